/* Tests for firmware/link/link.c over the in-board pair (firmware/link/pair.c). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <pthread.h>
#include <stdatomic.h>
#include <sys/socket.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "common/alloc.h"
#include "link/chunk.h"
#include "link/compress.h"
#include "link/fdio.h"
#include "link/pair.h"

static int scale(void)
{
	const char *s = getenv("VOX_TIME_SCALE");
	int v = s ? atoi(s) : 1;

	return v < 1 ? 1 : v;
}

static void pair(struct vox_link *e[2], bool compress)
{
	struct vox_link_opts a = { .node = 0, .compress = compress, .timeout_ms = 2000 * scale() };
	struct vox_link_opts b = { .node = 1, .compress = compress, .timeout_ms = 2000 * scale() };

	assert_int_equal(vox_pair_new(&a, &b, e), 0);
	assert_string_equal(vox_link_kind(e[0]), "pair");
}

static void test_link_carries_messages_both_ways(void **state)
{
	struct vox_link *e[2];
	struct vox_msg m = { .type = VOX_MSG_MESSAGE }, back;
	struct vox_link_msg raw;
	(void)state;

	pair(e, false);
	memcpy(m.u.text.sender, "root", 4);
	m.u.text.text = "hello node";
	m.u.text.len = 10;
	assert_int_equal(vox_link_send_msg(e[0], 1, &m, -1), 0);
	assert_int_equal(vox_link_recv_msg(e[1], &raw, &back, -1), 0);
	assert_int_equal(raw.src, 0);
	assert_int_equal(raw.dst, 1);
	assert_int_equal(back.type, VOX_MSG_MESSAGE);
	assert_memory_equal(back.u.text.text, "hello node", 10);
	m.type = VOX_MSG_QUIT;
	m.u.request = (struct vox_msg_request){ 5, 0 };
	assert_int_equal(vox_link_send_msg(e[1], 0, &m, -1), 0);
	assert_int_equal(vox_link_recv_msg(e[0], &raw, &back, -1), 0);
	assert_int_equal(back.type, VOX_MSG_QUIT);
	assert_int_equal(back.u.request.request, 5);
	assert_int_equal(raw.src, 1);
	vox_link_free(e[0]);
	vox_link_free(e[1]);
}

struct edge_send {
	struct vox_link *l;
	const uint8_t *p;
	int rc;
};

static const size_t edge_lens[] = { 0, 1, 254, 255, VOX_FRAME_PAYLOAD_MAX, VOX_FRAME_PAYLOAD_MAX + 1 };

static void *edge_sender(void *arg)
{
	struct edge_send *s = arg;
	uint16_t types[64];
	size_t nt = vox_msg_types(types, 64);

	for (size_t t = 0; t < nt && !s->rc; t++)
		for (size_t k = 0; k < 6 && !s->rc; k++) {
			struct vox_link_msg m = { .type = types[t], .src = 0, .dst = (uint16_t)t,
						  .payload = s->p + t, .len = edge_lens[k] };
			s->rc = vox_link_send(s->l, &m, -1);
		}
	return NULL;
}

/* Every message type as a raw object of 0, 1, 254, 255, max and max+1 bytes (chunked). */
static void link_edge_lengths(struct vox_link *tx, struct vox_link *rx)
{
	uint16_t types[64];
	size_t nt = vox_msg_types(types, 64);
	uint8_t *p = malloc(VOX_FRAME_PAYLOAD_MAX + 64);
	struct edge_send s = { tx, p, 0 };
	pthread_t th;

	for (size_t i = 0; i < VOX_FRAME_PAYLOAD_MAX + 64; i++)
		p[i] = (uint8_t)(i * 7);
	pthread_create(&th, NULL, edge_sender, &s);
	for (size_t t = 0; t < nt; t++)
		for (size_t k = 0; k < 6; k++) {
			struct vox_link_msg got;
			assert_int_equal(vox_link_recv(rx, &got, -1), 0);
			assert_int_equal(got.type, types[t]);
			assert_int_equal(got.dst, t);
			assert_int_equal(got.len, edge_lens[k]);
			if (got.len)
				assert_memory_equal(got.payload, p + t, got.len);
		}
	pthread_join(th, NULL);
	assert_int_equal(s.rc, 0);
	free(p);
}

static void test_link_every_type_at_edge_lengths(void **state)
{
	struct vox_link *e[2];
	struct vox_link_stats st;
	(void)state;

	pair(e, false);
	link_edge_lengths(e[0], e[1]);
	vox_link_stats(e[1], &st);
	/* max+1 is the only length that needs two frames */
	uint16_t types[64];
	size_t nt = vox_msg_types(types, 64);
	assert_int_equal(st.frames_in, nt * 7);
	assert_int_equal(st.objects_in, nt * 6);
	vox_link_free(e[0]);
	vox_link_free(e[1]);
}

static void test_link_routes_to_a_node_that_is_not_a_neighbour(void **state)
{
	struct vox_link *ab[2], *bc[2];
	struct vox_link_opts a = { .node = 1 }, b = { .node = 2 }, c = { .node = 3 };
	struct vox_msg m = { .type = VOX_MSG_PE_SEND_SLICE }, got;
	struct vox_link_msg raw;
	(void)state;

	/* a chain 1 - 2 - 3: node 1 asks node 3 for a halo slice through node 2 */
	assert_int_equal(vox_pair_new(&a, &b, ab), 0);
	assert_int_equal(vox_pair_new(&b, &c, bc), 0);
	m.u.request = (struct vox_msg_request){ 21, 15 };
	assert_int_equal(vox_link_send_msg(ab[0], 3, &m, -1), 0);
	assert_int_equal(vox_link_recv(ab[1], &raw, -1), 0);
	assert_int_equal(raw.dst, 3);
	assert_int_not_equal(raw.dst, vox_link_node(ab[1]));
	assert_int_equal(raw.ttl, VOX_TTL_DEFAULT);
	assert_int_equal(vox_link_forward(bc[0], &raw, -1), 0);
	assert_int_equal(vox_link_recv_msg(bc[1], &raw, &got, -1), 0);
	assert_int_equal(raw.src, 1);      /* the originator, so the reply finds its way back */
	assert_int_equal(raw.dst, 3);
	assert_int_equal(raw.ttl, VOX_TTL_DEFAULT - 1);
	assert_int_equal(got.u.request.request, 21);
	assert_int_equal(got.u.request.arg, 15);
	/* a used-up ttl is not forwarded */
	raw.ttl = 1;
	assert_int_equal(vox_link_forward(bc[1], &raw, -1), -ELOOP);
	vox_link_free(ab[0]);
	vox_link_free(ab[1]);
	vox_link_free(bc[0]);
	vox_link_free(bc[1]);
}

struct big_send {
	struct vox_link *l;
	const uint8_t *p;
	size_t len;
	int rc;
};

static void *big_sender(void *arg)
{
	struct big_send *b = arg;
	struct vox_link_msg m = { .type = VOX_MSG_DATA_SLICE, .src = 0, .dst = 9, .payload = b->p,
				  .len = b->len };

	b->rc = vox_link_send(b->l, &m, -1);
	return NULL;
}

static void test_link_chunks_and_compresses_large_objects(void **state)
{
	size_t len = 3u << 20;   /* 3 MiB: 48 chunks */
	uint8_t *obj = malloc(len);
	(void)state;

	for (int compress = 0; compress < 2; compress++) {
		struct vox_link *e[2];
		struct vox_link_msg got;
		struct vox_link_stats st;
		pthread_t t;
		/* sparse: mostly zeros with a few bright spots, like a CLSM slice */
		memset(obj, 0, len);
		for (size_t i = 0; i < len; i += 997)
			obj[i] = (uint8_t)(i >> 4);
		pair(e, compress);
		struct big_send b = { e[0], obj, len, -1 };
		pthread_create(&t, NULL, big_sender, &b);
		assert_int_equal(vox_link_recv(e[1], &got, -1), 0);
		pthread_join(t, NULL);
		assert_int_equal(b.rc, 0);
		assert_int_equal(got.len, len);
		assert_int_equal(got.dst, 9);
		assert_int_equal(got.type, VOX_MSG_DATA_SLICE);
		assert_memory_equal(got.payload, obj, len);
		vox_link_stats(e[0], &st);
		if (compress)
			assert_true(st.bytes_out < len / 4);
		else
			assert_int_equal(st.frames_out, vox_chunk_count(len, VOX_CHUNK_PIECE_MAX));
		vox_link_free(e[0]);
		vox_link_free(e[1]);
	}
	free(obj);
}

#define WRITERS 4
#define PER_WRITER 30
#define OBJ_LEN (150 * 1024)

struct writer {
	struct vox_link *l;
	int id, rc;
};

static void *writer_main(void *arg)
{
	struct writer *w = arg;
	uint8_t *buf = malloc(OBJ_LEN);

	for (int i = 0; i < PER_WRITER && !w->rc; i++) {
		memset(buf, w->id * 16 + i % 16, OBJ_LEN);
		buf[0] = (uint8_t)w->id;
		buf[1] = (uint8_t)i;
		struct vox_link_msg m = { .type = VOX_MSG_DATA_IMAGE, .src = (uint16_t)(10 + w->id),
					  .dst = 0, .payload = buf, .len = OBJ_LEN };
		w->rc = vox_link_send(w->l, &m, -1);
	}
	free(buf);
	return NULL;
}

static void test_link_writers_sharing_a_link_never_interleave_frames(void **state)
{
	struct vox_link *e[2];
	pthread_t t[WRITERS];
	struct writer w[WRITERS];
	int next[WRITERS] = { 0 };
	(void)state;

	pair(e, false);
	for (int i = 0; i < WRITERS; i++) {
		w[i] = (struct writer){ e[0], i, 0 };
		pthread_create(&t[i], NULL, writer_main, &w[i]);
	}
	/* read the raw stream: chunks of one transfer must come back to back */
	struct vox_frame_decoder *d = vox_frame_decoder_new(0, false);
	int fd = vox_link_fd(e[1]), objects = 0;
	uint32_t cur_transfer = 0, cur_next = 0;
	uint8_t buf[8192];
	while (objects < WRITERS * PER_WRITER) {
		long n = vox_fd_read(fd, buf, sizeof(buf), 5000 * scale(), true);
		assert_true(n > 0);
		size_t at = 0;
		while (at < (size_t)n) {
			struct vox_frame f;
			size_t used;
			int rc = vox_frame_decoder_feed(d, buf + at, (size_t)n - at, &used, &f);
			at += used;
			assert_true(rc >= 0);
			if (rc == 0)
				break;
			struct vox_chunk c;
			assert_true(f.hdr.flags & VOX_FLAG_CHUNK);
			assert_int_equal(vox_chunk_parse(f.payload, f.hdr.len, &c), 0);
			if (c.index == 0) {
				assert_int_equal(cur_next, 0);   /* the previous object was complete */
				cur_transfer = c.transfer;
				int id = c.piece[0], i = c.piece[1];
				assert_int_equal(f.hdr.src, 10 + id);
				assert_int_equal(i, next[id]++);   /* each writer's order holds */
			} else {
				assert_int_equal(c.transfer, cur_transfer);
				assert_int_equal(c.index, cur_next);
			}
			cur_next = c.index + 1 == c.total ? 0 : c.index + 1;
			if (cur_next == 0)
				objects++;
		}
	}
	for (int i = 0; i < WRITERS; i++) {
		pthread_join(t[i], NULL);
		assert_int_equal(w[i].rc, 0);
	}
	vox_frame_decoder_free(d);
	vox_link_free(e[0]);
	vox_link_free(e[1]);
}

static void test_link_dead_peer_gives_econnreset_never_sigpipe(void **state)
{
	struct vox_link *e[2];
	struct vox_link_msg m = { .type = VOX_MSG_QUIT, .payload = (const uint8_t *)"\0\0\0\0\0\0\0\0",
				  .len = 8 };
	struct vox_link_msg got;
	(void)state;

	pair(e, false);
	vox_link_free(e[1]);
	assert_int_equal(vox_link_send(e[0], &m, -1), -ECONNRESET);
	/* broken from now on, at once */
	assert_int_equal(vox_link_send(e[0], &m, -1), -ECONNRESET);
	assert_int_equal(vox_link_recv(e[0], &got, 100), -ECONNRESET);
	vox_link_free(e[0]);

	/* a peer that vanishes mid-frame: the half frame is dropped, not returned */
	pair(e, false);
	uint8_t frame[64];
	struct vox_frame_hdr h = { .tag = 5, .type = 1, .len = 8 };
	long n = vox_frame_encode(&h, frame + 40, 8, false, NULL, frame, 40);
	assert_int_equal(n, 32);
	assert_int_equal(write(vox_link_fd(e[1]), frame, 20), 20);
	vox_link_free(e[1]);
	assert_int_equal(vox_link_recv(e[0], &got, 1000 * scale()), -ECONNRESET);
	vox_link_free(e[0]);
}

static void test_link_silent_peer_times_out(void **state)
{
	struct vox_link *e[2];
	struct vox_link_msg got;
	(void)state;

	pair(e, false);
	int64_t t0 = vox_now_ms();
	assert_int_equal(vox_link_recv(e[0], &got, 50), -ETIMEDOUT);
	assert_true(vox_now_ms() - t0 >= 45);
	assert_int_equal(vox_link_recv(e[0], &got, 0), -ETIMEDOUT);
	/* a writer whose peer never reads: the socket buffer fills, the send times out */
	size_t len = 64u << 20;
	uint8_t *big = calloc(1, len);
	struct vox_link_msg m = { .type = VOX_MSG_DATA_SLICE, .payload = big, .len = len };
	assert_int_equal(vox_link_send(e[0], &m, 100 * scale()), -ETIMEDOUT);
	free(big);
	vox_link_free(e[0]);
	vox_link_free(e[1]);
}

static void on_signal(int sig)
{
	(void)sig;
}

struct reader {
	struct vox_link *l;
	int rc;
	struct vox_link_msg got;
	atomic_int started;
};

static void *reader_main(void *arg)
{
	struct reader *r = arg;

	atomic_store(&r->started, 1);
	r->rc = vox_link_recv(r->l, &r->got, 5000 * scale());
	return NULL;
}

static void test_link_signals_interrupting_a_wait_are_retried(void **state)
{
	struct vox_link *e[2];
	struct sigaction sa = { .sa_handler = on_signal }, old;
	struct reader r = { 0 };
	pthread_t t;
	(void)state;

	sigemptyset(&sa.sa_mask);
	sa.sa_flags = 0;     /* no SA_RESTART: poll() and read() see EINTR */
	assert_int_equal(sigaction(SIGUSR1, &sa, &old), 0);
	pair(e, false);
	r.l = e[1];
	pthread_create(&t, NULL, reader_main, &r);
	while (!atomic_load(&r.started))
		usleep(1000);
	for (int i = 0; i < 20; i++) {
		pthread_kill(t, SIGUSR1);
		usleep(2000);
	}
	uint8_t p[300];
	memset(p, 0x11, sizeof(p));
	struct vox_link_msg m = { .type = VOX_MSG_DATA_SLICE, .payload = p, .len = sizeof(p) };
	assert_int_equal(vox_link_send(e[0], &m, -1), 0);
	pthread_join(t, NULL);
	assert_int_equal(r.rc, 0);
	assert_int_equal(r.got.len, sizeof(p));
	assert_memory_equal(r.got.payload, p, sizeof(p));
	sigaction(SIGUSR1, &old, NULL);
	vox_link_free(e[0]);
	vox_link_free(e[1]);
}

static void test_link_short_writes_through_a_small_socket_buffer(void **state)
{
	struct vox_link *e[2];
	int small = 4096;
	size_t len = 1u << 20;
	uint8_t *obj = malloc(len);
	struct vox_link_msg got;
	pthread_t t;
	(void)state;

	pair(e, false);
	/* every write() is short: the pair holds only a few KB */
	setsockopt(vox_link_fd(e[0]), SOL_SOCKET, SO_SNDBUF, &small, sizeof(small));
	setsockopt(vox_link_fd(e[1]), SOL_SOCKET, SO_RCVBUF, &small, sizeof(small));
	for (size_t i = 0; i < len; i++)
		obj[i] = (uint8_t)(i * 17 + (i >> 12));
	struct big_send b = { e[0], obj, len, -1 };
	pthread_create(&t, NULL, big_sender, &b);
	assert_int_equal(vox_link_recv(e[1], &got, -1), 0);
	pthread_join(t, NULL);
	assert_int_equal(b.rc, 0);
	assert_int_equal(got.len, len);
	assert_memory_equal(got.payload, obj, len);
	free(obj);
	vox_link_free(e[0]);
	vox_link_free(e[1]);
}

struct junk {
	int fd, count;
};

/* Write @count lying frames (announcing up to 4 GiB) as fast as the pair takes them. */
static void *junk_writer(void *arg)
{
	struct junk *j = arg;
	uint8_t buf[64 * (VOX_FRAME_HDR + VOX_CHUNK_HDR + 8)];
	unsigned seed = 11;
	int i = 0;

	while (i < j->count) {
		size_t n = 0;
		for (int k = 0; k < 64 && i < j->count; k++, i++) {
			uint8_t *f = buf + n;
			struct vox_frame_hdr h = { .tag = 4, .type = 1 };
			if (i % 2) {
				/* a frame header announcing more than the limit */
				h.len = VOX_FRAME_PAYLOAD_MAX + 1 + (uint32_t)rand_r(&seed);
				vox_frame_hdr_pack(&h, f);
				n += VOX_FRAME_HDR;
			} else {
				/* a good chunk frame announcing a 4 GiB object, or a compressed one */
				uint8_t p[VOX_CHUNK_HDR + 4];
				struct vox_chunk c = { .transfer = (uint32_t)i, .total = 70000,
						       .len = 0xfffffff0u };
				vox_chunk_pack(&c, p);
				vox_put32(p + VOX_CHUNK_HDR, 0xffffffffu);
				h.flags = i % 4 ? VOX_FLAG_CHUNK : VOX_FLAG_COMPRESSED;
				const uint8_t *pl = i % 4 ? p : p + VOX_CHUNK_HDR;
				size_t pn = i % 4 ? sizeof(p) : 4;
				h.len = (uint32_t)pn;
				n += (size_t)vox_frame_encode(&h, pl, pn, false, NULL, f, 128);
			}
		}
		if (vox_fd_write(j->fd, buf, n, 10000, true))
			break;
	}
	/* one good frame to end the run */
	struct vox_frame_hdr h = { .tag = 5, .type = 1, .len = 8 };
	uint8_t f[64], p[8] = { 0 };
	long n = vox_frame_encode(&h, p, 8, false, NULL, f, sizeof(f));
	vox_fd_write(j->fd, f, (size_t)n, 10000, true);
	return NULL;
}

static void test_link_lying_frames_are_rejected_without_allocating(void **state)
{
	struct vox_link *e[2];
	struct vox_link_msg got;
	struct vox_link_stats st;
	pthread_t t;
	(void)state;

	pair(e, false);
	struct junk j = { vox_link_fd(e[0]), 100000 };
	unsigned long before = vox_alloc_count();
	pthread_create(&t, NULL, junk_writer, &j);
	assert_int_equal(vox_link_recv(e[1], &got, 60000 * scale()), 0);
	unsigned long after = vox_alloc_count();
	pthread_join(t, NULL);
	assert_int_equal(got.type, VOX_MSG_QUIT);
	assert_int_equal(after, before);
	vox_link_stats(e[1], &st);
	/* a lying header may hold a "VX" of its own, refused in turn */
	assert_true(st.decoder.bad_header >= 50000);
	assert_int_equal(st.dropped, 50000);
	vox_link_free(e[0]);
	vox_link_free(e[1]);
}

struct hello_arg {
	struct vox_link *l;
	int rc;
	struct vox_msg_hello peer;
};

static void *hello_main(void *arg)
{
	struct hello_arg *h = arg;

	h->rc = vox_link_hello(h->l, VOX_ROLE_NODE, -1, &h->peer, NULL);
	return NULL;
}

static void test_link_hello_exchanges_version_node_and_limits(void **state)
{
	struct vox_link *e[2];
	struct vox_link_opts a = { .node = 0 }, b = { .node = 3, .max_payload = 1024 };
	struct vox_msg_hello peer;
	struct vox_err err = { 0 };
	pthread_t t;
	(void)state;

	assert_int_equal(vox_pair_new(&a, &b, e), 0);
	struct hello_arg h = { e[1], -1, { 0 } };
	pthread_create(&t, NULL, hello_main, &h);
	assert_int_equal(vox_link_hello(e[0], VOX_ROLE_ROOT, -1, &peer, &err), 0);
	pthread_join(t, NULL);
	assert_int_equal(h.rc, 0);
	assert_int_equal(peer.node, 3);
	assert_int_equal(peer.role, VOX_ROLE_NODE);
	assert_int_equal(peer.max_payload, 1024);
	assert_int_equal(h.peer.node, 0);
	assert_int_equal(h.peer.role, VOX_ROLE_ROOT);
	/* from now on e[0] chunks to the peer's 1024-byte limit */
	uint8_t obj[5000] = { 1 };
	struct vox_link_msg m = { .type = VOX_MSG_DATA_SLICE, .payload = obj, .len = sizeof(obj) },
			    got;
	struct vox_link_stats st;
	vox_link_stats(e[0], &st);
	uint64_t before = st.frames_out;
	assert_int_equal(vox_link_send(e[0], &m, -1), 0);
	assert_int_equal(vox_link_recv(e[1], &got, -1), 0);
	assert_int_equal(got.len, sizeof(obj));
	vox_link_stats(e[0], &st);
	assert_int_equal(st.frames_out - before, vox_chunk_count(5000, 1024 - VOX_CHUNK_HDR));
	/* a peer that starts with something else */
	struct vox_msg q = { .type = VOX_MSG_QUIT };
	assert_int_equal(vox_link_send_msg(e[1], 0, &q, -1), 0);
	assert_int_equal(vox_link_hello(e[0], VOX_ROLE_ROOT, -1, &peer, &err), -EPROTO);
	assert_non_null(strstr(err.msg, "quit"));
	vox_link_free(e[0]);
	vox_link_free(e[1]);
}

/* The downstream end of a hop (vox_link_hello_answer) sends nothing until the peer's hello. */
static void test_link_hello_answer_speaks_only_after_the_peer(void **state)
{
	struct vox_link *e[2];
	struct vox_msg_hello peer;
	struct vox_link_msg got;
	struct vox_err err = { 0 };
	pthread_t t;
	(void)state;

	pair(e, false);
	assert_int_equal(vox_link_hello_answer(e[1], VOX_ROLE_NODE, 50, &peer, &err), -ETIMEDOUT);
	assert_non_null(strstr(err.msg, "no hello from the peer"));
	assert_int_equal(vox_link_recv(e[0], &got, 50), -ETIMEDOUT);   /* nothing was said */
	struct hello_arg h = { e[0], -1, { 0 } };
	pthread_create(&t, NULL, hello_main, &h);
	assert_int_equal(vox_link_hello_answer(e[1], VOX_ROLE_NODE, -1, &peer, &err), 0);
	pthread_join(t, NULL);
	assert_int_equal(h.rc, 0);
	assert_int_equal(peer.version, VOX_HELLO_VERSION);
	assert_int_equal(h.peer.version, VOX_HELLO_VERSION);
	vox_link_free(e[0]);
	vox_link_free(e[1]);
}

static void test_link_never_compresses_towards_a_peer_without_zlib(void **state)
{
	struct vox_link *e[2];
	struct vox_msg h = { .type = VOX_MSG_HELLO };
	struct vox_link_stats st;
	struct vox_link_msg got;
	size_t len = 100000;
	uint8_t *obj = calloc(1, len);
	pthread_t t;
	(void)state;

	pair(e, true);
	/* the peer's hello, sent by hand, announces no features */
	h.u.hello = (struct vox_msg_hello){ VOX_HELLO_VERSION, 1, VOX_ROLE_NODE, 65536, 0, 0 };
	assert_int_equal(vox_link_send_msg(e[1], 0, &h, -1), 0);
	assert_int_equal(vox_link_hello(e[0], VOX_ROLE_ROOT, -1, NULL, NULL), 0);
	assert_int_equal(vox_link_recv(e[1], &got, -1), 0);   /* e[0]'s hello */
	struct big_send b = { e[0], obj, len, -1 };
	pthread_create(&t, NULL, big_sender, &b);
	assert_int_equal(vox_link_recv(e[1], &got, -1), 0);
	pthread_join(t, NULL);
	assert_int_equal(got.len, len);
	vox_link_stats(e[0], &st);
	assert_true(st.bytes_out > len);   /* all zeros, yet sent as they are */
	free(obj);
	vox_link_free(e[0]);
	vox_link_free(e[1]);
}

static void test_link_hello_refuses_a_peer_of_another_version_naming_both(void **state)
{
	struct vox_link *e[2];
	struct vox_msg h = { .type = VOX_MSG_HELLO };
	struct vox_err err = { 0 };
	struct vox_link_msg got;
	char want[64];
	(void)state;

	/* a v1 peer: its hello parses, and is refused with both versions named */
	pair(e, false);
	assert_int_equal(vox_link_features(e[0]), 0);
	h.u.hello = (struct vox_msg_hello){ 1, 1, VOX_ROLE_NODE, 65536, VOX_FEATURE_ZLIB, 0 };
	assert_int_equal(vox_link_send_msg(e[1], 0, &h, -1), 0);
	assert_int_equal(vox_link_hello(e[0], VOX_ROLE_ROOT, -1, NULL, &err), -EPROTO);
	snprintf(want, sizeof(want), "protocol version 1, this end version %d", VOX_HELLO_VERSION);
	if (!strstr(err.msg, want))
		fail_msg("expected '%s' in '%s'", want, err.msg);
	assert_int_equal(vox_link_recv(e[1], &got, -1), 0);   /* e[0]'s hello */
	/* a later version is refused alike */
	h.u.hello.version = VOX_HELLO_VERSION + 1;
	assert_int_equal(vox_link_send_msg(e[1], 0, &h, -1), 0);
	assert_int_equal(vox_link_hello(e[0], VOX_ROLE_ROOT, -1, NULL, &err), -EPROTO);
	snprintf(want, sizeof(want), "version %d, this end version %d", VOX_HELLO_VERSION + 1,
		 VOX_HELLO_VERSION);
	assert_non_null(strstr(err.msg, want));
	assert_int_equal(vox_link_recv(e[1], &got, -1), 0);
	/* the same version: the features both announce are kept, unknown bits dropped */
	h.u.hello = (struct vox_msg_hello){ VOX_HELLO_VERSION, 1, VOX_ROLE_NODE, 65536,
					    VOX_FEATURE_ZLIB | 0x80000000u, 0 };
	assert_int_equal(vox_link_send_msg(e[1], 0, &h, -1), 0);
	assert_int_equal(vox_link_hello(e[0], VOX_ROLE_ROOT, -1, NULL, &err), 0);
	assert_int_equal(vox_link_features(e[0]), VOX_FEATURE_ZLIB);
	vox_link_free(e[0]);
	vox_link_free(e[1]);
}

static void test_link_compress_round_trips_and_refuses_lies(void **state)
{
	uint8_t in[4096], *z, *back;
	(void)state;

	for (size_t i = 0; i < sizeof(in); i++)
		in[i] = (uint8_t)(i % 64 == 0 ? i : 0);
	long n = vox_compress(in, sizeof(in), 6, &z);
	assert_true(n > 4 && n < 400);
	assert_int_equal(vox_decompress(z, (size_t)n, sizeof(in), &back), (long)sizeof(in));
	assert_memory_equal(back, in, sizeof(in));
	vox_free(back);
	unsigned long before = vox_alloc_count();
	assert_int_equal(vox_decompress(z, (size_t)n, sizeof(in) - 1, &back), -EMSGSIZE);
	assert_int_equal(vox_alloc_count(), before);
	/* a wrong announced length, a cut stream */
	vox_put32(z, sizeof(in) - 1);
	assert_int_equal(vox_decompress(z, (size_t)n, sizeof(in), &back), -EBADMSG);
	vox_put32(z, sizeof(in));
	assert_int_equal(vox_decompress(z, (size_t)n - 3, sizeof(in), &back), -EBADMSG);
	assert_int_equal(vox_decompress(z, 3, sizeof(in), &back), -EBADMSG);
	vox_free(z);
}

static void test_link_new_fails_cleanly_without_memory(void **state)
{
	struct vox_link *e[2];
	(void)state;

	for (unsigned long n = 1; n <= 14; n++) {
		vox_alloc_fail_after(n);
		int rc = vox_pair_new(NULL, NULL, e);
		vox_alloc_fail_after(0);
		if (rc == 0) {
			vox_link_free(e[0]);
			vox_link_free(e[1]);
			assert_true(n > 8);
			continue;
		}
		assert_int_equal(rc, -ENOMEM);
		assert_null(e[0]);
		assert_null(e[1]);
	}
	struct vox_link_opts bad = { .max_payload = 10 };
	assert_int_equal(vox_pair_new(&bad, NULL, e), -EINVAL);
	vox_link_free(NULL);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_link_carries_messages_both_ways),
		cmocka_unit_test(test_link_every_type_at_edge_lengths),
		cmocka_unit_test(test_link_routes_to_a_node_that_is_not_a_neighbour),
		cmocka_unit_test(test_link_chunks_and_compresses_large_objects),
		cmocka_unit_test(test_link_writers_sharing_a_link_never_interleave_frames),
		cmocka_unit_test(test_link_dead_peer_gives_econnreset_never_sigpipe),
		cmocka_unit_test(test_link_silent_peer_times_out),
		cmocka_unit_test(test_link_lying_frames_are_rejected_without_allocating),
		cmocka_unit_test(test_link_signals_interrupting_a_wait_are_retried),
		cmocka_unit_test(test_link_short_writes_through_a_small_socket_buffer),
		cmocka_unit_test(test_link_hello_exchanges_version_node_and_limits),
		cmocka_unit_test(test_link_hello_answer_speaks_only_after_the_peer),
		cmocka_unit_test(test_link_never_compresses_towards_a_peer_without_zlib),
		cmocka_unit_test(test_link_hello_refuses_a_peer_of_another_version_naming_both),
		cmocka_unit_test(test_link_compress_round_trips_and_refuses_lies),
		cmocka_unit_test(test_link_new_fails_cleanly_without_memory),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
