/*
 * Tests for the voxlink program (tools/voxlink.c over firmware/link/link_cli.c
 * and linkspec.c), run as $QEMU_RUN $VOX_BIN/voxlink.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <pthread.h>
#include <pty.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "link/auth.h"
#include "link/chunk.h"
#include "link/fdio.h"
#include "link/tcp.h"
#include "link/uart.h"
#include "support/cluster.h"
#include "support/fixture.h"
#include "support/program.h"

static void command(char *cmd, size_t len, const char *args)
{
	program_command(cmd, len, "voxlink", args);
}

/* Run voxlink with @args; its stdout+stderr in @out; returns the exit status. */
static int run(const char *args, char *out, size_t len)
{
	char cmd[1024];
	size_t n = 0;

	command(cmd, sizeof(cmd) - 8, args);
	strcat(cmd, " 2>&1");
	FILE *p = popen(cmd, "r");
	assert_non_null(p);
	n = fread(out, 1, len - 1, p);
	out[n] = '\0';
	int st = pclose(p);
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static size_t put_frame(uint8_t *out, uint16_t type, uint8_t flags, uint32_t seq,
			const uint8_t *p, size_t len, bool stuffed)
{
	static uint8_t scratch[VOX_FRAME_MAX];
	struct vox_frame_hdr h = { .tag = (uint8_t)(type >> 8), .type = (uint8_t)type,
				   .flags = flags, .src = 4, .dst = 0, .seq = seq,
				   .len = (uint32_t)len };
	long n = vox_frame_encode(&h, p, len, stuffed, scratch, out, 1 << 20);

	assert_true(n > 0);
	return (size_t)n;
}

static void test_voxlink_decode_lists_frames_and_drops(void **state)
{
	static uint8_t file[1 << 20];
	char path[PATH_LEN], args[PATH_LEN + 32], out[8192];
	uint8_t p[256];
	struct vox_msg m = { .type = VOX_MSG_MESSAGE };
	size_t n = 0;

	for (int stuffed = 0; stuffed < 2; stuffed++) {
		n = 0;
		memcpy(m.u.text.sender, "node-04", 7);
		m.u.text.text = "slab ready";
		m.u.text.len = 10;
		long k = vox_msg_encode(&m, p, sizeof(p));
		n += put_frame(file + n, VOX_MSG_MESSAGE, 0, 1, p, (size_t)k, stuffed);
		/* a damaged frame */
		size_t at = n;
		n += put_frame(file + n, VOX_MSG_MESSAGE, 0, 2, p, (size_t)k, stuffed);
		file[at + 25] ^= 0x10;
		/* a chunk */
		struct vox_chunk c = { .transfer = 9, .index = 0, .total = 3, .len = 300 };
		vox_chunk_pack(&c, p);
		n += put_frame(file + n, VOX_MSG_MERGE_IMAGE, VOX_FLAG_CHUNK, 3, p, VOX_CHUNK_HDR + 100,
			       stuffed);
		fx_path(state, "capture.bin", path);
		fx_write_file(path, file, n);
		snprintf(args, sizeof(args), "decode %s%s", path, stuffed ? " --stuffed" : "");
		assert_int_equal(run(args, out, sizeof(out)), 0);
		assert_non_null(strstr(out, "seq=1 src=4 dst=0 len=20 message from=node-04 text=\"slab ready\""));
		assert_non_null(strstr(out, "dropped"));
		assert_non_null(strstr(out, "merge.image chunk 1/3 of transfer 9"));
		assert_null(strstr(out, "seq=2"));
	}
	assert_int_equal(run("decode /nonexistent/file", out, sizeof(out)), 1);
	assert_non_null(strstr(out, "/nonexistent/file"));
	assert_int_equal(run("frobnicate", out, sizeof(out)), 1);
	assert_int_equal(run("--help", out, sizeof(out)), 0);
	assert_non_null(strstr(out, "usage"));
	assert_int_equal(run("send --tcp 127.0.0.1:1 raw nonsense 00", out, sizeof(out)), 1);
	assert_non_null(strstr(out, "nonsense"));
}

struct acceptor {
	int lfd;
	const struct vox_auth_key *key;   /* authenticate as the downstream end first */
	int auth;                         /* its result */
	int rc;
	struct vox_msg msg;
	char text[64];
	uint16_t src, dst;
};

static void *accept_main(void *arg)
{
	struct acceptor *a = arg;
	struct vox_link_opts o = { .timeout_ms = 20000 * cluster_time_scale() };
	struct vox_link *l = vox_tcp_accept(a->lfd, &o, 20000 * cluster_time_scale(), NULL);
	struct vox_link_msg raw;

	a->rc = -1;
	if (!l)
		return NULL;
	if (a->key) {
		a->auth = vox_auth_handshake(l, a->key, VOX_AUTH_DOWN, 20000 * cluster_time_scale(),
					     NULL);
		if (a->auth) {
			vox_link_free(l);
			return NULL;
		}
	}
	a->rc = vox_link_recv_msg(l, &raw, &a->msg, -1);
	if (!a->rc && a->msg.type == VOX_MSG_MESSAGE)
		snprintf(a->text, sizeof(a->text), "%.*s", (int)a->msg.u.text.len,
			 a->msg.u.text.text);
	a->src = raw.src;
	a->dst = raw.dst;
	vox_link_free(l);
	return NULL;
}

/* Run "voxlink send --tcp 127.0.0.1:PORT @what" to a listener here; what arrived in *@a. */
static void send_to_acceptor(const char *what, struct acceptor *a)
{
	char args[512], out[4096];
	uint16_t port;
	pthread_t t;

	a->lfd = vox_tcp_listen("127.0.0.1", 0, &port, NULL);
	assert_true(a->lfd >= 0);
	pthread_create(&t, NULL, accept_main, a);
	snprintf(args, sizeof(args), "send --tcp 127.0.0.1:%u %s", port, what);
	assert_int_equal(run(args, out, sizeof(out)), 0);
	pthread_join(t, NULL);
	close(a->lfd);
	assert_int_equal(a->rc, 0);
}

/* With --key FILE voxlink authenticates as a root would; a keyed board hears nothing else. */
static void test_voxlink_send_with_the_cluster_key(void **state)
{
	struct vox_auth_key k;
	struct acceptor a = { .key = &k };
	char key[PATH_LEN], what[PATH_LEN + 64];

	fx_path(state, "cluster.key", key);
	cluster_write_key(key, &k);
	snprintf(what, sizeof(what), "--key %s message 'signed'", key);
	send_to_acceptor(what, &a);
	assert_int_equal(a.auth, 0);
	assert_string_equal(a.text, "signed");
}

/* keygen: a 0600 key that the boards load, new each time, never over an existing file. */
static void test_voxlink_keygen_makes_a_private_key(void **state)
{
	struct vox_auth_key k1, k2;
	struct vox_err err = { 0 };
	char a[PATH_LEN], b[PATH_LEN], args[2 * PATH_LEN], out[512];
	struct stat st;

	fx_path(state, "a.key", a);
	fx_path(state, "b.key", b);
	snprintf(args, sizeof(args), "keygen %s", a);
	assert_int_equal(run(args, out, sizeof(out)), 0);
	snprintf(args, sizeof(args), "keygen %s", b);
	assert_int_equal(run(args, out, sizeof(out)), 0);
	assert_int_equal(stat(a, &st), 0);
	assert_int_equal(st.st_mode & 0777, 0600);
	assert_int_equal(vox_auth_key_load(a, &k1, &err), 0);
	assert_int_equal(vox_auth_key_load(b, &k2, &err), 0);
	assert_memory_not_equal(k1.k, k2.k, sizeof(k1.k));
	/* an existing key is kept byte for byte */
	snprintf(args, sizeof(args), "keygen %s", a);
	assert_int_equal(run(args, out, sizeof(out)), 1);
	assert_non_null(strstr(out, "never overwritten"));
	assert_int_equal(vox_auth_key_load(a, &k2, &err), 0);
	assert_memory_equal(k1.k, k2.k, sizeof(k1.k));
}

static void test_voxlink_send_over_tcp(void **state)
{
	struct acceptor a = { 0 };
	(void)state;

	send_to_acceptor("--src 7 --dst 3 message 'hi there'", &a);
	assert_string_equal(a.text, "hi there");
	assert_int_equal(a.src, 7);
	assert_int_equal(a.dst, 3);
}

/* raw TYPE HEX, TYPE in hexadecimal: the payload arrives as the message it encodes. */
static void test_voxlink_sends_a_raw_object_with_a_hex_type(void **state)
{
	struct vox_msg m = { .type = VOX_MSG_MESSAGE };
	struct acceptor a = { 0 };
	char what[512], hex[256];
	uint8_t p[128];
	long k;
	(void)state;

	memcpy(m.u.text.sender, "tester", 6);
	m.u.text.text = "raw hi";
	m.u.text.len = 6;
	k = vox_msg_encode(&m, p, sizeof(p));
	assert_true(k > 0);
	for (long i = 0; i < k; i++)
		snprintf(hex + 2 * i, 3, "%02x", p[i]);
	snprintf(what, sizeof(what), "--src 0x11 --dst 2 raw 0x%04x %s", VOX_MSG_MESSAGE, hex);
	send_to_acceptor(what, &a);
	assert_string_equal(a.text, "raw hi");
	assert_int_equal(a.src, 17);
	assert_int_equal(a.dst, 2);
}

static void test_voxlink_dump_listens_and_prints_what_arrives(void **state)
{
	char cmd[512], line[512], out[4096] = "";
	unsigned port = 0;
	struct vox_err err = { 0 };
	(void)state;

	command(cmd, sizeof(cmd), "dump --listen 127.0.0.1:0 --count 2 --timeout 20");
	FILE *p = popen(cmd, "r");
	assert_non_null(p);
	assert_non_null(fgets(line, sizeof(line), p));
	assert_int_equal(sscanf(line, "listening on %u", &port), 1);
	struct vox_link_opts o = { .node = 5, .timeout_ms = 5000 * cluster_time_scale() };
	struct vox_tcp_retry r = { .attempts = 5, .base_ms = 50, .max_ms = 500 };
	struct vox_link *l = vox_tcp_connect("127.0.0.1", (uint16_t)port, &o, &r, 2000 * cluster_time_scale(), &err);
	assert_non_null(l);
	struct vox_msg m = { .type = VOX_MSG_MERGE_DONE };
	m.u.done = (struct vox_msg_done){ 12, 0, 3 };
	assert_int_equal(vox_link_send_msg(l, 0, &m, -1), 0);
	m.type = VOX_MSG_QUIT;
	m.u.request = (struct vox_msg_request){ 13, 0 };
	assert_int_equal(vox_link_send_msg(l, 0, &m, -1), 0);
	size_t n = fread(out, 1, sizeof(out) - 1, p);
	out[n] = '\0';
	int st = pclose(p);
	vox_link_free(l);
	assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
	assert_non_null(strstr(out, "src=5 dst=0 len=12 merge.done request=12 status=0 nodes=3"));
	assert_non_null(strstr(out, "quit request=13"));
}

struct pusher {
	int fd;
	int rc;
};

/*
 * Two quits from a uart link of our own: its ARQ sends them again until
 * the dump has opened the device (which flushes what came before) and
 * acknowledged them, as a board's would.
 */
static void *push_main(void *arg)
{
	struct pusher *p = arg;
	struct vox_link_opts o = { .node = 1, .timeout_ms = 10000 * cluster_time_scale() };
	struct vox_link *l = vox_uart_link(p->fd, &o);
	struct vox_msg q = { .type = VOX_MSG_QUIT };

	p->rc = l ? 0 : -ENOMEM;
	q.u.request.request = 5;
	for (int i = 0; i < 2 && !p->rc; i++)
		p->rc = vox_link_send_msg(l, 0, &q, -1);
	/* the dump exits after the second: its end hangs up, and the link hears it */
	struct vox_link_msg raw;
	while (l && vox_link_recv(l, &raw, 20000 * cluster_time_scale()) == 0)
		;
	vox_link_free(l);
	return NULL;
}

static void test_voxlink_dump_decodes_a_uart(void **state)
{
	char args[256], out[8192];
	int m, s;
	pthread_t t;
	(void)state;

	assert_int_equal(openpty(&m, &s, NULL, NULL, NULL), 0);
	struct vox_uart_cfg cfg = { 115200, false };
	assert_int_equal(vox_uart_configure(s, &cfg, NULL), 0);
	struct pusher p = { .fd = m };
	pthread_create(&t, NULL, push_main, &p);
	snprintf(args, sizeof(args), "dump --uart %s --count 2 --timeout %d", ttyname(s),
		 10 * cluster_time_scale());
	int rc = run(args, out, sizeof(out));
	close(s);   /* the dump's end is gone: the pusher's link hears the hang-up */
	pthread_join(t, NULL);
	assert_int_equal(p.rc, 0);
	assert_int_equal(rc, 0);
	assert_non_null(strstr(out, "quit request=5"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_voxlink_decode_lists_frames_and_drops, fx_setup,
						fx_teardown),
		cmocka_unit_test(test_voxlink_send_over_tcp),
		cmocka_unit_test_setup_teardown(test_voxlink_keygen_makes_a_private_key, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_voxlink_send_with_the_cluster_key, fx_setup,
						fx_teardown),
		cmocka_unit_test(test_voxlink_sends_a_raw_object_with_a_hex_type),
		cmocka_unit_test(test_voxlink_dump_decodes_a_uart),
		cmocka_unit_test(test_voxlink_dump_listens_and_prints_what_arrives),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
