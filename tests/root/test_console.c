/*
 * test_console.c - voxroot's interactive console driven through a pty with
 * the key sequences a real terminal sends, its screen read back through an
 * independent terminal emulator (tests/support/console.h): the menus, the
 * highlighted entry, windows, the interactive states (rotate, z-cut,
 * slice), the debug pane, the shell, the bytes an arrow key costs.
 * test_console_lod.c has the rotate state's level of detail and
 * test_console_session.c the rest (hang-up, a lost board, the autopilot,
 * LUT edit, Load Image, the histogram, a cluster): three programs, since
 * every key waits for the console to go quiet and one would take longer
 * than a test program's bound on a slow machine.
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


static void test_console_f_keys_of_every_terminal_jump_to_the_top_menus(void **state)
{
	struct con s;
	size_t first, n;

	con_start(state, &s);
	first = s.total;
	con_assert_highlighted(&s, "F2 MAIN");
	con_assert_shows(&s, "Load Object");
	con_assert_highlighted(&s, "Load Object");
	con_assert_shows(&s, "Settings");
	con_assert_shows(&s, "Display none");      /* where results are shown: nowhere yet */
	con_press(&s, K_F3);
	con_assert_highlighted(&s, "F3 RENDER");
	con_assert_highlighted(&s, "Render");
	con_press(&s, K_F4);
	con_assert_highlighted(&s, "F4 OPTIONS");
	con_assert_shows(&s, "Step of rotation");
	con_press(&s, K_ESC "5");          /* the fallback: ESC digit */
	con_assert_highlighted(&s, "F5 COLOR");
	con_assert_shows(&s, "LUT 3 sixteen bands");
	con_press(&s, K_F7);
	con_assert_highlighted(&s, "F7 OBJECT");
	con_assert_shows(&s, "Median filter");
	con_press(&s, K_F2_LNX);
	con_assert_highlighted(&s, "F2 MAIN");
	con_press(&s, K_LEFT);             /* Left from the first menu: the last */
	con_assert_highlighted(&s, "F7 OBJECT");
	/* Ctrl-L: the whole screen again, the same screen */
	n = con_press(&s, "\014");
	assert_true(n > 256 && n > first / 2);   /* as much as the first draw, not a diff */
	con_assert_highlighted(&s, "F7 OBJECT");
	con_assert_shows(&s, "Settings");
	con_quit_and_expect_restored(&s, "@");
	con_end(&s);
}

static void test_console_arrows_move_the_highlight_for_under_256_bytes(void **state)
{
	static const char *const main_entries[] = { "Load Phantom", "Load Raw Object",
						     "Save Object", "Load Image" };
	struct con s;
	size_t n;

	con_start(state, &s);
	for (unsigned i = 0; i < 4; i++) {
		n = con_press(&s, K_DOWN);
		assert_true(n > 0);
		assert_true(n <= 256);
		con_assert_highlighted(&s, main_entries[i]);
	}
	n = con_press(&s, K_UP);
	assert_true(n > 0 && n <= 256);
	con_assert_highlighted(&s, "Save Object");
	/* a first letter selects; a key that means nothing beeps */
	con_press(&s, "q");
	con_assert_highlighted(&s, "Quit");
	assert_false(con_captured_has(&s, "\a"));
	con_press(&s, "z");
	assert_int_equal(s.last, 1);
	assert_true(con_captured_has(&s, "\a"));
	con_quit_and_expect_restored(&s, K_RET);   /* Quit runs `quit` */
	con_end(&s);
}

static void test_console_file_errors_open_a_window_and_keep_the_object(void **state)
{
	static const char header[] = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 16 16\n"
				     "encoding: raw\n\nshort";
	char cut[PATH_LEN];
	struct con s;
	struct con_screen sc;

	fx_path(state, "cut.nrrd", cut);
	fx_write_file(cut, header, sizeof(header) - 1);
	con_start(state, &s);
	con_load_phantom(&s);
	con_screen_read(&s, &sc);
	/* a missing file: the window refuses it and stays open */
	con_press(&s, K_ESC "2");
	con_press(&s, K_UP);
	con_assert_highlighted(&s, "Load Object");
	con_press(&s, K_RET);
	con_assert_shows(&s, "Object file");
	con_type(&s, "missing.nrrd");
	con_press(&s, K_RET);
	con_assert_shows(&s, "No such file or directory");
	con_assert_shows(&s, "Object file");
	con_press(&s, K_ESC);
	con_assert_not_shown(&s, "Object file");
	/* a truncated NRRD: it passes the window, the load fails in an error window */
	con_press(&s, K_RET);
	con_type(&s, "cut.nrrd");
	con_press(&s, K_RET);
	con_assert_shows(&s, "Error");
	con_assert_shows(&s, "cut.nrrd");
	con_assert_shows(&s, "any key closes");
	con_press(&s, "x");                /* any key closes it, and does nothing else */
	con_assert_not_shown(&s, "any key closes");
	assert_false(con_captured_has(&s, "\a"));
	con_assert_shows(&s, "phantom:head");
	con_quit_and_expect_restored(&s, "@");
	con_end(&s);
}

static void test_console_rotate_state_turns_by_the_step_and_renders(void **state)
{
	struct con s;

	con_start(state, &s);
	/* without an object the state cannot render: an error window, back in the menu */
	con_press(&s, K_F3);
	con_press(&s, K_DOWN);
	con_assert_highlighted(&s, "Rotate (arrows)");
	con_press(&s, K_RET);
	con_assert_shows(&s, "Error");
	con_press(&s, K_RET);
	con_assert_not_shown(&s, "ROTATE");
	con_load_phantom(&s);
	/* the step's window opens holding the step: "10", Backspace, "5" is 15 */
	con_press(&s, K_F4);
	con_press(&s, "s");
	con_assert_highlighted(&s, "Step of rotation");
	con_press(&s, K_RET);
	con_assert_shows(&s, "Degrees per arrow key (1..180)");
	con_press(&s, "\177");
	con_press(&s, "5");
	con_press(&s, K_RET);
	con_assert_shows(&s, "0,0,0  step 15");
	con_press(&s, K_F3);
	con_press(&s, K_RET);
	con_assert_shows(&s, "ROTATE  angles 0,0,0  step 15");
	con_assert_shows(&s, "+-Image");
	con_assert_image_drawn(&s);
	con_press(&s, K_RIGHT);
	con_assert_shows(&s, "ROTATE  angles 0,15,0");
	con_press(&s, K_UP);
	con_assert_shows(&s, "ROTATE  angles -15,15,0");
	con_press(&s, K_ESC);
	con_assert_not_shown(&s, "ROTATE");
	con_assert_shows(&s, "-15,15,0  step 15");
	con_save_result_equals_voxroot(state, &s, "rot -15,15,0");
	con_quit_and_expect_restored(&s, "@");
	con_end(&s);
}

static void test_console_zcut_and_slice_states_move_by_up_and_down(void **state)
{
	struct con s;

	con_start(state, &s);
	con_load_phantom(&s);
	con_press(&s, K_F3);
	con_press(&s, "z");
	con_assert_highlighted(&s, "Z-cut (Up/Down)");
	con_press(&s, K_RET);
	con_assert_shows(&s, "Z-CUT  zcut 0");
	con_press(&s, K_DOWN);             /* nearer than 0: nothing to move, a beep */
	assert_true(con_captured_has(&s, "\a"));
	con_press(&s, K_UP);
	con_press(&s, K_UP);
	con_assert_shows(&s, "Z-CUT  zcut 2");
	con_press(&s, K_ESC);
	con_assert_shows(&s, "zcut 2");
	con_press(&s, "b");
	con_assert_highlighted(&s, "Browse slices");
	con_press(&s, K_RET);
	con_assert_shows(&s, "SLICE  0 of");
	con_press(&s, K_UP);
	con_assert_shows(&s, "SLICE  1 of");
	con_assert_shows(&s, ",1:2");       /* the one-slice VOI */
	con_press(&s, K_ESC);
	con_assert_not_shown(&s, "SLICE");
	con_assert_shows(&s, "VOI     all");
	con_quit_and_expect_restored(&s, "@");
	con_end(&s);
}

static void test_console_debug_pane_and_greyed_out_grabber_settings(void **state)
{
	struct con s;

	con_start(state, &s);
	con_press(&s, "#");
	con_assert_shows(&s, "DEBUG  commands 0");
	con_assert_shows(&s, "link: none (work runs in this process)");
	con_press(&s, K_F6);
	con_assert_shows(&s, "Manual grab");
	con_assert_shows(&s, "(Grabber settings)");
	for (int i = 0; i < 4; i++)
		con_press(&s, K_DOWN);
	con_press(&s, K_RET);
	con_assert_shows(&s, "Not available");
	con_assert_shows(&s, "voxtfg --grab");
	con_press(&s, K_RET);
	con_assert_not_shown(&s, "Not available");
	con_press(&s, K_F3);
	con_press(&s, K_RET);              /* Render without an object: an error */
	con_assert_shows(&s, "Error");
	con_press(&s, " ");
	con_assert_shows(&s, "DEBUG  commands 1  errors 1");
	con_assert_shows(&s, "last: render");
	con_press(&s, "#");
	con_assert_not_shown(&s, "DEBUG");
	con_quit_and_expect_restored(&s, "@");
	con_end(&s);
}

static void test_console_shell_gets_the_terminal_restored_and_returns(void **state)
{
	char script[PATH_LEN], stty[PATH_LEN], text[PATH_LEN * 2 + 64], *old;
	struct con s;
	uint8_t *got;
	size_t n;

	fx_path(state, "shell.sh", script);
	fx_path(state, "stty.txt", stty);
	snprintf(text, sizeof(text), "#!/bin/sh\nstty -a > '%s'\nread line\necho \"$line\" >> '%s'\n",
		 stty, stty);
	fx_write_file(script, text, strlen(text));
	assert_int_equal(chmod(script, 0700), 0);
	old = getenv("SHELL") ? strdup(getenv("SHELL")) : NULL;
	setenv("SHELL", script, 1);
	con_start(state, &s);
	if (old)
		setenv("SHELL", old, 1);
	else
		unsetenv("SHELL");
	free(old);
	con_press(&s, "s");
	con_press(&s, "s");
	con_press(&s, "s");
	con_assert_highlighted(&s, "Shell");
	con_press(&s, K_RET);
	con_assert_not_shown(&s, "Settings");      /* the console cleared the screen for the shell */
	con_press(&s, "typed line\r");
	con_assert_shows(&s, "F2 MAIN");            /* back: the whole screen drawn again */
	con_assert_shows(&s, "Settings");
	got = fx_read_file(stty, &n);
	assert_non_null(memmem(got, n, " icanon", 7));
	assert_non_null(memmem(got, n, " echo ", 6));
	assert_non_null(memmem(got, n, "typed line\n", 11));
	free(got);
	con_quit_and_expect_restored(&s, "@");
	con_end(&s);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_console_f_keys_of_every_terminal_jump_to_the_top_menus,
						fx_setup, con_teardown),
		cmocka_unit_test_setup_teardown(test_console_arrows_move_the_highlight_for_under_256_bytes,
						fx_setup, con_teardown),
		cmocka_unit_test_setup_teardown(test_console_file_errors_open_a_window_and_keep_the_object,
						fx_setup, con_teardown),
		cmocka_unit_test_setup_teardown(test_console_rotate_state_turns_by_the_step_and_renders,
						fx_setup, con_teardown),
		cmocka_unit_test_setup_teardown(test_console_zcut_and_slice_states_move_by_up_and_down,
						fx_setup, con_teardown),
		cmocka_unit_test_setup_teardown(test_console_debug_pane_and_greyed_out_grabber_settings,
						fx_setup, con_teardown),
		cmocka_unit_test_setup_teardown(test_console_shell_gets_the_terminal_restored_and_returns,
						fx_setup, con_teardown),
	};

	/*
	 * Each key here waits for the console to go quiet; emulated by qemu-user
	 * (with ASan) every key costs seconds and the whole exceeds its bound.
	 * The console's parts (keys, screen, prompt, menu, term, root) run their
	 * own tests under qemu; this one drives the program natively only.
	 */
	if (getenv("QEMU_RUN") && getenv("QEMU_RUN")[0]) {
		printf("test_console: skipped under qemu-user (natively only: quiet-period timing)\n");
		return 0;
	}
	return cmocka_run_group_tests(tests, NULL, NULL);
}
