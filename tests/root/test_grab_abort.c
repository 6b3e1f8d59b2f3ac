/*
 * test_grab_abort.c - aborting a running grab-volume (firmware/root/root.c
 * vox_root_on_abort / vox_root_abort_flag, the console's Esc or q in
 * firmware/root/console.c, voxroot's SIGTERM): it stops between slices,
 * the stage still goes home, the object stays as it was, and voxtfg's own
 * counters (--stats on the test GPIO backend) show every step up matched
 * by one down.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <pty.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "common/alloc.h"
#include "root/console.h"
#include "root/root.h"
#include "root/term.h"
#include "support/cluster.h"
#include "support/fixture.h"
#include "support/program.h"
#include "support/tfg.h"

#define K_F6 "\033[17~"
#define K_DOWN "\033[B"

static pid_t started;

static int teardown(void **state)
{
	if (started > 0) {
		kill(started, SIGKILL);
		waitpid(started, NULL, 0);
		started = 0;
	}
	return fx_teardown(state);
}

static long now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec * 1000L + ts.tv_nsec / 1000000L;
}

static void wait_ms(long ms)
{
	struct timespec ts = { ms / 1000, (ms % 1000) * 1000000L };

	while (nanosleep(&ts, &ts) && errno == EINTR)
		;
}

/* A port nobody listens on now (the cluster file must name the display's). */
static uint16_t free_port(void)
{
	struct sockaddr_in a = { .sin_family = AF_INET, .sin_addr.s_addr = htonl(INADDR_LOOPBACK) };
	socklen_t len = sizeof(a);
	int fd = socket(AF_INET, SOCK_STREAM, 0);

	assert_true(fd >= 0);
	assert_int_equal(bind(fd, (struct sockaddr *)&a, sizeof(a)), 0);
	assert_int_equal(getsockname(fd, (struct sockaddr *)&a, &len), 0);
	close(fd);
	return ntohs(a.sin_port);
}

/*
 * voxtfg with a synthetic grabber and a z-stage on the test GPIO backend
 * (step line 2, dir line 3), settling @settle_ms after each move; its
 * --stats go to "voxtfg.out".  Writes the display's command into @line.
 */
static void display_up(void **state, unsigned settle_ms, char *line, size_t len)
{
	char cfg[PATH_LEN], out[PATH_LEN], text[512], screen[PATH_LEN], backend[PATH_LEN + 8];
	uint16_t port = free_port();
	const char *args[] = { "--config", cfg, "--gpio", "test", "--stats", "--backend", backend,
			       "--once", "--grab", "synth:16x8,noise=0", NULL };

	fx_path(state, "cluster.conf", cfg);
	fx_path(state, "voxtfg.out", out);
	fx_path(state, "screen.png", screen);
	snprintf(backend, sizeof(backend), "png:%s", screen);
	snprintf(text, sizeof(text), "board 0 cores 1 link tcp 127.0.0.1:0\n"
		 "display link tcp 127.0.0.1:%u\ninsecure\n"
		 "gpio step gpiochip0 2\ngpio dir gpiochip0 3\nstage pulse 1 settle %u\n", port,
		 settle_ms);
	fx_write_file(cfg, text, strlen(text));
	tfg_start(args, out, &started);
	snprintf(line, len, "display tcp:127.0.0.1:%u", port);
}

/* Wait for voxtfg's end; its --stats text into @text. */
static void display_stats(void **state, char *text, size_t len)
{
	char out[PATH_LEN];
	uint8_t *got;
	size_t n;
	int st;

	assert_int_equal(waitpid(started, &st, 0), started);
	started = 0;
	assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
	fx_path(state, "voxtfg.out", out);
	got = fx_read_file(out, &n);
	assert_non_null(got);
	snprintf(text, len, "%.*s", (int)n, (const char *)got);
	vox_free(got);
}

/* voxtfg saw @slices snapshots, @slices - 1 moves of @steps up and one home move down. */
static void assert_stage_home(const char *text, unsigned slices, unsigned steps)
{
	char want[3][64];

	snprintf(want[0], sizeof(want[0]), "snapshots %u ", slices);
	snprintf(want[1], sizeof(want[1]), "moves %u ", slices);   /* slices - 1 up, 1 home */
	snprintf(want[2], sizeof(want[2]), "steps %u\n", 2 * (slices - 1) * steps);
	for (int i = 0; i < 3; i++)
		if (!strstr(text, want[i]))
			fail_msg("voxtfg --stats does not say \"%s\":\n%s", want[i], text);
	if (!strstr(text, "gpio dir: 2 toggles"))   /* up once, down once */
		fail_msg("voxtfg --stats:\n%s", text);
}

static bool abort_at_fifth(void *arg)
{
	unsigned *asked = arg;

	return ++*asked == 5;
}

/* The hook says stop before slice 5: five slices grabbed, four moves up, home; no object. */
static void test_an_aborted_grab_volume_sends_the_stage_home(void **state)
{
	struct vox_root *r = vox_root_new();
	struct vox_err err = { 0 };
	char line[64], text[1024];
	unsigned asked = 0;

	display_up(state, 0, line, sizeof(line));
	assert_int_equal(vox_root_run(r, line, &err), 0);
	vox_root_on_abort(r, abort_at_fifth, &asked);
	assert_int_equal(vox_root_run(r, "grab-volume 16 1 2; grab-volume 3 1", &err), -ECANCELED);
	assert_string_equal(err.msg, "grab-volume: aborted after 5 of 16 slices; the stage is home");
	assert_int_equal(asked, 5);
	assert_int_equal(vox_root_settings(r)->dz, 0);   /* no object made */
	vox_root_on_abort(r, NULL, NULL);
	assert_int_equal(vox_root_run(r, "quit", &err), 0);
	vox_root_free(r);
	display_stats(state, text, sizeof(text));
	assert_stage_home(text, 5, 2);
}

/* voxroot -c "...; grab-volume" killed with SIGTERM half-way: it stops there, homes, exits 1. */
static void test_voxroot_sigterm_aborts_a_grab_volume_and_homes_the_stage(void **state)
{
	int scale = cluster_time_scale();
	const char *qemu = getenv("QEMU_RUN");
	char line[64], prog[PATH_LEN], errfile[PATH_LEN], text[1024], cmds[128];
	char *argv[] = { qemu && *qemu ? (char *)qemu : prog, prog, "-c", cmds, NULL };
	unsigned slices = 0;
	uint8_t *got;
	size_t n;
	pid_t pid;
	int st;

	display_up(state, 100 * (unsigned)scale, line, sizeof(line));
	fx_path(state, "voxroot.err", errfile);
	program_path("voxroot", prog);
	snprintf(cmds, sizeof(cmds), "%s; grab-volume 40 1 3", line);
	pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		FILE *e = freopen(errfile, "w", stderr);

		(void)e;
		execvp(argv[0], qemu && *qemu ? argv : argv + 1);
		_exit(127);
	}
	wait_ms(1000L * scale);   /* 40 slices take 4 s or more: this is half-way at most */
	assert_int_equal(kill(pid, SIGTERM), 0);
	for (long end = now_ms() + 20000L * scale; waitpid(pid, &st, WNOHANG) == 0;) {
		if (now_ms() > end) {
			kill(pid, SIGKILL);
			waitpid(pid, NULL, 0);
			fail_msg("voxroot did not stop within 20 s of SIGTERM");
		}
		wait_ms(20);
	}
	assert_true(WIFEXITED(st));
	assert_int_equal(WEXITSTATUS(st), 1);
	got = fx_read_file(errfile, &n);
	snprintf(text, sizeof(text), "%.*s", (int)n, (const char *)got);
	vox_free(got);
	if (sscanf(text, "voxroot: grab-volume: aborted after %u of 40 slices; the stage is home",
		   &slices) != 1 || slices < 1 || slices >= 40)
		fail_msg("voxroot said: %s", text);
	display_stats(state, text, sizeof(text));
	assert_stage_home(text, slices, 3);
}

/* The console on a pty's slave, in a thread of this process. */
struct console_thread {
	struct vox_root *r;
	struct vox_term *t;
	struct vox_err err;
	int rc;
	pthread_t thread;
};

static void *console_main(void *arg)
{
	struct console_thread *c = arg;

	c->rc = vox_console_run(c->r, c->t, &c->err);
	return NULL;
}

/* What the console wrote within @ms, appended to @buf (NUL-terminated, @len bytes). */
static size_t drain(int master, char *buf, size_t len, size_t have, long ms)
{
	for (long end = now_ms() + ms; now_ms() < end && have + 1 < len;) {
		struct pollfd p = { .fd = master, .events = POLLIN };
		ssize_t n;

		if (poll(&p, 1, 20) <= 0)
			continue;
		n = read(master, buf + have, len - 1 - have);
		if (n <= 0)
			break;
		have += (size_t)n;
	}
	buf[have] = '\0';
	return have;
}

static void keys(int master, const char *k)
{
	assert_int_equal(write(master, k, strlen(k)), (ssize_t)strlen(k));
}

/* GRABBER > Auto grab 30 from the console, then q: aborted, an Error window, the stage home. */
static void test_console_q_aborts_a_running_grab_volume(void **state)
{
	int scale = cluster_time_scale(), master, slave;
	struct console_thread c = { 0 };
	size_t cap = 1 << 20, have = 0;
	char *screen = malloc(cap), line[64], text[1024];
	struct vox_err err = { 0 };
	unsigned slices;
	const char *msg;

	assert_non_null(screen);
	display_up(state, 100 * (unsigned)scale, line, sizeof(line));
	c.r = vox_root_new();
	assert_int_equal(vox_root_run(c.r, line, &err), 0);
	assert_int_equal(openpty(&master, &slave, NULL, NULL,
				 &(struct winsize){ .ws_row = 24, .ws_col = 80 }), 0);
	c.t = vox_term_adopt(slave, 0, &err);
	if (!c.t)
		fail_msg("%s", err.msg);
	assert_int_equal(pthread_create(&c.thread, NULL, console_main, &c), 0);
	have = drain(master, screen, cap, have, 300L * scale);
	keys(master, K_F6 K_DOWN "\r");   /* GRABBER, Auto grab: how many slices? */
	have = drain(master, screen, cap, have, 300L * scale);
	keys(master, "30\r");             /* grab-volume 30 8: 100 ms a move */
	have = drain(master, screen, cap, have, 800L * scale);
	keys(master, "q");
	for (long end = now_ms() + 20000L * scale; !strstr(screen, "aborted after") &&
						     now_ms() < end;)
		have = drain(master, screen, cap, have, 100);
	msg = strstr(screen, "aborted after");
	if (!msg || sscanf(msg, "aborted after %u of 30 slices", &slices) != 1 || slices >= 30)
		fail_msg("the console did not say the grab was aborted");
	keys(master, " ");                /* close the window */
	have = drain(master, screen, cap, have, 200L * scale);
	keys(master, "@");                /* quit */
	pthread_join(c.thread, NULL);
	assert_int_equal(c.rc, 0);
	vox_term_close(c.t);
	close(master);
	vox_root_free(c.r);
	display_stats(state, text, sizeof(text));
	assert_stage_home(text, slices, 1);
	free(screen);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_an_aborted_grab_volume_sends_the_stage_home,
						fx_setup, teardown),
		cmocka_unit_test_setup_teardown(
			test_voxroot_sigterm_aborts_a_grab_volume_and_homes_the_stage, fx_setup,
			teardown),
		cmocka_unit_test_setup_teardown(test_console_q_aborts_a_running_grab_volume,
						fx_setup, teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
