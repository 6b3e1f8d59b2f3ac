/*
 * Tests for voxnode --stats (node/board_cli.c): a board on a uart hop
 * handed in as a pty (--hop-fd), run in this process, says each node's
 * link counters when it ends, the ARQ's included, and that a pty has no
 * UART error counters ("not available"), never a failure.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <pthread.h>
#include <pty.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "link/uart.h"
#include "node/board_cli.h"
#include "root/controller.h"
#include "support/cluster.h"
#include "support/fixture.h"

struct run {
	struct vox_board_cli cli;
	struct vox_err err;
	int rc;
	char said[2048];
};

static void say(void *arg, const char *text)
{
	struct run *r = arg;
	size_t n = strlen(r->said);

	snprintf(r->said + n, sizeof(r->said) - n, "%s\n", text);
}

static void *board_main(void *arg)
{
	struct run *r = arg;

	r->rc = vox_board_cli_run(&r->cli, &r->err);
	return NULL;
}

static void test_voxnode_stats_name_each_nodes_link_and_the_uart_counters(void **state)
{
	char conf[PATH_LEN];
	struct vox_uart_cfg cfg = { 115200, false };
	struct vox_link_opts o = { .node = 0, .timeout_ms = 5000 * cluster_time_scale() };
	struct vox_err err = { 0 };
	struct run r = { .rc = -1 };
	pthread_t t;
	int m, s;

	fx_path(state, "c.conf", conf);
	fx_write_file(conf, "insecure\nboard 0 cores 1 link uart - 115200 from -\n", 51);
	assert_int_equal(openpty(&m, &s, NULL, NULL, NULL), 0);
	assert_int_equal(vox_uart_configure(s, &cfg, NULL), 0);
	assert_int_equal(vox_uart_configure(m, &cfg, NULL), 0);
	char *argv[] = { "voxnode", "--config", conf, "--board", "0", "--stats", NULL };
	assert_int_equal(vox_board_cli_parse(6, argv, &r.cli, &err), 0);
	assert_true(r.cli.stats);
	r.cli.hop_fd[0] = s;
	r.cli.say = say;
	r.cli.warn = say;
	r.cli.warn_arg = &r;
	pthread_create(&t, NULL, board_main, &r);
	struct vox_ctl *ctl = vox_ctl_new(vox_uart_link(m, &o), 5000 * cluster_time_scale(), &err);
	if (!ctl)
		fail_msg("controller: %d %s; board said: %s", err.code, err.msg, r.said);
	assert_int_equal(vox_ctl_quit(ctl, &err), 0);
	vox_ctl_free(ctl);
	pthread_join(t, NULL);
	assert_int_equal(r.rc, 0);
	assert_non_null(strstr(r.said, "node 1: up link: frames in "));
	assert_non_null(strstr(r.said, "serial: retransmits "));
	assert_non_null(strstr(r.said, "uart errors: not available (TIOCGICOUNT: "));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(
			test_voxnode_stats_name_each_nodes_link_and_the_uart_counters, fx_setup,
			fx_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
