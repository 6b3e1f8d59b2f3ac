/*
 * Tests of liveness and recovery (docs/reliability.md, "Liveness and
 * recovery") over firmware/root/session.c, link/heartbeat.c and real
 * voxnode processes on 127.0.0.1: each board of a three-board tcp pipeline
 * in turn, board 0 included, is killed (SIGKILL) or stopped (SIGSTOP) with
 * a render in flight.  The loss is named (node, board, address) within
 * 4 s, that frame comes back incomplete (-ENOLINK), the next frame is whole
 * and equals the single-process image, and after the back-off the lost
 * board is started again, rejoins and the frames stay equal.  Every board
 * process is the session's (the test's children), and all are reaped.
 * Times scale with VOX_TIME_SCALE (qemu-user).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <errno.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <netinet/in.h>
#include <sys/socket.h>

#include "common/image.h"
#include "common/slab.h"
#include "link/auth.h"
#include "link/heartbeat.h"
#include "root/session.h"
#include "support/cluster.h"
#include "support/fixture.h"
#include "support/program.h"
#include "support/scene.h"

#define NAMED_MS   4000    /* the bound for naming a lost board */
#define REJOIN_MS  15000   /* the back-off (1..2 s at the first try) and a fresh board's start */

static int64_t now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

static void sleep_ms(int ms)
{
	struct timespec ts = { ms / 1000, (long)(ms % 1000) * 1000000 };

	while (nanosleep(&ts, &ts) < 0 && errno == EINTR)
		;
}

/* True once every thread of @pid is stopped (kill returns before a group stop is done). */
static bool all_threads_stopped(pid_t pid)
{
	char path[320], buf[512];
	struct dirent *e;
	DIR *d;
	bool all = true;

	snprintf(path, sizeof(path), "/proc/%d/task", (int)pid);
	d = opendir(path);
	if (!d)
		return false;
	while (all && (e = readdir(d))) {
		FILE *f;
		char *paren;

		if (e->d_name[0] == '.')
			continue;
		snprintf(path, sizeof(path), "/proc/%d/task/%s/stat", (int)pid, e->d_name);
		f = fopen(path, "r");
		if (!f)
			continue;
		buf[fread(buf, 1, sizeof(buf) - 1, f)] = '\0';
		fclose(f);
		paren = strrchr(buf, ')');
		all = paren && paren[1] == ' ' && (paren[2] == 'T' || paren[2] == 't');
	}
	closedir(d);
	return all;
}

static void wait_stopped(pid_t pid)
{
	int64_t deadline = now_ms() + 5000 * cluster_time_scale();

	while (!all_threads_stopped(pid)) {
		if (now_ms() > deadline)
			fail_msg("pid %d did not stop", (int)pid);
		sleep_ms(1);
	}
}

struct frame {
	struct vox_render_params p;
	struct vox_image *img;
	uint8_t *pix;
};

static void frame_init(struct frame *f, const struct vox_volume *v, const struct scene *s)
{
	memset(f, 0, sizeof(*f));
	f->p = (struct vox_render_params){ .mode = s->mode, .threshold = s->threshold,
					   .cue = 100, .skip_empty = true };
	f->p.voi = vox_voi_all(v->dx, v->dy, v->dz);
	assert_int_equal(vox_view_init(&f->p.view, v->dx, v->dy, v->dz, s->rot[0], s->rot[1],
				       s->rot[2], 0, NULL), 0);
	f->img = vox_image_new(f->p.view.w, f->p.view.h, f->p.mode);
	f->pix = malloc((size_t)f->p.view.w * f->p.view.h);
	assert_non_null(f->img);
	assert_non_null(f->pix);
}

static void frame_free(struct frame *f)
{
	vox_image_free(f->img);
	free(f->pix);
}

/* A render on @s that must be whole and equal @want. */
static void render_equal(struct vox_session *s, struct frame *f, const uint8_t *want,
			 const char *what)
{
	struct vox_err err = { 0 };

	if (vox_session_render(s, &f->p, NULL, f->img, &err))
		fail_msg("%s: render: %s", what, err.msg);
	vox_image_final(f->img, f->pix);
	if (scene_diff(want, f->pix, f->img->w, f->img->h, what))
		fail_msg("%s: differs from the single-process image", what);
}

/* The first loss the root hears of (a merge.lost, or its own link's), and when. */
struct heard {
	int64_t at;
	char text[256];
};

static void on_message(void *arg, uint16_t node, const char *sender, const char *text)
{
	struct heard *h = arg;

	(void)node;
	(void)sender;
	if (getenv("LIVENESS_DEBUG"))
		print_message("heard %s: %s\n", sender, text);
	if (!h->at && strstr(text, "lost node")) {
		h->at = now_ms();
		snprintf(h->text, sizeof(h->text), "%s", text);
	}
}

struct delayed_kill {
	pid_t pid;
	int after_ms;
	int64_t at;            /* when the kill went */
};

static void *kill_later(void *arg)
{
	struct delayed_kill *k = arg;

	sleep_ms(k->after_ms);
	k->at = now_ms();
	kill(k->pid, SIGKILL);
	return NULL;
}

static void assert_no_children_left(void)
{
	assert_int_equal(waitpid(-1, NULL, WNOHANG), -1);
	assert_int_equal(errno, ECHILD);
}

/*
 * Board @board of "3x1,tcp" lost with @sig while a render is in flight.
 * SIGSTOP: stopped just before the render (only the heartbeat can tell);
 * SIGKILL: stopped first so that the render stays in flight, then killed
 * 300 ms into it.
 */
static void check_board_lost(const char *spec, int board, int sig)
{
	struct scene sc = { .mode = VOX_MODE_MIP, .rot = { 10, 25, 5 } };
	struct vox_session_opts o = { .node_timeout_ms = 20000 * cluster_time_scale() };
	struct vox_err err = { 0 };
	struct delayed_kill k = { .after_ms = 300 };
	struct vox_volume *v = scene_volume(16, 14, 12);
	struct vox_session *s;
	struct frame f;
	pthread_t killer;
	uint32_t w, h, z0, z1;
	uint8_t *want;
	char what[64], named[96];
	int64_t t0, took;
	char path[PATH_LEN];
	struct heard heard = { 0 };
	int64_t named_ms;
	int rc;

	program_path("voxnode", path);   /* the boards' program: a test fails when it is not built */
	scene_fill_random(v, 40 + (uint32_t)board, 30);
	want = scene_render(v, &sc, 1, &w, &h);
	frame_init(&f, v, &sc);
	bool tcp = strstr(spec, "tcp") != NULL;

	snprintf(what, sizeof(what), "%s board %d, %s", spec, board,
		 sig == SIGKILL ? "SIGKILL" : "SIGSTOP");
	s = vox_session_start_opts(spec, v, &o, NULL, &err);
	if (!s)
		fail_msg("%s: start: %s", what, err.msg);
	render_equal(s, &f, want, what);

	vox_ctl_on_message(vox_session_ctl(s), on_message, &heard);
	k.pid = vox_session_pid(s, board);
	assert_true(k.pid > 0);
	assert_int_equal(kill(k.pid, SIGSTOP), 0);
	wait_stopped(k.pid);
	t0 = now_ms();
	if (sig == SIGKILL)
		assert_int_equal(pthread_create(&killer, NULL, kill_later, &k), 0);
	rc = vox_session_render(s, &f.p, NULL, f.img, &err);
	took = now_ms() - t0;
	if (sig == SIGKILL) {
		pthread_join(killer, NULL);
		t0 = k.at;
		took = now_ms() - k.at;
	}
	if (rc != -ENOLINK)
		fail_msg("%s: the frame in flight: rc %d (%s), expected -ENOLINK", what, rc, err.msg);
	/*
	 * board 0 is the root's own link: its loss is the render's error, which
	 * names it; it was heard before the session re-formed (which @took
	 * includes, and a loaded machine can stretch by a second or more)
	 */
	if (!heard.at && board == 0)
		heard.at = vox_session_lost_at_ms(s);
	if (!heard.at)
		fail_msg("%s: the root was not told of the loss", what);
	named_ms = heard.at - t0;
	print_message("%s: named after %lld ms, going on after %lld ms: %s\n", what,
		      (long long)named_ms, (long long)took, err.msg);
	if (named_ms > NAMED_MS * cluster_time_scale())
		fail_msg("%s: named after %lld ms, above %d", what, (long long)named_ms,
			 NAMED_MS * cluster_time_scale());

	/* named: its node, slices, board and address; incomplete frame marked with them */
	vox_slab_bounds(v->dz, 3, (uint32_t)board, &z0, &z1);
	snprintf(named, sizeof(named), "lost node %d (slices [%u,%u)) on board %d at %s",
		 board + 1, z0, v->dz, board, tcp ? "127.0.0.1:" : "a pty");
	if (!strstr(err.msg, named))
		fail_msg("%s: expected '%s' in '%s'", what, named, err.msg);
	snprintf(named, sizeof(named), "the frame is incomplete (slices [%u,%u) missing)", z0,
		 v->dz);
	if (!strstr(err.msg, named))
		fail_msg("%s: expected '%s' in '%s'", what, named, err.msg);
	if (sig == SIGSTOP && !strstr(err.msg, "silent for"))
		fail_msg("%s: a stopped board is found by its silence: '%s'", what, err.msg);

	/* the re-forming over the two boards left (their start and load) is in @took too */
	if (took > (NAMED_MS + 3000) * cluster_time_scale())
		fail_msg("%s: %lld ms", what, (long long)took);

	/* the session goes on over the survivors: whole frames, equal to a local render */
	assert_int_equal(vox_session_boards(s), 2);
	render_equal(s, &f, want, what);
	/* 2, or 3 where that render took longer than the back-off (qemu-user): it rejoined first */
	assert_true(vox_session_boards(s) >= 2);

	/* after the back-off, the lost board is started again and rejoins */
	int64_t lost_at = now_ms(), deadline = lost_at + REJOIN_MS * cluster_time_scale();
	while (vox_session_boards(s) < 3 && now_ms() < deadline) {
		sleep_ms(50);
		render_equal(s, &f, want, what);
	}
	print_message("%s: whole again %lld ms after the frame that lost it\n", what,
		      (long long)(now_ms() - lost_at));
	if (vox_session_boards(s) != 3)
		fail_msg("%s: the lost board did not rejoin within %d ms", what,
			 REJOIN_MS * cluster_time_scale());
	assert_int_equal(vox_session_losses(s), 1);
	render_equal(s, &f, want, what);

	if (vox_session_stop(s, &err))
		fail_msg("%s: stop: %s", what, err.msg);
	assert_no_children_left();
	frame_free(&f);
	free(want);
	vox_volume_free(v);
}

static void test_each_board_killed_mid_render_is_named_and_the_session_goes_on(void **state)
{
	(void)state;
	for (int b = 0; b < 3; b++)
		check_board_lost("3x1,tcp", b, SIGKILL);
}

static void test_each_board_stopped_mid_render_is_named_by_its_silence_and_the_session_goes_on(
	void **state)
{
	(void)state;
	for (int b = 0; b < 3; b++)
		check_board_lost("3x1,tcp", b, SIGSTOP);
}

/*
 * A serial line gives no hangup for a board that stops (CLOCAL, or a pty
 * whose holder is stopped): the heartbeat is what finds it.  The middle
 * board of 3x1,uart stopped, then the last one killed.
 */
static void test_a_board_stopped_on_a_serial_line_is_found_by_its_silence(void **state)
{
	(void)state;
	check_board_lost("3x1,uart", 1, SIGSTOP);
	check_board_lost("3x1,uart", 2, SIGKILL);
}

/* ---- a cluster file's serving boards (voxnode --serve), started by the test ---- */

#define SERVED 3
static pid_t served[SERVED];

static int served_teardown(void **state)
{
	for (int b = 0; b < SERVED; b++)
		if (served[b] > 0) {
			kill(served[b], SIGKILL);
			waitpid(served[b], NULL, 0);
			served[b] = 0;
		}
	return fx_teardown(state);
}

/* A port of 127.0.0.1 free a moment ago (the kernel's choice). */
static uint16_t free_port(void)
{
	struct sockaddr_in a = { .sin_family = AF_INET, .sin_addr.s_addr = htonl(INADDR_LOOPBACK) };
	socklen_t n = sizeof(a);
	int fd = socket(AF_INET, SOCK_STREAM, 0);

	assert_true(fd >= 0);
	assert_int_equal(bind(fd, (struct sockaddr *)&a, sizeof(a)), 0);
	assert_int_equal(getsockname(fd, (struct sockaddr *)&a, &n), 0);
	close(fd);
	return ntohs(a.sin_port);
}

/* `voxnode --serve --config @conf --board @b` (its stderr kept out of the test's). */
static void serve_board(const char *conf, int b)
{
	served[b] = program_serve_board(&(struct board_serve){ .conf = conf, .board = b });
}

static void end_board(int b, int sig)
{
	assert_int_equal(kill(served[b], sig), 0);
	assert_int_equal(waitpid(served[b], NULL, 0), served[b]);
	served[b] = 0;
}

/* Render until the session is whole again (the back-off, the probe, the new session). */
static void until_rejoined(struct vox_session *s, struct frame *f, const uint8_t *want,
			   const char *what)
{
	int64_t t0 = now_ms(), deadline = t0 + REJOIN_MS * cluster_time_scale();
	struct vox_err err = { 0 };

	while (vox_session_boards(s) < SERVED && now_ms() < deadline) {
		sleep_ms(50);
		if (vox_session_render(s, &f->p, NULL, f->img, &err) == 0 &&
		    vox_session_boards(s) == SERVED)
			break;
	}
	if (vox_session_boards(s) != SERVED)
		fail_msg("%s: not rejoined within %d ms (%s)", what,
			 REJOIN_MS * cluster_time_scale(), err.msg);
	print_message("%s: rejoined %lld ms after its restart\n", what, (long long)(now_ms() - t0));
	render_equal(s, f, want, what);
}

/* The frame in flight when board @b goes: its result and how long the naming took. */
static int lose_mid_render(struct vox_session *s, struct frame *f, int b, int sig,
			   struct vox_err *err, int64_t *named_ms)
{
	struct heard heard = { 0 };
	struct delayed_kill k = { .pid = served[b], .after_ms = 300 };
	pthread_t killer;
	int64_t t0;
	int rc;

	vox_ctl_on_message(vox_session_ctl(s), on_message, &heard);
	assert_int_equal(kill(served[b], SIGSTOP), 0);
	wait_stopped(served[b]);
	t0 = now_ms();
	if (sig == SIGKILL)
		assert_int_equal(pthread_create(&killer, NULL, kill_later, &k), 0);
	rc = vox_session_render(s, &f->p, NULL, f->img, err);
	if (!heard.at && b == 0)
		heard.at = vox_session_lost_at_ms(s);   /* the root's own link: the render's error */
	if (sig == SIGKILL) {
		pthread_join(killer, NULL);
		t0 = k.at;
		assert_int_equal(waitpid(served[b], NULL, 0), served[b]);
		served[b] = 0;
	}
	if (!heard.at)
		fail_msg("board %d: the root was not told of the loss (%s)", b, err->msg);
	*named_ms = heard.at - t0;
	if (*named_ms > NAMED_MS * cluster_time_scale())
		fail_msg("board %d: named after %lld ms", b, (long long)*named_ms);
	return rc;
}

/*
 * Boards that run on their own (a cluster file): the last board stopped
 * and the middle one killed mid-render leave a pipeline's head, which the
 * root sets up again and loads (the next frame whole); a lost board 0
 * leaves nothing the root can reach, and every later render still answers
 * at once.  Each board started again rejoins: the root finds it answering
 * and makes a whole session again.
 */
static void test_a_cluster_files_boards_go_on_without_a_lost_board_and_take_it_back(
	void **state)
{
	struct scene sc = { .mode = VOX_MODE_VIEW, .rot = { 0, 35, 10 }, .threshold = 10 };
	struct vox_session_opts o = { .node_timeout_ms = 20000 * cluster_time_scale() };
	char conf[PATH_LEN], key[PATH_LEN], spec[PATH_LEN + 8], text[1024], named[96];
	struct vox_volume *v = scene_volume(15, 13, 12);
	struct vox_auth_key k;
	struct vox_err err = { 0 };
	struct vox_session *s;
	struct frame f;
	uint16_t port[SERVED];
	uint32_t w, h;
	uint8_t *want;
	uint64_t sent;
	int64_t ms;
	int rc;

	scene_fill_random(v, 77, 30);
	want = scene_render(v, &sc, 1, &w, &h);
	frame_init(&f, v, &sc);
	fx_path(state, "cluster.key", key);
	cluster_write_key(key, &k);
	for (int b = 0; b < SERVED; b++)
		port[b] = free_port();
	snprintf(text, sizeof(text), "key %s\nboard 0 cores 1 link tcp 127.0.0.1:%u\n"
		 "board 1 cores 1 link tcp 127.0.0.1:%u\nboard 2 cores 1 link tcp 127.0.0.1:%u\n",
		 key, port[0], port[1], port[2]);
	fx_path(state, "served.conf", conf);
	fx_write_file(conf, text, strlen(text));
	snprintf(spec, sizeof(spec), "file:%s", conf);
	for (int b = SERVED - 1; b >= 0; b--)
		serve_board(conf, b);
	s = vox_session_start_opts(spec, v, &o, NULL, &err);
	for (int i = 0; !s && i < 50; i++) {   /* the boards are still binding */
		sleep_ms(100);
		s = vox_session_start_opts(spec, v, &o, NULL, &err);
	}
	if (!s)
		fail_msg("session: %s", err.msg);
	render_equal(s, &f, want, "whole");

	/* the last board stopped: only its silence tells; nodes 1..2 go on */
	sent = vox_ctl_slices_sent(vox_session_ctl(s));
	assert_int_equal(sent, 12);
	rc = lose_mid_render(s, &f, 2, SIGSTOP, &err, &ms);
	print_message("file, board 2 SIGSTOP: named after %lld ms: %s\n", (long long)ms, err.msg);
	assert_int_equal(rc, -ENOLINK);
	snprintf(named, sizeof(named), "lost node 3 (slices [8,12)) on board 2 at 127.0.0.1:%u",
		 port[2]);
	if (!strstr(err.msg, named) || !strstr(err.msg, "going on with nodes 1..2"))
		fail_msg("expected '%s' and the nodes left in '%s'", named, err.msg);
	assert_int_equal(vox_session_boards(s), 2);
	/* only the moved slices travelled: [0,4) [4,8) [8,12) became [0,6) [6,12), so node 1
	   got [4,6) and node 2 [8,12); each kept the rest of its new slab */
	assert_int_equal(vox_ctl_slices_sent(vox_session_ctl(s)) - sent, 6);
	render_equal(s, &f, want, "file, without board 2");
	end_board(2, SIGKILL);
	serve_board(conf, 2);
	until_rejoined(s, &f, want, "file, board 2 back");

	/* the middle board killed: node 1 goes on alone */
	sent = vox_ctl_slices_sent(vox_session_ctl(s));
	rc = lose_mid_render(s, &f, 1, SIGKILL, &err, &ms);
	print_message("file, board 1 SIGKILL: named after %lld ms: %s\n", (long long)ms, err.msg);
	assert_int_equal(rc, -ENOLINK);
	assert_int_equal(vox_session_boards(s), 1);
	assert_int_equal(vox_ctl_slices_sent(vox_session_ctl(s)) - sent, 8);   /* [4,12) */
	render_equal(s, &f, want, "file, board 0 alone");
	serve_board(conf, 1);
	until_rejoined(s, &f, want, "file, board 1 back");

	/* board 0 killed: nothing is reachable, but every render answers, at once */
	rc = lose_mid_render(s, &f, 0, SIGKILL, &err, &ms);
	print_message("file, board 0 SIGKILL: named after %lld ms: %s\n", (long long)ms, err.msg);
	assert_true(rc < 0 && rc != -ENOLINK);
	assert_non_null(strstr(err.msg, "lost node 1 (slices [0,12)) on board 0"));
	for (int i = 0; i < 3; i++) {
		int64_t t0 = now_ms();

		assert_true(vox_session_render(s, &f.p, NULL, f.img, &err) < 0);
		assert_true(now_ms() - t0 < 1000 * cluster_time_scale());
	}
	serve_board(conf, 0);
	until_rejoined(s, &f, want, "file, board 0 back");

	/* and the orderly end: quit comes back, the boards wait for the next root */
	int64_t t0 = now_ms();
	if (vox_session_stop(s, &err))
		fail_msg("stop: %s", err.msg);
	assert_true(now_ms() - t0 < 5000 * cluster_time_scale());
	for (int b = 0; b < SERVED; b++)
		end_board(b, SIGTERM);
	frame_free(&f);
	free(want);
	vox_volume_free(v);
}

/* ---- voxrender --frames through a loss ------------------------------------ */

/* The first child of @pid (a board process of its cluster), or -1. */
static pid_t first_child(pid_t pid)
{
	char path[64];
	FILE *f;
	int child = -1;

	snprintf(path, sizeof(path), "/proc/%d/task/%d/children", (int)pid, (int)pid);
	f = fopen(path, "r");
	if (f) {
		if (fscanf(f, "%d", &child) != 1)
			child = -1;
		fclose(f);
	}
	return child;
}

/*
 * voxrender --frames on a 3x1,tcp cluster, one of its boards killed after
 * the second frame: the series goes on over the boards left; the frame
 * that lost it is said on stderr; exit 0, or 1 with --strict.  Returns
 * stderr in @msg.
 */
static int frames_through_a_loss(void **state, bool strict, char *msg, size_t size)
{
	const char *bin = getenv("VOX_BIN"), *qemu = getenv("QEMU_RUN");
	char prog[256], out[PATH_LEN], second[PATH_LEN], last[PATH_LEN], errfile[PATH_LEN];
	char *argv[] = { qemu && *qemu ? (char *)qemu : prog, prog, "phantom:marker", "-o", out,
			 "--cluster", "3x1,tcp", "--frames", "60", strict ? "--strict" : NULL, NULL };
	int64_t deadline;
	struct stat st;
	int status = 0;
	pid_t pid, board;
	FILE *f;

	snprintf(prog, sizeof(prog), "%s/voxrender", bin ? bin : "build/host-test/bin");
	fx_path(state, strict ? "strict.png" : "spin.png", out);
	fx_path(state, strict ? "strict-0001.png" : "spin-0001.png", second);
	fx_path(state, "spin-0059.png", last);
	fx_path(state, "stderr.txt", errfile);
	pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		FILE *e = freopen(errfile, "w", stderr);
		(void)e;
		execvp(argv[0], qemu && *qemu ? argv : argv + 1);
		_exit(127);
	}
	deadline = now_ms() + 20000 * cluster_time_scale();
	while (stat(second, &st) != 0 && now_ms() < deadline)
		sleep_ms(5);
	board = first_child(pid);
	if (board <= 0 || stat(second, &st) != 0) {
		kill(pid, SIGKILL);
		waitpid(pid, NULL, 0);
		fail_msg("voxrender made no second frame, or has no board process");
	}
	assert_int_equal(kill(board, SIGKILL), 0);   /* a voxnode of the cluster it started */
	deadline = now_ms() + 60000 * cluster_time_scale();
	while (waitpid(pid, &status, WNOHANG) == 0) {
		if (now_ms() > deadline) {
			kill(pid, SIGKILL);
			waitpid(pid, &status, 0);
			fail_msg("voxrender did not finish its series");
		}
		sleep_ms(10);
	}
	f = fopen(errfile, "r");
	assert_non_null(f);
	size_t n = fread(msg, 1, size - 1, f);
	msg[n] = '\0';
	fclose(f);
	if (!strict && stat(last, &st) != 0)
		fail_msg("the series stopped short: %s", msg);
	assert_true(WIFEXITED(status));
	return WEXITSTATUS(status);
}

static void test_voxrender_frames_go_on_through_a_lost_board_and_say_so(void **state)
{
	char msg[4096];
	int rc = frames_through_a_loss(state, false, msg, sizeof(msg));

	print_message("voxrender --frames 60: exit %d, stderr:\n%s", rc, msg);
	assert_int_equal(rc, 0);
	if (!strstr(msg, "voxrender: frame ") || !strstr(msg, "lost node") ||
	    !strstr(msg, "the frame is incomplete") ||
	    !strstr(msg, "voxrender: warning: ") || !strstr(msg, " of 60 frames incomplete"))
		fail_msg("stderr does not say the loss: %s", msg);
}

static void test_voxrender_strict_fails_the_series_a_lost_board_made_incomplete(void **state)
{
	char msg[4096];
	int rc = frames_through_a_loss(state, true, msg, sizeof(msg));

	assert_int_equal(rc, 1);
	if (!strstr(msg, "lost node") || !strstr(msg, "frames incomplete: a node was lost (--strict)"))
		fail_msg("stderr: %s", msg);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_each_board_killed_mid_render_is_named_and_the_session_goes_on),
		cmocka_unit_test(
			test_each_board_stopped_mid_render_is_named_by_its_silence_and_the_session_goes_on),
		cmocka_unit_test(test_a_board_stopped_on_a_serial_line_is_found_by_its_silence),
		cmocka_unit_test_setup_teardown(
			test_voxrender_frames_go_on_through_a_lost_board_and_say_so, fx_setup,
			fx_teardown),
		cmocka_unit_test_setup_teardown(
			test_voxrender_strict_fails_the_series_a_lost_board_made_incomplete, fx_setup,
			fx_teardown),
		cmocka_unit_test_setup_teardown(
			test_a_cluster_files_boards_go_on_without_a_lost_board_and_take_it_back,
			fx_setup, served_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
