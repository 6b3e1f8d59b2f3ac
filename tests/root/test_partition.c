/*
 * A network partition between the root and a board is found by the
 * heartbeat (link/heartbeat.h) within 5 s: TCP alone would retransmit
 * for minutes.  Two network namespaces made by the test, joined by a
 * veth pair with link-local addresses (169.254.77.1 and .2, nothing
 * routed, no traffic leaves the machine): a serving voxnode in one, the
 * root (a child of the test that joined the other) rendering frame after
 * frame; the test takes the root's end of the veth down and times the
 * root's report.  The namespaces are deleted by name, on failure too.
 * Needs root (CI and sessions have it).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "common/image.h"
#include "link/auth.h"
#include "root/session.h"
#include "support/cluster.h"
#include "support/fixture.h"
#include "support/program.h"
#include "support/scene.h"

#define DETECT_MS 5000    /* the bound for a partition */

static char ns_root[32], ns_board[32], veth_root[16], veth_board[16];
static pid_t board_pid, root_pid;

static int64_t now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

static int sh(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int sh(const char *fmt, ...)
{
	char cmd[512];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(cmd, sizeof(cmd), fmt, ap);
	va_end(ap);
	return system(cmd);
}

static void end_pid(pid_t *pid)
{
	if (*pid > 0) {
		kill(*pid, SIGKILL);
		waitpid(*pid, NULL, 0);
		*pid = 0;
	}
}

/* Everything the test made, by name: its processes first, then its namespaces. */
static int partition_teardown(void **state)
{
	end_pid(&root_pid);
	end_pid(&board_pid);
	sh("ip netns del %s 2>/dev/null", ns_root);
	sh("ip netns del %s 2>/dev/null", ns_board);
	return fx_teardown(state);
}

static int partition_setup(void **state)
{
	int pid = (int)getpid();

	snprintf(ns_root, sizeof(ns_root), "voxtest-root-%d", pid);
	snprintf(ns_board, sizeof(ns_board), "voxtest-board-%d", pid);
	snprintf(veth_root, sizeof(veth_root), "vxr%d", pid % 100000);
	snprintf(veth_board, sizeof(veth_board), "vxb%d", pid % 100000);
	return fx_setup(state);
}

/* Two namespaces, a veth between them, 169.254.77.1/30 (root) and .2/30 (board). */
static void make_namespaces(void)
{
	assert_int_equal(sh("ip netns add %s", ns_root), 0);
	assert_int_equal(sh("ip netns add %s", ns_board), 0);
	assert_int_equal(sh("ip link add %s netns %s type veth peer name %s netns %s", veth_root,
			    ns_root, veth_board, ns_board), 0);
	assert_int_equal(sh("ip -n %s addr add 169.254.77.1/30 dev %s", ns_root, veth_root), 0);
	assert_int_equal(sh("ip -n %s addr add 169.254.77.2/30 dev %s", ns_board, veth_board), 0);
	assert_int_equal(sh("ip -n %s link set lo up && ip -n %s link set %s up", ns_root, ns_root,
			    veth_root), 0);
	assert_int_equal(sh("ip -n %s link set lo up && ip -n %s link set %s up", ns_board,
			    ns_board, veth_board), 0);
}

/* `ip netns exec NS [QEMU_RUN] voxnode --serve --config CONF --board 0` */
static pid_t serve_in_namespace(const char *conf)
{
	return program_serve_board(&(struct board_serve){ .conf = conf, .netns = ns_board });
}

/*
 * The root, in the child: join the root's namespace, start a session on
 * @spec, write "up" to @fd, then render until a render fails and write
 * "lost MS TEXT" (MS on CLOCK_MONOTONIC, shared with the parent).
 */
static void root_main(const char *spec, int fd)
{
	char path[64], line[600];
	struct scene sc = { .mode = VOX_MODE_MIP, .rot = { 10, 20, 0 } };
	struct vox_volume *v = scene_volume(16, 16, 8);
	struct vox_render_params p = { .mode = VOX_MODE_MIP, .skip_empty = true, .cue = 100 };
	struct vox_err err = { 0 };
	struct vox_session *s = NULL;
	struct vox_image *img;
	int nsfd, n;

	snprintf(path, sizeof(path), "/run/netns/%s", ns_root);
	nsfd = open(path, O_RDONLY | O_CLOEXEC);
	if (nsfd < 0 || setns(nsfd, CLONE_NEWNET))
		_exit(2);
	scene_fill_random(v, 5, 30);
	p.voi = vox_voi_all(v->dx, v->dy, v->dz);
	vox_view_init(&p.view, v->dx, v->dy, v->dz, sc.rot[0], sc.rot[1], sc.rot[2], 0, NULL);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	for (int i = 0; !s && i < 100; i++) {   /* the board may still be binding */
		s = vox_session_start(spec, v, 60000 * cluster_time_scale(), NULL, &err);
		if (!s)
			usleep(100 * 1000);
	}
	if (!s || !img) {
		n = snprintf(line, sizeof(line), "fail %s\n", err.msg);
		(void)!write(fd, line, (size_t)n);
		_exit(3);
	}
	(void)!write(fd, "up\n", 3);
	while (vox_session_render(s, &p, NULL, img, &err) == 0)
		;
	n = snprintf(line, sizeof(line), "lost %lld %s\n", (long long)now_ms(), err.msg);
	(void)!write(fd, line, (size_t)n);
	_exit(0);
}

/* One line from @fd within @ms, or fail. */
static void read_line(int fd, char *buf, size_t size, int ms)
{
	size_t n = 0;
	int64_t deadline = now_ms() + ms;

	while (n + 1 < size) {
		struct pollfd pf = { .fd = fd, .events = POLLIN };
		int left = (int)(deadline - now_ms());

		if (left <= 0 || poll(&pf, 1, left) <= 0)
			fail_msg("the root said nothing within %d ms (so far '%.*s')", ms, (int)n, buf);
		if (read(fd, buf + n, 1) != 1)
			fail_msg("the root ended without a word (so far '%.*s')", (int)n, buf);
		if (buf[n] == '\n')
			break;
		n++;
	}
	buf[n] = '\0';
}

static void test_a_partition_between_root_and_board_is_found_within_5_s(void **state)
{
	char key[PATH_LEN], conf[PATH_LEN], spec[PATH_LEN + 8], text[1024], line[700];
	struct vox_auth_key k;
	long long lost_at;
	int64_t cut_at;
	int p[2], off;

	assert_int_equal(geteuid(), 0);   /* namespaces need root: CI and sessions have it */
	make_namespaces();
	fx_path(state, "cluster.key", key);
	cluster_write_key(key, &k);
	snprintf(text, sizeof(text), "key %s\nboard 0 cores 1 link tcp 169.254.77.2:7000\n", key);
	fx_path(state, "partition.conf", conf);
	fx_write_file(conf, text, strlen(text));
	snprintf(spec, sizeof(spec), "file:%s", conf);
	board_pid = serve_in_namespace(conf);

	assert_int_equal(pipe(p), 0);
	root_pid = fork();
	assert_true(root_pid >= 0);
	if (root_pid == 0) {
		close(p[0]);
		root_main(spec, p[1]);
	}
	close(p[1]);
	read_line(p[0], line, sizeof(line), 30000 * cluster_time_scale());
	if (strcmp(line, "up"))
		fail_msg("the root: %s", line);
	usleep(500 * 1000);   /* frames in flight */

	/* the partition: the root's end of the veth goes down; no FIN, no RST ever comes */
	cut_at = now_ms();
	assert_int_equal(sh("ip -n %s link set %s down", ns_root, veth_root), 0);
	read_line(p[0], line, sizeof(line), 2 * DETECT_MS * cluster_time_scale());
	close(p[0]);
	if (sscanf(line, "lost %lld %n", &lost_at, &off) != 1)
		fail_msg("the root: %s", line);
	print_message("partition found after %lld ms: %s\n", lost_at - (long long)cut_at,
		      line + off);
	if (!strstr(line + off, "lost node 1 (slices [0,8)) on board 0 at 169.254.77.2:7000") ||
	    !strstr(line + off, "silent for"))
		fail_msg("the root's words: %s", line + off);
	if (lost_at - cut_at > DETECT_MS * cluster_time_scale())
		fail_msg("found after %lld ms, above %d", lost_at - (long long)cut_at,
			 DETECT_MS * cluster_time_scale());
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(
			test_a_partition_between_root_and_board_is_found_within_5_s,
			partition_setup, partition_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
