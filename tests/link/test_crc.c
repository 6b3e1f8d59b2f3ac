/* Tests for firmware/link/crc.c: zlib's CRC-32, in hardware where the CPU has it. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "link/crc.h"

static void test_crc_matches_the_check_value_of_crc32(void **state)
{
	(void)state;
	/* the standard check value of CRC-32/ISO-HDLC (zlib's) */
	assert_int_equal(vox_crc32(0, "123456789", 9), 0xcbf43926u);
	assert_int_equal(vox_crc32(0, "", 0), 0);
	assert_int_equal(vox_crc32(0x1234, "", 0), 0x1234);
}

static void test_crc_equals_zlib_at_every_length_and_alignment(void **state)
{
	enum { MAX = 300 };
	uint8_t *buf = malloc(MAX + 8);
	uint32_t seed = 7;
	(void)state;

	for (size_t i = 0; i < MAX + 8; i++) {
		seed = seed * 1103515245u + 12345u;
		buf[i] = (uint8_t)(seed >> 16);
	}
	for (size_t off = 0; off < 8; off++)
		for (size_t len = 0; len <= MAX; len++)
			assert_int_equal(vox_crc32(0, buf + off, len),
					 (uint32_t)crc32(0, buf + off, (uInt)len));
	free(buf);
}

static void test_crc_chains_like_zlib_across_pieces(void **state)
{
	enum { LEN = 70001 };
	uint8_t *buf = malloc(LEN);
	uint32_t whole, part;
	(void)state;

	for (size_t i = 0; i < LEN; i++)
		buf[i] = (uint8_t)(i * 31 + (i >> 8));
	whole = (uint32_t)crc32(0, buf, LEN);
	assert_int_equal(vox_crc32(0, buf, LEN), whole);
	part = vox_crc32(0, buf, 13);
	part = vox_crc32(part, buf + 13, 40000);
	part = vox_crc32(part, buf + 40013, LEN - 40013);
	assert_int_equal(part, whole);
	free(buf);
}

static void test_crc_names_its_implementation(void **state)
{
	const char *impl = vox_crc32_impl();
	(void)state;

	assert_true(strcmp(impl, "armv8-crc32") == 0 || strcmp(impl, "zlib") == 0);
#if !defined(__aarch64__)
	assert_string_equal(impl, "zlib");
#endif
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_crc_matches_the_check_value_of_crc32),
		cmocka_unit_test(test_crc_equals_zlib_at_every_length_and_alignment),
		cmocka_unit_test(test_crc_chains_like_zlib_across_pieces),
		cmocka_unit_test(test_crc_names_its_implementation),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
