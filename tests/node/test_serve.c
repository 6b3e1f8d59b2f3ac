/*
 * test_serve.c - voxnode --serve: one root session after another on the
 * same listeners, a second root refused while one is active, a root that
 * goes away without quit leaving the board ready, SIGTERM ending the
 * service; one serving board and a tree of two.  Roots connect through a
 * cluster file (session.h "file:"), as on a real cluster.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/dataset.h"
#include "common/image.h"
#include "common/volume.h"
#include "link/portreport.h"
#include "link/tcp.h"
#include "root/controller.h"
#include "root/local.h"
#include "root/session.h"
#include "support/cluster.h"
#include "support/fixture.h"
#include "support/program.h"

/* The boards this test started, killed by pid in the teardown if the test failed before. */
static pid_t started[4];

static int teardown(void **state)
{
	for (unsigned i = 0; i < sizeof(started) / sizeof(started[0]); i++)
		if (started[i] > 0) {
			kill(started[i], SIGKILL);
			waitpid(started[i], NULL, 0);
			started[i] = 0;
		}
	return fx_teardown(state);
}

/* Start `voxnode --serve --config @conf --board @board`; its port report on *@report_fd if asked. */
static pid_t serve_board(const char *conf, int board, int *report_fd)
{
	char path[PATH_LEN], b[16], fdarg[16], timeout[16];
	int p[2] = { -1, -1 };
	pid_t pid;

	program_path("voxnode", path);
	if (report_fd)
		assert_int_equal(pipe(p), 0);
	snprintf(b, sizeof(b), "%d", board);
	snprintf(fdarg, sizeof(fdarg), "%d", p[1]);
	snprintf(timeout, sizeof(timeout), "%d", 3000 * cluster_time_scale());
	pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		const char *qemu = getenv("QEMU_RUN");
		const char *argv[16];
		int n = 0;

		if (p[0] >= 0)
			close(p[0]);
		if (qemu && qemu[0])
			argv[n++] = qemu;
		argv[n++] = path;
		argv[n++] = "--serve";
		argv[n++] = "--config";
		argv[n++] = conf;
		argv[n++] = "--board";
		argv[n++] = b;
		argv[n++] = "--timeout";
		argv[n++] = timeout;
		if (report_fd) {
			argv[n++] = "--port-fd";
			argv[n++] = fdarg;
		}
		argv[n] = NULL;
		execvp(argv[0], (char **)argv);
		_exit(127);
	}
	if (report_fd) {
		close(p[1]);
		*report_fd = p[0];
	}
	for (unsigned i = 0; i < sizeof(started) / sizeof(started[0]); i++)
		if (started[i] == 0) {
			started[i] = pid;
			break;
		}
	return pid;
}

static void stop_board(pid_t pid)
{
	int st;

	assert_int_equal(kill(pid, SIGTERM), 0);
	assert_int_equal(waitpid(pid, &st, 0), pid);
	for (unsigned i = 0; i < sizeof(started) / sizeof(started[0]); i++)
		if (started[i] == pid)
			started[i] = 0;
	if (!WIFEXITED(st) || WEXITSTATUS(st) != 0)
		fail_msg("voxnode --serve (pid %d) did not end in order on SIGTERM (status %#x)",
			 (int)pid, st);
}

/* Render @v's MIP at 10,20,30 through session @s and compare with one process. */
static void render_matches(struct vox_session *s, const struct vox_volume *v)
{
	struct vox_render_params p = { .mode = VOX_MODE_MIP, .threshold = 20, .skip_empty = true };
	struct vox_image *a, *b;
	struct vox_err err = { 0 };
	uint8_t *pa, *pb;

	p.voi = vox_voi_all(v->dx, v->dy, v->dz);
	assert_int_equal(vox_view_init(&p.view, v->dx, v->dy, v->dz, 10, 20, 30, 0, &err), 0);
	a = vox_image_new(p.view.w, p.view.h, p.mode);
	b = vox_image_new(p.view.w, p.view.h, p.mode);
	if (vox_ctl_render(vox_session_ctl(s), &p, a, &err))
		fail_msg("render: %s", err.msg);
	assert_int_equal(vox_local_render(&p, v, 1, b, &err), 0);
	pa = malloc((size_t)p.view.w * p.view.h);
	pb = malloc((size_t)p.view.w * p.view.h);
	vox_image_final(a, pa);
	vox_image_final(b, pb);
	assert_memory_equal(pa, pb, (size_t)p.view.w * p.view.h);
	free(pa);
	free(pb);
	vox_image_free(a);
	vox_image_free(b);
}

static struct vox_session *session(const char *spec, const struct vox_volume *v)
{
	struct vox_err err = { 0 };
	struct vox_session *s = vox_session_start(spec, v, 3000 * cluster_time_scale(), NULL, &err);

	if (!s)
		fail_msg("session %s: %s", spec, err.msg);
	return s;
}

static void session_end(struct vox_session *s)
{
	struct vox_err err = { 0 };

	if (vox_session_stop(s, &err))
		fail_msg("session stop: %s", err.msg);
}

static void test_serve_one_board_serves_root_after_root(void **state)
{
	char conf[PATH_LEN], rootconf[PATH_LEN], spec[PATH_LEN + 8], text[256];
	struct vox_port_report r = { 0 };
	struct vox_volume *v = NULL;
	struct vox_err err = { 0 };
	struct vox_session *s;
	int fd;
	pid_t pid;

	fx_path(state, "serve.conf", conf);
	snprintf(text, sizeof(text), "board 0 cores 2 link tcp 127.0.0.1:0\n");
	fx_write_file(conf, text, strlen(text));
	pid = serve_board(conf, 0, &fd);
	assert_int_equal(vox_portreport_read(fd, 10000 * cluster_time_scale(), &r, &err), 0);
	close(fd);
	assert_true(r.ready);
	assert_int_equal(r.count, 1);
	/* the root's file names the port the board chose */
	fx_path(state, "root.conf", rootconf);
	snprintf(text, sizeof(text), "board 0 cores 2 link tcp 127.0.0.1:%u\n", r.port[0]);
	fx_write_file(rootconf, text, strlen(text));
	snprintf(spec, sizeof(spec), "file:%s", rootconf);
	assert_int_equal(vox_dataset_load("phantom:head", &v, NULL), 0);

	/* session 1, and a second root refused while it runs */
	s = session(spec, v);
	render_matches(s, v);
	assert_null(vox_session_start(spec, v, 3000 * cluster_time_scale(), NULL, &err));
	assert_int_equal(err.code, -ECONNREFUSED);
	assert_non_null(strstr(err.msg, "serving another root"));
	render_matches(s, v);        /* the refusal did not disturb the session */
	session_end(s);

	/* session 2 on the same listener */
	s = session(spec, v);
	render_matches(s, v);
	session_end(s);

	/* a root that says hello and vanishes: the board is ready again */
	{
		struct vox_link_opts o = { .node = 0, .timeout_ms = 3000 };
		struct vox_msg_hello peer;
		int rc = -ECONNREFUSED;

		/* the board may still be closing session 2: refused, then served (bounded) */
		for (int tries = 0; tries < 50 && rc == -ECONNREFUSED; tries++) {
			struct vox_link *l = vox_tcp_connect("127.0.0.1", r.port[0], &o, NULL, 3000,
							     &err);

			assert_non_null(l);
			rc = vox_link_hello(l, VOX_ROLE_ROOT, 3000, &peer, &err);
			vox_link_free(l);
			if (rc == -ECONNREFUSED)
				usleep(100 * 1000);
		}
		assert_int_equal(rc, 0);
	}
	s = session(spec, v);
	render_matches(s, v);
	session_end(s);
	stop_board(pid);
	vox_volume_free(v);
}

/* Two consecutive free ports on 127.0.0.1, the first returned (a small race, bounded tries). */
static uint16_t free_ports(int n)
{
	for (int attempt = 0; attempt < 50; attempt++) {
		struct sockaddr_in a = { .sin_family = AF_INET, .sin_addr.s_addr = htonl(0x7f000001) };
		socklen_t len = sizeof(a);
		int fds[4], ok = 1;
		uint16_t base;

		fds[0] = socket(AF_INET, SOCK_STREAM, 0);
		assert_true(fds[0] >= 0);
		assert_int_equal(bind(fds[0], (struct sockaddr *)&a, sizeof(a)), 0);
		assert_int_equal(getsockname(fds[0], (struct sockaddr *)&a, &len), 0);
		base = ntohs(a.sin_port);
		for (int k = 1; k < n; k++) {
			fds[k] = socket(AF_INET, SOCK_STREAM, 0);
			a.sin_port = htons((uint16_t)(base + k));
			if (base + k > 65535 || bind(fds[k], (struct sockaddr *)&a, sizeof(a)))
				ok = 0;
		}
		for (int k = 0; k < n; k++)
			close(fds[k]);
		if (ok)
			return base;
	}
	fail_msg("no %d consecutive free ports", n);
	return 0;
}

static void test_serve_a_tree_of_two_boards_serves_twice(void **state)
{
	char conf[PATH_LEN], spec[PATH_LEN + 8], text[256];
	struct vox_volume *v = NULL;
	struct vox_session *s;
	uint16_t p0 = free_ports(2), p1 = free_ports(2);
	pid_t b0, b1;

	fx_path(state, "tree.conf", conf);
	snprintf(text, sizeof(text),
		 "topology tree\nboard 0 cores 2 link tcp 127.0.0.1:%u\nboard 1 cores 2 link tcp 127.0.0.1:%u\n",
		 p0, p1);
	fx_write_file(conf, text, strlen(text));
	b1 = serve_board(conf, 1, NULL);
	b0 = serve_board(conf, 0, NULL);
	snprintf(spec, sizeof(spec), "file:%s", conf);
	assert_int_equal(vox_dataset_load("phantom:ic", &v, NULL), 0);
	for (int i = 0; i < 2; i++) {
		s = session(spec, v);     /* the root's connect retries while the boards bind */
		render_matches(s, v);
		session_end(s);
	}
	stop_board(b0);
	stop_board(b1);
	vox_volume_free(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_serve_one_board_serves_root_after_root,
						fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_serve_a_tree_of_two_boards_serves_twice,
						fx_setup, teardown),
	};
	signal(SIGPIPE, SIG_IGN);
	return cmocka_run_group_tests(tests, NULL, NULL);
}
