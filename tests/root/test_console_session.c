/*
 * test_console_session.c - voxroot's interactive console over a pty
 * (tests/support/console.h), whole sessions: the line hanging up, a board
 * lost mid-render, the autopilot, LUT edit, Load Image then Save Result,
 * the histogram's bars, load progress and the link's counters on a
 * cluster, and the terminal's settings after quit.  The menus and states
 * are in test_console.c.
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


static void test_console_ends_when_the_line_hangs_up(void **state)
{
	struct con s;
	int status;

	con_start(state, &s);
	close(s.master);               /* the terminal goes away: the console must not spin or hang */
	s.master = -1;
	/*
	 * The line is the child's controlling terminal, so the kernel's SIGHUP
	 * ends it (term.c restores first); on a line that is not, the read's
	 * -ECONNRESET does (status 1).
	 */
	status = con_wait(&s);
	assert_true(status == 1 || status == 128 + SIGHUP);
	con_end(&s);
}

/* The console child's voxnode boards (its children), their pids in @pids. */
static unsigned board_pids(pid_t parent, pid_t *pids, unsigned max)
{
	char path[64];
	unsigned n = 0;
	FILE *f;
	int pid;

	snprintf(path, sizeof(path), "/proc/%d/task/%d/children", (int)parent, (int)parent);
	f = fopen(path, "r");
	assert_non_null(f);
	while (n < max && fscanf(f, "%d", &pid) == 1)
		pids[n++] = pid;
	fclose(f);
	return n;
}

static void test_console_a_node_lost_mid_render_opens_an_error_window_and_stays_usable(void **state)
{
	char node[PATH_LEN], dir[PATH_LEN];
	struct con s;
	pid_t pids[8];
	unsigned n;

	/* the boards come from VOX_BIN, which the child (in the test directory) must find */
	program_path("voxnode", node);
	assert_non_null(realpath(node, dir));
	*strrchr(dir, '/') = '\0';
	setenv("VOX_BIN", dir, 1);
	con_start(state, &s);
	con_load_phantom(&s);
	con_press(&s, K_F4);
	con_assert_highlighted(&s, "Cluster");
	con_press(&s, K_RET);
	con_type(&s, "2x1,tcp");
	con_press(&s, K_RET);
	con_assert_shows(&s, "Cluster 2x1,tcp");
	n = board_pids(s.pid, pids, 8);
	assert_int_equal(n, 2);
	kill(pids[1], SIGKILL);
	con_press(&s, K_F3);
	con_press(&s, K_RET);
	/* the controller's words for the loss, in the error window */
	con_assert_shows(&s, "render: ");
	con_assert_shows(&s, "any key closes");
	con_press(&s, "x");
	con_assert_not_shown(&s, "any key closes");
	/* still usable: the menu moves, the object is held */
	con_press(&s, K_DOWN);
	con_assert_highlighted(&s, "Rotate (arrows)");
	con_assert_shows(&s, "phantom:head");
	con_quit_and_expect_restored(&s, "@");
	con_end(&s);
}

/* The two files hold the same bytes. */
static void assert_same_file(const char *a_path, const char *b_path)
{
	uint8_t *a, *b;
	size_t na, nb;

	a = fx_read_file(a_path, &na);
	b = fx_read_file(b_path, &nb);
	assert_true(na > 0);
	assert_int_equal(na, nb);
	assert_memory_equal(a, b, na);
	free(a);
	free(b);
}

/* Wait (bounded) until the console has written @path. */
static void wait_for_file(struct con *s, const char *path)
{
	long limit = con_now_ms() + 20000L * cluster_time_scale();

	while (access(path, R_OK) && con_now_ms() < limit)
		con_drain(s);
	assert_int_equal(access(path, R_OK), 0);
}

/*
 * The autopilot's line comes to show step @n or later, or a later round
 * (bounded); false if it never does.
 */
static bool autopilot_reaches(struct con *s, unsigned n)
{
	long limit = con_now_ms() + 20000L * cluster_time_scale();
	struct con_screen sc;

	do {
		unsigned step, steps, round;
		int r;

		con_drain(s);
		con_screen_read(s, &sc);
		r = con_screen_find(&sc, "AUTOPILOT step ");
		if (r >= 0 && sscanf(strstr(sc.text[r], "AUTOPILOT step "),
				     "AUTOPILOT step %u/%u  round %u", &step, &steps, &round) == 3 &&
		    (step >= n || round > 1))
			return true;
	} while (con_now_ms() < limit);
	con_screen_print(&sc);
	return false;
}

static void test_console_autopilot_runs_the_demo_until_f10_and_at_quits(void **state)
{
	struct con s;
	size_t beeps_before;

	con_start(state, &s);
	con_press(&s, K_F9);
	con_assert_shows(&s, "AUTOPILOT step");
	/*
	 * Step by step, on its own: the step count grows past the load and the
	 * first turn (a loaded machine may read the screen only several steps
	 * later, so the test asks for "at least", not for one step's screen).
	 */
	assert_true(autopilot_reaches(&s, 3));
	con_assert_shows(&s, "phantom:head");
	con_assert_image_drawn(&s);
	/* other keys beep and do nothing */
	assert_false(con_captured_has(&s, "\a"));
	beeps_before = s.total;
	con_press(&s, K_DOWN);
	assert_true(con_captured_has(&s, "\a"));
	assert_true(s.total > beeps_before);
	con_press(&s, K_F10);
	con_assert_not_shown(&s, "AUTOPILOT");
	con_assert_shows(&s, "phantom:head");
	con_assert_shows(&s, "Load Object");   /* the menu is back */
	/* stopped: nothing more runs, the screen stays as it is */
	usleep(900 * 1000);
	assert_int_equal(con_drain(&s), 0);
	/* ESC 9 is F9 too; '@' quits even while the autopilot runs */
	con_press(&s, K_ESC "9");
	con_assert_shows(&s, "AUTOPILOT step");
	con_quit_and_expect_restored(&s, "@");
	con_end(&s);
}

static void test_console_lut_edit_sets_entries_with_lut_entry(void **state)
{
	char got[PATH_LEN], ref[PATH_LEN], args[2 * PATH_LEN], cmd[3 * PATH_LEN];
	struct con s;

	fx_path(state, "e.lut", got);
	fx_path(state, "ref.lut", ref);
	con_start(state, &s);
	con_load_phantom(&s);
	con_press(&s, K_F3);
	con_press(&s, K_RET);              /* Render: an image for the preview */
	con_press(&s, K_ESC "5");
	con_press(&s, "e");
	con_assert_highlighted(&s, "Edit LUT");
	con_press(&s, K_RET);
	con_assert_shows(&s, "LUT EDIT  entry 0  [R 0]  G 0   B 0");
	con_assert_shows(&s, "entries   0..31  | ");
	con_assert_image_drawn(&s);        /* the preview through the active LUT */
	con_press(&s, K_DOWN);             /* no entry below 0: a beep */
	assert_true(con_captured_has(&s, "\a"));
	con_press(&s, K_UP);
	con_press(&s, K_UP);
	con_assert_shows(&s, "LUT EDIT  entry 2  [R 2]  G 2   B 2");
	con_press(&s, "+");
	con_assert_shows(&s, "entry 2  [R 3]  G 2   B 2");
	con_press(&s, K_RIGHT);
	con_press(&s, K_PGUP);
	con_assert_shows(&s, "entry 2   R 3  [G 18]  B 2");
	con_press(&s, "-");
	con_assert_shows(&s, "entry 2   R 3  [G 17]  B 2");
	con_press(&s, K_ESC);
	con_assert_not_shown(&s, "LUT EDIT");
	/* Save LUT writes the edited table: the same bytes as the commands in a script */
	con_press(&s, "s");
	con_assert_highlighted(&s, "Save LUT");
	con_press(&s, K_RET);
	con_type(&s, "e.lut");
	con_press(&s, K_RET);
	wait_for_file(&s, got);
	snprintf(args, sizeof(args), "-c 'lut-entry 2 3,2,2; lut-entry 2 3,18,2; "
		 "lut-entry 2 3,17,2; save-lut \"%s\"'", ref);
	program_command(cmd, sizeof(cmd), "voxroot", args);
	assert_int_equal(system(cmd), 0);
	assert_same_file(got, ref);
	con_quit_and_expect_restored(&s, "@");
	con_end(&s);
}

static void test_console_load_image_then_save_result_writes_the_same_png(void **state)
{
	char in[PATH_LEN], out[PATH_LEN];
	struct vox_err err = { 0 };
	uint8_t pix[24 * 16];
	struct con s;

	for (unsigned i = 0; i < sizeof(pix); i++)
		pix[i] = (uint8_t)(i * 7 + i / 24);
	fx_path(state, "i.png", in);
	fx_path(state, "o.png", out);
	assert_int_equal(vox_png_write_grey(in, pix, 24, 16, &err), 0);
	con_start(state, &s);
	for (unsigned i = 0; i < 4; i++)
		con_press(&s, K_DOWN);
	con_assert_highlighted(&s, "Load Image");
	con_press(&s, K_RET);
	con_assert_shows(&s, "Image file to read");
	con_type(&s, "i.png");
	con_press(&s, K_RET);
	con_assert_not_shown(&s, "Image file to read");
	con_assert_not_shown(&s, "Error");
	con_press(&s, K_DOWN);
	con_assert_highlighted(&s, "Save Result");
	con_press(&s, K_RET);
	con_type(&s, "o.png");
	con_press(&s, K_RET);
	wait_for_file(&s, out);
	assert_same_file(out, in);
	con_quit_and_expect_restored(&s, "@");
	con_end(&s);
}

/* Cells of '#' (histogram bars) on the screen's rows @r0..@r1. */
static unsigned bar_cells(const struct con_screen *sc, int r0, int r1)
{
	unsigned n = 0;

	for (int r = r0; r <= r1; r++)
		for (int c = 0; c < CON_COLS; c++)
			n += sc->text[r][c] == '#';
	return n;
}

static void test_console_histogram_window_shows_bars(void **state)
{
	struct con s;
	struct con_screen sc;
	int top;

	con_start(state, &s);
	con_load_phantom(&s);
	con_press(&s, K_F7);
	con_press(&s, "h");
	con_assert_highlighted(&s, "Histogram (bars)");
	con_press(&s, K_RET);
	con_assert_shows(&s, "voxels, largest column");
	con_screen_read(&s, &sc);
	top = con_screen_find(&sc, "voxels, largest column");
	assert_true(top >= 0 && top + 12 < CON_ROWS);
	assert_true(bar_cells(&sc, top + 1, top + 10) > 10);
	assert_non_null(strstr(sc.text[top + 11], "0"));
	assert_non_null(strstr(sc.text[top + 11], "255"));
	con_press(&s, "x");                /* any key closes it */
	con_assert_not_shown(&s, "largest column");
	assert_false(con_captured_has(&s, "\a"));
	/* the file entry is still there */
	con_press(&s, "h");
	con_assert_highlighted(&s, "Histogram to file");
	con_quit_and_expect_restored(&s, "@");
	con_end(&s);
}

/* The console wrote "WHAT" then blanks and a percentage ("load  37%") at some point. */
static bool captured_progress(const struct con *s, const char *what)
{
	size_t n, w = strlen(what);
	uint8_t *all = fx_read_file(s->capture, &n);
	bool found = false;

	for (uint8_t *p = all; !found && (p = memmem(p, n - (size_t)(p - all), what, w)); p++) {
		size_t i = w;
		while (p + i < all + n && p[i] == ' ')
			i++;
		if (i == w || p + i >= all + n || p[i] < '0' || p[i] > '9')
			continue;
		while (p + i < all + n && p[i] >= '0' && p[i] <= '9')
			i++;
		found = p + i < all + n && p[i] == '%';
	}
	free(all);
	return found;
}

static void test_console_on_a_cluster_shows_load_progress_and_the_link(void **state)
{
	static const char *const args[] = { "--cluster", "2x2,tcp", NULL };
	char node[PATH_LEN], dir[PATH_LEN];
	struct con s;
	struct con_screen sc;
	unsigned long long fin, fout, bin, bout;
	int r;

	program_path("voxnode", node);
	assert_non_null(realpath(node, dir));
	*strrchr(dir, '/') = '\0';
	setenv("VOX_BIN", dir, 1);
	con_start_with(state, &s, args);
	con_assert_shows(&s, "Cluster 2x2,tcp");
	con_load_phantom(&s);
	assert_true(captured_progress(&s, "load "));
	con_assert_not_shown(&s, "load 100%");   /* gone once the load is done */
	con_press(&s, "#");
	con_assert_shows(&s, "link  frames in ");
	con_screen_read(&s, &sc);
	r = con_screen_find(&sc, "link  frames in ");
	assert_int_equal(sscanf(strstr(sc.text[r], "link"), "link  frames in %llu out %llu  bytes in %llu out %llu",
				&fin, &fout, &bin, &bout), 4);
	assert_true(fin > 0 && fout > 0 && bin > 0);
	assert_true(bout > 16 * 16 * 16);    /* the object went out */
	con_quit_and_expect_restored(&s, "@");
	con_end(&s);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_console_ends_when_the_line_hangs_up,
						fx_setup, con_teardown),
		cmocka_unit_test_setup_teardown(test_console_a_node_lost_mid_render_opens_an_error_window_and_stays_usable,
						fx_setup, con_teardown),
		cmocka_unit_test_setup_teardown(test_console_autopilot_runs_the_demo_until_f10_and_at_quits,
						fx_setup, con_teardown),
		cmocka_unit_test_setup_teardown(test_console_lut_edit_sets_entries_with_lut_entry,
						fx_setup, con_teardown),
		cmocka_unit_test_setup_teardown(test_console_load_image_then_save_result_writes_the_same_png,
						fx_setup, con_teardown),
		cmocka_unit_test_setup_teardown(test_console_histogram_window_shows_bars,
						fx_setup, con_teardown),
		cmocka_unit_test_setup_teardown(test_console_on_a_cluster_shows_load_progress_and_the_link,
						fx_setup, con_teardown),
	};

	/*
	 * Each key here waits for the console to go quiet; emulated by qemu-user
	 * (with ASan) every key costs seconds and the whole exceeds its bound.
	 * The console's parts (keys, screen, prompt, menu, term, root) run their
	 * own tests under qemu; this one drives the program natively only.
	 */
	if (getenv("QEMU_RUN") && getenv("QEMU_RUN")[0]) {
		printf("test_console_session: skipped under qemu-user (natively only: quiet-period timing)\n");
		return 0;
	}
	return cmocka_run_group_tests(tests, NULL, NULL);
}
