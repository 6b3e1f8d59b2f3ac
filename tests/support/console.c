/*
 * console.c - voxroot's menu console driven over a pty (console.h).
 */
#include "console.h"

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
#include <time.h>
#include <unistd.h>

#include "cluster.h"
#include "fixture.h"
#include "program.h"

long con_now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec * 1000L + ts.tv_nsec / 1000000L;
}

/* The console child of the running test, killed by the teardown if the test fails. */
static pid_t con_live_child;

int con_teardown(void **state)
{
	if (con_live_child > 0) {
		kill(con_live_child, SIGKILL);
		waitpid(con_live_child, NULL, 0);
		con_live_child = 0;
	}
	return fx_teardown(state);
}

/*
 * The child: the voxroot program with its menu console on the slave side
 * (`voxroot --tty PATH`, then @extra, NULL-ended, if not NULL), in the
 * test directory (so file names typed stay short).
 */
static void con_child(int master, const char *path, const char *dir, const char *const *extra)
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
size_t con_drain(struct con *s)
{
	long limit = con_now_ms() + 10000L * cluster_time_scale();
	long quiet = CON_QUIET_MS * cluster_time_scale();  /* emulated, the console is slower */
	size_t got = 0;
	char buf[4096];

	while (s->master >= 0) {
		struct pollfd p = { .fd = s->master, .events = POLLIN };
		/* the first bytes of a session wait for the program to start (bounded) */
		int n = poll(&p, 1, s->total == 0 && got == 0 ? (int)(limit - con_now_ms()) : (int)quiet);
		ssize_t r;

		if (n == 0 || con_now_ms() > limit)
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
void con_start_with(void **state, struct con *s, const char *const *extra)
{
	struct winsize ws = { .ws_row = CON_ROWS, .ws_col = CON_COLS };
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
		con_child(s->master, path, ((struct fx *)*state)->dir, extra);
	con_live_child = s->pid;
	con_drain(s);
	assert_true(s->total > 0);
}

void con_start(void **state, struct con *s)
{
	con_start_with(state, s, NULL);
}

/* Send @keys (one key or several), then wait until the console is done. */
size_t con_press(struct con *s, const char *keys)
{
	size_t n = strlen(keys);

	assert_int_equal(write(s->master, keys, n), (ssize_t)n);
	s->last = con_drain(s);
	return s->last;
}

/* Type @text as single keys. */
void con_type(struct con *s, const char *text)
{
	char one[2] = { 0, 0 };

	for (const char *p = text; *p; p++) {
		one[0] = *p;
		con_press(s, one);
	}
}

/* The child's exit status, waiting at most a few seconds (then it is killed: a failure). */
int con_wait(struct con *s)
{
	long limit = con_now_ms() + 10000L * cluster_time_scale();
	int status = 0;
	pid_t w;

	while ((w = waitpid(s->pid, &status, WNOHANG)) == 0 && con_now_ms() < limit) {
		con_drain(s);
		usleep(20000);
	}
	if (w == 0) {
		kill(s->pid, SIGKILL);
		waitpid(s->pid, &status, 0);
		fail_msg("the console did not end");
	}
	con_drain(s);
	s->pid = 0;
	con_live_child = 0;
	return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

void con_end(struct con *s)
{
	if (s->pid > 0) {
		kill(s->pid, SIGKILL);
		waitpid(s->pid, NULL, 0);
		con_live_child = 0;
	}
	fclose(s->out);
	close(s->slave);
	if (s->master >= 0)
		close(s->master);
}

/* What the terminal shows now, through pyte. */
void con_screen_read(const struct con *s, struct con_screen *sc)
{
	char cmd[PATH_LEN * 2 + 64], script[PATH_LEN], line[256];
	const char *file = __FILE__;
	const char *slash = strrchr(file, '/');
	FILE *p;

	assert_int_equal(access(CON_PYTHON, X_OK), 0);
	snprintf(script, sizeof(script), "%.*s/pty_screen.py", slash ? (int)(slash - file) : 1,
		 slash ? file : ".");
	assert_int_equal(access(script, R_OK), 0);
	snprintf(cmd, sizeof(cmd), "%s %s %s %d %d", CON_PYTHON, script, s->capture, CON_ROWS, CON_COLS);
	p = popen(cmd, "r");
	assert_non_null(p);
	memset(sc, 0, sizeof(*sc));
	for (int r = 0; r < 2 * CON_ROWS; r++) {
		char *dst = r < CON_ROWS ? sc->text[r] : sc->rev[r - CON_ROWS];
		assert_non_null(fgets(line, sizeof(line), p));
		line[strcspn(line, "\n")] = '\0';
		line[CON_COLS + 1] = '\0';
		memcpy(dst, line, strlen(line) + 1);
	}
	assert_non_null(fgets(line, sizeof(line), p));
	assert_int_equal(sscanf(line, "cursor %d %d %d", &sc->crow, &sc->ccol, &sc->cvisible), 3);
	assert_int_equal(pclose(p), 0);
}

void con_screen_print(const struct con_screen *sc)
{
	if (!sc)
		return;
	for (int r = 0; r < CON_ROWS; r++)
		print_message("|%s|\n", sc->text[r]);
}

/* The row showing @text, or -1. */
int con_screen_find(const struct con_screen *sc, const char *text)
{
	for (int r = 0; r < CON_ROWS; r++)
		if (strstr(sc->text[r], text))
			return r;
	return -1;
}

enum want { WANT_SHOWN, WANT_GONE, WANT_HIGHLIGHTED, WANT_IMAGE };

/* @text is on the screen with every one of its cells in reverse video (the highlight). */
bool con_highlighted(const struct con_screen *sc, const char *text)
{
	int r = con_screen_find(sc, text);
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
bool con_image_drawn(const struct con_screen *sc)
{
	for (int r = 3; r < 13; r++)
		for (int c = 3; c < 35; c++)
			if (strchr(".:-=+*#%@", sc->text[r][c]))
				return true;
	return false;
}

static bool con_screen_has(const struct con_screen *sc, enum want w, const char *text)
{
	switch (w) {
	case WANT_SHOWN: return con_screen_find(sc, text) >= 0;
	case WANT_GONE: return con_screen_find(sc, text) < 0;
	case WANT_HIGHLIGHTED: return con_highlighted(sc, text);
	case WANT_IMAGE: return con_image_drawn(sc);
	}
	return false;
}

/*
 * The screen comes to be as @w says (bounded; a loaded machine may be
 * slow, work such as starting a cluster takes a while), else the test fails
 * showing the screen.
 */
static void con_expect(struct con *s, enum want w, const char *text)
{
	static const char *const words[] = { "show", "stop showing", "highlight", "draw an image" };
	long limit = con_now_ms() + 20000L * cluster_time_scale();
	struct con_screen sc;

	for (;;) {
		con_screen_read(s, &sc);
		if (con_screen_has(&sc, w, text))
			return;
		if (con_now_ms() > limit)
			break;
		con_drain(s);
	}
	con_screen_print(&sc);
	fail_msg("the screen did not %s \"%s\"", words[w], text ? text : "");
}

void con_assert_shows(struct con *s, const char *text)
{
	con_expect(s, WANT_SHOWN, text);
}

void con_assert_not_shown(struct con *s, const char *text)
{
	con_expect(s, WANT_GONE, text);
}

void con_assert_highlighted(struct con *s, const char *text)
{
	con_expect(s, WANT_HIGHLIGHTED, text);
}

void con_assert_image_drawn(struct con *s)
{
	con_expect(s, WANT_IMAGE, NULL);
}

bool con_captured_has(const struct con *s, const char *bytes)
{
	size_t n;
	uint8_t *all = fx_read_file(s->capture, &n);
	bool found = memmem(all, n, bytes, strlen(bytes)) != NULL;

	free(all);
	return found;
}

void con_quit_and_expect_restored(struct con *s, const char *keys)
{
	struct termios after;

	con_press(s, keys);
	assert_int_equal(con_wait(s), 0);
	assert_int_equal(tcgetattr(s->slave, &after), 0);
	assert_int_equal(after.c_lflag, s->before.c_lflag);
	assert_int_equal(after.c_iflag, s->before.c_iflag);
	assert_int_equal(after.c_oflag, s->before.c_oflag);
	assert_int_equal(after.c_cflag, s->before.c_cflag);
	assert_memory_equal(after.c_cc, s->before.c_cc, sizeof(after.c_cc));
}

void con_load_phantom(struct con *s)
{
	con_press(s, K_ESC "2");
	con_press(s, "\033[1;5~");         /* Home (a modifier parameter is ignored) */
	con_press(s, "l");                 /* from Load Object: the next "L", Load Phantom */
	con_assert_highlighted(s, "Load Phantom");
	con_press(s, K_RET);
	con_assert_shows(s, "Phantom (head");
	con_type(s, "head");
	con_press(s, K_RET);
	con_assert_not_shown(s, "Phantom (head");
	con_assert_shows(s, "phantom:head");
}

/*
 * MAIN's Save Result writes the last render: the same bytes as voxroot -c
 * with the same settings (@settings: the commands that set them).
 */
void con_save_result_equals_voxroot(void **state, struct con *s, const char *settings)
{
	char out[PATH_LEN], ref[PATH_LEN], args[3 * PATH_LEN], cmd[4 * PATH_LEN];
	long limit = con_now_ms() + 20000L * cluster_time_scale();
	uint8_t *a, *b;
	size_t na, nb;

	fx_path(state, "out.png", out);
	fx_path(state, "ref.png", ref);
	con_press(s, K_ESC "2");
	con_press(s, "\033[1~");          /* Home */
	con_press(s, "s");
	con_press(s, "s");
	con_assert_highlighted(s, "Save Result");
	con_press(s, K_RET);
	con_type(s, "out.png");
	con_press(s, K_RET);
	con_assert_not_shown(s, "Image file to write");
	while (access(out, R_OK) && con_now_ms() < limit)
		con_drain(s);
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
