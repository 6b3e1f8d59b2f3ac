/*
 * Tests for firmware/link/arq.c: reliable delivery on serial links, and
 * the corrupting relay (tests/support/relay.h) between two links on pty
 * pairs (uart) and on loopback (tcp), at 1e-5 and 1e-4 error events per
 * byte (flips, bursts of 1-64 bytes, drops of 1-64 bytes).  Every object
 * is checked byte for byte against what was sent; the goodput of each run
 * is printed ("arq: ...", quoted in docs/reliability.md).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <pthread.h>
#include <pty.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "link/arq.h"
#include "link/auth.h"
#include "link/fdio.h"
#include "link/tcp.h"
#include "link/uart.h"
#include "support/cluster.h"
#include "support/relay.h"

#define SEED 0x5eed15b

static int tms(int ms)
{
	return ms * cluster_time_scale();
}

/* Object @i of a run: its length and bytes, from a seeded generator (both ends make it). */
static size_t obj_len(uint64_t seed, unsigned i, size_t lo, size_t hi)
{
	uint64_t x = (seed + i) * 0x9e3779b97f4a7c15ull;

	return lo + (size_t)((x >> 17) % (hi - lo + 1));
}

static void obj_fill(uint64_t seed, unsigned i, uint8_t *p, size_t n)
{
	uint64_t x = (seed ^ ((uint64_t)i << 32)) | 1;

	for (size_t k = 0; k < n; k++) {
		x ^= x << 13;
		x ^= x >> 7;
		x ^= x << 17;
		p[k] = (uint8_t)(k % 7 ? x : 0);   /* zeros to stuff */
	}
	if (n >= 4)
		vox_put32(p, i);
}

struct flow {
	struct vox_link *tx, *rx;
	uint64_t seed;
	unsigned first, n;      /* objects [first, n) */
	size_t lo, hi;
	int tx_rc, rx_rc;
	unsigned got;           /* objects received intact, in order */
	unsigned bad;           /* objects received damaged or out of order: must stay 0 */
	uint64_t bytes;
};

static void *flow_send(void *arg)
{
	struct flow *f = arg;
	uint8_t *p = malloc(f->hi);

	for (unsigned i = f->first; i < f->n && !f->tx_rc; i++) {
		size_t len = obj_len(f->seed, i, f->lo, f->hi);
		obj_fill(f->seed, i, p, len);
		struct vox_link_msg m = { .type = VOX_MSG_DATA_SLICE, .dst = 2, .payload = p,
					  .len = len };
		f->tx_rc = vox_link_send(f->tx, &m, tms(20000));
	}
	free(p);
	return NULL;
}

static void *flow_recv(void *arg)
{
	struct flow *f = arg;
	uint8_t *want = malloc(f->hi);

	for (unsigned i = f->first + f->got; i < f->n; i = f->first + f->got) {
		struct vox_link_msg m;
		f->rx_rc = vox_link_recv(f->rx, &m, tms(20000));
		if (f->rx_rc)
			break;
		size_t len = obj_len(f->seed, i, f->lo, f->hi);
		obj_fill(f->seed, i, want, len);
		if (m.len != len || memcmp(m.payload, want, len)) {
			f->bad++;
			break;
		}
		f->got++;
		f->bytes += len;
	}
	free(want);
	return NULL;
}

/* Two uart links joined by @relay over two pty pairs: a on one, b on the other. */
static struct relay *uart_pair(struct vox_link **a, struct vox_link **b, double rate,
			       uint64_t seed)
{
	struct vox_link_opts oa = { .node = 0, .timeout_ms = tms(5000) };
	struct vox_link_opts ob = { .node = 2, .timeout_ms = tms(5000) };
	struct vox_uart_cfg cfg = { 115200, false };
	int m1, s1, m2, s2;

	assert_int_equal(openpty(&m1, &s1, NULL, NULL, NULL), 0);
	assert_int_equal(openpty(&m2, &s2, NULL, NULL, NULL), 0);
	assert_int_equal(vox_uart_configure(s1, &cfg, NULL), 0);
	assert_int_equal(vox_uart_configure(s2, &cfg, NULL), 0);
	assert_int_equal(vox_uart_configure(m1, &cfg, NULL), 0);
	assert_int_equal(vox_uart_configure(m2, &cfg, NULL), 0);
	*a = vox_uart_link(s1, &oa);
	*b = vox_uart_link(s2, &ob);
	assert_non_null(*a);
	assert_non_null(*b);
	struct relay *r = relay_start(m1, m2, rate, seed);
	assert_non_null(r);
	return r;
}

/* A message of request @id from @from to @to, which must be the next to arrive there. */
static void msg_through(struct vox_link *from, struct vox_link *to, uint16_t dst, uint32_t id)
{
	struct vox_msg q = { .type = VOX_MSG_QUIT }, got;
	struct vox_link_msg raw;

	q.u.request.request = id;
	assert_int_equal(vox_link_send_msg(from, dst, &q, tms(5000)), 0);
	assert_int_equal(vox_link_recv_msg(to, &raw, &got, tms(8000)), 0);
	assert_int_equal(got.type, VOX_MSG_QUIT);
	assert_int_equal(got.u.request.request, id);
}

/* Both directions synced (arq.h) before a test takes a direction's frames away. */
static void sync_pair(struct vox_link *a, struct vox_link *b)
{
	msg_through(a, b, 2, 1000);
	msg_through(b, a, 0, 1001);
}

struct hs {
	struct vox_link *l;
	struct vox_auth_key key;
	int rc;
	struct vox_err err;
};

static void *hs_down(void *arg)
{
	struct hs *h = arg;

	h->rc = vox_auth_handshake(h->l, &h->key, VOX_AUTH_DOWN, tms(5000), &h->err);
	return NULL;
}

/* Authenticate @a (up) and @b (down) with one key: 0, or the first failure. */
static int seal_pair(struct vox_link *a, struct vox_link *b)
{
	struct hs d = { .l = b };
	struct vox_err err = { 0 };
	pthread_t t;

	memset(d.key.k, 0x5a, sizeof(d.key.k));
	pthread_create(&t, NULL, hs_down, &d);
	int rc = vox_auth_handshake(a, &d.key, VOX_AUTH_UP, tms(5000), &err);
	pthread_join(t, NULL);
	return rc ? rc : d.rc;
}

static uint64_t caught(const struct vox_link_stats *st)
{
	return st->decoder.bad_crc + st->decoder.bad_mac + st->decoder.bad_header +
	       st->decoder.bad_flags;
}

/*
 * Objects both ways at once between two uart links over a relay at @rate:
 * every one arrives, whole and in order; the figures are printed.
 */
static void uart_run(double rate, bool sealed, unsigned n, size_t lo, size_t hi)
{
	struct vox_link *a, *b;
	struct relay *r = uart_pair(&a, &b, rate, SEED);
	struct relay_counts rc[2];
	struct vox_link_stats sa, sb;
	pthread_t t[4];

	if (sealed)
		assert_int_equal(seal_pair(a, b), 0);
	struct flow ab = { .tx = a, .rx = b, .seed = 1, .n = n, .lo = lo, .hi = hi };
	struct flow ba = { .tx = b, .rx = a, .seed = 2, .n = n / 2, .lo = lo, .hi = hi };
	int64_t t0 = vox_now_ms();
	pthread_create(&t[0], NULL, flow_send, &ab);
	pthread_create(&t[1], NULL, flow_recv, &ab);
	pthread_create(&t[2], NULL, flow_send, &ba);
	pthread_create(&t[3], NULL, flow_recv, &ba);
	for (int i = 0; i < 4; i++)
		pthread_join(t[i], NULL);
	int64_t ms = vox_now_ms() - t0;
	vox_link_stats(a, &sa);
	vox_link_stats(b, &sb);
	relay_counts(r, rc);
	vox_link_free(a);
	vox_link_free(b);
	relay_stop(r, NULL);

	double mb = (double)(ab.bytes + ba.bytes) / 1e6;
	printf("arq: uart %s rate %.0e: %.2f MB in %lld ms, goodput %.2f MB/s; relay events: "
	       "flips %llu, bursts %llu, drops %llu; caught %llu frames; retransmits %llu "
	       "(timeouts %llu, fast %llu), duplicates %llu, gaps %llu; payload now %u/%u\n",
	       sealed ? "sealed" : "insecure", rate, mb, (long long)ms, mb * 1000.0 / (double)(ms + 1),
	       (unsigned long long)(rc[0].flips + rc[1].flips),
	       (unsigned long long)(rc[0].bursts + rc[1].bursts),
	       (unsigned long long)(rc[0].drops + rc[1].drops),
	       (unsigned long long)(caught(&sa) + caught(&sb)),
	       (unsigned long long)(sa.arq.retransmits + sb.arq.retransmits),
	       (unsigned long long)(sa.arq.timeouts + sb.arq.timeouts),
	       (unsigned long long)(sa.arq.fast_retransmits + sb.arq.fast_retransmits),
	       (unsigned long long)(sa.arq.duplicates + sb.arq.duplicates),
	       (unsigned long long)(sa.arq.gaps + sb.arq.gaps), sa.arq.payload, sb.arq.payload);
	assert_int_equal(ab.tx_rc, 0);
	assert_int_equal(ba.tx_rc, 0);
	assert_int_equal(ab.rx_rc, 0);
	assert_int_equal(ba.rx_rc, 0);
	assert_int_equal(ab.bad + ba.bad, 0);
	assert_int_equal(ab.got, ab.n);
	assert_int_equal(ba.got, ba.n);
	if (rate >= 1e-4) {
		/* the line was hit, the hits were caught, and what they cost was sent again */
		assert_true(rc[0].damaged + rc[1].damaged > 0);
		assert_true(caught(&sa) + caught(&sb) > 0);
		assert_true(sa.arq.retransmits + sb.arq.retransmits > 0);
	}
}

static void test_arq_ack_layout_round_trips(void **state)
{
	uint8_t p[VOX_ARQ_ACK_LEN];
	uint32_t next;
	uint16_t room;
	(void)state;

	vox_arq_ack_pack(0xdeadbeef, 7, p);
	assert_int_equal(vox_arq_ack_parse(p, sizeof(p), &next, &room), 0);
	assert_int_equal(next, 0xdeadbeef);
	assert_int_equal(room, 7);
	assert_int_equal(p[6] | p[7], 0);
	assert_int_equal(vox_arq_ack_parse(p, 7, &next, &room), -EBADMSG);
	assert_int_equal(vox_arq_ack_parse(p, 9, &next, &room), -EBADMSG);
}

static void test_arq_sync_layout_round_trips(void **state)
{
	struct vox_arq_sync y = { 0xfeedf00d, 0x12345678, 0x9abcdef0, true }, back;
	uint8_t p[VOX_ARQ_SYNC_LEN];
	(void)state;

	vox_arq_sync_pack(&y, p);
	assert_int_equal(vox_get32(p), 0xfeedf00d);
	assert_int_equal(vox_get32(p + 4), 0x12345678);
	assert_int_equal(vox_get32(p + 8), 0x9abcdef0);
	assert_int_equal(vox_get16(p + 12), VOX_ARQ_SYNC_SYNCED);
	assert_int_equal(p[14] | p[15], 0);
	assert_int_equal(vox_arq_sync_parse(p, sizeof(p), &back), 0);
	assert_int_equal(back.epoch, y.epoch);
	assert_int_equal(back.seq, y.seq);
	assert_int_equal(back.echo, y.echo);
	assert_true(back.synced);
	assert_int_equal(vox_arq_sync_parse(p, 15, &back), -EBADMSG);
	memset(p, 0, 4);   /* epoch 0 is no instance */
	assert_int_equal(vox_arq_sync_parse(p, sizeof(p), &back), -EBADMSG);
}

static void test_arq_clean_line_delivers_everything_both_ways(void **state)
{
	(void)state;
	uart_run(0, false, 24, 1, 90000);
}

/* Acks lost for a while: the sender sends again, the receiver applies each frame once. */
static void test_arq_lost_acks_are_resent_and_applied_once(void **state)
{
	struct vox_link *a, *b;
	struct relay *r = uart_pair(&a, &b, 0, SEED);
	struct vox_link_stats sa, sb;
	struct vox_msg q = { .type = VOX_MSG_QUIT }, got;
	struct vox_link_msg raw;
	(void)state;

	sync_pair(a, b);
	relay_blackhole(r, 1, true);   /* b's acks never reach a */
	for (uint32_t i = 0; i < 5; i++) {
		q.u.request.request = i;
		assert_int_equal(vox_link_send_msg(a, 2, &q, -1), 0);
	}
	for (uint32_t i = 0; i < 5; i++) {
		assert_int_equal(vox_link_recv_msg(b, &raw, &got, tms(5000)), 0);
		assert_int_equal(got.u.request.request, i);
	}
	/* a resends on its timeout; b has them already */
	int64_t end = vox_now_ms() + tms(5000);
	do {
		vox_link_stats(b, &sb);
		struct timespec ts = { 0, 20000000 };
		nanosleep(&ts, NULL);
	} while (sb.arq.duplicates < 5 && vox_now_ms() < end);
	assert_true(sb.arq.duplicates >= 5);
	relay_blackhole(r, 1, false);
	/* nothing is delivered twice: the next object is the next one sent */
	q.u.request.request = 99;
	assert_int_equal(vox_link_send_msg(a, 2, &q, -1), 0);
	assert_int_equal(vox_link_recv_msg(b, &raw, &got, tms(5000)), 0);
	assert_int_equal(got.u.request.request, 99);
	vox_link_stats(a, &sa);
	assert_true(sa.arq.retransmits >= 5);
	assert_true(sa.arq.timeouts >= 1);
	vox_link_free(a);
	vox_link_free(b);
	relay_stop(r, NULL);
}

/* A frame dropped on the line: the ones after it are a gap, and all come again in order. */
static void test_arq_lost_frames_are_resent_in_order(void **state)
{
	struct vox_link *a, *b;
	struct relay *r = uart_pair(&a, &b, 0, SEED);
	struct vox_msg q = { .type = VOX_MSG_QUIT }, got;
	struct vox_link_msg raw;
	struct vox_link_stats sa;
	(void)state;

	sync_pair(a, b);
	relay_blackhole(r, 0, true);   /* a's frames are lost */
	for (uint32_t i = 0; i < 3; i++) {
		q.u.request.request = i;
		assert_int_equal(vox_link_send_msg(a, 2, &q, -1), 0);
	}
	struct timespec ts = { 0, 100000000 };
	nanosleep(&ts, NULL);
	relay_blackhole(r, 0, false);
	for (uint32_t i = 0; i < 3; i++) {
		assert_int_equal(vox_link_recv_msg(b, &raw, &got, tms(8000)), 0);
		assert_int_equal(got.u.request.request, i);
	}
	vox_link_stats(a, &sa);
	assert_true(sa.arq.retransmits >= 3);
	vox_link_free(a);
	vox_link_free(b);
	relay_stop(r, NULL);
}

/* The window is bounded: with every ack lost a sender stops after VOX_ARQ_WINDOW frames. */
static void test_arq_window_bounds_what_is_in_flight(void **state)
{
	struct vox_link *a, *b;
	struct relay *r = uart_pair(&a, &b, 0, SEED);
	struct vox_msg q = { .type = VOX_MSG_QUIT };
	(void)state;

	sync_pair(a, b);
	relay_blackhole(r, 1, true);
	for (unsigned i = 0; i < VOX_ARQ_WINDOW; i++)
		assert_int_equal(vox_link_send_msg(a, 2, &q, -1), 0);
	assert_int_equal(vox_link_send_msg(a, 2, &q, 300), -ETIMEDOUT);
	vox_link_free(a);
	vox_link_free(b);
	relay_stop(r, NULL);
}

static void test_arq_uart_insecure_at_1e5(void **state)
{
	(void)state;
	uart_run(1e-5, false, 24, 16384, 98304);
}

static void test_arq_uart_insecure_at_1e4(void **state)
{
	(void)state;
	uart_run(1e-4, false, 24, 16384, 98304);
}

static void test_arq_uart_sealed_at_1e5(void **state)
{
	(void)state;
	uart_run(1e-5, true, 24, 16384, 98304);
}

static void test_arq_uart_sealed_at_1e4(void **state)
{
	(void)state;
	uart_run(1e-4, true, 24, 16384, 98304);
}

/* A tcp session through the relay: a's connection to b, via a listener of the test's. */
struct tcp_rig {
	int lr, lb;          /* the relay's and b's listeners */
	uint16_t pr, pb;
};

static int tcp_plain_connect(uint16_t port)
{
	struct sockaddr_in sa = { .sin_family = AF_INET, .sin_port = htons(port) };
	int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);

	sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	assert_true(fd >= 0);
	assert_int_equal(connect(fd, (struct sockaddr *)&sa, sizeof(sa)), 0);
	return fd;
}

static struct relay *tcp_session(struct tcp_rig *g, struct vox_link **a, struct vox_link **b,
				 uint32_t max_payload, double rate, uint64_t seed)
{
	struct vox_link_opts oa = { .node = 0, .timeout_ms = tms(3000) };
	struct vox_link_opts ob = { .node = 2, .timeout_ms = tms(3000) };

	*a = vox_tcp_connect("127.0.0.1", g->pr, &oa, NULL, tms(3000), NULL);
	assert_non_null(*a);
	int ra = accept(g->lr, NULL, NULL);
	assert_true(ra >= 0);
	int rb = tcp_plain_connect(g->pb);
	*b = vox_tcp_accept(g->lb, &ob, tms(3000), NULL);
	assert_non_null(*b);
	vox_link_set_peer_max(*a, max_payload);
	return relay_start(ra, rb, rate, seed);
}

/*
 * Sealed tcp through the relay at @rate: a damaged frame fails its MAC
 * and the receiver ends the link (-ECONNRESET, bad_mac counted), never
 * delivering it; a new session (new connection, new handshake) takes
 * over from the first object not received, with frames half as long
 * after each failure.  Every object arrives intact.
 */
static void tcp_run(double rate, unsigned n, size_t lo, size_t hi)
{
	struct tcp_rig g;
	uint32_t max = VOX_FRAME_PAYLOAD_MAX;
	unsigned got = 0, sessions = 0, failures = 0, hs_fail = 0;
	uint64_t bytes = 0, bad_mac = 0;
	int64_t t0 = vox_now_ms();

	g.lr = vox_tcp_listen("127.0.0.1", 0, &g.pr, NULL);
	g.lb = vox_tcp_listen("127.0.0.1", 0, &g.pb, NULL);
	assert_true(g.lr >= 0 && g.lb >= 0);
	while (got < n && sessions < 400) {
		struct vox_link *a, *b;
		struct relay *r = tcp_session(&g, &a, &b, max, rate, SEED + sessions++);
		if (seal_pair(a, b)) {
			hs_fail++;
		} else {
			struct flow f = { .tx = a, .rx = b, .seed = 3, .first = got, .n = n,
					  .lo = lo, .hi = hi };
			pthread_t t;
			pthread_create(&t, NULL, flow_send, &f);
			flow_recv(&f);
			struct vox_link_stats sb;
			vox_link_stats(b, &sb);
			bad_mac += sb.decoder.bad_mac;
			assert_int_equal(f.bad, 0);
			if (f.rx_rc) {
				/* the failure is named: the MAC, then the end of the link */
				assert_int_equal(f.rx_rc, -ECONNRESET);
				failures++;
			}
			got += f.got;
			bytes += f.bytes;
			relay_stop(r, NULL);   /* a's sends fail now */
			r = NULL;
			pthread_join(t, NULL);
		}
		if (r)
			relay_stop(r, NULL);
		vox_link_free(a);
		vox_link_free(b);
		if (got < n && max / 2 >= 1024)
			max /= 2;
	}
	close(g.lr);
	close(g.lb);
	int64_t ms = vox_now_ms() - t0;
	printf("arq: tcp sealed rate %.0e: %.2f MB in %lld ms, goodput %.2f MB/s; %u sessions, "
	       "%u ended by a bad MAC (%llu caught), %u handshakes failed; frames at last %u\n",
	       rate, (double)bytes / 1e6, (long long)ms, (double)bytes / 1e3 / (double)(ms + 1),
	       sessions, failures, (unsigned long long)bad_mac, hs_fail, max);
	assert_int_equal(got, n);
	assert_true(bad_mac >= failures);
	if (rate >= 1e-4)
		assert_true(failures + hs_fail > 0);
}

static void test_arq_tcp_sealed_at_1e5(void **state)
{
	(void)state;
	tcp_run(1e-5, 24, 4096, 16384);
}

static void test_arq_tcp_sealed_at_1e4(void **state)
{
	(void)state;
	tcp_run(1e-4, 24, 1024, 4096);
}


/*
 * An insecure uart peer that restarts begins again at seq 0 with a new
 * epoch: the end that kept its link syncs to it (arq.h), and frames both
 * ways after the restart, and those sent while it was down, are delivered
 * once each, in order.
 */
static void test_arq_a_restarted_peer_is_synced_and_nothing_lost_or_doubled(void **state)
{
	struct vox_link_opts ob = { .node = 2, .timeout_ms = tms(5000) };
	struct vox_link *a, *b;
	struct relay *r = uart_pair(&a, &b, 0, SEED);
	struct vox_link_stats sa, sb;
	struct vox_msg q = { .type = VOX_MSG_QUIT }, got;
	struct vox_link_msg raw;
	int keep;
	(void)state;

	for (uint32_t i = 0; i < 5; i++)
		msg_through(a, b, 2, i);
	for (uint32_t i = 0; i < 3; i++)
		msg_through(b, a, 0, 100 + i);
	/* b's board restarts: its link goes, the line (the pty's end) stays */
	keep = dup(vox_link_fd(b));
	assert_true(keep >= 0);
	vox_link_free(b);
	/* a goes on sending meanwhile: two frames nobody reads */
	for (uint32_t i = 5; i < 7; i++) {
		q.u.request.request = i;
		assert_int_equal(vox_link_send_msg(a, 2, &q, tms(5000)), 0);
	}
	b = vox_uart_link(keep, &ob);
	assert_non_null(b);
	/* the two sent while b was down come first, then the rest, once each */
	for (uint32_t i = 5; i < 7; i++) {
		assert_int_equal(vox_link_recv_msg(b, &raw, &got, tms(8000)), 0);
		assert_int_equal(got.u.request.request, i);
	}
	for (uint32_t i = 7; i < 12; i++)
		msg_through(a, b, 2, i);
	for (uint32_t i = 0; i < 5; i++)   /* b's seq began again at 0 */
		msg_through(b, a, 0, 200 + i);
	/* nothing more is waiting on either end: no frame came twice */
	assert_int_equal(vox_link_recv_msg(b, &raw, &got, tms(300)), -ETIMEDOUT);
	assert_int_equal(vox_link_recv_msg(a, &raw, &got, tms(300)), -ETIMEDOUT);
	vox_link_stats(a, &sa);
	vox_link_stats(b, &sb);
	assert_int_equal(sa.arq.resyncs, 1);    /* a saw b's new epoch once */
	assert_int_equal(sb.arq.resyncs, 0);    /* b's first sync was a's */
	assert_true(sa.arq.syncs_in >= 2 && sb.arq.syncs_in >= 1);
	vox_link_free(a);
	vox_link_free(b);
	relay_stop(r, NULL);
}

static long sock_read(void *ctx, void *buf, size_t len, int timeout_ms)
{
	return vox_fd_read(*(int *)ctx, buf, len, timeout_ms, true);
}

static int sock_write(void *ctx, const void *buf, size_t len, int timeout_ms)
{
	return vox_fd_write(*(int *)ctx, buf, len, timeout_ms, true);
}

/* The receiver notes when it last heard the line, acks and noise alike (for liveness). */
static void test_arq_heard_moves_with_every_byte_read(void **state)
{
	int sv[2];
	(void)state;

	assert_int_equal(socketpair(AF_UNIX, SOCK_STREAM, 0, sv), 0);
	assert_int_equal(vox_fd_nonblock(sv[0]), 0);
	struct vox_frame_decoder *dec = vox_frame_decoder_new(0, true);
	struct vox_arq_cfg cfg = { .read = sock_read, .write = sock_write, .ctx = &sv[0], .dec = dec,
				   .max_payload = 4096, .write_timeout_ms = 1000, .start = true };
	struct vox_arq *a = vox_arq_new(&cfg);
	assert_non_null(a);
	int64_t t0 = vox_arq_heard_ms(a);
	struct timespec ts = { 0, 30000000 };
	nanosleep(&ts, NULL);
	assert_int_equal(vox_arq_heard_ms(a), t0);   /* silence: nothing heard */
	assert_int_equal(write(sv[1], "\x01\x02noise", 7), 7);
	int64_t end = vox_now_ms() + tms(2000);
	while (vox_arq_heard_ms(a) == t0 && vox_now_ms() < end)
		nanosleep(&ts, NULL);
	assert_true(vox_arq_heard_ms(a) > t0);
	vox_arq_free(a, 0);
	vox_frame_decoder_free(dec);
	close(sv[0]);
	close(sv[1]);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_arq_ack_layout_round_trips),
		cmocka_unit_test(test_arq_sync_layout_round_trips),
		cmocka_unit_test(test_arq_heard_moves_with_every_byte_read),
		cmocka_unit_test(test_arq_clean_line_delivers_everything_both_ways),
		cmocka_unit_test(test_arq_lost_acks_are_resent_and_applied_once),
		cmocka_unit_test(test_arq_lost_frames_are_resent_in_order),
		cmocka_unit_test(test_arq_window_bounds_what_is_in_flight),
		cmocka_unit_test(test_arq_a_restarted_peer_is_synced_and_nothing_lost_or_doubled),
		cmocka_unit_test(test_arq_uart_insecure_at_1e5),
		cmocka_unit_test(test_arq_uart_insecure_at_1e4),
		cmocka_unit_test(test_arq_uart_sealed_at_1e5),
		cmocka_unit_test(test_arq_uart_sealed_at_1e4),
		cmocka_unit_test(test_arq_tcp_sealed_at_1e5),
		cmocka_unit_test(test_arq_tcp_sealed_at_1e4),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
