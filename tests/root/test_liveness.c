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
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "common/image.h"
#include "common/slab.h"
#include "link/heartbeat.h"
#include "root/session.h"
#include "support/cluster.h"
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

	if (vox_session_render(s, &f->p, f->img, &err))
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
static void check_board_lost(int board, int sig)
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
	snprintf(what, sizeof(what), "board %d, %s", board, sig == SIGKILL ? "SIGKILL" : "SIGSTOP");
	s = vox_session_start_opts("3x1,tcp", v, &o, NULL, &err);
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
	rc = vox_session_render(s, &f.p, f.img, &err);
	took = now_ms() - t0;
	if (sig == SIGKILL) {
		pthread_join(killer, NULL);
		t0 = k.at;
		took = now_ms() - k.at;
	}
	if (rc != -ENOLINK)
		fail_msg("%s: the frame in flight: rc %d (%s), expected -ENOLINK", what, rc, err.msg);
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
	snprintf(named, sizeof(named), "lost node %d (slices [%u,%u)) on board %d at 127.0.0.1:",
		 board + 1, z0, v->dz, board);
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
	assert_int_equal(vox_session_boards(s), 2);

	/* after the back-off, the lost board is started again and rejoins */
	int64_t deadline = now_ms() + REJOIN_MS * cluster_time_scale();
	while (vox_session_boards(s) < 3 && now_ms() < deadline) {
		sleep_ms(200);
		render_equal(s, &f, want, what);
	}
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
		check_board_lost(b, SIGKILL);
}

static void test_each_board_stopped_mid_render_is_named_by_its_silence_and_the_session_goes_on(
	void **state)
{
	(void)state;
	for (int b = 0; b < 3; b++)
		check_board_lost(b, SIGSTOP);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_each_board_killed_mid_render_is_named_and_the_session_goes_on),
		cmocka_unit_test(
			test_each_board_stopped_mid_render_is_named_by_its_silence_and_the_session_goes_on),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
