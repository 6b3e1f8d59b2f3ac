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

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <zlib.h>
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
#include "link/auth.h"
#include "link/fdio.h"
#include "link/frame.h"
#include "link/pair.h"
#include "link/portreport.h"
#include "link/tcp.h"
#include "root/controller.h"
#include "root/local.h"
#include "root/root.h"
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
	pid_t pid = program_serve_board(&(struct board_serve){
		.conf = conf, .board = board, .timeout_ms = 3000 * cluster_time_scale(),
		.report_fd = report_fd });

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

/*
 * A root on the running boards; it waits twice the boards' own --timeout,
 * so a board that waits its whole timeout for a child (a loaded machine,
 * qemu-user) still answers, with its error if it has one, before the root
 * gives up on it.
 */
static struct vox_session *session(const char *spec, const struct vox_volume *v)
{
	struct vox_err err = { 0 };
	struct vox_session *s = vox_session_start(spec, v, 6000 * cluster_time_scale(), NULL, &err);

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
	char conf[PATH_LEN], rootconf[PATH_LEN], spec[PATH_LEN + 8], text[768], key[PATH_LEN];
	struct vox_auth_key k;
	struct vox_port_report r = { 0 };
	struct vox_volume *v = NULL;
	struct vox_err err = { 0 };
	struct vox_session *s;
	int fd;
	pid_t pid;

	fx_path(state, "cluster.key", key);
	cluster_write_key(key, &k);
	fx_path(state, "serve.conf", conf);
	snprintf(text, sizeof(text), "key %s\nboard 0 cores 2 link tcp 127.0.0.1:0\n", key);
	fx_write_file(conf, text, strlen(text));
	pid = serve_board(conf, 0, &fd);
	assert_int_equal(vox_portreport_read(fd, 10000 * cluster_time_scale(), &r, &err), 0);
	close(fd);
	assert_true(r.ready);
	assert_int_equal(r.count, 1);
	/* the root's file names the port the board chose */
	fx_path(state, "root.conf", rootconf);
	snprintf(text, sizeof(text), "key %s\nboard 0 cores 2 link tcp 127.0.0.1:%u\n", key,
		 r.port[0]);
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
			rc = vox_auth_handshake(l, &k, VOX_AUTH_UP, 3000, &err);
			if (rc == 0)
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


/* A raw connection to 127.0.0.1:@port. */
static int raw_connect(uint16_t port)
{
	struct sockaddr_in a = { .sin_family = AF_INET, .sin_port = htons(port),
				 .sin_addr.s_addr = htonl(0x7f000001) };
	int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);

	assert_true(fd >= 0);
	assert_int_equal(connect(fd, (struct sockaddr *)&a, sizeof(a)), 0);
	return fd;
}

/* Bytes the board sends on @fd before it closes it or @ms pass. */
static size_t heard(int fd, int ms)
{
	uint8_t buf[1024];
	size_t n = 0;
	int64_t dl = vox_now_ms() + ms;

	for (;;) {
		struct pollfd p = { fd, POLLIN, 0 };
		if (poll(&p, 1, vox_left_ms(dl)) <= 0)
			return n;
		ssize_t k = read(fd, buf, sizeof(buf));
		if (k <= 0)
			return n;
		n += (size_t)k;
	}
}

/*
 * A root's side of the handshake through a relay the test holds: what it
 * writes towards the board is recorded into @cap (*@ncap bytes), and with
 * @flip the proof's first MAC byte is changed (its frame's CRC made good
 * again, so only the MAC is wrong).  Returns the handshake's result.
 */
struct relay {
	int a, b;              /* the root link's far end; the board's connection */
	bool flip;
	uint8_t cap[512];
	size_t ncap;
};

#define HELLO_FRAME (VOX_FRAME_HDR + 36 + VOX_FRAME_CRC)
#define PROOF_FRAME (VOX_FRAME_HDR + 32 + VOX_FRAME_CRC)

static void *relay_main(void *arg)
{
	struct relay *r = arg;
	size_t sent = 0;
	int64_t dl = vox_now_ms() + 10000 * cluster_time_scale();

	while (vox_now_ms() < dl) {
		struct pollfd p[2] = { { r->a, POLLIN, 0 }, { r->b, POLLIN, 0 } };
		uint8_t buf[512];

		if (poll(p, 2, 50) <= 0)
			continue;
		if (p[1].revents) {
			ssize_t k = read(r->b, buf, sizeof(buf));
			if (k <= 0 || vox_fd_write(r->a, buf, (size_t)k, 1000, true))
				break;
		}
		if (p[0].revents) {
			ssize_t k = read(r->a, r->cap + r->ncap, sizeof(r->cap) - r->ncap);
			if (k <= 0)
				break;
			r->ncap += (size_t)k;
		}
		size_t upto = r->ncap;
		if (r->flip && upto < HELLO_FRAME + PROOF_FRAME)
			upto = upto < HELLO_FRAME ? upto : HELLO_FRAME;
		if (r->flip && r->ncap >= HELLO_FRAME + PROOF_FRAME && sent <= HELLO_FRAME) {
			uint8_t *f = r->cap + HELLO_FRAME;
			f[VOX_FRAME_HDR] ^= 0x01;
			vox_put32(f + VOX_FRAME_HDR + 32,
				  (uint32_t)crc32(0, f, VOX_FRAME_HDR + 32));
		}
		if (upto > sent && vox_fd_write(r->b, r->cap + sent, upto - sent, 1000, true))
			break;
		sent = upto > sent ? upto : sent;
	}
	shutdown(r->b, SHUT_RDWR);
	shutdown(r->a, SHUT_RDWR);
	return NULL;
}

static int relayed_handshake(uint16_t port, const struct vox_auth_key *k, struct relay *r)
{
	struct vox_link_opts o = { .node = 0, .timeout_ms = 3000 * cluster_time_scale() };
	struct vox_link *l;
	pthread_t t;
	int sp[2], rc;

	assert_int_equal(socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sp), 0);
	l = vox_link_new(&vox_pair_ops, sp[0], NULL, &o);
	assert_non_null(l);
	r->a = sp[1];
	r->b = raw_connect(port);
	assert_int_equal(pthread_create(&t, NULL, relay_main, r), 0);
	rc = vox_auth_handshake(l, k, VOX_AUTH_UP, 3000 * cluster_time_scale(), NULL);
	vox_link_free(l);   /* the relay sees the end and hangs up on the board */
	pthread_join(t, NULL);
	close(r->a);
	close(r->b);
	return rc;
}

/*
 * Wrong key, no MAC (a plain hello, `voxlink send quit`), one flipped MAC
 * bit, a replayed capture, a port scan, a stranger that connects first:
 * none gets a word or changes anything, and the board keeps waiting for
 * its root, which then gets a whole session.
 */
static void test_serve_board_drops_hostile_peers_and_keeps_waiting(void **state)
{
	char conf[PATH_LEN], spec[PATH_LEN + 8], text[768], key[PATH_LEN], cmd[1024];
	int quiet = 500 * cluster_time_scale();
	struct vox_auth_key k, wrong;
	struct vox_port_report r = { 0 };
	struct vox_volume *v = NULL;
	struct vox_err err = { 0 };
	struct relay *rl = calloc(1, sizeof(*rl));
	struct vox_session *s;
	int fd;
	pid_t pid;

	assert_non_null(rl);
	fx_path(state, "cluster.key", key);
	cluster_write_key(key, &k);
	assert_int_equal(vox_auth_key_random(&wrong), 0);
	fx_path(state, "serve.conf", conf);
	snprintf(text, sizeof(text), "key %s\nboard 0 cores 1 link tcp 127.0.0.1:0\n", key);
	fx_write_file(conf, text, strlen(text));
	pid = serve_board(conf, 0, &fd);
	assert_int_equal(vox_portreport_read(fd, 10000 * cluster_time_scale(), &r, &err), 0);
	close(fd);
	assert_true(r.ready);

	/* a port scan: connect, close, many times */
	for (int i = 0; i < 20; i++)
		close(raw_connect(r.port[0]));
	/* a stranger that connects first and sits there while others come */
	int stranger = raw_connect(r.port[0]);
	/* no MAC: a plain hello, as a root without the key would say it */
	{
		struct vox_link_opts o = { .node = 0, .timeout_ms = 1000 };
		struct vox_link *l = vox_tcp_connect("127.0.0.1", r.port[0], &o, NULL, 1000, NULL);
		struct vox_msg m = { .type = VOX_MSG_HELLO };

		assert_non_null(l);
		m.u.hello = (struct vox_msg_hello){ VOX_HELLO_VERSION, 0, VOX_ROLE_ROOT, 65536,
						    VOX_FEATURES, 0 };
		assert_int_equal(vox_link_send_msg(l, VOX_NODE_BROADCAST, &m, 1000), 0);
		assert_int_equal(heard(vox_link_fd(l), quiet), 0);
		vox_link_free(l);
	}
	/* voxlink send quit: once enough to stop a board */
	snprintf(text, sizeof(text), "send --tcp 127.0.0.1:%u quit", r.port[0]);
	program_command(cmd, sizeof(cmd), "voxlink", text);
	assert_true(system(cmd) != -1);
	assert_int_equal(waitpid(pid, NULL, WNOHANG), 0);   /* still running */
	/* the wrong key: the board's nonce, and no proof */
	memset(rl, 0, sizeof(*rl));
	assert_int_not_equal(relayed_handshake(r.port[0], &wrong, rl), 0);
	/* one flipped MAC bit in the proof */
	memset(rl, 0, sizeof(*rl));
	rl->flip = true;
	assert_int_not_equal(relayed_handshake(r.port[0], &k, rl), 0);
	/* a replayed capture of a good handshake (its session ended with it) */
	memset(rl, 0, sizeof(*rl));
	assert_int_equal(relayed_handshake(r.port[0], &k, rl), 0);
	assert_true(rl->ncap >= HELLO_FRAME + PROOF_FRAME);
	{
		int64_t dl = vox_now_ms() + 5000 * cluster_time_scale();
		size_t got = 0;

		/* the board may still be closing that session: try until it answers the hello */
		while (got == 0 && vox_now_ms() < dl) {
			int c = raw_connect(r.port[0]);
			assert_int_equal(vox_fd_write(c, rl->cap, rl->ncap, 1000, true), 0);
			got = heard(c, quiet);
			close(c);
		}
		assert_int_equal(got, HELLO_FRAME);   /* its fresh nonce, then silence: no proof */
	}
	close(stranger);
	assert_int_equal(waitpid(pid, NULL, WNOHANG), 0);

	/* the root with the key is served as if nothing had happened */
	snprintf(text, sizeof(text), "key %s\nboard 0 cores 1 link tcp 127.0.0.1:%u\n", key,
		 r.port[0]);
	fx_write_file(conf, text, strlen(text));
	snprintf(spec, sizeof(spec), "file:%s", conf);
	assert_int_equal(vox_dataset_load("phantom:head", &v, NULL), 0);
	s = session(spec, v);
	render_matches(s, v);
	session_end(s);
	stop_board(pid);
	vox_volume_free(v);
	free(rl);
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
	char conf[PATH_LEN], spec[PATH_LEN + 8], text[768], key[PATH_LEN];
	struct vox_volume *v = NULL;
	struct vox_session *s;
	uint16_t p0 = free_ports(2), p1 = free_ports(2);
	pid_t b0, b1;

	fx_path(state, "cluster.key", key);
	cluster_write_key(key, NULL);
	fx_path(state, "tree.conf", conf);
	snprintf(text, sizeof(text),
		 "topology tree\nkey %s\nboard 0 cores 2 link tcp 127.0.0.1:%u\nboard 1 cores 2 link tcp 127.0.0.1:%u\n",
		 key, p0, p1);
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

/* Run @line on root @r; it must succeed. */
static void root_ok(struct vox_root *r, const char *line)
{
	struct vox_err err = { 0 };

	if (vox_root_run(r, line, &err))
		fail_msg("%s: %s", line, err.msg);
}

/*
 * A root on running boards loads one object after another: the boards
 * serve one session at a time, so the old session ends before the new one
 * starts, and the second object renders as one process renders it.
 */
static void test_serve_a_root_loads_twice_on_running_boards(void **state)
{
	char conf[PATH_LEN], rootconf[PATH_LEN], text[768], key[PATH_LEN], line[PATH_LEN + 32];
	struct vox_auth_key k;
	struct vox_port_report rep = { 0 };
	struct vox_err err = { 0 };
	struct vox_root *r = vox_root_new(), *here = vox_root_new();
	const uint8_t *a, *b;
	uint32_t aw, ah, bw, bh;
	int fd;
	pid_t pid;

	fx_path(state, "cluster.key", key);
	cluster_write_key(key, &k);
	fx_path(state, "serve.conf", conf);
	snprintf(text, sizeof(text), "key %s\nboard 0 cores 2 link tcp 127.0.0.1:0\n", key);
	fx_write_file(conf, text, strlen(text));
	pid = serve_board(conf, 0, &fd);
	assert_int_equal(vox_portreport_read(fd, 10000 * cluster_time_scale(), &rep, &err), 0);
	close(fd);
	fx_path(state, "root.conf", rootconf);
	snprintf(text, sizeof(text), "key %s\nboard 0 cores 2 link tcp 127.0.0.1:%u\n", key,
		 rep.port[0]);
	fx_write_file(rootconf, text, strlen(text));
	snprintf(line, sizeof(line), "cluster file:%s", rootconf);
	assert_non_null(r);
	assert_non_null(here);
	root_ok(r, line);
	root_ok(r, "load phantom:head; render mip 10,20,30; load phantom:ic; render mip 10,20,30");
	root_ok(here, "load phantom:ic; render mip 10,20,30");
	a = vox_root_image(r, &aw, &ah);
	b = vox_root_image(here, &bw, &bh);
	assert_non_null(a);
	assert_non_null(b);
	assert_int_equal(aw, bw);
	assert_int_equal(ah, bh);
	assert_memory_equal(a, b, (size_t)aw * ah);
	vox_root_free(r);
	vox_root_free(here);
	stop_board(pid);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_serve_one_board_serves_root_after_root,
						fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_serve_a_tree_of_two_boards_serves_twice,
						fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_serve_a_root_loads_twice_on_running_boards,
						fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_serve_board_drops_hostile_peers_and_keeps_waiting,
						fx_setup, teardown),
	};
	signal(SIGPIPE, SIG_IGN);
	return cmocka_run_group_tests(tests, NULL, NULL);
}
