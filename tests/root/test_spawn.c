/*
 * Tests for firmware/root/spawn.c with firmware/node/board.c and voxnode:
 * clusters of real board processes on 127.0.0.1 (kernel-chosen ports) or
 * over ptys, their images, their orderly quit, and nodes that die or stop
 * answering.  voxnode comes from $VOX_BIN, run as "$QEMU_RUN voxnode".
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "common/cluster.h"
#include "common/image.h"
#include "common/slab.h"
#include "root/controller.h"
#include "root/spawn.h"
#include "support/cluster.h"
#include "support/program.h"
#include "support/scene.h"

#define NODE_TIMEOUT_MS 500

static int64_t now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

/* The board processes' program: a test fails when it is not built. */
static void need_voxnode(void)
{
	char path[PATH_LEN];

	program_path("voxnode", path);
}

struct procs {
	struct vox_spawn *spawn;
	struct vox_ctl *ctl;
	int boards, nodes, depth;
};

static void procs_up(struct procs *p, const char *spec, const struct vox_volume *v)
{
	struct vox_spawn_cfg cfg = { .node_timeout_ms = NODE_TIMEOUT_MS * cluster_time_scale(),
				     .start_timeout_ms = 10000 * cluster_time_scale() };
	struct vox_err err = { 0 };
	struct vox_cluster *c = vox_cluster_shorthand(spec, &err);
	struct vox_link *root;

	if (!c)
		fail_msg("%s: %s", spec, err.msg);
	p->boards = c->boards;
	p->nodes = c->nodes;
	p->spawn = vox_spawn_start(c, &cfg, &root, &err);
	vox_cluster_free(c);
	if (!p->spawn)
		fail_msg("%s: spawn: %s", spec, err.msg);
	p->depth = vox_spawn_topo(p->spawn)->depth;
	p->ctl = vox_ctl_new(root, cfg.node_timeout_ms, &err);
	if (!p->ctl)
		fail_msg("%s: controller: %s", spec, err.msg);
	if (vox_ctl_setup(p->ctl, v->dx, v->dy, v->dz, vox_spawn_topo(p->spawn), &err))
		fail_msg("%s: setup: %s", spec, err.msg);
	if (vox_ctl_load(p->ctl, v, NULL, &err))
		fail_msg("%s: load: %s", spec, err.msg);
}

/* Quit (expected to succeed or not), then stop: the wait statuses in @status. */
static int procs_down(struct procs *p, bool quit_ok, int *status, struct vox_err *err)
{
	struct vox_err qerr = { 0 };
	int rc = vox_ctl_quit(p->ctl, &qerr);

	if (quit_ok && rc)
		fail_msg("quit: %s", qerr.msg);
	vox_ctl_free(p->ctl);
	p->ctl = NULL;
	return vox_spawn_stop(p->spawn, 2000 * cluster_time_scale(), status, err);
}

static int render(struct procs *p, const struct vox_volume *v, const struct scene *s,
		  uint8_t **pix, uint32_t *w, uint32_t *h, struct vox_err *err)
{
	struct vox_render_params rp = { .mode = s->mode, .threshold = s->threshold,
					.cue = s->cue ? s->cue : 100, .skip_empty = true };
	struct vox_image *img;
	int rc;

	rp.voi = vox_voi_all(v->dx, v->dy, v->dz);
	assert_int_equal(vox_view_init(&rp.view, v->dx, v->dy, v->dz, s->rot[0], s->rot[1],
				       s->rot[2], 0, NULL), 0);
	img = vox_image_new(rp.view.w, rp.view.h, rp.mode);
	assert_non_null(img);
	rc = vox_ctl_render(p->ctl, &rp, img, err);
	if (rc == 0 && pix) {
		*w = img->w;
		*h = img->h;
		*pix = malloc((size_t)img->w * img->h);
		vox_image_final(img, *pix);
	}
	vox_image_free(img);
	return rc;
}

/* True once every thread of @pid is stopped. */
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
			continue; /* a thread that has just gone */
		buf[fread(buf, 1, sizeof(buf) - 1, f)] = '\0';
		fclose(f);
		paren = strrchr(buf, ')');
		all = paren && paren[1] == ' ' && (paren[2] == 'T' || paren[2] == 't');
	}
	closedir(d);
	return all;
}

/*
 * kill() returns before a group stop is complete: until the thread that
 * takes the signal gets a CPU, the others run on.  Wait until they stop.
 */
static void wait_stopped(pid_t pid)
{
	int64_t deadline = now_ms() + 5000 * cluster_time_scale();

	while (!all_threads_stopped(pid)) {
		if (now_ms() > deadline)
			fail_msg("pid %d did not stop", (int)pid);
		usleep(1000);
	}
}

static void assert_no_children_left(void)
{
	assert_int_equal(waitpid(-1, NULL, WNOHANG), -1);
	assert_int_equal(errno, ECHILD);
}

static void test_board_processes_over_tcp_and_uart_give_the_single_process_image(void **state)
{
	/* with mesh, voxnode makes the mesh links between the processes (node/board.c) */
	static const char *const specs[] = { "3x1,tcp", "2x2,tcp,tree", "2x2,uart", "3x1,uart",
					     "3x2,tcp,tree,mesh", "4x1,tcp,mesh" };
	struct vox_volume *v;
	(void)state;

	need_voxnode();
	v = scene_volume(17, 15, 12);
	scene_fill_random(v, 21, 30);
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++) {
		struct scene s = { .mode = VOX_MODE_VIEW, .rot = { 20, 40, 10 }, .threshold = 20 };
		struct vox_err err = { 0 };
		int status[8];
		uint32_t w, h, w1, h1;
		uint8_t *got, *want = scene_render(v, &s, 1, &w1, &h1);
		struct procs p;

		procs_up(&p, specs[i], v);
		for (int m = 0; m < VOX_MODE_COUNT; m += 2) {
			if (m == VOX_MODE_ALPHA)
				continue;       /* alpha renders locally */
			s.mode = (enum vox_mode)m;
			free(want);
			want = scene_render(v, &s, 1, &w1, &h1);
			if (render(&p, v, &s, &got, &w, &h, &err))
				fail_msg("%s: render: %s", specs[i], err.msg);
			assert_int_equal(w, w1);
			assert_int_equal(h, h1);
			if (scene_diff(want, got, w, h, specs[i]))
				fail_msg("%s: %s differs from the single-process image", specs[i],
					 vox_mode_name(s.mode));
			free(got);
		}
		free(want);
		/* the ordered quit: every board process reaped, each with exit status 0 */
		if (procs_down(&p, true, status, &err))
			fail_msg("%s: stop: %s", specs[i], err.msg);
		for (int b = 0; b < p.boards; b++) {
			assert_true(WIFEXITED(status[b]));
			assert_int_equal(WEXITSTATUS(status[b]), 0);
		}
		assert_no_children_left();
	}
	vox_volume_free(v);
}

/*
 * Node 2 (board 1's core, the middle of a three-board pipeline) holds
 * slab 1; its subtree reaches the last slice.  The render must fail within
 * the controller's bound with its parent's report naming it.
 */
static void check_lost_middle_board(int sig)
{
	struct vox_volume *v;
	struct scene s = { .mode = VOX_MODE_MIP, .rot = { 10, 20, 30 } };
	struct vox_err err = { 0 };
	int status[3], bound, rc;
	uint32_t z0, z1;
	char want[64];
	int64_t t0;
	struct procs p;

	need_voxnode();
	v = scene_volume(16, 12, 12);
	scene_fill_random(v, 22, 30);
	procs_up(&p, "3x1,tcp", v);
	assert_int_equal(render(&p, v, &s, NULL, NULL, NULL, &err), 0);
	assert_int_equal(kill(vox_spawn_pid(p.spawn, 1), sig), 0);
	if (sig == SIGSTOP)
		wait_stopped(vox_spawn_pid(p.spawn, 1));
	t0 = now_ms();
	rc = render(&p, v, &s, NULL, NULL, NULL, &err);
	bound = NODE_TIMEOUT_MS * cluster_time_scale() * (p.depth + 2);
	assert_true(rc < 0);
	assert_true(now_ms() - t0 <= bound + 500 * cluster_time_scale());
	vox_slab_bounds(v->dz, 3, 1, &z0, &z1);
	snprintf(want, sizeof(want), "lost node 2 (slices [%u,%u))", z0, v->dz);
	if (!strstr(err.msg, want))
		fail_msg("expected '%s' in '%s'", want, err.msg);

	/*
	 * The rest shuts down: the stopped board is killed, board 0 quits in
	 * order, board 2 stops when its upstream goes; all are reaped.
	 */
	if (sig == SIGSTOP)
		assert_int_equal(kill(vox_spawn_pid(p.spawn, 1), SIGKILL), 0);
	rc = procs_down(&p, true, status, &err);
	assert_int_equal(rc, -EIO);
	assert_true(WIFEXITED(status[0]) && WEXITSTATUS(status[0]) == 0);
	assert_true(WIFSIGNALED(status[1]) && WTERMSIG(status[1]) == SIGKILL);
	assert_true(WIFEXITED(status[2]) && WEXITSTATUS(status[2]) == 1);
	assert_non_null(strstr(err.msg, "board 1 (pid "));
	assert_no_children_left();
	vox_volume_free(v);
}

static void test_a_killed_board_is_reported_as_its_lost_node_and_slices_in_bounded_time(
	void **state)
{
	(void)state;
	check_lost_middle_board(SIGKILL);
}

static void test_a_stopped_board_is_reported_as_its_lost_node_and_slices_in_bounded_time(
	void **state)
{
	(void)state;
	check_lost_middle_board(SIGSTOP);
}

struct delayed_kill {
	pid_t pid;
	int after_ms;
};

static void *kill_later(void *arg)
{
	struct delayed_kill *k = arg;

	usleep((useconds_t)k->after_ms * 1000);
	kill(k->pid, SIGKILL);
	return NULL;
}

/*
 * Mid-render: the leaf (board 2) is stopped so that the render stays in
 * flight, then the middle board is killed.  Its parent sees the link go and
 * reports it at once, long before anyone's timeout.
 */
static void test_a_board_killed_mid_render_is_reported_as_its_lost_node_and_slices(void **state)
{
	struct scene s = { .mode = VOX_MODE_VIEW, .rot = { 0, 30, 0 } };
	struct vox_err err = { 0 };
	struct delayed_kill k;
	struct vox_volume *v;
	int status[3], rc;
	uint32_t z0, z1;
	pthread_t killer;
	char want[64];
	int64_t t0;
	struct procs p;
	(void)state;

	need_voxnode();
	v = scene_volume(16, 12, 12);
	scene_fill_random(v, 23, 30);
	procs_up(&p, "3x1,tcp", v);
	assert_int_equal(kill(vox_spawn_pid(p.spawn, 2), SIGSTOP), 0);
	wait_stopped(vox_spawn_pid(p.spawn, 2));
	k = (struct delayed_kill){ vox_spawn_pid(p.spawn, 1), 100 * cluster_time_scale() };
	assert_int_equal(pthread_create(&killer, NULL, kill_later, &k), 0);
	t0 = now_ms();
	rc = render(&p, v, &s, NULL, NULL, NULL, &err);
	pthread_join(killer, NULL);
	assert_true(rc < 0);
	/* well before node 2's own timeout on the stopped leaf (one node timeout) */
	assert_true(now_ms() - t0 < NODE_TIMEOUT_MS * cluster_time_scale());
	vox_slab_bounds(v->dz, 3, 1, &z0, &z1);
	snprintf(want, sizeof(want), "lost node 2 (slices [%u,%u))", z0, v->dz);
	if (!strstr(err.msg, want))
		fail_msg("expected '%s' in '%s'", want, err.msg);

	assert_int_equal(kill(vox_spawn_pid(p.spawn, 2), SIGKILL), 0);
	assert_int_equal(procs_down(&p, true, status, &err), -EIO);
	assert_true(WIFEXITED(status[0]) && WEXITSTATUS(status[0]) == 0);
	assert_true(WIFSIGNALED(status[1]) && WTERMSIG(status[1]) == SIGKILL);
	assert_true(WIFSIGNALED(status[2]) && WTERMSIG(status[2]) == SIGKILL);
	assert_no_children_left();
	vox_volume_free(v);
}

static void test_a_board_that_cannot_start_is_named_and_nothing_is_left_running(void **state)
{
	struct vox_spawn_cfg cfg = { .program = "/nonexistent/voxnode", .prefix = "" };
	struct vox_cluster *c = vox_cluster_shorthand("2x1,tcp", NULL);
	struct vox_err err = { 0 };
	struct vox_link *root = (struct vox_link *)&cfg;
	(void)state;

	assert_non_null(c);
	assert_null(vox_spawn_start(c, &cfg, &root, &err));
	assert_null(root);
	assert_non_null(strstr(err.msg, "/nonexistent/voxnode"));
	vox_cluster_free(c);
	assert_no_children_left();
}

static void test_pair_links_are_refused_between_board_processes(void **state)
{
	struct vox_spawn_cfg cfg = { 0 };
	struct vox_cluster *c = vox_cluster_shorthand("2x1,pair", NULL);
	struct vox_err err = { 0 };
	struct vox_link *root;
	(void)state;

	assert_null(vox_spawn_start(c, &cfg, &root, &err));
	assert_non_null(strstr(err.msg, "pair"));
	vox_cluster_free(c);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_board_processes_over_tcp_and_uart_give_the_single_process_image),
		cmocka_unit_test(test_a_killed_board_is_reported_as_its_lost_node_and_slices_in_bounded_time),
		cmocka_unit_test(test_a_stopped_board_is_reported_as_its_lost_node_and_slices_in_bounded_time),
		cmocka_unit_test(test_a_board_killed_mid_render_is_reported_as_its_lost_node_and_slices),
		cmocka_unit_test(test_a_board_that_cannot_start_is_named_and_nothing_is_left_running),
		cmocka_unit_test(test_pair_links_are_refused_between_board_processes),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
