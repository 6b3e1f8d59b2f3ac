/*
 * Tests for firmware/node/busy.c (a board's busy LED) and its use by
 * voxnode (firmware/node/board_cli.c, `gpio board B busy` in the cluster
 * file): the line is high exactly while a node renders or filters, N
 * renders give 2N toggles, and without the statement no gpio is touched.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/cluster.h"
#include "common/gpio.h"
#include "common/image.h"
#include "link/portreport.h"
#include "link/tcp.h"
#include "node/board_cli.h"
#include "node/busy.h"
#include "root/controller.h"
#include "support/cluster.h"
#include "support/fixture.h"
#include "support/program.h"
#include "support/scene.h"

#define BUSY_OFFSET 5

static struct vox_gpio_line *test_line(struct vox_gpio *g)
{
	struct vox_gpio_where w = { .chip = "gpiochip0", .offset = BUSY_OFFSET };
	struct vox_gpio_line *l = vox_gpio_request(g, &w, "voxproc-busy", 0, NULL);

	assert_non_null(l);
	return l;
}

/* Two nodes at work at once light the line once: it follows "any node busy". */
static void test_busy_line_is_lit_while_any_node_works(void **state)
{
	struct vox_gpio *g = vox_gpio_test();
	struct vox_gpio_line *l = test_line(g);
	struct vox_busy *b = vox_busy_new(l);

	(void)state;
	vox_busy_enter(b);
	vox_busy_enter(b);
	vox_busy_leave(b);
	assert_string_equal(vox_gpio_test_log(g), "5:1 ");
	vox_busy_leave(b);
	vox_busy_leave(b);   /* one too many: no change, no underflow */
	vox_busy_enter(NULL);
	vox_busy_leave(NULL);
	assert_string_equal(vox_gpio_test_log(g), "5:1 5:0 ");
	assert_int_equal(vox_gpio_toggles(l), 2);
	assert_int_equal(vox_busy_error(b, NULL), 0);
	vox_busy_free(b);
	vox_busy_free(NULL);
	vox_gpio_free(g);
}

/* voxnode's board (vox_board_cli_run) on a thread, its port read from --port-fd. */
struct cli_thread {
	struct vox_board_cli cli;
	struct vox_err err;
	int rc;
	pthread_t thread;
};

static void *cli_main(void *arg)
{
	struct cli_thread *t = arg;

	t->rc = vox_board_cli_run(&t->cli, &t->err);
	return NULL;
}

/* Start board 0 of @text (one core, tcp) with @g as its gpio; its port. */
static uint16_t cli_up(void **state, struct cli_thread *t, const char *text, struct vox_gpio *g)
{
	char conf[PATH_LEN], fd[16];
	char *argv[] = { "voxnode", "--config", conf, "--board", "0", "--port-fd", fd, "--stats",
			 NULL };
	struct vox_port_report r;
	struct vox_err err = { 0 };
	int p[2];

	fx_path(state, "c.conf", conf);
	fx_write_file(conf, text, strlen(text));
	assert_int_equal(pipe(p), 0);
	snprintf(fd, sizeof(fd), "%d", p[1]);
	memset(t, 0, sizeof(*t));
	assert_int_equal(vox_board_cli_parse(8, argv, &t->cli, &err), 0);
	assert_true(t->cli.stats);
	t->cli.gpio_use = g;
	assert_int_equal(pthread_create(&t->thread, NULL, cli_main, t), 0);
	if (vox_portreport_read(p[0], 10000 * cluster_time_scale(), &r, &err))
		fail_msg("port report: %s", err.msg);
	close(p[0]);
	assert_true(r.ready);
	assert_int_equal(r.count, 1);
	return r.port[0];
}

/* @renders renders and @filters filters of a small volume through the board on @port. */
static void cli_work(uint16_t port, int renders, int filters)
{
	struct vox_link_opts opts = { .node = VOX_NODE_ROOT };
	struct vox_render_params p = { .mode = VOX_MODE_MIP, .skip_empty = true };
	struct vox_filter_params f = { .op = VOX_FILTER_MEAN };
	struct vox_volume *v = scene_volume(12, 10, 8);
	struct vox_err err = { 0 };
	struct vox_topo topo;
	struct vox_link *root;
	struct vox_image *img;
	struct vox_ctl *ctl;

	scene_fill_random(v, 3, 40);
	assert_int_equal(vox_topo_build(&topo, 1, VOX_TOPO_KIND_PIPELINE), 0);
	root = vox_tcp_connect("127.0.0.1", port, &opts, NULL, 5000, &err);
	assert_non_null(root);
	ctl = vox_ctl_new(root, 2000 * cluster_time_scale(), &err);
	if (!ctl)
		fail_msg("controller: %s", err.msg);
	if (vox_ctl_setup(ctl, v->dx, v->dy, v->dz, &topo, &err) || vox_ctl_load(ctl, v, NULL, &err))
		fail_msg("setup: %s", err.msg);
	p.voi = vox_voi_all(v->dx, v->dy, v->dz);
	assert_int_equal(vox_view_init(&p.view, v->dx, v->dy, v->dz, 20, 30, 0, 0, NULL), 0);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	for (int i = 0; i < renders; i++)
		if (vox_ctl_render(ctl, &p, img, &err))
			fail_msg("render %d: %s", i, err.msg);
	for (int i = 0; i < filters; i++)
		if (vox_ctl_filter(ctl, &f, &p.voi, &err))
			fail_msg("filter %d: %s", i, err.msg);
	assert_int_equal(vox_ctl_quit(ctl, &err), 0);
	vox_ctl_free(ctl);
	vox_image_free(img);
	vox_volume_free(v);
}

#define BOARD0 "board 0 cores 1 link tcp 127.0.0.1:0\ninsecure\n"

static void test_voxnode_busy_line_toggles_twice_a_render_or_filter(void **state)
{
	struct vox_gpio *g = vox_gpio_test();
	struct cli_thread t;
	char want[256] = "";

	cli_work(cli_up(state, &t, BOARD0 "gpio board 0 busy gpiochip0 5\n", g), 7, 2);
	pthread_join(t.thread, NULL);
	if (t.rc)
		fail_msg("board: %s", t.err.msg);
	assert_true(t.cli.busy_set);
	assert_int_equal(t.cli.busy_toggles, 2 * (7 + 2));
	for (int i = 0; i < 7 + 2; i++)
		strcat(want, "5:1 5:0 ");
	assert_string_equal(vox_gpio_test_log(g), want);
	vox_gpio_free(g);
}

static void test_voxnode_without_a_busy_statement_touches_no_gpio(void **state)
{
	struct vox_gpio *g = vox_gpio_test();
	struct vox_gpio_where w = { .chip = "gpiochip0", .offset = BUSY_OFFSET };
	struct vox_gpio_line *l;
	struct cli_thread t;

	/* the display's busy line is not the board's */
	cli_work(cli_up(state, &t, BOARD0 "gpio busy gpiochip0 5\n", g), 3, 1);
	pthread_join(t.thread, NULL);
	if (t.rc)
		fail_msg("board: %s", t.err.msg);
	assert_false(t.cli.busy_set);
	assert_int_equal(t.cli.busy_toggles, 0);
	assert_string_equal(vox_gpio_test_log(g), "");
	l = vox_gpio_request(g, &w, "check", 0, NULL);   /* never requested: still free */
	assert_non_null(l);
	vox_gpio_free(g);
}

/* Run $QEMU_RUN $VOX_BIN/voxnode ARGS; its exit status and stderr. */
static int run_voxnode(void **state, const char *args, char *msg, size_t len)
{
	char cmd[1024], errfile[PATH_LEN], words[PATH_LEN + 128];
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

/* Through libgpiod on a machine without that chip: the line is named, voxnode exits 1. */
static void test_voxnode_names_a_busy_line_it_cannot_request(void **state)
{
	static const char text[] = BOARD0 "gpio board 0 busy vox-no-such-chip 5\n";
	char conf[PATH_LEN], args[PATH_LEN + 64], msg[512];

	fx_path(state, "c.conf", conf);
	fx_write_file(conf, text, strlen(text));
	snprintf(args, sizeof(args), "--config %s --board 0 --gpio gpiod", conf);
	assert_int_equal(run_voxnode(state, args, msg, sizeof(msg)), 1);
	if (!strstr(msg, "voxnode: board 0: busy line: gpio vox-no-such-chip: no such chip"))
		fail_msg("%s", msg);
	snprintf(args, sizeof(args), "--config %s --board 0 --gpio led", conf);
	assert_int_equal(run_voxnode(state, args, msg, sizeof(msg)), 1);
	assert_non_null(strstr(msg, "--gpio led: gpiod or test"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_busy_line_is_lit_while_any_node_works),
		cmocka_unit_test_setup_teardown(test_voxnode_busy_line_toggles_twice_a_render_or_filter,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_voxnode_without_a_busy_statement_touches_no_gpio,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_voxnode_names_a_busy_line_it_cannot_request,
						fx_setup, fx_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
