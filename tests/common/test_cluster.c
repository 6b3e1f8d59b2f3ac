/* Tests for firmware/common/cluster.c */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "common/cluster.h"
#include "common/topology.h"
#include "support/fixture.h"

static const char rich[] =
	"# a test cluster\n"
	"\n"
	"   topology pipeline   # comment after words\n"
	"board 1 cores 2 link uart /dev/ttyAMA1 3000000 from /dev/ttyAMA2 rtscts\n"
	"board 0\tcores 4 link tcp 10.0.0.10:7000\r\n"
	"board 2 cores 1 link tcp [fe80::1]:7001\n"
	"board 3 cores 3 link uart - 115200 from -\n"
	"board 4 cores 1 link pair\n";

static struct vox_cluster *parse_ok(const char *text)
{
	struct vox_err err = { 0 };
	struct vox_cluster *c = vox_cluster_parse(text, strlen(text), "test.cluster", &err);

	if (!c)
		fail_msg("parse: %s", err.msg);
	return c;
}

static char *format(const struct vox_cluster *c)
{
	size_t n = vox_cluster_format(c, NULL, 0);
	char *buf = malloc(n + 1);

	assert_non_null(buf);
	assert_int_equal(vox_cluster_format(c, buf, n + 1), n);
	assert_int_equal(strlen(buf), n);
	return buf;
}

/* Format, parse back, compare; and formatting again gives the same text. */
static void assert_round_trips(const struct vox_cluster *c)
{
	char *text = format(c), *again;
	struct vox_cluster *back = parse_ok(text);

	assert_true(vox_cluster_equal(c, back));
	again = format(back);
	assert_string_equal(text, again);
	free(again);
	free(text);
	vox_cluster_free(back);
}

static void test_cluster_parse_reads_every_field(void **state)
{
	struct vox_cluster *c = parse_ok(rich);

	(void)state;
	assert_int_equal(c->topology, VOX_TOPO_KIND_PIPELINE);
	assert_int_equal(c->boards, 5);
	assert_int_equal(c->nodes, 11);
	assert_int_equal(c->board[0].cores, 4);
	assert_int_equal(c->board[0].first, 0);
	assert_int_equal(c->board[0].up.kind, VOX_HOP_TCP);
	assert_string_equal(c->board[0].up.host, "10.0.0.10");
	assert_int_equal(c->board[0].up.port, 7000);
	assert_int_equal(c->board[1].first, 4);
	assert_int_equal(c->board[1].up.kind, VOX_HOP_UART);
	assert_string_equal(c->board[1].up.device, "/dev/ttyAMA1");
	assert_string_equal(c->board[1].up.peer, "/dev/ttyAMA2");
	assert_int_equal(c->board[1].up.baud, 3000000);
	assert_true(c->board[1].up.rtscts);
	assert_int_equal(c->board[2].first, 6);
	assert_string_equal(c->board[2].up.host, "fe80::1");
	assert_int_equal(c->board[2].up.port, 7001);
	assert_int_equal(c->board[3].first, 7);
	assert_string_equal(c->board[3].up.device, "");
	assert_string_equal(c->board[3].up.peer, "");
	assert_int_equal(c->board[3].up.baud, 115200);
	assert_false(c->board[3].up.rtscts);
	assert_int_equal(c->board[4].first, 10);
	assert_int_equal(c->board[4].up.kind, VOX_HOP_PAIR);
	vox_cluster_free(c);
}

static void test_cluster_format_then_parse_round_trips(void **state)
{
	struct vox_cluster *c = parse_ok(rich);
	char *text = format(c);

	(void)state;
	assert_non_null(strstr(text, "board 2 cores 1 link tcp [fe80::1]:7001\n"));
	assert_non_null(strstr(text, "board 3 cores 3 link uart - 115200 from -\n"));
	assert_non_null(strstr(text,
			       "board 1 cores 2 link uart /dev/ttyAMA1 3000000 from /dev/ttyAMA2 rtscts\n"));
	assert_round_trips(c);
	free(text);
	vox_cluster_free(c);

	c = parse_ok("topology tree\nboard 0 cores 256 link pair\n");
	assert_int_equal(c->topology, VOX_TOPO_KIND_TREE);
	assert_round_trips(c);
	vox_cluster_free(c);
}

static void test_cluster_key_insecure_bind_memory_parse_and_round_trip(void **state)
{
	static const char text[] = "key /etc/voxproc/cluster.key\nmemory 512\n"
				   "board 0 cores 2 link tcp 10.0.0.2:7000\n"
				   "board 1 cores 2 link tcp 192.168.1.9:7000\nbind 1 10.0.0.3\n";
	struct vox_err err = { 0 };
	struct vox_cluster *c = vox_cluster_parse(text, sizeof(text) - 1, "a.conf", &err), *back;
	char buf[1024];

	(void)state;
	if (!c)
		fail_msg("%s", err.msg);
	assert_string_equal(c->key, "/etc/voxproc/cluster.key");
	assert_false(c->insecure);
	assert_int_equal(c->memory_mib, 512);
	assert_string_equal(c->board[0].bind, "");
	assert_string_equal(c->board[1].bind, "10.0.0.3");
	assert_true(vox_cluster_format(c, buf, sizeof(buf)) < sizeof(buf));
	assert_non_null(strstr(buf, "key /etc/voxproc/cluster.key\n"));
	assert_non_null(strstr(buf, "bind 1 10.0.0.3\n"));
	back = vox_cluster_parse(buf, strlen(buf), "formatted", &err);
	assert_non_null(back);
	assert_true(vox_cluster_equal(c, back));
	back->board[1].bind[0] = '\0';
	assert_false(vox_cluster_equal(c, back));
	vox_cluster_free(back);
	vox_cluster_free(c);

	c = vox_cluster_parse("insecure\nboard 0 cores 1 link pair\n",
			      strlen("insecure\nboard 0 cores 1 link pair\n"), "b.conf", &err);
	assert_non_null(c);
	assert_true(c->insecure);
	assert_string_equal(c->key, "");
	vox_cluster_free(c);
}

static void test_cluster_format_is_snprintf_like_on_a_short_buffer(void **state)
{
	struct vox_cluster *c = parse_ok(rich);
	size_t n = vox_cluster_format(c, NULL, 0);
	char small[20], *full = format(c);

	(void)state;
	assert_int_equal(vox_cluster_format(c, small, sizeof(small)), n);
	assert_int_equal(strlen(small), sizeof(small) - 1);
	assert_memory_equal(small, full, sizeof(small) - 1);
	free(full);
	vox_cluster_free(c);
}

struct bad_case {
	const char *text;
	int line;
	const char *says;
};

static void test_cluster_parse_errors_name_file_and_line(void **state)
{
	static char longline[VOX_CLUSTER_LINE_MAX + 40];
	const struct bad_case cases[] = {
		{ "nodes 4\n", 1, "unknown keyword 'nodes'" },
		{ "# c\nboard x cores 4 link pair\n", 2, "bad number 'x' for board" },
		{ "board 0 cores 4x link pair\n", 1, "bad number '4x' for cores" },
		{ "board -1 cores 4 link pair\n", 1, "bad number '-1' for board" },
		{ "board 256 cores 1 link pair\n", 1, "board 256: at most 255" },
		{ "board 0 cores 1 link tcp h:70000\n", 1, "tcp port 70000: at most 65535" },
		{ "board 0 cores 1 link uart /dev/x fast from /dev/y\n", 1, "bad number 'fast' for baud" },
		{ "board 0 cores 1 link uart /dev/x 0 from /dev/y\n", 1, "baud 0" },
		{ "board 0 cores 1 link uart /dev/x 5000000 from /dev/y\n", 1, "at most 4000000" },
		{ "board 0 cores 1 link pair\n\nboard 0 cores 2 link pair\n", 3,
		  "board 0 already described on line 1" },
		{ "board 0 cores 1 link pair\nboard 2 cores 1 link pair\n# end\n", 3, "board 1 missing" },
		{ "# nothing\n", 1, "no boards" },
		{ "", 1, "no boards" },
		{ "board 0 cores 0 link pair\n", 1, "cores 0" },
		{ "board 0 cores 200 link pair\nboard 1 cores 57 link pair\n", 2, "too many nodes" },
		{ "board 0 cores 300 link pair\n", 1, "too many nodes" },
		{ "board 0 cores 99999999999999 link pair\n", 1, "too many nodes" },
		{ "board 0 cores 1 link pair\n", 0, NULL },   /* placeholder: long line below */
		{ "board 0 cores 4 link pair", 1, "truncated" },
		{ "board 0 cores 4 link pair\nboard 1 cores", 2, "truncated" },
		{ "topology tree\ntopology pipeline\n", 2, "topology already given on line 1" },
		{ "topology ring\n", 1, "topology takes 'pipeline' or 'tree'" },
		{ "topology\n", 1, "topology takes" },
		{ "board\n", 1, "missing board number" },
		{ "board 0 cpus 4 link pair\n", 1, "expected 'cores N'" },
		{ "board 0 cores 4\n", 1, "expected 'link" },
		{ "board 0 cores 4 link udp x\n", 1, "unknown link 'udp'" },
		{ "board 0 cores 4 link tcp\n", 1, "link tcp takes HOST:PORT" },
		{ "board 0 cores 4 link tcp host\n", 1, "bad tcp address 'host'" },
		{ "board 0 cores 4 link tcp :7000\n", 1, "no host" },
		{ "board 0 cores 4 link tcp fe80::1:7000\n", 1, "bad tcp address" },
		{ "board 0 cores 4 link tcp [fe80::1]7000\n", 1, "bad tcp address" },
		{ "board 0 cores 4 link tcp h:\n", 1, "bad number '' for tcp port" },
		{ "board 0 cores 4 link tcp h:65533\n", 1, "tcp ports 65533..65536: at most 65535" },
		{ "board 0 cores 4 link uart /dev/x 9600\n", 1, "link uart takes" },
		{ "board 0 cores 4 link uart /dev/x 9600 to /dev/y\n", 1, "link uart takes" },
		{ "board 0 cores 4 link uart /dev/x 9600 from /dev/y cts\n", 1, "link uart takes" },
		{ "board 0 cores 4 link pair now\n", 1, "link pair takes nothing more" },
		{ "board 0 cores 4 link pair a b c d e f g h\n", 1, "too many words" },
		{ "board 0 cores 4 link pair\nboa\0rd\n", 2, "NUL byte" },
		/* 2x4 tree: board 1's nodes 4..7 hang off nodes 1, 1, 2, 2 and 3 of board 0 */
		{ "topology tree\nboard 0 cores 4 link tcp h:1\n"
		  "board 1 cores 4 link uart /dev/ttyAMA1 3000000 from /dev/ttyAMA2\n", 3,
		  "a uart link is one hop, but the tree gives this board 4; use tcp" },
		{ "board 0 cores 1 link tcp h:1\n"
		  "board 1 cores 1 link uart /dev/ttyAMA1 3000000 from /dev/ttyAMA2\n"
		  "board 2 cores 1 link uart /dev/ttyAMA2 3000000 from /dev/ttyAMA1\n", 3,
		  "uart device /dev/ttyAMA1 used twice on board 1" },
		{ "board 0 cores 1 link uart /dev/ttyS0 9600 from /dev/ttyUSB0\n"
		  "board 1 cores 1 link uart /dev/ttyS0 9600 from /dev/ttyS0\n", 2,
		  "uart device /dev/ttyS0 used twice on board 0" },
		{ "key a\nkey b\nboard 0 cores 1 link pair\n", 2, "key already given on line 1" },
		{ "key\nboard 0 cores 1 link pair\n", 1, "key takes one PATH" },
		{ "key a\ninsecure\nboard 0 cores 1 link pair\n", 2, "key and insecure both given" },
		{ "insecure now\nboard 0 cores 1 link pair\n", 1, "insecure takes nothing more" },
		{ "memory 0\nboard 0 cores 1 link pair\n", 1, "memory 0" },
		{ "memory 16777216\nboard 0 cores 1 link pair\n", 1, "memory" },
		{ "memory 64\nmemory 64\nboard 0 cores 1 link pair\n", 2, "memory already given" },
		{ "bind 0\nboard 0 cores 1 link pair\n", 1, "bind takes B ADDR" },
		{ "bind 0 a\nbind 0 b\nboard 0 cores 1 link pair\n", 2, "bind 0 already given" },
		{ "board 0 cores 1 link pair\nbind 3 10.0.0.1\n", 2, "bind 3: no such board" },
	};
	size_t nlong = 17;

	(void)state;
	memset(longline, 'x', sizeof(longline) - 2);
	memcpy(longline, "# ", 2);
	longline[sizeof(longline) - 2] = '\n';
	longline[sizeof(longline) - 1] = '\0';
	for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		struct vox_err err = { 0 };
		const char *text = i == nlong ? longline : cases[i].text;
		int line = i == nlong ? 1 : cases[i].line;
		const char *says = i == nlong ? "line too long" : cases[i].says;
		/* the NUL case's text runs past its first NUL */
		size_t len = strstr(says, "NUL") ? strlen(text) + 4 : strlen(text);
		char where[64];
		struct vox_cluster *c;

		errno = 0;
		c = vox_cluster_parse(text, len, "my.cluster", &err);
		if (c)
			fail_msg("case %zu parsed: %s", i, text);
		assert_int_equal(errno, EINVAL);
		assert_int_equal(err.code, -EINVAL);
		snprintf(where, sizeof(where), "my.cluster:%d: ", line);
		if (strncmp(err.msg, where, strlen(where)) != 0 || !strstr(err.msg, says))
			fail_msg("case %zu: got \"%s\", want \"%s...%s...\"", i, err.msg, where, says);
	}
}

static void test_cluster_uart_is_fine_along_a_pipeline(void **state)
{
	struct vox_cluster *c = parse_ok(
		"board 0 cores 4 link uart /dev/ttyAMA1 3000000 from /dev/ttyUSB0\n"
		"board 1 cores 4 link uart /dev/ttyAMA1 3000000 from /dev/ttyAMA2\n"
		"board 2 cores 4 link uart /dev/ttyAMA1 3000000 from /dev/ttyAMA2\n");

	(void)state;
	assert_int_equal(c->nodes, 12);
	vox_cluster_free(c);
	/* one core per board: every tree hop is its own cable */
	c = parse_ok("topology tree\n"
		     "board 0 cores 1 link uart /dev/ttyAMA1 3000000 from /dev/ttyUSB0\n"
		     "board 1 cores 1 link uart /dev/ttyAMA1 3000000 from /dev/ttyAMA2\n"
		     "board 2 cores 1 link uart /dev/ttyAMA1 3000000 from /dev/ttyAMA3\n");
	vox_cluster_free(c);
}

static void test_cluster_too_large_a_text_is_refused_before_allocating(void **state)
{
	struct vox_err err = { 0 };
	unsigned long before = vox_alloc_count();
	char dummy = '\n';

	(void)state;
	errno = 0;
	assert_null(vox_cluster_parse(&dummy, VOX_CLUSTER_FILE_MAX + 1, "big.cluster", &err));
	assert_int_equal(errno, EINVAL);
	assert_int_equal(vox_alloc_count(), before);
	assert_non_null(strstr(err.msg, "big.cluster: 65537 bytes"));
}

static void test_cluster_load_reads_a_file_and_names_it_in_errors(void **state)
{
	struct vox_err err = { 0 };
	char path[PATH_LEN], bad[PATH_LEN], big[PATH_LEN], want[PATH_LEN + 32];
	struct vox_cluster *c, *ref = parse_ok(rich);
	char *huge;
	unsigned long before;

	fx_path(state, "ok.cluster", path);
	fx_write_file(path, rich, strlen(rich));
	c = vox_cluster_load(path, &err);
	if (!c)
		fail_msg("load: %s", err.msg);
	assert_true(vox_cluster_equal(c, ref));
	vox_cluster_free(c);

	fx_path(state, "bad.cluster", bad);
	fx_write_file(bad, "topology tree\nboard 0 cores 1 link pair\nfrob\n", 45);
	errno = 0;
	assert_null(vox_cluster_load(bad, &err));
	assert_int_equal(errno, EINVAL);
	snprintf(want, sizeof(want), "%s:3: unknown keyword 'frob'", bad);
	assert_non_null(strstr(err.msg, want));

	fx_path(state, "nope.cluster", path);
	errno = 0;
	assert_null(vox_cluster_load(path, &err));
	assert_int_equal(errno, ENOENT);
	assert_int_equal(err.code, -ENOENT);
	assert_non_null(strstr(err.msg, path));

	/* out of memory while reading */
	fx_path(state, "ok.cluster", path);
	vox_alloc_fail_after(1);
	errno = 0;
	assert_null(vox_cluster_load(path, &err));
	vox_alloc_fail_after(0);
	assert_int_equal(errno, ENOMEM);

	/* a directory is not a cluster file */
	errno = 0;
	assert_null(vox_cluster_load(((struct fx *)*state)->dir, &err));
	assert_int_equal(errno, EISDIR);
	assert_non_null(strstr(err.msg, ((struct fx *)*state)->dir));

	/* a huge file is refused from its size, before anything is allocated */
	fx_path(state, "big.cluster", big);
	huge = calloc(1, VOX_CLUSTER_FILE_MAX + 10);
	assert_non_null(huge);
	memset(huge, '\n', VOX_CLUSTER_FILE_MAX + 10);
	fx_write_file(big, huge, VOX_CLUSTER_FILE_MAX + 10);
	free(huge);
	before = vox_alloc_count();
	errno = 0;
	assert_null(vox_cluster_load(big, &err));
	assert_int_equal(errno, EINVAL);
	assert_int_equal(vox_alloc_count(), before);
	assert_non_null(strstr(err.msg, big));
	vox_cluster_free(ref);
}

static void test_cluster_out_of_memory_is_enomem_and_leaks_nothing(void **state)
{
	const char *texts[] = { rich, "topology tree\nboard 0 cores 1 link uart /dev/a 9600 from /dev/b\n" };

	(void)state;
	for (size_t t = 0; t < 2; t++)
		for (unsigned long n = 1; n <= 6; n++) {
			struct vox_err err = { 0 };
			struct vox_cluster *c;

			vox_alloc_fail_after(n);
			errno = 0;
			c = vox_cluster_parse(texts[t], strlen(texts[t]), "oom.cluster", &err);
			vox_alloc_fail_after(0);
			if (c) {
				vox_cluster_free(c);
				continue;
			}
			assert_int_equal(errno, ENOMEM);
			assert_int_equal(err.code, -ENOMEM);
		}
	vox_alloc_fail_after(1);
	errno = 0;
	assert_null(vox_cluster_shorthand("2x4", NULL));
	vox_alloc_fail_after(0);
	assert_int_equal(errno, ENOMEM);
}

static void test_cluster_shorthand_defaults_to_tcp_pipeline_on_port_0(void **state)
{
	struct vox_err err = { 0 };
	struct vox_cluster *c = vox_cluster_shorthand("2x4", &err);

	(void)state;
	assert_non_null(c);
	assert_int_equal(c->topology, VOX_TOPO_KIND_PIPELINE);
	assert_int_equal(c->boards, 2);
	assert_int_equal(c->nodes, 8);
	for (int b = 0; b < 2; b++) {
		assert_int_equal(c->board[b].cores, 4);
		assert_int_equal(c->board[b].first, 4 * b);
		assert_int_equal(c->board[b].up.kind, VOX_HOP_TCP);
		assert_string_equal(c->board[b].up.host, "127.0.0.1");
		assert_int_equal(c->board[b].up.port, 0);
	}
	assert_round_trips(c);
	vox_cluster_free(c);
}

static void test_cluster_shorthand_takes_link_and_topology_in_either_order(void **state)
{
	const struct {
		const char *spec;
		enum vox_hop_kind link;
		enum vox_topo_kind kind;
		int boards, cores;
	} cases[] = {
		{ "1x1", VOX_HOP_TCP, VOX_TOPO_KIND_PIPELINE, 1, 1 },
		{ "3x2,uart", VOX_HOP_UART, VOX_TOPO_KIND_PIPELINE, 3, 2 },
		{ "3x2,tree", VOX_HOP_TCP, VOX_TOPO_KIND_TREE, 3, 2 },
		{ "4x4,pair,tree", VOX_HOP_PAIR, VOX_TOPO_KIND_TREE, 4, 4 },
		{ "4x4,tree,pair", VOX_HOP_PAIR, VOX_TOPO_KIND_TREE, 4, 4 },
		{ "2X3,uart,pipeline", VOX_HOP_UART, VOX_TOPO_KIND_PIPELINE, 2, 3 },
		{ "16x16,tcp,tree", VOX_HOP_TCP, VOX_TOPO_KIND_TREE, 16, 16 },
		{ "256x1", VOX_HOP_TCP, VOX_TOPO_KIND_PIPELINE, 256, 1 },
	};

	(void)state;
	for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		struct vox_err err = { 0 };
		struct vox_cluster *c = vox_cluster_shorthand(cases[i].spec, &err);

		if (!c)
			fail_msg("%s: %s", cases[i].spec, err.msg);
		assert_int_equal(c->topology, cases[i].kind);
		assert_int_equal(c->boards, cases[i].boards);
		assert_int_equal(c->nodes, cases[i].boards * cases[i].cores);
		for (int b = 0; b < c->boards; b++) {
			assert_int_equal(c->board[b].cores, cases[i].cores);
			assert_int_equal(c->board[b].up.kind, cases[i].link);
			if (cases[i].link == VOX_HOP_UART) {
				assert_string_equal(c->board[b].up.device, "");
				assert_int_equal(c->board[b].up.baud, VOX_CLUSTER_BAUD_DEFAULT);
			}
		}
		assert_round_trips(c);
		vox_cluster_free(c);
	}
}

static void test_cluster_shorthand_rejects_bad_specs_naming_them(void **state)
{
	const char *bad[] = {
		"", "2", "2x", "x4", "0x4", "2x0", "16x17", "2x4,udp", "2x4,tcp,uart",
		"2x4,tree,pipeline", "2x4,", "2x4,,tree", "2x4;tree", "-2x4", "2x4 ", " 2x4",
		"2x4,tree,", "99999999999999999999x1", "1x99999999999999999999", "2x4,treeeeeeeeeeeeeeeeeeeee",
		"2x4,mesh,mesh", "2x4,uart,mesh", "2x4,mesh,uart,tree",
	};

	(void)state;
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		struct vox_err err = { 0 };
		char want[64];

		errno = 0;
		if (vox_cluster_shorthand(bad[i], &err))
			fail_msg("'%s' was accepted", bad[i]);
		assert_int_equal(errno, EINVAL);
		assert_int_equal(err.code, -EINVAL);
		snprintf(want, sizeof(want), "cluster '%s': ", bad[i]);
		if (strncmp(err.msg, want, strlen(want)) != 0)
			fail_msg("'%s': got \"%s\"", bad[i], err.msg);
	}
}

static void test_cluster_numbers_nodes_board_major_and_picks_each_uplink(void **state)
{
	struct vox_err err = { 0 };
	struct vox_cluster *c = parse_ok("topology tree\n"
					 "board 0 cores 4 link tcp 10.0.0.10:7000\n"
					 "board 1 cores 4 link tcp 10.0.0.11:7000\n");
	struct vox_topo t;
	struct vox_cluster_hop hop;
	int board, core;

	(void)state;
	(void)err;
	assert_int_equal(vox_cluster_topo(c, &t), 0);
	assert_int_equal(t.count, 8);
	assert_int_equal(t.kind, VOX_TOPO_KIND_TREE);
	for (int id = 0; id < 8; id++) {
		assert_int_equal(vox_cluster_locate(c, id, &board, &core), 0);
		assert_int_equal(board, id / 4);
		assert_int_equal(core, id % 4);
	}
	assert_int_equal(vox_cluster_locate(c, 8, &board, &core), -EINVAL);
	assert_int_equal(vox_cluster_locate(c, -1, &board, &core), -EINVAL);

	/* node 0: from the root controller over board 0's hop */
	assert_int_equal(vox_cluster_uplink(c, &t, 0, &hop), 0);
	assert_int_equal(hop.kind, VOX_HOP_TCP);
	assert_string_equal(hop.host, "10.0.0.10");
	/* node 3's parent is node 1, on the same board */
	assert_int_equal(vox_cluster_uplink(c, &t, 3, &hop), 0);
	assert_int_equal(hop.kind, VOX_HOP_PAIR);
	/* node 4's parent is node 1 and node 7's is node 3, both on board 0 */
	assert_int_equal(vox_cluster_uplink(c, &t, 4, &hop), 0);
	assert_int_equal(hop.kind, VOX_HOP_TCP);
	assert_string_equal(hop.host, "10.0.0.11");
	assert_int_equal(vox_cluster_uplink(c, &t, 7, &hop), 0);
	assert_string_equal(hop.host, "10.0.0.11");
	assert_int_equal(vox_cluster_uplink(c, &t, 8, &hop), -EINVAL);
	vox_cluster_free(c);

	/* pipeline: only each board's first node leaves the board */
	c = vox_cluster_shorthand("3x2,uart", &err);
	assert_non_null(c);
	assert_int_equal(vox_cluster_topo(c, &t), 0);
	for (int id = 0; id < 6; id++) {
		assert_int_equal(vox_cluster_uplink(c, &t, id, &hop), 0);
		assert_int_equal(hop.kind, id % 2 == 0 ? VOX_HOP_UART : VOX_HOP_PAIR);
	}
	vox_cluster_free(c);
}

static void test_cluster_equal_sees_every_difference(void **state)
{
	struct vox_cluster *a = parse_ok(rich), *b = parse_ok(rich);

	(void)state;
	assert_true(vox_cluster_equal(a, b));
	b->board[1].up.rtscts = false;
	assert_false(vox_cluster_equal(a, b));
	b->board[1].up.rtscts = true;
	b->board[2].up.port = 1;
	assert_false(vox_cluster_equal(a, b));
	b->board[2].up.port = 7001;
	b->topology = VOX_TOPO_KIND_TREE;
	assert_false(vox_cluster_equal(a, b));
	b->topology = VOX_TOPO_KIND_PIPELINE;
	b->board[4].up.kind = VOX_HOP_TCP;
	assert_false(vox_cluster_equal(a, b));
	vox_cluster_free(a);
	vox_cluster_free(b);
	vox_cluster_free(NULL);
}

/* The display statement: parsed, formatted back, compared, and its errors named. */
static void test_cluster_display_statement_parses_and_round_trips(void **state)
{
	static const char tcp[] = "board 0 cores 2 link tcp 10.0.0.10:7000\n"
				  "display link tcp 10.0.0.20:7100\n";
	static const char uart[] = "display link uart /dev/ttyAMA0 3000000 from /dev/ttyUSB1 rtscts\n"
				   "board 0 cores 1 link uart /dev/ttyAMA1 115200 from /dev/ttyUSB0\n";
	const struct bad_case cases[] = {
		{ "display link tcp h:1\ndisplay link tcp h:2\nboard 0 cores 1 link pair\n", 2,
		  "display already described on line 1" },
		{ "board 0 cores 1 link pair\ndisplay tcp h:1\n", 2, "display: expected 'link" },
		{ "board 0 cores 1 link pair\ndisplay link pair\n", 2, "display: unknown link 'pair'" },
		{ "board 0 cores 1 link pair\ndisplay link tcp h:0\n", 2, "display: tcp port 0" },
		{ "board 0 cores 1 link pair\ndisplay link tcp h:1 x\n", 2,
		  "display link tcp takes HOST:PORT" },
		{ "board 0 cores 1 link pair\ndisplay link uart - 9600 from /dev/ttyS1\n", 2,
		  "display: uart device '-'" },
		{ "board 0 cores 1 link pair\ndisplay link uart /dev/ttyS1 9600 to /dev/ttyS2\n", 2,
		  "link uart takes" },
		{ "board 0 cores 1 link uart /dev/ttyS0 9600 from /dev/ttyUSB0\n"
		  "display link uart /dev/ttyS0 9600 from /dev/ttyUSB0\n", 2,
		  "display: uart device /dev/ttyUSB0 used twice on the root" },
		{ "display link tcp h:1\n", 1, "no boards" },
	};
	struct vox_cluster *c = parse_ok(tcp), *d;
	char *text;

	(void)state;
	assert_true(c->has_display);
	assert_int_equal(c->display.kind, VOX_HOP_TCP);
	assert_string_equal(c->display.host, "10.0.0.20");
	assert_int_equal(c->display.port, 7100);
	text = format(c);
	assert_non_null(strstr(text, "\ndisplay link tcp 10.0.0.20:7100\n"));
	free(text);
	assert_round_trips(c);
	d = parse_ok(uart);
	assert_true(d->has_display);
	assert_int_equal(d->display.kind, VOX_HOP_UART);
	assert_string_equal(d->display.device, "/dev/ttyAMA0");
	assert_string_equal(d->display.peer, "/dev/ttyUSB1");
	assert_int_equal(d->display.baud, 3000000);
	assert_true(d->display.rtscts);
	assert_round_trips(d);
	/* equal sees the display: present or not, and each field */
	vox_cluster_free(d);
	d = parse_ok(tcp);
	d->display.port = 7101;
	assert_false(vox_cluster_equal(c, d));
	d->display.port = 7100;
	d->has_display = false;
	assert_false(vox_cluster_equal(c, d));
	vox_cluster_free(d);
	d = parse_ok(rich);
	assert_false(d->has_display);
	vox_cluster_free(d);
	vox_cluster_free(c);
	for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		struct vox_err err = { 0 };
		char where[64];

		c = vox_cluster_parse(cases[i].text, strlen(cases[i].text), "my.cluster", &err);
		if (c)
			fail_msg("case %zu parsed: %s", i, cases[i].text);
		snprintf(where, sizeof(where), "my.cluster:%d: ", cases[i].line);
		if (strncmp(err.msg, where, strlen(where)) != 0 || !strstr(err.msg, cases[i].says))
			fail_msg("case %zu: got \"%s\", want \"%s...%s...\"", i, err.msg, where,
				 cases[i].says);
	}
}

/* `mesh` (docs/cluster.md): parsed, written, compared; refused over uart, mixed links, twice. */
static void test_cluster_mesh_statement_parses_round_trips_and_refuses_uart(void **state)
{
	static const char text[] = "topology tree\nmesh   # direct send\n"
				   "board 0 cores 2 link tcp 10.0.0.1:7000\n"
				   "board 1 cores 2 link tcp 10.0.0.2:7000\ninsecure\n";
	const struct bad_case cases[] = {
		{ "mesh\nboard 0 cores 1 link pair\nboard 1 cores 1 link uart - 115200 from -\n", 3,
		  "mesh: board 1's link is uart, and a cable carries one hop" },
		{ "board 0 cores 1 link uart /dev/a 115200 from /dev/b\nmesh\n", 1,
		  "mesh: board 0's link is uart" },
		{ "mesh\nboard 0 cores 1 link tcp h:1\nboard 1 cores 1 link pair\n", 3,
		  "mesh: board 1's link is pair but board 0's is tcp" },
		{ "mesh\nmesh\nboard 0 cores 1 link pair\n", 2, "mesh already given on line 1" },
		{ "mesh on\nboard 0 cores 1 link pair\n", 1, "mesh takes no words" },
	};
	struct vox_cluster *c = parse_ok(text), *d;
	struct vox_err err = { 0 };
	char *out;

	(void)state;
	assert_true(c->mesh);
	assert_int_equal(c->topology, VOX_TOPO_KIND_TREE);
	out = format(c);
	assert_non_null(strstr(out, "\nmesh\n"));
	free(out);
	assert_round_trips(c);
	d = parse_ok("topology tree\nboard 0 cores 2 link tcp 10.0.0.1:7000\n"
		     "board 1 cores 2 link tcp 10.0.0.2:7000\ninsecure\n");
	assert_false(d->mesh);
	assert_false(vox_cluster_equal(c, d));
	out = format(d);
	assert_null(strstr(out, "mesh"));
	free(out);
	vox_cluster_free(d);
	vox_cluster_free(c);
	for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		char want[VOX_ERR_LEN];

		memset(&err, 0, sizeof(err));
		errno = 0;
		assert_null(vox_cluster_parse(cases[i].text, strlen(cases[i].text), "m.conf", &err));
		assert_int_equal(errno, EINVAL);
		snprintf(want, sizeof(want), "m.conf:%d: %s", cases[i].line, cases[i].says);
		if (strncmp(err.msg, want, strlen(want)) != 0)
			fail_msg("case %zu: got \"%s\", want \"%s...\"", i, err.msg, want);
	}
	/* the shorthand: in any place among the options */
	c = vox_cluster_shorthand("2x3,mesh,tree", &err);
	assert_non_null(c);
	assert_true(c->mesh);
	assert_int_equal(c->topology, VOX_TOPO_KIND_TREE);
	assert_int_equal(c->board[1].up.kind, VOX_HOP_TCP);
	assert_round_trips(c);
	vox_cluster_free(c);
	c = vox_cluster_shorthand("1x4,pair,mesh", &err);
	assert_non_null(c);
	assert_true(c->mesh);
	vox_cluster_free(c);
	assert_null(vox_cluster_shorthand("2x2,uart,mesh", &err));
	assert_non_null(strstr(err.msg, "a cable carries one hop"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_cluster_parse_reads_every_field),
		cmocka_unit_test(test_cluster_format_then_parse_round_trips),
		cmocka_unit_test(test_cluster_key_insecure_bind_memory_parse_and_round_trip),
		cmocka_unit_test(test_cluster_format_is_snprintf_like_on_a_short_buffer),
		cmocka_unit_test(test_cluster_parse_errors_name_file_and_line),
		cmocka_unit_test(test_cluster_uart_is_fine_along_a_pipeline),
		cmocka_unit_test(test_cluster_too_large_a_text_is_refused_before_allocating),
		cmocka_unit_test_setup_teardown(test_cluster_load_reads_a_file_and_names_it_in_errors,
						fx_setup, fx_teardown),
		cmocka_unit_test(test_cluster_out_of_memory_is_enomem_and_leaks_nothing),
		cmocka_unit_test(test_cluster_shorthand_defaults_to_tcp_pipeline_on_port_0),
		cmocka_unit_test(test_cluster_shorthand_takes_link_and_topology_in_either_order),
		cmocka_unit_test(test_cluster_shorthand_rejects_bad_specs_naming_them),
		cmocka_unit_test(test_cluster_numbers_nodes_board_major_and_picks_each_uplink),
		cmocka_unit_test(test_cluster_equal_sees_every_difference),
		cmocka_unit_test(test_cluster_display_statement_parses_and_round_trips),
		cmocka_unit_test(test_cluster_mesh_statement_parses_round_trips_and_refuses_uart),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
