/* Tests for firmware/link/frame.c: the frame, its CRC and the resumable decoder. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "link/cobs.h"
#include "link/frame.h"
#include "link/message.h"

#define CAP (VOX_FRAME_MAX + VOX_FRAME_MAX / 254 + 16)

static uint8_t *scratch, *wire, *payload;

static int setup(void **state)
{
	(void)state;
	scratch = malloc(VOX_FRAME_MAX);
	wire = malloc(CAP * 2);
	payload = malloc(VOX_FRAME_PAYLOAD_MAX + 1);
	for (size_t i = 0; i <= VOX_FRAME_PAYLOAD_MAX; i++)
		payload[i] = (uint8_t)(i * 131u + (i >> 8));   /* zeros included */
	return 0;
}

static int teardown(void **state)
{
	(void)state;
	free(scratch);
	free(wire);
	free(payload);
	return 0;
}

static struct vox_frame_hdr hdr_for(uint16_t type, uint32_t len, uint32_t seq)
{
	return (struct vox_frame_hdr){ .tag = (uint8_t)(type >> 8), .type = (uint8_t)type,
				       .ttl = 3, .src = 7, .dst = 0x1234, .seq = seq, .len = len };
}

static size_t encode(const struct vox_frame_hdr *h, const uint8_t *p, bool stuffed, uint8_t *out)
{
	long n = vox_frame_encode(h, p, h->len, stuffed, scratch, out, CAP);

	assert_true(n > 0);
	return (size_t)n;
}

/* Feed @len bytes in pieces of @step (0: random 1..97); collect frames. */
static size_t feed_all(struct vox_frame_decoder *d, const uint8_t *in, size_t len, size_t step,
		       void (*on_frame)(const struct vox_frame *, void *), void *ctx, int *errors)
{
	size_t frames = 0, at = 0;
	unsigned seed = 1;

	while (at < len) {
		size_t k = step ? step : 1 + (size_t)(rand_r(&seed) % 97);
		if (k > len - at)
			k = len - at;
		size_t off = 0;
		while (off < k) {
			struct vox_frame f;
			size_t used;
			int rc = vox_frame_decoder_feed(d, in + at + off, k - off, &used, &f);
			assert_true(used <= k - off);
			off += used;
			if (rc == 1) {
				frames++;
				if (on_frame)
					on_frame(&f, ctx);
			} else if (rc < 0) {
				(*errors)++;
			} else {
				assert_int_equal(off, k);
			}
		}
		at += k;
	}
	return frames;
}

static void test_frame_round_trips_every_type_at_edge_lengths(void **state)
{
	static const uint32_t lens[] = { 0, 1, 254, 255, VOX_FRAME_PAYLOAD_MAX };
	uint16_t types[64];
	size_t nt = vox_msg_types(types, 64);
	(void)state;

	for (int stuffed = 0; stuffed < 2; stuffed++) {
		struct vox_frame_decoder *d = vox_frame_decoder_new(0, stuffed);
		assert_non_null(d);
		for (size_t t = 0; t < nt; t++) {
			for (size_t k = 0; k < sizeof(lens) / sizeof(lens[0]); k++) {
				struct vox_frame_hdr h = hdr_for(types[t], lens[k], (uint32_t)(t * 10 + k));
				size_t n = encode(&h, payload, stuffed, wire), used;
				struct vox_frame f;

				assert_true(n <= vox_frame_encoded_size(lens[k], stuffed));
				assert_int_equal(vox_frame_decoder_feed(d, wire, n, &used, &f), 1);
				assert_int_equal(used, n);
				assert_int_equal(f.hdr.version, VOX_PROTO_VERSION);
				assert_int_equal(f.hdr.tag, h.tag);
				assert_int_equal(f.hdr.type, h.type);
				assert_int_equal(f.hdr.ttl, 3);
				assert_int_equal(f.hdr.src, 7);
				assert_int_equal(f.hdr.dst, 0x1234);
				assert_int_equal(f.hdr.seq, h.seq);
				assert_int_equal(f.hdr.len, lens[k]);
				if (lens[k])
					assert_memory_equal(f.payload, payload, lens[k]);
			}
			/* maximum + 1: the encoder refuses it */
			struct vox_frame_hdr h = hdr_for(types[t], VOX_FRAME_PAYLOAD_MAX + 1, 0);
			assert_int_equal(vox_frame_encode(&h, payload, h.len, stuffed, scratch, wire,
							  CAP * 2), -EMSGSIZE);
		}
		assert_int_equal(vox_frame_decoder_stats(d)->frames, nt * 5);
		vox_frame_decoder_free(d);
	}
}

static void test_frame_decoder_refuses_a_header_announcing_max_plus_one(void **state)
{
	(void)state;
	for (int stuffed = 0; stuffed < 2; stuffed++) {
		struct vox_frame_decoder *d = vox_frame_decoder_new(0, stuffed);
		struct vox_frame_hdr h = hdr_for(VOX_MSG_PE_RENDER, 4, 1);
		uint8_t raw[64];
		long n0 = vox_frame_encode(&h, payload, 4, false, NULL, raw, sizeof(raw));
		size_t n = (size_t)n0, used;
		struct vox_frame f;

		vox_put32(raw + 16, VOX_FRAME_PAYLOAD_MAX + 1);
		if (stuffed) {
			wire[0] = 0;
			n = vox_cobs_encode(raw, VOX_FRAME_HDR + 4 + 4, wire + 1) + 1;
			wire[n++] = 0;
		} else {
			memcpy(wire, raw, n);
		}
		int rc = vox_frame_decoder_feed(d, wire, n, &used, &f);
		assert_int_equal(rc, -EMSGSIZE);
		vox_frame_decoder_free(d);
	}
}

struct collect {
	size_t n;
	uint32_t seq[256];
};

static void on_frame(const struct vox_frame *f, void *ctx)
{
	struct collect *c = ctx;

	/* payload i is i bytes of the pattern starting at seq */
	for (uint32_t i = 0; i < f->hdr.len; i++)
		assert_int_equal(f->payload[i], (uint8_t)(f->hdr.seq + i));
	c->seq[c->n++] = f->hdr.seq;
}

static size_t make_stream(bool stuffed, size_t nframes, uint8_t *out, size_t *offs)
{
	size_t at = 0;
	uint8_t p[2000];

	for (size_t i = 0; i < nframes; i++) {
		uint32_t len = (uint32_t)((i * 397) % 1500);
		for (uint32_t k = 0; k < len; k++)
			p[k] = (uint8_t)(i + k);
		struct vox_frame_hdr h = hdr_for(VOX_MSG_DATA_SLICE, len, (uint32_t)i);
		if (offs)
			offs[i] = at;
		at += encode(&h, p, stuffed, out + at);
	}
	if (offs)
		offs[nframes] = at;
	return at;
}

static void test_frame_decoder_takes_any_chunking_of_the_stream(void **state)
{
	uint8_t *stream = malloc(200 * 2100);
	(void)state;

	for (int stuffed = 0; stuffed < 2; stuffed++) {
		size_t len = make_stream(stuffed, 150, stream, NULL);
		static const size_t steps[] = { 1, 2, 3, 7, 64, 4096, 0 };
		for (size_t s = 0; s < sizeof(steps) / sizeof(steps[0]); s++) {
			struct vox_frame_decoder *d = vox_frame_decoder_new(2000, stuffed);
			struct collect c = { 0 };
			int errors = 0;
			assert_int_equal(feed_all(d, stream, len, steps[s], on_frame, &c, &errors), 150);
			assert_int_equal(errors, 0);
			for (size_t i = 0; i < c.n; i++)
				assert_int_equal(c.seq[i], i);
			vox_frame_decoder_free(d);
		}
	}
	free(stream);
}

/* Decode @in and return how many of frames 0..n-1 (by seq) arrived intact. */
static size_t decode_count(bool stuffed, const uint8_t *in, size_t len, struct collect *c,
			   int *errors)
{
	struct vox_frame_decoder *d = vox_frame_decoder_new(2000, stuffed);
	size_t n;

	memset(c, 0, sizeof(*c));
	*errors = 0;
	n = feed_all(d, in, len, 0, on_frame, c, errors);
	vox_frame_decoder_free(d);
	return n;
}

static void test_frame_decoder_resyncs_after_garbage_fake_delimiter_and_half_frame(void **state)
{
	uint8_t *good = malloc(20 * 2100), *bad = malloc(20 * 2100 + 4096);
	size_t offs[21];
	struct collect c;
	int errors;
	(void)state;

	for (int stuffed = 0; stuffed < 2; stuffed++) {
		size_t len = make_stream(stuffed, 20, good, offs), n = 0;
		/* garbage prefix (with a false 'V' 'X' start in it) */
		const uint8_t junk[] = { 0x56, 0x13, 0x56, 0x58, 0xff, 0x01, 0x56, 0x99, 7, 7, 7 };
		memcpy(bad, junk, sizeof(junk));
		n = sizeof(junk);
		/* frames 0..4 intact */
		memcpy(bad + n, good, offs[5]);
		n += offs[5];
		/* half of frame 5, then frame 6 onwards */
		size_t half = (offs[6] - offs[5]) / 2;
		memcpy(bad + n, good + offs[5], half);
		n += half;
		if (stuffed)
			bad[n++] = 0;   /* a serial line: the next frame begins after a delimiter */
		memcpy(bad + n, good + offs[6], offs[10] - offs[6]);
		n += offs[10] - offs[6];
		/* frame 10 with a fake delimiter in its middle (stuffed) or a byte lost (plain) */
		size_t f10 = offs[11] - offs[10], mid = f10 / 2;
		memcpy(bad + n, good + offs[10], f10);
		if (stuffed)
			bad[n + mid] = 0;
		else
			bad[n + mid] ^= 0x40;
		n += f10;
		memcpy(bad + n, good + offs[11], len - offs[11]);
		n += len - offs[11];

		size_t got = decode_count(stuffed, bad, n, &c, &errors);
		if (stuffed) {
			/* only the damaged frames 5 and 10 are lost */
			assert_int_equal(got, 18);
		} else {
			/* a plain stream after a half frame: that frame swallows part of
			 * the next, so at most one more is lost per damage; the garbage
			 * prefix costs nothing */
			assert_true(got >= 16);
			assert_int_equal(c.seq[0], 0);
		}
		for (size_t i = 0; i < c.n; i++)
			assert_true(c.seq[i] != 5 && c.seq[i] != 10);
		assert_true(c.seq[c.n - 1] == 19);
		assert_true(errors >= 1);
	}
	free(good);
	free(bad);
}

static void test_frame_every_corrupted_frame_is_rejected(void **state)
{
	uint8_t p[40], raw[128], frame[160], damaged[2600];
	(void)state;

	for (size_t i = 0; i < sizeof(p); i++)
		p[i] = (uint8_t)(i * 3);
	for (int stuffed = 0; stuffed < 2; stuffed++) {
		struct vox_frame_hdr h = hdr_for(VOX_MSG_MESSAGE, sizeof(p), 77);
		size_t n = encode(&h, p, stuffed, frame);
		/* every single-bit flip of the frame, followed by an intact frame */
		for (size_t bit = 0; bit < n * 8; bit++) {
			struct vox_frame_decoder *d = vox_frame_decoder_new(2000, stuffed);
			size_t m = 0, good = 0;
			memcpy(damaged, frame, n);
			damaged[bit / 8] ^= (uint8_t)(1u << (bit % 8));
			m = n;
			memcpy(damaged + m, frame, n);
			m += n;
			if (!stuffed) {
				/* a lying length may make the damaged frame swallow the next;
				 * fill up so the decoder always gets past it */
				memset(damaged + m, 0x33, 2100);
				m += 2100;
				memcpy(damaged + m, frame, n);
				m += n;
			}
			size_t at = 0;
			while (at < m) {
				struct vox_frame f;
				size_t used;
				int rc = vox_frame_decoder_feed(d, damaged + at, m - at, &used, &f);
				at += used;
				if (rc == 1) {
					/* never a frame that differs from the original */
					assert_int_equal(f.hdr.seq, 77);
					assert_int_equal(f.hdr.len, sizeof(p));
					assert_memory_equal(f.payload, p, sizeof(p));
					good++;
				}
				if (rc == 0)
					break;
			}
			/* the damaged copy is never delivered, an intact one always is */
			if (stuffed && good != 1)
				fail_msg("stuffed bit %zu of %zu: %zu good frames", bit, n * 8, good);
			else
				if (good < 1 || good > 2)
					fail_msg("bit %zu: %zu good frames", bit, good);
			vox_frame_decoder_free(d);
		}
	}
	(void)raw;
}

static void test_frame_crc_catches_random_damage(void **state)
{
	uint8_t p[300], frame[400];
	unsigned seed = 42;
	(void)state;

	for (size_t i = 0; i < sizeof(p); i++)
		p[i] = (uint8_t)rand_r(&seed);
	struct vox_frame_hdr h = hdr_for(VOX_MSG_DATA_IMAGE, sizeof(p), 5);
	size_t n = encode(&h, p, false, frame);
	struct vox_frame_decoder *d = vox_frame_decoder_new(2000, false);
	for (int trial = 0; trial < 2000; trial++) {
		uint8_t copy[400];
		memcpy(copy, frame, n);
		/* damage only payload and CRC bytes so the frame stays framed */
		int k = 1 + rand_r(&seed) % 8;
		for (int j = 0; j < k; j++)
			copy[VOX_FRAME_HDR + (size_t)rand_r(&seed) % (n - VOX_FRAME_HDR)] ^=
				(uint8_t)(1 + rand_r(&seed) % 255);
		if (memcmp(copy, frame, n) == 0)
			continue;
		struct vox_frame f;
		size_t used;
		assert_int_equal(vox_frame_decoder_feed(d, copy, n, &used, &f), -EBADMSG);
		assert_int_equal(used, n);
	}
	assert_true(vox_frame_decoder_stats(d)->bad_crc > 1900);
	vox_frame_decoder_free(d);
}

static void test_frame_flags_unknown_must_understand_drops_advisory_passes(void **state)
{
	uint8_t out[64];
	(void)state;

	struct vox_frame_decoder *d = vox_frame_decoder_new(0, false);
	struct vox_frame_hdr h = hdr_for(VOX_MSG_QUIT, 0, 1);
	struct vox_frame f;
	size_t used;

	h.flags = 0x80;
	long n = vox_frame_encode(&h, NULL, 0, false, NULL, out, sizeof(out));
	assert_int_equal(vox_frame_decoder_feed(d, out, (size_t)n, &used, &f), -EPROTO);
	h.flags = 0x08;
	n = vox_frame_encode(&h, NULL, 0, false, NULL, out, sizeof(out));
	assert_int_equal(vox_frame_decoder_feed(d, out, (size_t)n, &used, &f), 1);
	assert_int_equal(f.hdr.flags, 0x08);
	/* another protocol version */
	h.flags = 0;
	n = vox_frame_encode(&h, NULL, 0, false, NULL, out, sizeof(out));
	out[2] = 2;
	assert_int_equal(vox_frame_decoder_feed(d, out, (size_t)n, &used, &f), -EPROTO);
	assert_int_equal(vox_frame_decoder_stats(d)->bad_flags, 1);
	vox_frame_decoder_free(d);
}

static void test_frame_lying_lengths_are_rejected_without_allocating(void **state)
{
	uint8_t raw[VOX_FRAME_HDR + 8], st[64];
	(void)state;

	for (int stuffed = 0; stuffed < 2; stuffed++) {
		struct vox_frame_decoder *d = vox_frame_decoder_new(1024, stuffed);
		unsigned long before = vox_alloc_count();
		unsigned seed = 9;
		int rejected = 0;

		for (int i = 0; i < 100000; i++) {
			struct vox_frame_hdr h = hdr_for(VOX_MSG_DATA_SLICE, 0, (uint32_t)i);
			vox_frame_hdr_pack(&h, raw);
			/* anything from just above the limit to 4 GiB */
			vox_put32(raw + 16, 1025u + (uint32_t)rand_r(&seed) * 2u);
			const uint8_t *in = raw;
			size_t n = VOX_FRAME_HDR, used;
			if (stuffed) {
				st[0] = 0;
				n = vox_cobs_encode(raw, VOX_FRAME_HDR, st + 1) + 1;
				st[n++] = 0;
				in = st;
			}
			struct vox_frame f;
			size_t at = 0;
			while (at < n) {
				int rc = vox_frame_decoder_feed(d, in + at, n - at, &used, &f);
				at += used;
				assert_true(rc != 1);
				rejected += rc == -EMSGSIZE;
				if (rc == 0)
					break;
			}
		}
		assert_int_equal(vox_alloc_count(), before);
		/* (a plain stream may also refuse a "VX" inside a lying header) */
		assert_true(rejected >= 100000);
		vox_frame_decoder_free(d);
	}
}

static void test_frame_decoder_new_fails_cleanly(void **state)
{
	(void)state;
	assert_null(vox_frame_decoder_new(VOX_FRAME_PAYLOAD_MAX + 1, false));
	assert_int_equal(errno, EINVAL);
	for (unsigned long n = 1; n <= 2; n++) {
		vox_alloc_fail_after(n);
		struct vox_frame_decoder *d = vox_frame_decoder_new(0, true);
		vox_alloc_fail_after(0);
		assert_null(d);
		assert_int_equal(errno, ENOMEM);
	}
	vox_frame_decoder_free(NULL);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_frame_round_trips_every_type_at_edge_lengths),
		cmocka_unit_test(test_frame_decoder_refuses_a_header_announcing_max_plus_one),
		cmocka_unit_test(test_frame_decoder_takes_any_chunking_of_the_stream),
		cmocka_unit_test(test_frame_decoder_resyncs_after_garbage_fake_delimiter_and_half_frame),
		cmocka_unit_test(test_frame_every_corrupted_frame_is_rejected),
		cmocka_unit_test(test_frame_crc_catches_random_damage),
		cmocka_unit_test(test_frame_flags_unknown_must_understand_drops_advisory_passes),
		cmocka_unit_test(test_frame_lying_lengths_are_rejected_without_allocating),
		cmocka_unit_test(test_frame_decoder_new_fails_cleanly),
	};
	return cmocka_run_group_tests(tests, setup, teardown);
}
