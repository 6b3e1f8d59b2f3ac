/* Tests for firmware/link/cobs.c: byte stuffing for serial lines. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "link/cobs.h"

static void roundtrip(const uint8_t *in, size_t len)
{
	uint8_t *st = malloc(vox_cobs_max(len)), *back = malloc(len + 1);
	size_t n = vox_cobs_encode(in, len, st);

	assert_true(n <= vox_cobs_max(len));
	assert_true(n >= len + 1);
	for (size_t i = 0; i < n; i++)
		assert_int_not_equal(st[i], VOX_COBS_DELIM);
	assert_int_equal(vox_cobs_decode(st, n, back), (int)len);
	if (len)
		assert_memory_equal(back, in, len);
	free(st);
	free(back);
}

static void test_cobs_stuffs_out_every_zero_at_block_edges(void **state)
{
	static const size_t lens[] = { 0, 1, 2, 253, 254, 255, 256, 507, 508, 509, 1000, 70000 };
	uint8_t *buf = malloc(70000);
	(void)state;

	for (size_t k = 0; k < sizeof(lens) / sizeof(lens[0]); k++) {
		size_t len = lens[k];
		memset(buf, 0xa5, len);         /* no zeros: full blocks */
		roundtrip(buf, len);
		memset(buf, 0, len);            /* only zeros */
		roundtrip(buf, len);
		for (size_t i = 0; i < len; i++) /* mixed, zeros at odd places */
			buf[i] = (uint8_t)((i * 7919u) % 5 == 0 ? 0 : i * 31u + 1);
		roundtrip(buf, len);
		if (len) {
			memset(buf, 1, len);
			buf[len - 1] = 0;       /* trailing zero */
			roundtrip(buf, len);
		}
	}
	free(buf);
}

static void test_cobs_overhead_is_one_byte_per_254(void **state)
{
	uint8_t in[254 * 4], out[vox_cobs_max(254 * 4)];
	(void)state;

	memset(in, 9, sizeof(in));
	assert_int_equal(vox_cobs_encode(in, sizeof(in), out), sizeof(in) + 5);
	assert_int_equal(vox_cobs_encode(in, 254, out), 256);
	assert_int_equal(vox_cobs_encode(in, 0, out), 1);
}

static void test_cobs_decode_rejects_a_delimiter_inside(void **state)
{
	const uint8_t bad[] = { 3, 1, 0, 2 };
	uint8_t out[4];
	(void)state;

	assert_int_equal(vox_cobs_decode(bad, sizeof(bad), out), -EBADMSG);
}

static void test_cobs_decoder_is_resumable_byte_by_byte(void **state)
{
	uint8_t in[600], st[vox_cobs_max(600)], out[600], tmp[2];
	struct vox_cobs c = { 0 };
	size_t n, o = 0;
	(void)state;

	for (size_t i = 0; i < sizeof(in); i++)
		in[i] = (uint8_t)(i % 300 == 17 ? 0 : i);
	n = vox_cobs_encode(in, sizeof(in), st);
	for (size_t i = 0; i < n; i++) {
		int k = vox_cobs_decode_byte(&c, st[i], tmp);
		for (int j = 0; j < k; j++)
			out[o++] = tmp[j];
	}
	assert_int_equal(o, sizeof(in));
	assert_memory_equal(out, in, sizeof(in));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_cobs_stuffs_out_every_zero_at_block_edges),
		cmocka_unit_test(test_cobs_overhead_is_one_byte_per_254),
		cmocka_unit_test(test_cobs_decode_rejects_a_delimiter_inside),
		cmocka_unit_test(test_cobs_decoder_is_resumable_byte_by_byte),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
