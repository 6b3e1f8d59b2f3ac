/*
 * test_console.c - voxroot's interactive console driven through a pty
 * with the key sequences a real terminal sends, its screen read back
 * through an independent terminal emulator (Debian's python3-pyte, in
 * tests/root/pty_screen.py), not the console's own screen model: menus,
 * the highlighted entry, windows, the interactive states, the shell, the
 * bytes an arrow key costs, a board lost mid-render, the autopilot, LUT
 * edit, Load Image, the histogram's bars, load progress and the link's
 * counters on a cluster, and the terminal's settings after quit.
 *
 * The console is the voxroot program (`voxroot --tty PATH`), in a forked
 * child on the pty's slave side; the test is the terminal on the master side
 * and keeps every byte the console wrote in a file for the emulator.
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
#include "support/program.h"

#define ROWS 24
#define COLS 80
#define QUIET_MS 150          /* a key is done when the console has sent nothing for this long */
#define PYTHON "/usr/bin/python3"   /* Debian's, where python3-pyte lives */

/* Keys as a terminal sends them. */
#define K_UP     "\033[A"
#define K_DOWN   "\033[B"
#define K_RIGHT  "\033[C"
#define K_LEFT   "\033[D"
#define K_F3     "\033[13~"   /* VT220/xterm */
#define K_F4     "\033OS"     /* xterm PF4 */
#define K_F2_LNX "\033[[B"    /* Linux console */
#define K_F6     "\033[17~"
#define K_F7     "\033[18~"
#define K_F9     "\033[20~"
#define K_F10    "\033[21~"
#define K_PGUP   "\033[5~"
#define K_ESC    "\033"
#define K_RET    "\r"

struct session {
	int master;
	int slave;            /* the test's own view of the line: its settings */
	pid_t pid;
	char capture[PATH_LEN];
	FILE *out;
	size_t total;         /* bytes the console has written */
	size_t last;          /* of which after the last key */
	struct termios before;
};

struct screen {
	char text[ROWS][COLS + 2];
	char rev[ROWS][COLS + 2];
	int crow, ccol, cvisible;
};

static long now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec * 1000L + ts.tv_nsec / 1000000L;
}

/* The console child of the running test, killed by the teardown if the test fails. */
static pid_t live_child;

static int console_teardown(void **state)
{
	if (live_child > 0) {
		kill(live_child, SIGKILL);
		waitpid(live_child, NULL, 0);
		live_child = 0;
	}
	return fx_teardown(state);
}

/*
 * The child: the voxroot program with its menu console on the slave side
 * (`voxroot --tty PATH`, then @extra, NULL-ended, if not NULL), in the
 * test directory (so file names typed stay short).
 */
static void console_child(int master, const char *path, const char *dir, const char *const *extra)
{
	const char *qemu = getenv("QEMU_RUN");
	char rel[PATH_LEN], prog[PATH_MAX];
	const char *argv[12];
	int fd, n = 0;

	program_path("voxroot", rel);
	if (!realpath(rel, prog))   /* the child changes directory before it runs it */
		_exit(88);
	close(master);              /* the test's end: a hang-up is the test closing it */
	setsid();
	if (chdir(dir))
		_exit(89);
	fd = open(path, O_RDWR);   /* the session's controlling terminal */
	if (fd < 0)
		_exit(90);
	if (qemu && qemu[0])
		argv[n++] = qemu;
	argv[n++] = prog;
	argv[n++] = "--tty";
	argv[n++] = path;
	for (unsigned i = 0; extra && extra[i] && n < 11; i++)
		argv[n++] = extra[i];
	argv[n] = NULL;
	execvp(argv[0], (char **)argv);
	_exit(127);
}

/* Read what the console sends until it is quiet (bounded); returns the bytes read. */
static size_t drain(struct session *s)
{
	long limit = now_ms() + 10000L * cluster_time_scale();
	long quiet = QUIET_MS * cluster_time_scale();  /* emulated, the console is slower */
	size_t got = 0;
	char buf[4096];

	while (s->master >= 0) {
		struct pollfd p = { .fd = s->master, .events = POLLIN };
		/* the first bytes of a session wait for the program to start (bounded) */
		int n = poll(&p, 1, s->total == 0 && got == 0 ? (int)(limit - now_ms()) : (int)quiet);
		ssize_t r;

		if (n == 0 || now_ms() > limit)
			break;
		r = read(s->master, buf, sizeof(buf));
		if (r <= 0)
			break;   /* EIO: the slave side is closed */
		fwrite(buf, 1, (size_t)r, s->out);
		got += (size_t)r;
	}
	fflush(s->out);
	s->total += got;
	return got;
}

/* Start voxroot's console on a new pty with @extra arguments (NULL: none). */
static void session_start_with(void **state, struct session *s, const char *const *extra)
{
	struct winsize ws = { .ws_row = ROWS, .ws_col = COLS };
	char path[64];

	memset(s, 0, sizeof(*s));
	s->master = posix_openpt(O_RDWR | O_NOCTTY);
	assert_true(s->master >= 0);
	assert_int_equal(grantpt(s->master), 0);
	assert_int_equal(unlockpt(s->master), 0);
	assert_int_equal(ptsname_r(s->master, path, sizeof(path)), 0);
	assert_int_equal(ioctl(s->master, TIOCSWINSZ, &ws), 0);
	s->slave = open(path, O_RDWR | O_NOCTTY);
	assert_true(s->slave >= 0);
	assert_int_equal(tcgetattr(s->slave, &s->before), 0);
	fx_path(state, "console.bytes", s->capture);
	s->out = fopen(s->capture, "wb");
	assert_non_null(s->out);
	fflush(NULL);
	s->pid = fork();
	assert_true(s->pid >= 0);
	if (s->pid == 0)
		console_child(s->master, path, ((struct fx *)*state)->dir, extra);
	live_child = s->pid;
	drain(s);
	assert_true(s->total > 0);
}

static void session_start(void **state, struct session *s)
{
	session_start_with(state, s, NULL);
}

/* Send @keys (one key or several), then wait until the console is done. */
static size_t press(struct session *s, const char *keys)
{
	size_t n = strlen(keys);

	assert_int_equal(write(s->master, keys, n), (ssize_t)n);
	s->last = drain(s);
	return s->last;
}

/* Type @text as single keys. */
static void type(struct session *s, const char *text)
{
	char one[2] = { 0, 0 };

	for (const char *p = text; *p; p++) {
		one[0] = *p;
		press(s, one);
	}
}

/* The child's exit status, waiting at most a few seconds (then it is killed: a failure). */
static int session_wait(struct session *s)
{
	long limit = now_ms() + 10000L * cluster_time_scale();
	int status = 0;
	pid_t w;

	while ((w = waitpid(s->pid, &status, WNOHANG)) == 0 && now_ms() < limit) {
		drain(s);
		usleep(20000);
	}
	if (w == 0) {
		kill(s->pid, SIGKILL);
		waitpid(s->pid, &status, 0);
		fail_msg("the console did not end");
	}
	drain(s);
	s->pid = 0;
	live_child = 0;
	return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

static void session_end(struct session *s)
{
	if (s->pid > 0) {
		kill(s->pid, SIGKILL);
		waitpid(s->pid, NULL, 0);
		live_child = 0;
	}
	fclose(s->out);
	close(s->slave);
	if (s->master >= 0)
		close(s->master);
}

/* What the terminal shows now, through pyte. */
static void screen_read(const struct session *s, struct screen *sc)
{
	char cmd[PATH_LEN * 2 + 64], script[PATH_LEN], line[256];
	const char *file = __FILE__;
	const char *slash = strrchr(file, '/');
	FILE *p;

	assert_int_equal(access(PYTHON, X_OK), 0);
	snprintf(script, sizeof(script), "%.*s/pty_screen.py", slash ? (int)(slash - file) : 1,
		 slash ? file : ".");
	assert_int_equal(access(script, R_OK), 0);
	snprintf(cmd, sizeof(cmd), "%s %s %s %d %d", PYTHON, script, s->capture, ROWS, COLS);
	p = popen(cmd, "r");
	assert_non_null(p);
	memset(sc, 0, sizeof(*sc));
	for (int r = 0; r < 2 * ROWS; r++) {
		char *dst = r < ROWS ? sc->text[r] : sc->rev[r - ROWS];
		assert_non_null(fgets(line, sizeof(line), p));
		line[strcspn(line, "\n")] = '\0';
		line[COLS + 1] = '\0';
		memcpy(dst, line, strlen(line) + 1);
	}
	assert_non_null(fgets(line, sizeof(line), p));
	assert_int_equal(sscanf(line, "cursor %d %d %d", &sc->crow, &sc->ccol, &sc->cvisible), 3);
	assert_int_equal(pclose(p), 0);
}

static void screen_print(const struct screen *sc)
{
	if (!sc)
		return;
	for (int r = 0; r < ROWS; r++)
		print_message("|%s|\n", sc->text[r]);
}

/* The row showing @text, or -1. */
static int screen_find(const struct screen *sc, const char *text)
{
	for (int r = 0; r < ROWS; r++)
		if (strstr(sc->text[r], text))
			return r;
	return -1;
}

enum want { WANT_SHOWN, WANT_GONE, WANT_HIGHLIGHTED, WANT_IMAGE };

/* @text is on the screen with every one of its cells in reverse video (the highlight). */
static bool highlighted(const struct screen *sc, const char *text)
{
	int r = screen_find(sc, text);
	size_t c0;

	if (r < 0)
		return false;
	c0 = (size_t)(strstr(sc->text[r], text) - sc->text[r]);
	for (size_t c = c0; c < c0 + strlen(text); c++)
		if (sc->rev[r][c] != 'R')
			return false;
	return true;
}

/* In a state the image's ASCII preview fills the menu's box: some cell of the ramp is not blank. */
static bool image_drawn(const struct screen *sc)
{
	for (int r = 3; r < 13; r++)
		for (int c = 3; c < 35; c++)
			if (strchr(".:-=+*#%@", sc->text[r][c]))
				return true;
	return false;
}

static bool screen_has(const struct screen *sc, enum want w, const char *text)
{
	switch (w) {
	case WANT_SHOWN: return screen_find(sc, text) >= 0;
	case WANT_GONE: return screen_find(sc, text) < 0;
	case WANT_HIGHLIGHTED: return highlighted(sc, text);
	case WANT_IMAGE: return image_drawn(sc);
	}
	return false;
}

/*
 * The screen comes to be as @w says (bounded; a loaded machine may be
 * slow, work such as starting a cluster takes a while), else the test fails
 * showing the screen.
 */
static void expect(struct session *s, enum want w, const char *text)
{
	static const char *const words[] = { "show", "stop showing", "highlight", "draw an image" };
	long limit = now_ms() + 20000L * cluster_time_scale();
	struct screen sc;

	for (;;) {
		screen_read(s, &sc);
		if (screen_has(&sc, w, text))
			return;
		if (now_ms() > limit)
			break;
		drain(s);
	}
	screen_print(&sc);
	fail_msg("the screen did not %s \"%s\"", words[w], text ? text : "");
}

static void assert_shows(struct session *s, const char *text)
{
	expect(s, WANT_SHOWN, text);
}

static void assert_not_shown(struct session *s, const char *text)
{
	expect(s, WANT_GONE, text);
}

static void assert_highlighted(struct session *s, const char *text)
{
	expect(s, WANT_HIGHLIGHTED, text);
}

static void assert_image_drawn(struct session *s)
{
	expect(s, WANT_IMAGE, NULL);
}

static bool captured_has(const struct session *s, const char *bytes)
{
	size_t n;
	uint8_t *all = fx_read_file(s->capture, &n);
	bool found = memmem(all, n, bytes, strlen(bytes)) != NULL;

	free(all);
	return found;
}

static void quit_and_expect_restored(struct session *s, const char *keys)
{
	struct termios after;

	press(s, keys);
	assert_int_equal(session_wait(s), 0);
	assert_int_equal(tcgetattr(s->slave, &after), 0);
	assert_int_equal(after.c_lflag, s->before.c_lflag);
	assert_int_equal(after.c_iflag, s->before.c_iflag);
	assert_int_equal(after.c_oflag, s->before.c_oflag);
	assert_int_equal(after.c_cflag, s->before.c_cflag);
	assert_memory_equal(after.c_cc, s->before.c_cc, sizeof(after.c_cc));
}

/* ---- the tests ---- */

static void test_console_f_keys_of_every_terminal_jump_to_the_top_menus(void **state)
{
	struct session s;
	size_t first, n;

	session_start(state, &s);
	first = s.total;
	assert_highlighted(&s, "F2 MAIN");
	assert_shows(&s, "Load Object");
	assert_highlighted(&s, "Load Object");
	assert_shows(&s, "Settings");
	assert_shows(&s, "Display none");      /* where results are shown: nowhere yet */
	press(&s, K_F3);
	assert_highlighted(&s, "F3 RENDER");
	assert_highlighted(&s, "Render");
	press(&s, K_F4);
	assert_highlighted(&s, "F4 OPTIONS");
	assert_shows(&s, "Step of rotation");
	press(&s, K_ESC "5");          /* the fallback: ESC digit */
	assert_highlighted(&s, "F5 COLOR");
	assert_shows(&s, "LUT 3 sixteen bands");
	press(&s, K_F7);
	assert_highlighted(&s, "F7 OBJECT");
	assert_shows(&s, "Median filter");
	press(&s, K_F2_LNX);
	assert_highlighted(&s, "F2 MAIN");
	press(&s, K_LEFT);             /* Left from the first menu: the last */
	assert_highlighted(&s, "F7 OBJECT");
	/* Ctrl-L: the whole screen again, the same screen */
	n = press(&s, "\014");
	assert_true(n > 256 && n > first / 2);   /* as much as the first draw, not a diff */
	assert_highlighted(&s, "F7 OBJECT");
	assert_shows(&s, "Settings");
	quit_and_expect_restored(&s, "@");
	session_end(&s);
}

static void test_console_arrows_move_the_highlight_for_under_256_bytes(void **state)
{
	static const char *const main_entries[] = { "Load Phantom", "Load Raw Object",
						     "Save Object", "Load Image" };
	struct session s;
	size_t n;

	session_start(state, &s);
	for (unsigned i = 0; i < 4; i++) {
		n = press(&s, K_DOWN);
		assert_true(n > 0);
		assert_true(n <= 256);
		assert_highlighted(&s, main_entries[i]);
	}
	n = press(&s, K_UP);
	assert_true(n > 0 && n <= 256);
	assert_highlighted(&s, "Save Object");
	/* a first letter selects; a key that means nothing beeps */
	press(&s, "q");
	assert_highlighted(&s, "Quit");
	assert_false(captured_has(&s, "\a"));
	press(&s, "z");
	assert_int_equal(s.last, 1);
	assert_true(captured_has(&s, "\a"));
	quit_and_expect_restored(&s, K_RET);   /* Quit runs `quit` */
	session_end(&s);
}

static void load_phantom(struct session *s)
{
	press(s, K_ESC "2");
	press(s, "\033[1;5~");         /* Home (a modifier parameter is ignored) */
	press(s, "l");                 /* from Load Object: the next "L", Load Phantom */
	assert_highlighted(s, "Load Phantom");
	press(s, K_RET);
	assert_shows(s, "Phantom (head");
	type(s, "head");
	press(s, K_RET);
	assert_not_shown(s, "Phantom (head");
	assert_shows(s, "phantom:head");
}

static void test_console_file_errors_open_a_window_and_keep_the_object(void **state)
{
	static const char header[] = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 16 16\n"
				     "encoding: raw\n\nshort";
	char cut[PATH_LEN];
	struct session s;
	struct screen sc;

	fx_path(state, "cut.nrrd", cut);
	fx_write_file(cut, header, sizeof(header) - 1);
	session_start(state, &s);
	load_phantom(&s);
	screen_read(&s, &sc);
	/* a missing file: the window refuses it and stays open */
	press(&s, K_ESC "2");
	press(&s, K_UP);
	assert_highlighted(&s, "Load Object");
	press(&s, K_RET);
	assert_shows(&s, "Object file");
	type(&s, "missing.nrrd");
	press(&s, K_RET);
	assert_shows(&s, "No such file or directory");
	assert_shows(&s, "Object file");
	press(&s, K_ESC);
	assert_not_shown(&s, "Object file");
	/* a truncated NRRD: it passes the window, the load fails in an error window */
	press(&s, K_RET);
	type(&s, "cut.nrrd");
	press(&s, K_RET);
	assert_shows(&s, "Error");
	assert_shows(&s, "cut.nrrd");
	assert_shows(&s, "any key closes");
	press(&s, "x");                /* any key closes it, and does nothing else */
	assert_not_shown(&s, "any key closes");
	assert_false(captured_has(&s, "\a"));
	assert_shows(&s, "phantom:head");
	quit_and_expect_restored(&s, "@");
	session_end(&s);
}

/*
 * MAIN's Save Result writes the last render: the same bytes as voxroot -c
 * with the same settings (@settings: the commands that set them).
 */
static void save_result_equals_voxroot(void **state, struct session *s, const char *settings)
{
	char out[PATH_LEN], ref[PATH_LEN], args[3 * PATH_LEN], cmd[4 * PATH_LEN];
	long limit = now_ms() + 20000L * cluster_time_scale();
	uint8_t *a, *b;
	size_t na, nb;

	fx_path(state, "out.png", out);
	fx_path(state, "ref.png", ref);
	press(s, K_ESC "2");
	press(s, "\033[1~");          /* Home */
	press(s, "s");
	press(s, "s");
	assert_highlighted(s, "Save Result");
	press(s, K_RET);
	type(s, "out.png");
	press(s, K_RET);
	assert_not_shown(s, "Image file to write");
	while (access(out, R_OK) && now_ms() < limit)
		drain(s);
	snprintf(args, sizeof(args), "-c 'load phantom:head; %s; render; save \"%s\"'", settings, ref);
	program_command(cmd, sizeof(cmd), "voxroot", args);
	assert_int_equal(system(cmd), 0);
	a = fx_read_file(out, &na);
	b = fx_read_file(ref, &nb);
	assert_true(na > 8);
	assert_memory_equal(a, "\x89PNG", 4);
	assert_int_equal(na, nb);
	assert_memory_equal(a, b, na);
	free(a);
	free(b);
}

static void test_console_rotate_state_turns_by_the_step_and_renders(void **state)
{
	struct session s;

	session_start(state, &s);
	/* without an object the state cannot render: an error window, back in the menu */
	press(&s, K_F3);
	press(&s, K_DOWN);
	assert_highlighted(&s, "Rotate (arrows)");
	press(&s, K_RET);
	assert_shows(&s, "Error");
	press(&s, K_RET);
	assert_not_shown(&s, "ROTATE");
	load_phantom(&s);
	/* the step's window opens holding the step: "10", Backspace, "5" is 15 */
	press(&s, K_F4);
	press(&s, "s");
	assert_highlighted(&s, "Step of rotation");
	press(&s, K_RET);
	assert_shows(&s, "Degrees per arrow key (1..180)");
	press(&s, "\177");
	press(&s, "5");
	press(&s, K_RET);
	assert_shows(&s, "0,0,0  step 15");
	press(&s, K_F3);
	press(&s, K_RET);
	assert_shows(&s, "ROTATE  angles 0,0,0  step 15");
	assert_shows(&s, "+-Image");
	assert_image_drawn(&s);
	press(&s, K_RIGHT);
	assert_shows(&s, "ROTATE  angles 0,15,0");
	press(&s, K_UP);
	assert_shows(&s, "ROTATE  angles -15,15,0");
	press(&s, K_ESC);
	assert_not_shown(&s, "ROTATE");
	assert_shows(&s, "-15,15,0  step 15");
	save_result_equals_voxroot(state, &s, "rot -15,15,0");
	quit_and_expect_restored(&s, "@");
	session_end(&s);
}

static bool highlighted_now(const struct session *s, const char *text)
{
	struct screen sc;

	screen_read(s, &sc);
	return highlighted(&sc, text);
}

/* The render menu's Method window: @name instead of forward (the editor holds the current one). */
static void choose_method(struct session *s, const char *name)
{
	press(s, K_F3);
	for (unsigned i = 0; i < 3 && !highlighted_now(s, "Method"); i++)
		press(s, "m");
	assert_highlighted(s, "Method");
	press(s, K_RET);
	assert_shows(s, "Method: forward splat shear-warp");
	for (unsigned i = 0; i < 7; i++)   /* "forward" */
		press(s, "\177");
	type(s, name);
	press(s, K_RET);
	assert_shows(s, name);
}

/* From the menus into the rotate state of the render menu, its full frame drawn. */
static void enter_rotate(struct session *s)
{
	press(s, K_F3);
	press(s, "\033[1~");          /* Home */
	press(s, K_DOWN);
	assert_highlighted(s, "Rotate (arrows)");
	press(s, K_RET);
	assert_shows(s, "ROTATE  angles 0,0,0");
	assert_image_drawn(s);
}

/*
 * Three arrows in one write (a held key's repeats, queued behind a
 * frame): each frame is coarse (raycast-linear at rate 1, lod.h) and says
 * so; after the quiet time the full frame replaces it, the same bytes as
 * a script's render.  With `lod off` (L in the state) no frame is coarse.
 */
static void test_console_held_rotate_key_renders_coarse_then_full(void **state)
{
	struct session s;

	session_start(state, &s);
	load_phantom(&s);
	choose_method(&s, "raycast-linear");
	enter_rotate(&s);
	assert_false(captured_has(&s, "coarse"));
	press(&s, K_RIGHT K_RIGHT K_RIGHT);
	assert_shows(&s, "ROTATE  angles 0,30,0");
	assert_true(captured_has(&s, "coarse"));
	assert_not_shown(&s, "coarse");   /* the full frame came after the quiet time */
	press(&s, K_ESC);
	save_result_equals_voxroot(state, &s, "method raycast-linear; rot 0,30,0");
	quit_and_expect_restored(&s, "@");
	session_end(&s);
}

static void test_console_lod_off_renders_only_full_frames(void **state)
{
	struct session s;
	size_t before;

	session_start(state, &s);
	load_phantom(&s);
	choose_method(&s, "raycast-linear");
	enter_rotate(&s);
	assert_shows(&s, "lod on");
	press(&s, "l");
	assert_shows(&s, "lod off");
	before = s.total;
	press(&s, K_LEFT K_LEFT K_LEFT K_UP);
	assert_shows(&s, "ROTATE  angles -10,-30,0");
	assert_true(s.total > before);
	assert_false(captured_has(&s, "coarse"));
	press(&s, K_ESC);
	save_result_equals_voxroot(state, &s, "method raycast-linear; rot -10,-30,0");
	quit_and_expect_restored(&s, "@");
	session_end(&s);
}

static void test_console_zcut_and_slice_states_move_by_up_and_down(void **state)
{
	struct session s;

	session_start(state, &s);
	load_phantom(&s);
	press(&s, K_F3);
	press(&s, "z");
	assert_highlighted(&s, "Z-cut (Up/Down)");
	press(&s, K_RET);
	assert_shows(&s, "Z-CUT  zcut 0");
	press(&s, K_DOWN);             /* nearer than 0: nothing to move, a beep */
	assert_true(captured_has(&s, "\a"));
	press(&s, K_UP);
	press(&s, K_UP);
	assert_shows(&s, "Z-CUT  zcut 2");
	press(&s, K_ESC);
	assert_shows(&s, "zcut 2");
	press(&s, "b");
	assert_highlighted(&s, "Browse slices");
	press(&s, K_RET);
	assert_shows(&s, "SLICE  0 of");
	press(&s, K_UP);
	assert_shows(&s, "SLICE  1 of");
	assert_shows(&s, ",1:2");       /* the one-slice VOI */
	press(&s, K_ESC);
	assert_not_shown(&s, "SLICE");
	assert_shows(&s, "VOI     all");
	quit_and_expect_restored(&s, "@");
	session_end(&s);
}

static void test_console_debug_pane_and_greyed_out_grabber_settings(void **state)
{
	struct session s;

	session_start(state, &s);
	press(&s, "#");
	assert_shows(&s, "DEBUG  commands 0");
	assert_shows(&s, "link: none (work runs in this process)");
	press(&s, K_F6);
	assert_shows(&s, "Manual grab");
	assert_shows(&s, "(Grabber settings)");
	for (int i = 0; i < 4; i++)
		press(&s, K_DOWN);
	press(&s, K_RET);
	assert_shows(&s, "Not available");
	assert_shows(&s, "voxtfg --grab");
	press(&s, K_RET);
	assert_not_shown(&s, "Not available");
	press(&s, K_F3);
	press(&s, K_RET);              /* Render without an object: an error */
	assert_shows(&s, "Error");
	press(&s, " ");
	assert_shows(&s, "DEBUG  commands 1  errors 1");
	assert_shows(&s, "last: render");
	press(&s, "#");
	assert_not_shown(&s, "DEBUG");
	quit_and_expect_restored(&s, "@");
	session_end(&s);
}

static void test_console_shell_gets_the_terminal_restored_and_returns(void **state)
{
	char script[PATH_LEN], stty[PATH_LEN], text[PATH_LEN * 2 + 64], *old;
	struct session s;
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
	session_start(state, &s);
	if (old)
		setenv("SHELL", old, 1);
	else
		unsetenv("SHELL");
	free(old);
	press(&s, "s");
	press(&s, "s");
	press(&s, "s");
	assert_highlighted(&s, "Shell");
	press(&s, K_RET);
	assert_not_shown(&s, "Settings");      /* the console cleared the screen for the shell */
	press(&s, "typed line\r");
	assert_shows(&s, "F2 MAIN");            /* back: the whole screen drawn again */
	assert_shows(&s, "Settings");
	got = fx_read_file(stty, &n);
	assert_non_null(memmem(got, n, " icanon", 7));
	assert_non_null(memmem(got, n, " echo ", 6));
	assert_non_null(memmem(got, n, "typed line\n", 11));
	free(got);
	quit_and_expect_restored(&s, "@");
	session_end(&s);
}

static void test_console_ends_when_the_line_hangs_up(void **state)
{
	struct session s;
	int status;

	session_start(state, &s);
	close(s.master);               /* the terminal goes away: the console must not spin or hang */
	s.master = -1;
	/*
	 * The line is the child's controlling terminal, so the kernel's SIGHUP
	 * ends it (term.c restores first); on a line that is not, the read's
	 * -ECONNRESET does (status 1).
	 */
	status = session_wait(&s);
	assert_true(status == 1 || status == 128 + SIGHUP);
	session_end(&s);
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
	struct session s;
	pid_t pids[8];
	unsigned n;

	/* the boards come from VOX_BIN, which the child (in the test directory) must find */
	program_path("voxnode", node);
	assert_non_null(realpath(node, dir));
	*strrchr(dir, '/') = '\0';
	setenv("VOX_BIN", dir, 1);
	session_start(state, &s);
	load_phantom(&s);
	press(&s, K_F4);
	assert_highlighted(&s, "Cluster");
	press(&s, K_RET);
	type(&s, "2x1,tcp");
	press(&s, K_RET);
	assert_shows(&s, "Cluster 2x1,tcp");
	n = board_pids(s.pid, pids, 8);
	assert_int_equal(n, 2);
	kill(pids[1], SIGKILL);
	press(&s, K_F3);
	press(&s, K_RET);
	/* the controller's words for the loss, in the error window */
	assert_shows(&s, "render: ");
	assert_shows(&s, "any key closes");
	press(&s, "x");
	assert_not_shown(&s, "any key closes");
	/* still usable: the menu moves, the object is held */
	press(&s, K_DOWN);
	assert_highlighted(&s, "Rotate (arrows)");
	assert_shows(&s, "phantom:head");
	quit_and_expect_restored(&s, "@");
	session_end(&s);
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
static void wait_for_file(struct session *s, const char *path)
{
	long limit = now_ms() + 20000L * cluster_time_scale();

	while (access(path, R_OK) && now_ms() < limit)
		drain(s);
	assert_int_equal(access(path, R_OK), 0);
}

static void test_console_autopilot_runs_the_demo_until_f10_and_at_quits(void **state)
{
	struct session s;
	size_t beeps_before;

	session_start(state, &s);
	press(&s, K_F9);
	assert_shows(&s, "AUTOPILOT step 1/");
	assert_shows(&s, "load phantom:head");
	assert_shows(&s, "AUTOPILOT step 3/");   /* step by step, on its own */
	assert_shows(&s, "turn 0,15,0; render");
	assert_image_drawn(&s);
	/* other keys beep and do nothing */
	assert_false(captured_has(&s, "\a"));
	beeps_before = s.total;
	press(&s, K_DOWN);
	assert_true(captured_has(&s, "\a"));
	assert_true(s.total > beeps_before);
	press(&s, K_F10);
	assert_not_shown(&s, "AUTOPILOT");
	assert_shows(&s, "phantom:head");
	assert_shows(&s, "Load Object");   /* the menu is back */
	/* stopped: nothing more runs, the screen stays as it is */
	usleep(900 * 1000);
	assert_int_equal(drain(&s), 0);
	/* ESC 9 is F9 too; '@' quits even while the autopilot runs */
	press(&s, K_ESC "9");
	assert_shows(&s, "AUTOPILOT step");
	quit_and_expect_restored(&s, "@");
	session_end(&s);
}

static void test_console_lut_edit_sets_entries_with_lut_entry(void **state)
{
	char got[PATH_LEN], ref[PATH_LEN], args[2 * PATH_LEN], cmd[3 * PATH_LEN];
	struct session s;

	fx_path(state, "e.lut", got);
	fx_path(state, "ref.lut", ref);
	session_start(state, &s);
	load_phantom(&s);
	press(&s, K_F3);
	press(&s, K_RET);              /* Render: an image for the preview */
	press(&s, K_ESC "5");
	press(&s, "e");
	assert_highlighted(&s, "Edit LUT");
	press(&s, K_RET);
	assert_shows(&s, "LUT EDIT  entry 0  [R 0]  G 0   B 0");
	assert_shows(&s, "entries   0..31  | ");
	assert_image_drawn(&s);        /* the preview through the active LUT */
	press(&s, K_DOWN);             /* no entry below 0: a beep */
	assert_true(captured_has(&s, "\a"));
	press(&s, K_UP);
	press(&s, K_UP);
	assert_shows(&s, "LUT EDIT  entry 2  [R 2]  G 2   B 2");
	press(&s, "+");
	assert_shows(&s, "entry 2  [R 3]  G 2   B 2");
	press(&s, K_RIGHT);
	press(&s, K_PGUP);
	assert_shows(&s, "entry 2   R 3  [G 18]  B 2");
	press(&s, "-");
	assert_shows(&s, "entry 2   R 3  [G 17]  B 2");
	press(&s, K_ESC);
	assert_not_shown(&s, "LUT EDIT");
	/* Save LUT writes the edited table: the same bytes as the commands in a script */
	press(&s, "s");
	assert_highlighted(&s, "Save LUT");
	press(&s, K_RET);
	type(&s, "e.lut");
	press(&s, K_RET);
	wait_for_file(&s, got);
	snprintf(args, sizeof(args), "-c 'lut-entry 2 3,2,2; lut-entry 2 3,18,2; "
		 "lut-entry 2 3,17,2; save-lut \"%s\"'", ref);
	program_command(cmd, sizeof(cmd), "voxroot", args);
	assert_int_equal(system(cmd), 0);
	assert_same_file(got, ref);
	quit_and_expect_restored(&s, "@");
	session_end(&s);
}

static void test_console_load_image_then_save_result_writes_the_same_png(void **state)
{
	char in[PATH_LEN], out[PATH_LEN];
	struct vox_err err = { 0 };
	uint8_t pix[24 * 16];
	struct session s;

	for (unsigned i = 0; i < sizeof(pix); i++)
		pix[i] = (uint8_t)(i * 7 + i / 24);
	fx_path(state, "i.png", in);
	fx_path(state, "o.png", out);
	assert_int_equal(vox_png_write_grey(in, pix, 24, 16, &err), 0);
	session_start(state, &s);
	for (unsigned i = 0; i < 4; i++)
		press(&s, K_DOWN);
	assert_highlighted(&s, "Load Image");
	press(&s, K_RET);
	assert_shows(&s, "Image file to read");
	type(&s, "i.png");
	press(&s, K_RET);
	assert_not_shown(&s, "Image file to read");
	assert_not_shown(&s, "Error");
	press(&s, K_DOWN);
	assert_highlighted(&s, "Save Result");
	press(&s, K_RET);
	type(&s, "o.png");
	press(&s, K_RET);
	wait_for_file(&s, out);
	assert_same_file(out, in);
	quit_and_expect_restored(&s, "@");
	session_end(&s);
}

/* Cells of '#' (histogram bars) on the screen's rows @r0..@r1. */
static unsigned bar_cells(const struct screen *sc, int r0, int r1)
{
	unsigned n = 0;

	for (int r = r0; r <= r1; r++)
		for (int c = 0; c < COLS; c++)
			n += sc->text[r][c] == '#';
	return n;
}

static void test_console_histogram_window_shows_bars(void **state)
{
	struct session s;
	struct screen sc;
	int top;

	session_start(state, &s);
	load_phantom(&s);
	press(&s, K_F7);
	press(&s, "h");
	assert_highlighted(&s, "Histogram (bars)");
	press(&s, K_RET);
	assert_shows(&s, "voxels, largest column");
	screen_read(&s, &sc);
	top = screen_find(&sc, "voxels, largest column");
	assert_true(top >= 0 && top + 12 < ROWS);
	assert_true(bar_cells(&sc, top + 1, top + 10) > 10);
	assert_non_null(strstr(sc.text[top + 11], "0"));
	assert_non_null(strstr(sc.text[top + 11], "255"));
	press(&s, "x");                /* any key closes it */
	assert_not_shown(&s, "largest column");
	assert_false(captured_has(&s, "\a"));
	/* the file entry is still there */
	press(&s, "h");
	assert_highlighted(&s, "Histogram to file");
	quit_and_expect_restored(&s, "@");
	session_end(&s);
}

/* The console wrote "WHAT" then blanks and a percentage ("load  37%") at some point. */
static bool captured_progress(const struct session *s, const char *what)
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
	struct session s;
	struct screen sc;
	unsigned long long fin, fout, bin, bout;
	int r;

	program_path("voxnode", node);
	assert_non_null(realpath(node, dir));
	*strrchr(dir, '/') = '\0';
	setenv("VOX_BIN", dir, 1);
	session_start_with(state, &s, args);
	assert_shows(&s, "Cluster 2x2,tcp");
	load_phantom(&s);
	assert_true(captured_progress(&s, "load "));
	assert_not_shown(&s, "load 100%");   /* gone once the load is done */
	press(&s, "#");
	assert_shows(&s, "link  frames in ");
	screen_read(&s, &sc);
	r = screen_find(&sc, "link  frames in ");
	assert_int_equal(sscanf(strstr(sc.text[r], "link"), "link  frames in %llu out %llu  bytes in %llu out %llu",
				&fin, &fout, &bin, &bout), 4);
	assert_true(fin > 0 && fout > 0 && bin > 0);
	assert_true(bout > 16 * 16 * 16);    /* the object went out */
	quit_and_expect_restored(&s, "@");
	session_end(&s);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(
			test_console_f_keys_of_every_terminal_jump_to_the_top_menus, fx_setup,
			console_teardown),
		cmocka_unit_test_setup_teardown(
			test_console_arrows_move_the_highlight_for_under_256_bytes, fx_setup,
			console_teardown),
		cmocka_unit_test_setup_teardown(
			test_console_file_errors_open_a_window_and_keep_the_object, fx_setup,
			console_teardown),
		cmocka_unit_test_setup_teardown(
			test_console_rotate_state_turns_by_the_step_and_renders, fx_setup,
			console_teardown),
		cmocka_unit_test_setup_teardown(
			test_console_zcut_and_slice_states_move_by_up_and_down, fx_setup,
			console_teardown),
		cmocka_unit_test_setup_teardown(test_console_held_rotate_key_renders_coarse_then_full,
						fx_setup, console_teardown),
		cmocka_unit_test_setup_teardown(test_console_lod_off_renders_only_full_frames,
						fx_setup, console_teardown),
		cmocka_unit_test_setup_teardown(test_console_debug_pane_and_greyed_out_grabber_settings,
						fx_setup, console_teardown),
		cmocka_unit_test_setup_teardown(
			test_console_shell_gets_the_terminal_restored_and_returns, fx_setup,
			console_teardown),
		cmocka_unit_test_setup_teardown(test_console_ends_when_the_line_hangs_up,
						fx_setup, console_teardown),
		cmocka_unit_test_setup_teardown(
			test_console_a_node_lost_mid_render_opens_an_error_window_and_stays_usable, fx_setup,
			console_teardown),
		cmocka_unit_test_setup_teardown(
			test_console_autopilot_runs_the_demo_until_f10_and_at_quits, fx_setup,
			console_teardown),
		cmocka_unit_test_setup_teardown(test_console_lut_edit_sets_entries_with_lut_entry,
						fx_setup, console_teardown),
		cmocka_unit_test_setup_teardown(
			test_console_load_image_then_save_result_writes_the_same_png, fx_setup,
			console_teardown),
		cmocka_unit_test_setup_teardown(test_console_histogram_window_shows_bars, fx_setup,
						console_teardown),
		cmocka_unit_test_setup_teardown(
			test_console_on_a_cluster_shows_load_progress_and_the_link, fx_setup,
			console_teardown),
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
