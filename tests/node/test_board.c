/*
 * Tests for firmware/node/board.c (boards on threads of this process,
 * joined over TCP on 127.0.0.1 with kernel-chosen ports) and the voxnode
 * program's command line (firmware/node/board_cli.c).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/cluster.h"
#include "common/image.h"
#include "link/frame.h"
#include "link/tcp.h"
#include "node/board.h"
#include "node/board_cli.h"
#include "root/controller.h"
#include "support/cluster.h"
#include "support/fixture.h"
#include "support/program.h"
#include "support/scene.h"

/* One board on its own thread; its reported ports come back through a pipe. */
struct board_thread {
	struct vox_cluster c;         /* this board's own copy of the description */
	struct vox_board_cfg cfg;
	struct vox_board *board;
	struct vox_err err;
	int pipe[2];
	int count;
	int node[VOX_TOPO_NODES_MAX];
	uint16_t port[VOX_TOPO_NODES_MAX];
	pthread_t thread;
};

static void on_ports(void *arg, int count, const int *node, const uint16_t *port)
{
	struct board_thread *bt = arg;

	bt->count = count;
	memcpy(bt->node, node, sizeof(int) * (size_t)count);
	memcpy(bt->port, port, sizeof(uint16_t) * (size_t)count);
	if (write(bt->pipe[1], "r", 1) != 1)
		abort(); /* not cmocka's assert: this is the board's thread */
}

static void *board_main(void *arg)
{
	struct board_thread *bt = arg;

	bt->board = vox_board_start(&bt->cfg, &bt->err);
	if (!bt->board) /* say so: the test thread waits for the ports */
		if (write(bt->pipe[1], "f", 1) != 1)
			abort();
	return NULL;
}

/* Start board @b of @c on a thread and wait until its ports are bound. */
static struct board_thread *board_up(const struct vox_cluster *c, int b, bool pin)
{
	struct board_thread *bt = calloc(1, sizeof(*bt));
	char r;

	assert_non_null(bt);
	bt->c = *c;
	vox_board_cfg_init(&bt->cfg, &bt->c, b);
	bt->cfg.node_timeout_ms = 2000 * cluster_time_scale();
	bt->cfg.accept_timeout_ms = 10000 * cluster_time_scale();
	bt->cfg.pin = pin;
	bt->cfg.on_ports = on_ports;
	bt->cfg.on_ports_arg = bt;
	assert_int_equal(pipe(bt->pipe), 0);
	assert_int_equal(pthread_create(&bt->thread, NULL, board_main, bt), 0);
	assert_int_equal(read(bt->pipe[0], &r, 1), 1);
	if (r != 'r')
		fail_msg("board %d: %s", b, bt->err.msg);
	return bt;
}

static int board_down(struct board_thread *bt, struct vox_err *err)
{
	int rc;

	pthread_join(bt->thread, NULL);
	rc = bt->board ? vox_board_join(bt->board, NULL, err) : bt->err.code;
	close(bt->pipe[0]);
	close(bt->pipe[1]);
	free(bt);
	return rc;
}

static void test_boards_on_threads_over_tcp_give_the_single_process_image(void **state)
{
	struct vox_cluster *c = vox_cluster_shorthand("2x4,tcp,tree", NULL);
	struct vox_volume *v = scene_volume(15, 13, 11);
	struct scene s = { .mode = VOX_MODE_SHADE, .rot = { 25, 35, 5 }, .threshold = 30 };
	struct vox_render_params p = { .mode = VOX_MODE_SHADE, .threshold = 30, .skip_empty = true };
	struct vox_link_opts root_opts = { .node = VOX_NODE_ROOT };
	struct board_thread *b1, *b0;
	struct vox_err err = { 0 };
	struct vox_topo topo;
	struct vox_link *root;
	struct vox_ctl *ctl;
	struct vox_image *img;
	uint32_t w, h;
	uint8_t *want, *got;
	(void)state;

	assert_non_null(c);
	scene_fill_random(v, 5, 30);
	assert_int_equal(vox_cluster_topo(c, &topo), 0);
	/* board 1's four nodes all hang off board 0: four ports, PORT+k each */
	b1 = board_up(c, 1, false);
	assert_int_equal(b1->count, 4);
	for (int k = 0; k < 4; k++) {
		assert_int_equal(b1->node[k], 4 + k);
		assert_int_equal(b1->port[k], b1->port[0] + k);
	}
	c->board[1].up.port = b1->port[0];
	b0 = board_up(c, 0, true); /* pinned: the same pixels */
	assert_int_equal(b0->count, 1);
	assert_int_equal(b0->node[0], 0);

	root = vox_tcp_connect("127.0.0.1", b0->port[0], &root_opts, NULL, 5000, &err);
	assert_non_null(root);
	ctl = vox_ctl_new(root, 2000 * cluster_time_scale(), &err);
	if (!ctl)
		fail_msg("controller: %s", err.msg);
	if (vox_ctl_setup(ctl, v->dx, v->dy, v->dz, &topo, &err) || vox_ctl_load(ctl, v, NULL, &err))
		fail_msg("setup: %s", err.msg);
	want = scene_render(v, &s, 1, &w, &h);
	p.voi = vox_voi_all(v->dx, v->dy, v->dz);
	assert_int_equal(vox_view_init(&p.view, v->dx, v->dy, v->dz, 25, 35, 5, 0, NULL), 0);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	if (vox_ctl_render(ctl, &p, img, &err))
		fail_msg("render: %s", err.msg);
	got = malloc((size_t)w * h);
	vox_image_final(img, got);
	assert_int_equal(scene_diff(want, got, w, h, "2x4,tcp,tree"), 0);
	assert_int_equal(vox_ctl_quit(ctl, &err), 0);
	vox_ctl_free(ctl);
	assert_int_equal(board_down(b0, &err), 0);
	assert_int_equal(board_down(b1, &err), 0);
	free(got);
	free(want);
	vox_image_free(img);
	vox_volume_free(v);
	vox_cluster_free(c);
}

static void test_a_board_nobody_connects_to_gives_up_naming_node_and_port(void **state)
{
	struct vox_cluster *c = vox_cluster_shorthand("1x2,tcp", NULL);
	struct vox_board_cfg cfg;
	struct vox_err err = { 0 };
	(void)state;

	vox_board_cfg_init(&cfg, c, 0);
	cfg.accept_timeout_ms = 50;
	assert_null(vox_board_start(&cfg, &err));
	assert_int_equal(err.code, -ETIMEDOUT);
	assert_non_null(strstr(err.msg, "node 1: port "));
	vox_cluster_free(c);
}

/* The address board 0's listener of @text is bound to, as dotted IPv4. */
static void bound_address(const char *text, char *addr, size_t len)
{
	struct vox_err err = { 0 };
	struct vox_cluster *c = vox_cluster_parse(text, strlen(text), "b.conf", &err);
	struct sockaddr_in a;
	socklen_t al = sizeof(a);
	struct vox_board_cfg cfg;
	int lfd[VOX_TOPO_NODES_MAX];

	if (!c)
		fail_msg("%s", err.msg);
	vox_board_cfg_init(&cfg, c, 0);
	assert_int_equal(vox_board_listen(&cfg, lfd, &err), 0);
	assert_int_equal(getsockname(lfd[0], (struct sockaddr *)&a, &al), 0);
	assert_non_null(inet_ntop(AF_INET, &a.sin_addr, addr, (socklen_t)len));
	for (int k = 0; k < VOX_TOPO_NODES_MAX; k++)
		if (lfd[k] >= 0)
			close(lfd[k]);
	vox_cluster_free(c);
}

/* Nodes bind only to the configured address: the link's HOST, or `bind B ADDR`; never every one. */
static void test_a_board_binds_only_its_configured_address(void **state)
{
	char addr[32];

	(void)state;
	bound_address("board 0 cores 1 link tcp 127.0.0.2:0\n", addr, sizeof(addr));
	assert_string_equal(addr, "127.0.0.2");
	bound_address("board 0 cores 1 link tcp 127.0.0.2:0\nbind 0 127.0.0.3\n", addr,
		      sizeof(addr));
	assert_string_equal(addr, "127.0.0.3");
}

static void test_a_board_refuses_links_it_cannot_make(void **state)
{
	struct vox_cluster *c = vox_cluster_shorthand("2x1,pair", NULL);
	struct vox_board_cfg cfg;
	struct vox_err err = { 0 };
	(void)state;

	vox_board_cfg_init(&cfg, c, 1);
	assert_null(vox_board_start(&cfg, &err));
	assert_non_null(strstr(err.msg, "pair"));
	vox_cluster_free(c);

	/* a launcher's pty that was never handed over */
	c = vox_cluster_shorthand("2x1,uart", NULL);
	vox_board_cfg_init(&cfg, c, 1);
	assert_null(vox_board_start(&cfg, &err));
	assert_non_null(strstr(err.msg, "node 2: uart device '-'"));
	vox_board_cfg_init(&cfg, c, 2);
	assert_null(vox_board_start(&cfg, &err));
	assert_non_null(strstr(err.msg, "no such board (the cluster has boards 0..1)"));
	vox_cluster_free(c);
}

/* Run $QEMU_RUN $VOX_BIN/voxnode ARGS; its exit status and stderr. */
static int run_voxnode(void **state, const char *args, char *msg, size_t len)
{
	char cmd[1024], errfile[PATH_LEN], words[PATH_LEN + 64];
	size_t n;
	uint8_t *text;
	int st;

	fx_path(state, "stderr.txt", errfile);
	snprintf(words, sizeof(words), "%s >/dev/null 2>%s", args, errfile);
	program_command(cmd, sizeof(cmd), "voxnode", words);
	st = system(cmd);
	text = fx_read_file(errfile, &n);
	snprintf(msg, len, "%.*s", (int)n, (const char *)text);
	free(text);
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void test_voxnode_exits_1_with_one_line_naming_the_problem(void **state)
{
	char conf[PATH_LEN], args[PATH_LEN + 64], msg[512];
	static const char text[] = "board 0 cores 1 link tcp 127.0.0.1:0\n"
				   "board 1 cores 1 link tcp 127.0.0.1:0\n";

	fx_path(state, "c.conf", conf);
	fx_write_file(conf, text, sizeof(text) - 1);
	snprintf(args, sizeof(args), "--config %s --board 2", conf);
	assert_int_equal(run_voxnode(state, args, msg, sizeof(msg)), 1);
	assert_string_equal(msg, "voxnode: board 2: no such board (the cluster has boards 0..1)\n");
	assert_int_equal(run_voxnode(state, "--board 0", msg, sizeof(msg)), 1);
	assert_non_null(strstr(msg, "--config"));
	snprintf(args, sizeof(args), "--config %s.missing --board 0", conf);
	assert_int_equal(run_voxnode(state, args, msg, sizeof(msg)), 1);
	assert_non_null(strstr(msg, "c.conf.missing"));
	assert_int_equal(run_voxnode(state, "--config x --board 0 --hop-fd 0=3", msg, sizeof(msg)), 1);
	assert_non_null(strstr(msg, "--hop-fd '0=3'"));
	assert_int_equal(run_voxnode(state, "--config x --board zero", msg, sizeof(msg)), 1);
	assert_non_null(strstr(msg, "--board 'zero'"));
	assert_int_equal(run_voxnode(state, "--help", msg, sizeof(msg)), 0);
}

static void test_voxnode_refuses_a_cluster_without_a_private_key(void **state)
{
	char conf[PATH_LEN], key[PATH_LEN], args[PATH_LEN + 64], msg[1024], text[PATH_LEN + 128];

	fx_path(state, "c.conf", conf);
	fx_write_file(conf, "board 0 cores 1 link tcp 127.0.0.1:0\n", 37);
	snprintf(args, sizeof(args), "--config %s --board 0", conf);
	assert_int_equal(run_voxnode(state, args, msg, sizeof(msg)), 1);
	assert_non_null(strstr(msg, "no cluster key: add 'key FILE'"));
	assert_non_null(strstr(msg, "--insecure"));

	fx_path(state, "cluster.key", key);
	cluster_write_key(key, NULL);
	assert_int_equal(chmod(key, 0644), 0);
	snprintf(text, sizeof(text), "key %s\nboard 0 cores 1 link tcp 127.0.0.1:0\n", key);
	fx_write_file(conf, text, strlen(text));
	assert_int_equal(run_voxnode(state, args, msg, sizeof(msg)), 1);
	assert_non_null(strstr(msg, "cluster.key: group or others may read it (mode 0644)"));

	/* --insecure: warned at once, before anything else goes wrong (here: no such device) */
	fx_write_file(conf, "board 0 cores 1 link uart /nonexistent/tty 115200 from /x\n", 58);
	snprintf(args, sizeof(args), "--config %s --board 0 --insecure", conf);
	assert_int_equal(run_voxnode(state, args, msg, sizeof(msg)), 1);
	assert_true(strncmp(msg, "voxnode: warning: board 0: insecure (--insecure): its links are "
			    "not authenticated", 80) == 0);
	assert_non_null(strstr(msg, "/nonexistent/tty"));
}

static void test_voxnode_command_line_parses_into_a_board_cli(void **state)
{
	char *argv[] = { "voxnode", "--config", "c.conf", "--board", "3", "--pin", "--timeout",
			 "700", "--port-fd", "5", "--hop-fd", "2=7", NULL };
	struct vox_board_cli cli;
	struct vox_err err = { 0 };
	(void)state;

	assert_int_equal(vox_board_cli_parse(12, argv, &cli, &err), 0);
	assert_string_equal(cli.config, "c.conf");
	assert_int_equal(cli.board, 3);
	assert_true(cli.pin);
	assert_int_equal(cli.timeout_ms, 700);
	assert_int_equal(cli.port_fd, 5);
	assert_int_equal(cli.hop_fd[1], 7);
	assert_int_equal(cli.hop_fd[0], -1);
	argv[4] = "256";
	assert_int_equal(vox_board_cli_parse(12, argv, &cli, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "--board '256'"));
	argv[4] = "3";
	argv[11] = "2=";
	assert_int_equal(vox_board_cli_parse(12, argv, &cli, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "--hop-fd '2='"));
	assert_int_equal(vox_board_cli_parse(2, (char *[]){ "voxnode", "--help", NULL }, &cli,
					     &err), 0);
	assert_true(cli.help);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_boards_on_threads_over_tcp_give_the_single_process_image),
		cmocka_unit_test(test_a_board_nobody_connects_to_gives_up_naming_node_and_port),
		cmocka_unit_test(test_a_board_refuses_links_it_cannot_make),
		cmocka_unit_test(test_a_board_binds_only_its_configured_address),
		cmocka_unit_test(test_voxnode_command_line_parses_into_a_board_cli),
		cmocka_unit_test_setup_teardown(test_voxnode_refuses_a_cluster_without_a_private_key,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_voxnode_exits_1_with_one_line_naming_the_problem,
						fx_setup, fx_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
