/*
 * test_font.c - PSF1 and PSF2 fonts made here (plain and gzip'd) read back
 * bit for bit with their Unicode tables; truncated, corrupt and huge headers
 * refused with a clear error; the built-in font equals the console font file
 * it was generated from.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "common/alloc.h"
#include "support/fixture.h"
#include "tfg/font.h"

#define CONSOLE_FONT "/usr/share/consolefonts/Lat15-VGA16.psf.gz"

static void put32(uint8_t *p, uint32_t v)
{
	for (int i = 0; i < 4; i++)
		p[i] = (uint8_t)(v >> (8 * i));
}

/* PSF1, 256 glyphs of 8x@h; glyph g row r = g ^ (r * 37); table if @tab: 'A' and 0xe9 on glyph 5. */
static size_t make_psf1(uint8_t *buf, unsigned h, bool tab)
{
	size_t n = 4;

	buf[0] = 0x36;
	buf[1] = 0x04;
	buf[2] = tab ? 0x02 : 0x00;
	buf[3] = (uint8_t)h;
	for (unsigned g = 0; g < 256; g++)
		for (unsigned r = 0; r < h; r++)
			buf[n++] = (uint8_t)(g ^ (r * 37));
	if (tab) {
		for (unsigned g = 0; g < 256; g++) {
			if (g == 5) {
				/* 'A', then e-acute, then a sequence (e + combining acute) that must be ignored */
				static const uint8_t e[] = { 'A', 0, 0xe9, 0, 0xfe, 0xff, 'z', 0, 0x01, 0x03 };

				memcpy(buf + n, e, sizeof(e));
				n += sizeof(e);
			} else if (g == 63) {
				buf[n++] = '?';
				buf[n++] = 0;
			}
			buf[n++] = 0xff;
			buf[n++] = 0xff;
		}
	}
	return n;
}

/* PSF2, 3 glyphs of 10x12 (2 bytes a row), UTF-8 table: 'a' -> 0, U+00E9 -> 1, '?' -> 2. */
static size_t make_psf2(uint8_t *buf, bool tab)
{
	static const uint8_t table[] = { 'a', 0xff, 0xc3, 0xa9, 0xfe, 'b', 0xff, '?', 0xff };
	size_t n = 32;

	memset(buf, 0, 32);
	put32(buf, 0x864ab572u);
	put32(buf + 4, 0);
	put32(buf + 8, 32);
	put32(buf + 12, tab ? 1 : 0);
	put32(buf + 16, 3);
	put32(buf + 20, 24);
	put32(buf + 24, 12);
	put32(buf + 28, 10);
	for (unsigned i = 0; i < 3 * 24; i++)
		buf[n++] = (uint8_t)(i * 11 + 3);
	if (tab) {
		memcpy(buf + n, table, sizeof(table));
		n += sizeof(table);
	}
	return n;
}

static void test_font_psf1_glyph_bits_come_from_the_file(void **state)
{
	uint8_t buf[8192];
	size_t n = make_psf1(buf, 16, false);
	struct vox_err err = { 0 };
	struct vox_font *f = vox_font_parse(buf, n, "t.psf", &err);

	(void)state;
	assert_non_null(f);
	assert_int_equal(vox_font_width(f), 8);
	assert_int_equal(vox_font_height(f), 16);
	assert_int_equal(vox_font_count(f), 256);
	for (unsigned g = 0; g < 256; g++)
		for (unsigned r = 0; r < 16; r++)
			for (unsigned x = 0; x < 8; x++)
				assert_int_equal(vox_font_bit(f, g, x, r),
						 ((g ^ (r * 37)) >> (7 - x)) & 1);
	assert_false(vox_font_bit(f, 256, 0, 0));
	assert_false(vox_font_bit(f, 0, 8, 0));
	assert_null(vox_font_glyph(f, 256));
	/* No table: byte c is glyph c. */
	assert_int_equal(vox_font_index(f, 'A'), 'A');
	assert_int_equal(vox_font_index(f, 0xe9), 0xe9);
	vox_font_free(f);
}

static void test_font_psf1_unicode_table_maps_latin1_and_ignores_sequences(void **state)
{
	uint8_t buf[8192];
	size_t n = make_psf1(buf, 14, true);
	struct vox_err err = { 0 };
	struct vox_font *f = vox_font_parse(buf, n, "t.psf", &err);

	(void)state;
	assert_non_null(f);
	assert_int_equal(vox_font_height(f), 14);
	assert_int_equal(vox_font_index(f, 'A'), 5);
	assert_int_equal(vox_font_index(f, 0xe9), 5);
	assert_int_equal(vox_font_index(f, '?'), 63);
	assert_int_equal(vox_font_index(f, 'z'), 63);    /* only in a sequence: shown as '?' */
	assert_int_equal(vox_font_index(f, 'B'), 63);
	vox_font_free(f);
}

static void test_font_psf2_wide_glyphs_and_utf8_table(void **state)
{
	uint8_t buf[256];
	size_t n = make_psf2(buf, true);
	struct vox_err err = { 0 };
	struct vox_font *f = vox_font_parse(buf, n, "t.psfu", &err);

	(void)state;
	assert_non_null(f);
	assert_int_equal(vox_font_width(f), 10);
	assert_int_equal(vox_font_height(f), 12);
	assert_int_equal(vox_font_count(f), 3);
	for (unsigned g = 0; g < 3; g++)
		for (unsigned r = 0; r < 12; r++)
			for (unsigned x = 0; x < 10; x++) {
				uint8_t byte = (uint8_t)((g * 24 + r * 2 + x / 8) * 11 + 3);

				assert_int_equal(vox_font_bit(f, g, x, r), (byte >> (7 - x % 8)) & 1);
			}
	assert_int_equal(vox_font_index(f, 'a'), 0);
	assert_int_equal(vox_font_index(f, 0xe9), 1);
	assert_int_equal(vox_font_index(f, 'b'), 2);     /* only in a sequence */
	assert_int_equal(vox_font_index(f, '?'), 2);
	vox_font_free(f);
}

static void write_gz(const char *path, const uint8_t *buf, size_t n)
{
	gzFile gz = gzopen(path, "wb9");

	assert_non_null(gz);
	assert_int_equal(gzwrite(gz, buf, (unsigned)n), (int)n);
	assert_int_equal(gzclose(gz), Z_OK);
}

static void test_font_load_reads_gzip_and_plain_files_alike(void **state)
{
	uint8_t buf[8192];
	size_t n = make_psf1(buf, 16, true);
	char plain[PATH_LEN], gz[PATH_LEN];
	struct vox_err err = { 0 };
	struct vox_font *a, *b;

	fx_path(state, "f.psf", plain);
	fx_path(state, "f.psf.gz", gz);
	fx_write_file(plain, buf, n);
	write_gz(gz, buf, n);
	a = vox_font_load(plain, &err);
	b = vox_font_load(gz, &err);
	assert_non_null(a);
	assert_non_null(b);
	assert_memory_equal(vox_font_glyph(a, 0), vox_font_glyph(b, 0), 256 * 16);
	assert_int_equal(vox_font_index(b, 'A'), 5);
	vox_font_free(a);
	vox_font_free(b);
}

/* Header errors are found before any allocation; table errors (@allocates) after. */
static void expect_error(const uint8_t *buf, size_t n, int code, const char *words, bool allocates)
{
	struct vox_err err = { 0 };
	unsigned long allocs = vox_alloc_count();

	errno = 0;
	assert_null(vox_font_parse(buf, n, "bad.psf", &err));
	assert_int_equal(errno, code);
	assert_non_null(strstr(err.msg, "bad.psf"));
	assert_non_null(strstr(err.msg, words));
	if (!allocates)
		assert_int_equal(vox_alloc_count(), allocs);
}

static void expect_parse_error(const uint8_t *buf, size_t n, int code, const char *words)
{
	expect_error(buf, n, code, words, false);
}

static void test_font_truncated_and_corrupt_headers_are_refused(void **state)
{
	uint8_t buf[8192];
	size_t n;

	(void)state;
	expect_parse_error((const uint8_t *)"", 0, EPROTO, "bad magic");
	expect_parse_error((const uint8_t *)"PK\3\4", 4, EPROTO, "bad magic");
	n = make_psf1(buf, 16, false);
	expect_parse_error(buf, 3, EPROTO, "PSF1 header truncated");
	expect_parse_error(buf, n - 1, EPROTO, "256 glyphs of 16 bytes");
	buf[3] = 0;
	expect_parse_error(buf, n, EINVAL, "glyph size 8x0");
	n = make_psf2(buf, false);
	expect_parse_error(buf, 20, EPROTO, "PSF2 header truncated");
	put32(buf + 4, 7);
	expect_parse_error(buf, n, EPROTO, "PSF2 version 7");
	n = make_psf2(buf, false);
	put32(buf + 8, 100000);
	expect_parse_error(buf, n, EPROTO, "header size 100000");
	n = make_psf2(buf, false);
	put32(buf + 20, 23);
	expect_parse_error(buf, n, EPROTO, "glyph size 23 bytes");
	n = make_psf2(buf, false);
	put32(buf + 28, 0);
	expect_parse_error(buf, n, EINVAL, "glyph size 0x12");
}

static void test_font_huge_glyph_counts_are_refused_without_allocating(void **state)
{
	uint8_t buf[256];
	size_t n;

	(void)state;
	n = make_psf2(buf, false);
	put32(buf + 16, 0x7fffffffu);
	expect_parse_error(buf, n, EINVAL, "glyph count 2147483647");
	put32(buf + 16, 0);
	expect_parse_error(buf, n, EINVAL, "glyph count 0");
	put32(buf + 16, 65536);               /* allowed count, but the data is not there */
	expect_parse_error(buf, n, EPROTO, "65536 glyphs of 24 bytes");
}

static void test_font_truncated_unicode_tables_are_refused(void **state)
{
	uint8_t buf[8192];
	size_t n = make_psf1(buf, 16, true);

	(void)state;
	expect_error(buf, n - 2, EPROTO, "Unicode table ends inside glyph 255", true);
	n = make_psf2(buf, true);
	expect_error(buf, n - 1, EPROTO, "Unicode table ends inside glyph 2", true);
}

static void test_font_load_refuses_missing_and_corrupt_gzip_files(void **state)
{
	uint8_t buf[8192], *gzbuf;
	size_t n = make_psf1(buf, 16, false), gn;
	char path[PATH_LEN], cut[PATH_LEN];
	struct vox_err err = { 0 };

	fx_path(state, "missing.psf.gz", path);
	errno = 0;
	assert_null(vox_font_load(path, &err));
	assert_int_equal(errno, ENOENT);
	assert_non_null(strstr(err.msg, path));

	fx_path(state, "whole.psf.gz", path);
	write_gz(path, buf, n);
	gzbuf = fx_read_file(path, &gn);
	fx_path(state, "cut.psf.gz", cut);
	fx_write_file(cut, gzbuf, gn / 2);
	free(gzbuf);
	errno = 0;
	assert_null(vox_font_load(cut, &err));
	assert_int_equal(errno, EPROTO);
	assert_non_null(strstr(err.msg, cut));
}

static void test_font_allocation_failures_are_reported(void **state)
{
	uint8_t buf[8192];
	size_t n = make_psf1(buf, 16, true);
	struct vox_err err = { 0 };

	(void)state;
	for (unsigned k = 1; k <= 2; k++) {
		vox_alloc_fail_after(k);
		errno = 0;
		assert_null(vox_font_parse(buf, n, "t.psf", &err));
		assert_int_equal(errno, ENOMEM);
		vox_alloc_fail_after(0);
	}
}

static void test_font_builtin_is_the_console_font_bit_for_bit(void **state)
{
	struct vox_err err = { 0 };
	const struct vox_font *b = vox_font_builtin();
	struct vox_font *f = vox_font_load(CONSOLE_FONT, &err);

	(void)state;
	if (!f)
		fail_msg("%s (installed by make deps: console-setup-linux): %s", CONSOLE_FONT, err.msg);
	assert_int_equal(vox_font_width(b), 8);
	assert_int_equal(vox_font_height(b), 16);
	assert_int_equal(vox_font_count(b), vox_font_count(f));
	assert_memory_equal(vox_font_glyph(b, 0), vox_font_glyph(f, 0), 16 * vox_font_count(f));
	for (unsigned c = 0; c < 256; c++)
		assert_int_equal(vox_font_index(b, (unsigned char)c), vox_font_index(f, (unsigned char)c));
	/* 'A' of a VGA font: the top rows blank, a filled row where the bar is. */
	assert_int_equal(vox_font_glyph(b, vox_font_index(b, 'A'))[0], 0);
	vox_font_free(f);
	vox_font_free(b);          /* a no-op for the built-in font */
	assert_int_equal(vox_font_width(vox_font_builtin()), 8);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_font_psf1_glyph_bits_come_from_the_file),
		cmocka_unit_test(test_font_psf1_unicode_table_maps_latin1_and_ignores_sequences),
		cmocka_unit_test(test_font_psf2_wide_glyphs_and_utf8_table),
		cmocka_unit_test_setup_teardown(test_font_load_reads_gzip_and_plain_files_alike,
						fx_setup, fx_teardown),
		cmocka_unit_test(test_font_truncated_and_corrupt_headers_are_refused),
		cmocka_unit_test(test_font_huge_glyph_counts_are_refused_without_allocating),
		cmocka_unit_test(test_font_truncated_unicode_tables_are_refused),
		cmocka_unit_test_setup_teardown(test_font_load_refuses_missing_and_corrupt_gzip_files,
						fx_setup, fx_teardown),
		cmocka_unit_test(test_font_allocation_failures_are_reported),
		cmocka_unit_test(test_font_builtin_is_the_console_font_bit_for_bit),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
