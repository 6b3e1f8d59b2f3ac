/*
 * Tests for firmware/link/auth.c and the sealed frames of link.c: the key
 * file, the handshake, and what a sealed link does with a frame that is
 * not its peer's (no MAC, a flipped MAC bit, a replay, a reordering): it
 * is dropped before any of it is parsed and the stream ends in silence.
 *
 * Two links talk through a relay the test holds (a socketpair each side),
 * so it can pass the handshake through and then forward, change, repeat
 * or reorder the sealed frames by hand.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include "link/auth.h"
#include "link/fdio.h"
#include "link/link.h"
#include "link/message.h"
#include "link/pair.h"
#include "support/cluster.h"
#include "support/fixture.h"

#define MS (5000 * cluster_time_scale())

/* A up -- ra | relay | rb -- B down. */
struct rig {
	struct vox_link *a, *b;
	int ra, rb;
	atomic_bool stop;
	pthread_t relay;
};

static void *relay_main(void *arg)
{
	struct rig *r = arg;
	uint8_t buf[4096];

	while (!atomic_load(&r->stop)) {
		struct pollfd p[2] = { { r->ra, POLLIN, 0 }, { r->rb, POLLIN, 0 } };

		if (poll(p, 2, 20) <= 0)
			continue;
		for (int i = 0; i < 2; i++) {
			if (!(p[i].revents & (POLLIN | POLLHUP)))
				continue;
			ssize_t n = read(p[i].fd, buf, sizeof(buf));
			if (n <= 0)
				return NULL;
			if (vox_fd_write(i ? r->ra : r->rb, buf, (size_t)n, 1000, true))
				return NULL;
		}
	}
	return NULL;
}

static void rig_open(struct rig *r)
{
	struct vox_link_opts up = { .node = 0 }, down = { .node = 1 };
	int sa[2], sb[2];

	memset(r, 0, sizeof(*r));
	assert_int_equal(socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sa), 0);
	assert_int_equal(socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sb), 0);
	r->a = vox_link_new(&vox_pair_ops, sa[0], NULL, &up);
	r->b = vox_link_new(&vox_pair_ops, sb[0], NULL, &down);
	assert_non_null(r->a);
	assert_non_null(r->b);
	r->ra = sa[1];
	r->rb = sb[1];
	atomic_init(&r->stop, false);
	assert_int_equal(pthread_create(&r->relay, NULL, relay_main, r), 0);
}

static void rig_stop_relay(struct rig *r)
{
	atomic_store(&r->stop, true);
	pthread_join(r->relay, NULL);
}

static void rig_close(struct rig *r)
{
	vox_link_free(r->a);
	vox_link_free(r->b);
	close(r->ra);
	close(r->rb);
}

struct side {
	struct vox_link *l;
	const struct vox_auth_key *key;
	enum vox_auth_side side;
	int rc;
	struct vox_err err;
	pthread_t t;
};

static void *side_main(void *arg)
{
	struct side *s = arg;

	s->rc = vox_auth_handshake(s->l, s->key, s->side, MS, &s->err);
	return NULL;
}

/* Both ends' handshakes at once, A with @ka upstream and B with @kb downstream. */
static void handshake(struct rig *r, const struct vox_auth_key *ka, const struct vox_auth_key *kb,
		      int *rca, int *rcb, struct vox_err *errb)
{
	struct side a = { .l = r->a, .key = ka, .side = VOX_AUTH_UP };
	struct side b = { .l = r->b, .key = kb, .side = VOX_AUTH_DOWN };

	assert_int_equal(pthread_create(&a.t, NULL, side_main, &a), 0);
	assert_int_equal(pthread_create(&b.t, NULL, side_main, &b), 0);
	pthread_join(b.t, NULL);
	if (b.rc) {
		/* the downstream end gives up: it closes, and says nothing more */
		rig_stop_relay(r);
		shutdown(r->ra, SHUT_RDWR);
	}
	pthread_join(a.t, NULL);
	*rca = a.rc;
	*rcb = b.rc;
	if (errb)
		*errb = b.err;
}

/* Every byte waiting on @fd (the relay stopped), within a short bound. */
static size_t drain(int fd, uint8_t *buf, size_t cap)
{
	size_t n = 0;
	struct pollfd p = { fd, POLLIN, 0 };

	while (n < cap && poll(&p, 1, n ? 50 : MS) > 0) {
		ssize_t k = read(fd, buf + n, cap - n);
		if (k <= 0)
			break;
		n += (size_t)k;
	}
	return n;
}

static void send_text(struct vox_link *l, const char *text)
{
	struct vox_msg m = { .type = VOX_MSG_MESSAGE };

	memcpy(m.u.text.sender, "test", 5);
	m.u.text.len = (uint16_t)strlen(text);
	m.u.text.text = text;
	assert_int_equal(vox_link_send_msg(l, 1, &m, MS), 0);
}

static void expect_text(struct vox_link *l, const char *text)
{
	struct vox_link_msg raw;
	struct vox_msg m;

	assert_int_equal(vox_link_recv_msg(l, &raw, &m, MS), 0);
	assert_int_equal(m.type, VOX_MSG_MESSAGE);
	assert_int_equal(m.u.text.len, strlen(text));
	assert_memory_equal(m.u.text.text, text, strlen(text));
}

static void key_of(struct vox_auth_key *k, uint8_t fill)
{
	memset(k->k, fill, sizeof(k->k));
}

static void test_auth_same_key_seals_both_directions(void **state)
{
	struct vox_auth_key k;
	struct vox_link_stats st;
	struct rig r;
	int ra, rb;

	(void)state;
	assert_int_equal(vox_auth_key_random(&k), 0);
	rig_open(&r);
	handshake(&r, &k, &k, &ra, &rb, NULL);
	assert_int_equal(ra, 0);
	assert_int_equal(rb, 0);
	assert_true(vox_link_sealed(r.a) && vox_link_sealed(r.b));
	send_text(r.a, "down the link");
	expect_text(r.b, "down the link");
	send_text(r.b, "and back up");
	expect_text(r.a, "and back up");
	vox_link_stats(r.b, &st);
	assert_int_equal(st.decoder.bad_mac, 0);
	assert_int_equal(st.decoder.bad_crc, 0);
	rig_stop_relay(&r);
	rig_close(&r);
}

static void test_auth_wrong_key_fails_both_ends_and_the_board_says_nothing(void **state)
{
	struct vox_auth_key ka, kb;
	struct vox_err err = { 0 };
	struct rig r;
	int ra, rb;

	(void)state;
	key_of(&ka, 1);
	key_of(&kb, 2);
	rig_open(&r);
	handshake(&r, &ka, &kb, &ra, &rb, &err);
	assert_int_equal(rb, -EACCES);
	assert_non_null(strstr(err.msg, "does not hold the cluster key"));
	assert_int_not_equal(ra, 0);   /* no proof came back: the wrong key learnt nothing */
	assert_false(vox_link_sealed(r.b));
	rig_close(&r);
}

/* A sealed pair with the relay stopped: the test forwards A's frames to B by hand. */
static void sealed(struct rig *r)
{
	struct vox_auth_key k;
	int ra, rb;

	key_of(&k, 7);
	rig_open(r);
	handshake(r, &k, &k, &ra, &rb, NULL);
	assert_int_equal(ra, 0);
	assert_int_equal(rb, 0);
	rig_stop_relay(r);
}

/* B takes nothing of it: the stream ends (-ECONNRESET), one frame refused, none parsed. */
static void expect_refused(struct rig *r)
{
	struct vox_link_msg raw;
	struct vox_msg m;
	struct vox_link_stats st;

	assert_int_equal(vox_link_recv_msg(r->b, &raw, &m, MS), -ECONNRESET);
	vox_link_stats(r->b, &st);
	assert_int_equal(st.decoder.bad_mac, 1);
	assert_int_equal(st.dropped, 0);   /* never reached the parser */
	/* and B says nothing back */
	struct pollfd p = { r->rb, POLLIN, 0 };
	assert_int_equal(poll(&p, 1, 100), 0);
}

static void test_sealed_link_refuses_a_frame_without_mac(void **state)
{
	struct vox_link_opts o = { .node = 0 };
	struct vox_link *plain;
	uint8_t buf[512];
	int sp[2];
	size_t n;
	struct rig r;

	(void)state;
	sealed(&r);
	/* the same message from an unsealed link: a CRC where the MAC should be */
	assert_int_equal(socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sp), 0);
	plain = vox_link_new(&vox_pair_ops, sp[0], NULL, &o);
	assert_non_null(plain);
	/* two of them: the first's 4-byte CRC and 28 bytes of the next make its "MAC" */
	send_text(plain, "quit, please");
	send_text(plain, "quit, please");
	n = drain(sp[1], buf, sizeof(buf));
	assert_true(n > 0);
	assert_int_equal(vox_fd_write(r.rb, buf, n, 1000, true), 0);
	expect_refused(&r);
	vox_link_free(plain);
	close(sp[1]);
	rig_close(&r);
}

static void test_sealed_link_refuses_one_flipped_mac_bit(void **state)
{
	uint8_t buf[512];
	size_t n;
	struct rig r;

	(void)state;
	sealed(&r);
	send_text(r.a, "render");
	n = drain(r.ra, buf, sizeof(buf));
	assert_true(n > VOX_FRAME_HDR + VOX_FRAME_MAC);
	buf[n - 1] ^= 0x01;
	assert_int_equal(vox_fd_write(r.rb, buf, n, 1000, true), 0);
	expect_refused(&r);
	rig_close(&r);
}

static void test_sealed_link_refuses_a_replayed_frame(void **state)
{
	uint8_t buf[512];
	size_t n;
	struct rig r;

	(void)state;
	sealed(&r);
	send_text(r.a, "once");
	n = drain(r.ra, buf, sizeof(buf));
	assert_int_equal(vox_fd_write(r.rb, buf, n, 1000, true), 0);
	expect_text(r.b, "once");
	assert_int_equal(vox_fd_write(r.rb, buf, n, 1000, true), 0);   /* the capture again */
	expect_refused(&r);
	rig_close(&r);
}

static void test_sealed_link_refuses_reordered_frames(void **state)
{
	uint8_t one[512], two[512];
	size_t n1, n2;
	struct rig r;

	(void)state;
	sealed(&r);
	send_text(r.a, "first");
	n1 = drain(r.ra, one, sizeof(one));
	send_text(r.a, "second");
	n2 = drain(r.ra, two, sizeof(two));
	assert_int_equal(vox_fd_write(r.rb, two, n2, 1000, true), 0);
	assert_int_equal(vox_fd_write(r.rb, one, n1, 1000, true), 0);
	expect_refused(&r);
	rig_close(&r);
}

static void test_key_file_must_be_private_and_hold_a_key(void **state)
{
	static const char text[] =
		"00112233445566778899aabbccddeeff00112233445566778899AABBCCDDEEFF\n";
	char path[PATH_LEN];
	struct vox_auth_key k, back;
	struct vox_err err = { 0 };
	char fdpath[64], hex[66];
	int fd;

	fx_path(state, "cluster.key", path);
	fx_write_file(path, text, sizeof(text) - 1);
	assert_int_equal(chmod(path, 0644), 0);
	assert_int_equal(vox_auth_key_load(path, &k, &err), -EACCES);
	assert_non_null(strstr(err.msg, "cluster.key"));
	assert_non_null(strstr(err.msg, "mode 0644"));
	assert_int_equal(chmod(path, 0640), 0);
	assert_int_equal(vox_auth_key_load(path, &k, &err), -EACCES);
	assert_int_equal(chmod(path, 0600), 0);
	assert_int_equal(vox_auth_key_load(path, &k, &err), 0);
	assert_int_equal(k.k[0], 0x00);
	assert_int_equal(k.k[9], 0x99);
	assert_int_equal(k.k[31], 0xff);
	vox_auth_key_format(&k, hex);
	assert_string_equal(hex, "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff\n");

	fx_write_file(path, "0011", 4);
	assert_int_equal(vox_auth_key_load(path, &k, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "not a key"));
	fx_path(state, "none.key", path);
	assert_int_equal(vox_auth_key_load(path, &k, &err), -ENOENT);

	/* the launchers' in-memory key file */
	assert_int_equal(vox_auth_key_random(&k), 0);
	fd = vox_auth_key_memfd(&k, &err);
	assert_true(fd >= 0);
	snprintf(fdpath, sizeof(fdpath), "/proc/self/fd/%d", fd);
	assert_int_equal(vox_auth_key_load(fdpath, &back, &err), 0);
	assert_memory_equal(back.k, k.k, sizeof(k.k));
	close(fd);
}

static void test_handshakes_are_rate_limited(void **state)
{
	struct vox_auth_limit lim = { 0 };

	(void)state;
	assert_int_equal(vox_auth_limit_note(&lim, true), 50);
	assert_int_equal(vox_auth_limit_note(&lim, true), 100);
	for (int i = 0; i < 40; i++)
		vox_auth_limit_note(&lim, true);
	assert_int_equal(vox_auth_limit_note(&lim, true), 1000);
	assert_int_equal(vox_auth_limit_note(&lim, false), 0);
	assert_int_equal(vox_auth_limit_note(&lim, true), 50);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_auth_same_key_seals_both_directions),
		cmocka_unit_test(test_auth_wrong_key_fails_both_ends_and_the_board_says_nothing),
		cmocka_unit_test(test_sealed_link_refuses_a_frame_without_mac),
		cmocka_unit_test(test_sealed_link_refuses_one_flipped_mac_bit),
		cmocka_unit_test(test_sealed_link_refuses_a_replayed_frame),
		cmocka_unit_test(test_sealed_link_refuses_reordered_frames),
		cmocka_unit_test_setup_teardown(test_key_file_must_be_private_and_hold_a_key,
						fx_setup, fx_teardown),
		cmocka_unit_test(test_handshakes_are_rate_limited),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
