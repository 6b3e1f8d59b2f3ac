/*
 * test_console_lod.c - the level of detail of voxroot's rotate state over a
 * pty (tests/support/console.h): a held rotate key renders coarse frames,
 * then the full one after the quiet time; `lod off` renders only full ones.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdbool.h>
#include <stdint.h>

#include <cmocka.h>

#include <fcntl.h>
#include <limits.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "common/png.h"
#include "root/console.h"
#include "root/root.h"
#include "root/term.h"
#include "support/cluster.h"
#include "support/fixture.h"
#include "support/console.h"
#include "support/program.h"


static bool highlighted_now(const struct con *s, const char *text)
{
	struct con_screen sc;

	con_screen_read(s, &sc);
	return con_highlighted(&sc, text);
}

/* The render menu's Method window: @name instead of forward (the editor holds the current one). */
static void choose_method(struct con *s, const char *name)
{
	con_press(s, K_F3);
	for (unsigned i = 0; i < 3 && !highlighted_now(s, "Method"); i++)
		con_press(s, "m");
	con_assert_highlighted(s, "Method");
	con_press(s, K_RET);
	con_assert_shows(s, "Method: forward splat shear-warp");
	for (unsigned i = 0; i < 7; i++)   /* "forward" */
		con_press(s, "\177");
	con_type(s, name);
	con_press(s, K_RET);
	con_assert_shows(s, name);
}

/* From the menus into the rotate state of the render menu, its full frame drawn. */
static void enter_rotate(struct con *s)
{
	con_press(s, K_F3);
	con_press(s, "\033[1~");          /* Home */
	con_press(s, K_DOWN);
	con_assert_highlighted(s, "Rotate (arrows)");
	con_press(s, K_RET);
	con_assert_shows(s, "ROTATE  angles 0,0,0");
	con_assert_image_drawn(s);
}

/*
 * Three arrows in one write (a held key's repeats, queued behind a
 * frame): each frame is coarse (raycast-linear at rate 1, lod.h) and says
 * so; after the quiet time the full frame replaces it, the same bytes as
 * a script's render.  With `lod off` (L in the state) no frame is coarse.
 */
static void test_console_held_rotate_key_renders_coarse_then_full(void **state)
{
	struct con s;

	con_start(state, &s);
	con_load_phantom(&s);
	choose_method(&s, "raycast-linear");
	enter_rotate(&s);
	assert_false(con_captured_has(&s, "coarse"));
	con_press(&s, K_RIGHT K_RIGHT K_RIGHT);
	con_assert_shows(&s, "ROTATE  angles 0,30,0");
	assert_true(con_captured_has(&s, "coarse"));
	con_assert_not_shown(&s, "coarse");   /* the full frame came after the quiet time */
	con_press(&s, K_ESC);
	con_save_result_equals_voxroot(state, &s, "method raycast-linear; rot 0,30,0");
	con_quit_and_expect_restored(&s, "@");
	con_end(&s);
}

static void test_console_lod_off_renders_only_full_frames(void **state)
{
	struct con s;
	size_t before;

	con_start(state, &s);
	con_load_phantom(&s);
	choose_method(&s, "raycast-linear");
	enter_rotate(&s);
	con_assert_shows(&s, "lod on");
	con_press(&s, "l");
	con_assert_shows(&s, "lod off");
	before = s.total;
	con_press(&s, K_LEFT K_LEFT K_LEFT K_UP);
	con_assert_shows(&s, "ROTATE  angles -10,-30,0");
	assert_true(s.total > before);
	assert_false(con_captured_has(&s, "coarse"));
	con_press(&s, K_ESC);
	con_save_result_equals_voxroot(state, &s, "method raycast-linear; rot -10,-30,0");
	con_quit_and_expect_restored(&s, "@");
	con_end(&s);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_console_held_rotate_key_renders_coarse_then_full,
						fx_setup, con_teardown),
		cmocka_unit_test_setup_teardown(test_console_lod_off_renders_only_full_frames,
						fx_setup, con_teardown),
	};

	/*
	 * Each key here waits for the console to go quiet; emulated by qemu-user
	 * (with ASan) every key costs seconds and the whole exceeds its bound.
	 * The console's parts (keys, screen, prompt, menu, term, root) run their
	 * own tests under qemu; this one drives the program natively only.
	 */
	if (getenv("QEMU_RUN") && getenv("QEMU_RUN")[0]) {
		printf("test_console_lod: skipped under qemu-user (natively only: quiet-period timing)\n");
		return 0;
	}
	return cmocka_run_group_tests(tests, NULL, NULL);
}
