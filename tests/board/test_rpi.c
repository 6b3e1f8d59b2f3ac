/*
 * Tests for board/rpi/ (the Raspberry Pi deployment, docs/deploy.md): the
 * example cluster files are the clusters the comments and the guide describe,
 * and every option a systemd unit passes is one its program takes.
 * Files are read from $VOX_SRC (default: the working directory, the tree's top).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/cluster.h"
#include "common/topology.h"
#include "support/program.h"

#define TEXT_MAX 8192

static void src_path(const char *rel, char *buf, size_t len)
{
	const char *src = getenv("VOX_SRC");

	snprintf(buf, len, "%s/%s", src && src[0] ? src : ".", rel);
}

static struct vox_cluster *load(const char *rel)
{
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	struct vox_cluster *c;

	src_path(rel, path, sizeof(path));
	c = vox_cluster_load(path, &err);
	if (!c)
		fail_msg("%s: %s", path, err.msg);
	return c;
}

static void test_rpi_switch_cluster_is_four_pi4_boards_in_a_tree(void **state)
{
	struct vox_cluster *c = load("board/rpi/cluster.conf");
	char host[32];

	(void)state;
	assert_int_equal(c->topology, VOX_TOPO_KIND_TREE);
	assert_int_equal(c->boards, 4);
	assert_int_equal(c->nodes, 16);
	for (int b = 0; b < 4; b++) {
		snprintf(host, sizeof(host), "169.254.42.%d", 10 + b);
		assert_int_equal(c->board[b].cores, 4);
		assert_int_equal(c->board[b].up.kind, VOX_HOP_TCP);
		assert_string_equal(c->board[b].up.host, host);
		assert_int_equal(c->board[b].up.port, 7000);
	}
	vox_cluster_free(c);
}

static void test_rpi_two_board_cluster_is_a_pipeline_of_eight_nodes(void **state)
{
	struct vox_cluster *c = load("board/rpi/cluster-2.conf");

	(void)state;
	assert_int_equal(c->topology, VOX_TOPO_KIND_PIPELINE);
	assert_int_equal(c->boards, 2);
	assert_int_equal(c->nodes, 8);
	assert_string_equal(c->board[1].up.host, "169.254.42.11");
	vox_cluster_free(c);
}

/* uart3 up, uart4 down on every board: a board's hop from its parent arrives on its uart3. */
static void test_rpi_uart_cluster_chains_uart4_to_uart3_with_flow_control(void **state)
{
	struct vox_cluster *c = load("board/rpi/cluster-uart.conf");
	struct vox_cluster_hop hop;
	struct vox_topo t;
	int crossing = 0;

	(void)state;
	assert_int_equal(c->topology, VOX_TOPO_KIND_PIPELINE);
	assert_int_equal(c->boards, 4);
	for (int b = 0; b < 4; b++) {
		assert_int_equal(c->board[b].up.kind, VOX_HOP_UART);
		assert_string_equal(c->board[b].up.device, "/dev/vox-uart3");
		assert_string_equal(c->board[b].up.peer, "/dev/vox-uart4");
		assert_int_equal(c->board[b].up.baud, 3000000);
		assert_true(c->board[b].up.rtscts);
	}
	assert_int_equal(vox_cluster_topo(c, &t), 0);
	for (int id = 0; id < c->nodes; id++) {
		assert_int_equal(vox_cluster_uplink(c, &t, id, &hop), 0);
		crossing += hop.kind == VOX_HOP_UART;
	}
	assert_int_equal(crossing, 4); /* one cable into each board, the root's included */
	vox_cluster_free(c);
}

static void read_text(const char *rel, char *buf, size_t len)
{
	char path[PATH_LEN];
	size_t n;
	FILE *f;

	src_path(rel, path, sizeof(path));
	f = fopen(path, "r");
	if (!f)
		fail_msg("%s: cannot open", path);
	n = fread(buf, 1, len - 1, f);
	fclose(f);
	buf[n] = '\0';
}

/* Each --option on the unit's ExecStart= line must be in the program's --help. */
static void check_unit_options(const char *unit, const char *program)
{
	char text[TEXT_MAX], help[TEXT_MAX], cmd[PATH_LEN * 2], prefix[64], opt[64];
	const char *exec, *p;
	size_t n;
	FILE *f;

	read_text(unit, text, sizeof(text));
	snprintf(prefix, sizeof(prefix), "ExecStart=@BINDIR@/%s ", program);
	exec = strstr(text, prefix);
	if (!exec)
		fail_msg("%s: no '%s'", unit, prefix);
	program_command(cmd, sizeof(cmd), program, "--help");
	f = popen(cmd, "r");
	assert_non_null(f);
	n = fread(help, 1, sizeof(help) - 1, f);
	help[n] = '\0';
	assert_int_equal(pclose(f), 0);
	for (p = exec; *p && *p != '\n'; p++) {
		if (p[0] != '-' || p[1] != '-' || (p > exec && p[-1] != ' '))
			continue;
		n = strcspn(p, " \n");
		if (n >= sizeof(opt))
			fail_msg("%s: option too long", unit);
		memcpy(opt, p, n);
		opt[n] = '\0';
		if (!strstr(help, opt))
			fail_msg("%s passes %s, which %s --help does not list", unit, opt, program);
		p += n - 1;
	}
}

static void test_rpi_voxnode_unit_passes_options_voxnode_takes(void **state)
{
	char text[TEXT_MAX];

	(void)state;
	check_unit_options("board/rpi/voxnode.service.in", "voxnode");
	read_text("board/rpi/voxnode.service.in", text, sizeof(text));
	assert_non_null(strstr(text, "\nRestart=on-failure\n"));
	assert_non_null(strstr(text, "--board ${VOXNODE_BOARD}"));
}

static void test_rpi_voxroot_unit_owns_its_serial_console(void **state)
{
	char text[TEXT_MAX];

	(void)state;
	check_unit_options("board/rpi/voxroot@.service.in", "voxroot");
	read_text("board/rpi/voxroot@.service.in", text, sizeof(text));
	assert_non_null(strstr(text, "\nConflicts=serial-getty@%i.service\n"));
	assert_non_null(strstr(text, "\nStandardInput=tty\n"));
	assert_non_null(strstr(text, "\nStandardOutput=tty\n"));
	assert_non_null(strstr(text, "\nTTYPath=/dev/%I\n"));
	assert_non_null(strstr(text, "--tty /dev/%I"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_rpi_switch_cluster_is_four_pi4_boards_in_a_tree),
		cmocka_unit_test(test_rpi_two_board_cluster_is_a_pipeline_of_eight_nodes),
		cmocka_unit_test(test_rpi_uart_cluster_chains_uart4_to_uart3_with_flow_control),
		cmocka_unit_test(test_rpi_voxnode_unit_passes_options_voxnode_takes),
		cmocka_unit_test(test_rpi_voxroot_unit_owns_its_serial_console),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
