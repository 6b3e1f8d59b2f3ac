/* Tests for firmware/link/chunk.c: large objects in bounded chunks. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "common/alloc.h"
#include "link/chunk.h"

static const struct vox_frame_hdr hdr = { .tag = 2, .type = 0x30, .src = 4, .flags = VOX_FLAG_CHUNK };

/* Chunk @i of @obj (@len bytes) in pieces of @piece; *@buf receives header + piece. */
static struct vox_chunk chunk_of(const uint8_t *obj, size_t len, size_t piece, uint32_t i,
				 uint32_t transfer)
{
	struct vox_chunk c = { .transfer = transfer, .index = i,
			       .total = vox_chunk_count(len, piece), .len = (uint32_t)len,
			       .crc = (uint32_t)crc32(0, obj, (uInt)len) };
	size_t off = (size_t)i * piece;

	c.piece = obj + off;
	c.piece_len = (uint32_t)(len - off < piece ? len - off : piece);
	return c;
}

static void test_chunk_reassembles_objects_of_edge_lengths(void **state)
{
	static const size_t piece = 100;
	static const size_t lens[] = { 0, 1, 99, 100, 101, 305, 1000 };
	uint8_t obj[1000];
	(void)state;

	for (size_t i = 0; i < sizeof(obj); i++)
		obj[i] = (uint8_t)(i ^ 0x5a);
	struct vox_reasm *r = vox_reasm_new(4096);
	for (size_t k = 0; k < sizeof(lens) / sizeof(lens[0]); k++) {
		size_t len = lens[k];
		uint32_t total = vox_chunk_count(len, piece);
		struct vox_object o = { 0 };
		for (uint32_t i = 0; i < total; i++) {
			struct vox_chunk c = chunk_of(obj, len, piece, i, (uint32_t)k);
			int rc = vox_reasm_add(r, &hdr, &c, &o);
			assert_int_equal(rc, i + 1 == total ? 1 : 0);
		}
		assert_int_equal(o.len, len);
		assert_int_equal(o.src, 4);
		assert_int_equal(o.type, 0x30);
		assert_int_equal(o.flags & VOX_FLAG_CHUNK, 0);
		if (len)
			assert_memory_equal(o.data, obj, len);
		vox_free(o.data);
		assert_int_equal(vox_reasm_pending(r, NULL), 0);
	}
	vox_reasm_free(r);
}

static void test_chunk_header_packs_and_parses(void **state)
{
	uint8_t buf[VOX_CHUNK_HDR + 3] = { 0 };
	struct vox_chunk c = { 7, 2, 3, 1000, 0xdeadbeef, NULL, 0 }, back;
	(void)state;

	vox_chunk_pack(&c, buf);
	assert_int_equal(vox_chunk_parse(buf, sizeof(buf), &back), 0);
	assert_int_equal(back.transfer, 7);
	assert_int_equal(back.index, 2);
	assert_int_equal(back.total, 3);
	assert_int_equal(back.len, 1000);
	assert_int_equal(back.crc, 0xdeadbeef);
	assert_int_equal(back.piece_len, 3);
	assert_int_equal(vox_chunk_parse(buf, VOX_CHUNK_HDR - 1, &back), -EBADMSG);
	c.index = 3;
	vox_chunk_pack(&c, buf);
	assert_int_equal(vox_chunk_parse(buf, sizeof(buf), &back), -EBADMSG);
}

static void test_chunk_drops_transfers_that_do_not_add_up(void **state)
{
	uint8_t obj[500];
	struct vox_object o;
	(void)state;

	memset(obj, 3, sizeof(obj));
	struct vox_reasm *r = vox_reasm_new(1000);
	/* out of order */
	struct vox_chunk c0 = chunk_of(obj, 500, 100, 0, 1), c2 = chunk_of(obj, 500, 100, 2, 1);
	assert_int_equal(vox_reasm_add(r, &hdr, &c0, &o), 0);
	assert_int_equal(vox_reasm_add(r, &hdr, &c2, &o), -EBADMSG);
	assert_int_equal(vox_reasm_pending(r, NULL), 0);
	/* a chunk of a transfer never begun */
	assert_int_equal(vox_reasm_add(r, &hdr, &c2, &o), -EBADMSG);
	/* total that does not match length and piece */
	struct vox_chunk lie = chunk_of(obj, 500, 100, 0, 2);
	lie.total = 9;
	assert_int_equal(vox_reasm_add(r, &hdr, &lie, &o), -EBADMSG);
	lie.total = 1;
	assert_int_equal(vox_reasm_add(r, &hdr, &lie, &o), -EBADMSG);
	/* wrong piece length in the middle */
	struct vox_chunk c1 = chunk_of(obj, 500, 100, 1, 3);
	c0 = chunk_of(obj, 500, 100, 0, 3);
	c1.piece_len = 99;
	assert_int_equal(vox_reasm_add(r, &hdr, &c0, &o), 0);
	assert_int_equal(vox_reasm_add(r, &hdr, &c1, &o), -EBADMSG);
	/* a wrong object CRC */
	for (uint32_t i = 0; i < 5; i++) {
		struct vox_chunk c = chunk_of(obj, 500, 100, i, 4);
		c.crc ^= 1;
		assert_int_equal(vox_reasm_add(r, &hdr, &c, &o), i == 4 ? -EBADMSG : 0);
	}
	assert_int_equal(vox_reasm_pending(r, NULL), 0);
	vox_reasm_free(r);
}

static void test_chunk_lying_object_lengths_are_refused_without_allocating(void **state)
{
	uint8_t piece[64] = { 0 };
	struct vox_object o;
	unsigned seed = 3;
	(void)state;

	struct vox_reasm *r = vox_reasm_new(1 << 20);
	unsigned long before = vox_alloc_count();
	for (int i = 0; i < 100000; i++) {
		struct vox_chunk c = { .transfer = (uint32_t)i, .index = 0, .total = 2,
				       .len = (1u << 20) + 1 + (uint32_t)rand_r(&seed),
				       .piece = piece, .piece_len = sizeof(piece) };
		assert_int_equal(vox_reasm_add(r, &hdr, &c, &o), -EMSGSIZE);
		/* and one that fits the limit but not its own pieces */
		c.len = 1000;
		assert_int_equal(vox_reasm_add(r, &hdr, &c, &o), -EBADMSG);
	}
	assert_int_equal(vox_alloc_count(), before);
	vox_reasm_free(r);
}

static void test_chunk_interleaved_senders_and_eviction(void **state)
{
	uint8_t a[300], b[300];
	struct vox_object o;
	struct vox_frame_hdr ha = hdr, hb = hdr;
	(void)state;

	memset(a, 'a', sizeof(a));
	memset(b, 'b', sizeof(b));
	hb.src = 5;
	struct vox_reasm *r = vox_reasm_new(2000);
	/* the same transfer id from two senders, interleaved */
	for (uint32_t i = 0; i < 3; i++) {
		struct vox_chunk ca = chunk_of(a, 300, 100, i, 1), cb = chunk_of(b, 300, 100, i, 1);
		assert_int_equal(vox_reasm_add(r, &ha, &ca, &o), i == 2);
		if (i == 2) {
			assert_int_equal(o.src, 4);
			assert_memory_equal(o.data, a, 300);
			vox_free(o.data);
		}
		assert_int_equal(vox_reasm_add(r, &hb, &cb, &o), i == 2);
		if (i == 2) {
			assert_int_equal(o.src, 5);
			assert_memory_equal(o.data, b, 300);
			vox_free(o.data);
		}
	}
	/* more unfinished transfers than slots: the oldest give way */
	for (uint32_t t = 0; t < VOX_CHUNK_SLOTS + 2; t++) {
		struct vox_chunk c = chunk_of(a, 300, 100, 0, 10 + t);
		assert_int_equal(vox_reasm_add(r, &ha, &c, &o), 0);
	}
	size_t bytes;
	assert_int_equal(vox_reasm_pending(r, &bytes), VOX_CHUNK_SLOTS);
	assert_int_equal(bytes, VOX_CHUNK_SLOTS * 300);
	/* the budget: a big object pushes the others out */
	struct vox_chunk big = chunk_of(a, 300, 100, 0, 99);
	big.len = 1900;
	big.total = 19;
	assert_int_equal(vox_reasm_add(r, &ha, &big, &o), 0);
	assert_int_equal(vox_reasm_pending(r, &bytes), 1);
	assert_int_equal(bytes, 1900);
	vox_reasm_free(r);
}

static void test_chunk_reasm_fails_cleanly_without_memory(void **state)
{
	uint8_t obj[300] = { 0 };
	struct vox_object o;
	(void)state;

	assert_null(vox_reasm_new(0));
	struct vox_reasm *r = vox_reasm_new(1000);
	struct vox_chunk c = chunk_of(obj, 300, 100, 0, 1);
	vox_alloc_fail_after(1);
	assert_int_equal(vox_reasm_add(r, &hdr, &c, &o), -ENOMEM);
	vox_alloc_fail_after(0);
	assert_int_equal(vox_reasm_pending(r, NULL), 0);
	vox_reasm_free(r);
	vox_alloc_fail_after(1);
	assert_null(vox_reasm_new(10));
	vox_alloc_fail_after(0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_chunk_reassembles_objects_of_edge_lengths),
		cmocka_unit_test(test_chunk_header_packs_and_parses),
		cmocka_unit_test(test_chunk_drops_transfers_that_do_not_add_up),
		cmocka_unit_test(test_chunk_lying_object_lengths_are_refused_without_allocating),
		cmocka_unit_test(test_chunk_interleaved_senders_and_eviction),
		cmocka_unit_test(test_chunk_reasm_fails_cleanly_without_memory),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
