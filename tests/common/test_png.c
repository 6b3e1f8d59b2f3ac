/*
 * test_png.c - PNG writers and reader: round trips, the kinds the reader
 * refuses, damaged files, allocation failures, and that libpng stays quiet
 * on stderr.  Reference files of other kinds are made with libpng directly.
 * Each test gets its own directory under /tmp, removed afterwards.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dirent.h>
#include <fcntl.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "common/alloc.h"
#include "support/fixture.h"
#include "common/error.h"
#include "common/lut.h"
#include "common/png.h"

/* A w*h picture that compresses badly (so a cut file loses image data). */
static uint8_t *pattern(uint32_t w, uint32_t h)
{
	uint8_t *p = malloc((size_t)w * h);
	uint32_t s = 12345;

	assert_non_null(p);
	for (size_t i = 0; i < (size_t)w * h; i++) {
		s = s * 1103515245u + 12345u;
		p[i] = (uint8_t)(s >> 23);
	}
	return p;
}

/* Write a PNG of any kind with libpng itself; @rows holds h rows of rowbytes each. */
static void libpng_write(const char *path, uint32_t w, uint32_t h, int depth, int type,
			 int interlace, const uint8_t *data, size_t rowbytes)
{
	static const png_color palette[2] = { { 0, 0, 0 }, { 255, 255, 255 } };
	png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
	png_infop info = png_create_info_struct(png);
	png_bytep *rows = malloc(h * sizeof(*rows));
	FILE *fp = fopen(path, "wb");

	assert_non_null(png);
	assert_non_null(info);
	assert_non_null(rows);
	assert_non_null(fp);
	if (setjmp(png_jmpbuf(png)))
		fail_msg("libpng could not write the reference file %s", path);
	png_init_io(png, fp);
	png_set_IHDR(png, info, w, h, depth, type, interlace, PNG_COMPRESSION_TYPE_DEFAULT,
		     PNG_FILTER_TYPE_DEFAULT);
	if (type == PNG_COLOR_TYPE_PALETTE)
		png_set_PLTE(png, info, palette, 2);
	for (uint32_t y = 0; y < h; y++)
		rows[y] = (png_bytep)data + y * rowbytes;
	png_set_rows(png, info, rows);
	png_write_png(png, info, PNG_TRANSFORM_IDENTITY, NULL);
	png_destroy_write_struct(&png, &info);
	fclose(fp);
	free(rows);
}

static void put_be32(uint8_t *p, uint32_t v)
{
	p[0] = (uint8_t)(v >> 24);
	p[1] = (uint8_t)(v >> 16);
	p[2] = (uint8_t)(v >> 8);
	p[3] = (uint8_t)v;
}

/* Append chunk @type with @len bytes of @data at @out; a wrong CRC if @bad_crc.  Returns its size. */
static size_t put_chunk(uint8_t *out, const char *type, const uint8_t *data, uint32_t len,
			int bad_crc)
{
	uLong crc;

	put_be32(out, len);
	memcpy(out + 4, type, 4);
	if (len)
		memcpy(out + 8, data, len);
	crc = crc32(0L, out + 4, 4 + len);
	put_be32(out + 8 + len, (uint32_t)crc ^ (bad_crc ? 1u : 0u));
	return 12 + len;
}

/* Read must fail with @code and a message naming the file, leaving the outputs alone. */
static void expect_read_fails(const char *path, int code, const char *words)
{
	uint8_t *pix = (uint8_t *)&pix;
	uint32_t w = 77, h = 88;
	unsigned ch = 99;
	struct vox_err err = { 0 };

	assert_int_equal(vox_png_read(path, &pix, &w, &h, &ch, &err), code);
	assert_int_equal(err.code, code);
	assert_non_null(strstr(err.msg, path));
	if (words && !strstr(err.msg, words))
		fail_msg("message '%s' lacks '%s'", err.msg, words);
	assert_ptr_equal(pix, (uint8_t *)&pix);
	assert_int_equal(w, 77);
	assert_int_equal(h, 88);
	assert_int_equal(ch, 99);
}

/* ---- round trips -------------------------------------------------------- */

static void test_png_write_grey_round_trips(void **state)
{
	uint8_t *in = pattern(37, 11), *out = NULL;
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	uint32_t w, h;
	unsigned ch;

	fx_path(state, "grey.png", path);
	assert_int_equal(vox_png_write_grey(path, in, 37, 11, &err), 0);
	assert_int_equal(vox_png_read(path, &out, &w, &h, &ch, &err), 0);
	assert_int_equal(w, 37);
	assert_int_equal(h, 11);
	assert_int_equal(ch, 1);
	assert_memory_equal(in, out, 37 * 11);
	assert_int_equal(fx_count_files(state), 1);
	vox_free(out);
	free(in);
}

static void test_png_write_one_pixel_and_wide_images_round_trip(void **state)
{
	static const uint32_t size[][2] = { { 1, 1 }, { 1, 300 }, { 3000, 2 } };
	struct vox_err err = { 0 };
	char path[PATH_LEN];

	fx_path(state, "shape.png", path);
	for (size_t k = 0; k < sizeof(size) / sizeof(size[0]); k++) {
		uint8_t *in = pattern(size[k][0], size[k][1]), *out = NULL;
		uint32_t w, h;
		unsigned ch;

		assert_int_equal(vox_png_write_grey(path, in, size[k][0], size[k][1], &err), 0);
		assert_int_equal(vox_png_read(path, &out, &w, &h, &ch, &err), 0);
		assert_int_equal(w, size[k][0]);
		assert_int_equal(h, size[k][1]);
		assert_memory_equal(in, out, (size_t)w * h);
		vox_free(out);
		free(in);
	}
}

static void test_png_write_lut_through_grey_writes_one_channel(void **state)
{
	uint8_t *in = pattern(20, 30), *out = NULL;
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	uint32_t w, h;
	unsigned ch;

	fx_path(state, "lut0.png", path);
	assert_int_equal(vox_png_write_lut(path, in, 20, 30, vox_lut_builtin(0), &err), 0);
	assert_int_equal(vox_png_read(path, &out, &w, &h, &ch, &err), 0);
	assert_int_equal(ch, 1);
	assert_memory_equal(in, out, 20 * 30);
	vox_free(out);

	assert_int_equal(vox_png_write_lut(path, in, 20, 30, NULL, &err), 0);
	assert_int_equal(vox_png_read(path, &out, &w, &h, &ch, &err), 0);
	assert_int_equal(ch, 1);
	assert_memory_equal(in, out, 20 * 30);
	vox_free(out);
	free(in);
}

static void test_png_write_lut_through_colour_round_trips_as_rgb(void **state)
{
	uint8_t *in = pattern(64, 40), *out = NULL;
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	uint32_t w, h;
	unsigned ch;

	fx_path(state, "rgb.png", path);
	for (unsigned n = 1; n < 4; n++) {
		const struct vox_lut *l = vox_lut_builtin(n);

		assert_int_equal(vox_png_write_lut(path, in, 64, 40, l, &err), 0);
		assert_int_equal(vox_png_read(path, &out, &w, &h, &ch, &err), 0);
		assert_int_equal(w, 64);
		assert_int_equal(h, 40);
		assert_int_equal(ch, 3);
		for (size_t i = 0; i < 64 * 40; i++) {
			assert_int_equal(out[3 * i], l->r[in[i]]);
			assert_int_equal(out[3 * i + 1], l->g[in[i]]);
			assert_int_equal(out[3 * i + 2], l->b[in[i]]);
		}
		vox_free(out);
	}
	free(in);
}

static void test_png_write_replaces_an_existing_file_and_leaves_no_temporary(void **state)
{
	uint8_t *in = pattern(8, 8), *out = NULL;
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	struct stat st;
	uint32_t w, h;
	unsigned ch;

	fx_path(state, "again.png", path);
	fx_write_file(path, (const uint8_t *)"not yet a png", 13);
	assert_int_equal(vox_png_write_grey(path, in, 8, 8, &err), 0);
	assert_int_equal(vox_png_read(path, &out, &w, &h, &ch, &err), 0);
	assert_memory_equal(in, out, 64);
	assert_int_equal(stat(path, &st), 0);
	assert_int_equal(st.st_mode & 0777, 0644);
	assert_int_equal(fx_count_files(state), 1);
	vox_free(out);
	free(in);
}

static void test_png_read_accepts_interlaced_grey_and_rgb(void **state)
{
	uint8_t *in = pattern(33 * 3, 17), *out = NULL;
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	uint32_t w, h;
	unsigned ch;

	fx_path(state, "adam7.png", path);
	libpng_write(path, 33, 17, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_ADAM7, in, 33 * 3);
	assert_int_equal(vox_png_read(path, &out, &w, &h, &ch, &err), 0);
	assert_int_equal(ch, 3);
	assert_memory_equal(in, out, 33 * 3 * 17);
	vox_free(out);

	libpng_write(path, 33 * 3, 17, 8, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_ADAM7, in, 33 * 3);
	assert_int_equal(vox_png_read(path, &out, &w, &h, &ch, &err), 0);
	assert_int_equal(ch, 1);
	assert_int_equal(w, 99);
	assert_memory_equal(in, out, 33 * 3 * 17);
	vox_free(out);
	free(in);
}

/* ---- refused writes ------------------------------------------------------ */

static void test_png_write_rejects_empty_and_oversized_images(void **state)
{
	uint8_t pix[4] = { 0 };
	struct vox_err err = { 0 };
	char path[PATH_LEN];

	fx_path(state, "bad.png", path);
	assert_int_equal(vox_png_write_grey(path, pix, 0, 4, &err), -EINVAL);
	assert_non_null(strstr(err.msg, path));
	assert_int_equal(vox_png_write_grey(path, pix, 4, 0, &err), -EINVAL);
	assert_int_equal(vox_png_write_grey(path, pix, VOX_PNG_DIM_MAX + 1, 1, &err), -EINVAL);
	assert_int_equal(vox_png_write_lut(path, pix, 1, VOX_PNG_DIM_MAX + 1, vox_lut_builtin(2),
					   &err), -EINVAL);
	assert_int_equal(vox_png_write_grey(path, NULL, 2, 2, &err), -EINVAL);
	assert_int_equal(fx_count_files(state), 0);
}

static void test_png_write_into_a_missing_directory_fails_cleanly(void **state)
{
	uint8_t pix[4] = { 1, 2, 3, 4 };
	struct vox_err err = { 0 };
	char path[PATH_LEN];

	fx_path(state, "missing/dir.png", path);
	assert_int_equal(vox_png_write_grey(path, pix, 2, 2, &err), -ENOENT);
	assert_non_null(strstr(err.msg, path));
	assert_int_equal(fx_count_files(state), 0);
}

static void test_png_write_fails_cleanly_at_every_allocation(void **state)
{
	uint8_t *in = pattern(50, 20);
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	unsigned long n;
	int ret;

	fx_path(state, "oom.png", path);
	for (int pass = 0; pass < 2; pass++) {
		const struct vox_lut *lut = vox_lut_builtin(pass ? 2 : 0);

		for (n = 1; n < 1000; n++) {
			vox_alloc_fail_after(n);
			ret = vox_png_write_lut(path, in, 50, 20, lut, &err);
			vox_alloc_fail_after(0);
			if (ret == 0)
				break;
			assert_int_equal(ret, -ENOMEM);
			assert_non_null(strstr(err.msg, path));
			assert_int_equal(fx_count_files(state), 0);
		}
		assert_int_equal(ret, 0);
		assert_true(n > 2);     /* libpng's own allocations were reached */
		assert_int_equal(unlink(path), 0);
	}
	free(in);
}

/* ---- refused reads ------------------------------------------------------- */

static void test_png_read_of_a_missing_file_is_enoent(void **state)
{
	char path[PATH_LEN];

	fx_path(state, "nothing.png", path);
	expect_read_fails(path, -ENOENT, NULL);
}

static void test_png_read_rejects_a_non_png_file(void **state)
{
	char path[PATH_LEN];

	fx_path(state, "text.png", path);
	fx_write_file(path, (const uint8_t *)"P5\n2 2\n255\nabcd", 15);
	expect_read_fails(path, -EPROTO, "not a PNG");
	fx_write_file(path, (const uint8_t *)"\x89PN", 3);
	expect_read_fails(path, -EPROTO, "not a PNG");
	fx_write_file(path, NULL, 0);
	expect_read_fails(path, -EPROTO, "not a PNG");
}

static void test_png_read_rejects_a_truncated_file(void **state)
{
	uint8_t *in = pattern(64, 64), *png;
	struct vox_err err = { 0 };
	char good[PATH_LEN], cut[PATH_LEN];
	size_t n;

	fx_path(state, "good.png", good);
	fx_path(state, "cut.png", cut);
	assert_int_equal(vox_png_write_grey(good, in, 64, 64, &err), 0);
	png = fx_read_file(good, &n);
	assert_true(n > 1000);
	/* inside IHDR, inside the image data, and just without IEND */
	const size_t at[] = { 20, 33, n / 2, n - 12, n - 1 };

	for (size_t k = 0; k < sizeof(at) / sizeof(at[0]); k++) {
		fx_write_file(cut, png, at[k]);
		expect_read_fails(cut, -EPROTO, NULL);
	}
	free(png);
	free(in);
}

static void test_png_read_rejects_corrupt_image_data(void **state)
{
	uint8_t *in = pattern(64, 64), *png;
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	size_t n;

	fx_path(state, "crc.png", path);
	assert_int_equal(vox_png_write_grey(path, in, 64, 64, &err), 0);
	png = fx_read_file(path, &n);
	png[n / 2] ^= 0x40;     /* inside IDAT: zlib or the CRC notices */
	fx_write_file(path, png, n);
	expect_read_fails(path, -EPROTO, NULL);
	png[n / 2] ^= 0x40;
	png[30] ^= 0x01;        /* IHDR's CRC */
	fx_write_file(path, png, n);
	expect_read_fails(path, -EPROTO, "CRC");
	free(png);
	free(in);
}

static void test_png_read_rejects_kinds_other_than_8_bit_grey_and_rgb(void **state)
{
	static const struct {
		int depth, type, bytes_per_px;
	} kind[] = {
		{ 16, PNG_COLOR_TYPE_GRAY, 2 },
		{ 16, PNG_COLOR_TYPE_RGB, 6 },
		{ 8, PNG_COLOR_TYPE_RGB_ALPHA, 4 },
		{ 8, PNG_COLOR_TYPE_GRAY_ALPHA, 2 },
		{ 8, PNG_COLOR_TYPE_PALETTE, 1 },
		{ 1, PNG_COLOR_TYPE_GRAY, 1 },
		{ 4, PNG_COLOR_TYPE_GRAY, 1 },
	};
	uint8_t data[8 * 8 * 6] = { 0 };
	char path[PATH_LEN];

	fx_path(state, "kind.png", path);
	for (size_t k = 0; k < sizeof(kind) / sizeof(kind[0]); k++) {
		libpng_write(path, 8, 8, kind[k].depth, kind[k].type, PNG_INTERLACE_NONE, data,
			     8 * (size_t)kind[k].bytes_per_px);
		expect_read_fails(path, -EINVAL, "unsupported PNG kind");
	}
}

static void test_png_read_rejects_huge_dimensions_before_allocating(void **state)
{
	uint8_t file[128], ihdr[13] = { 0 };
	char path[PATH_LEN];
	size_t n = 0;

	fx_path(state, "huge.png", path);
	memcpy(file, "\x89PNG\r\n\x1a\n", 8);
	n = 8;
	put_be32(ihdr, 100000);
	put_be32(ihdr + 4, 100000);
	ihdr[8] = 8;            /* bit depth */
	ihdr[9] = 0;            /* grey */
	n += put_chunk(file + n, "IHDR", ihdr, 13, 0);
	n += put_chunk(file + n, "IDAT", NULL, 0, 0);
	n += put_chunk(file + n, "IEND", NULL, 0, 0);
	fx_write_file(path, file, n);
	expect_read_fails(path, -EINVAL, "100000x100000");
}

static void test_png_read_fails_cleanly_at_every_allocation(void **state)
{
	uint8_t *in = pattern(40, 30), *out = NULL;
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	unsigned long n;
	uint32_t w, h;
	unsigned ch;
	int ret;

	fx_path(state, "oomread.png", path);
	assert_int_equal(vox_png_write_lut(path, in, 40, 30, vox_lut_builtin(3), &err), 0);
	for (n = 1; n < 1000; n++) {
		vox_alloc_fail_after(n);
		ret = vox_png_read(path, &out, &w, &h, &ch, &err);
		vox_alloc_fail_after(0);
		if (ret == 0)
			break;
		assert_int_equal(ret, -ENOMEM);
		assert_null(out);
		assert_non_null(strstr(err.msg, path));
	}
	assert_int_equal(ret, 0);
	assert_true(n > 2);
	assert_int_equal(ch, 3);
	vox_free(out);
	free(in);
}

/* ---- libpng stays quiet -------------------------------------------------- */

static void test_png_libpng_errors_and_warnings_never_reach_stderr(void **state)
{
	uint8_t *in = pattern(16, 16), *png, *odd, *out = NULL;
	struct vox_err err = { 0 };
	char path[PATH_LEN], log[PATH_LEN];
	size_t n, m;
	struct stat st;
	uint32_t w, h;
	unsigned ch;
	int saved, fd;

	fx_path(state, "warn.png", path);
	fx_path(state, "stderr.log", log);
	assert_int_equal(vox_png_write_grey(path, in, 16, 16, &err), 0);
	/* a tEXt chunk with a bad CRC after IHDR: libpng warns and skips it */
	png = fx_read_file(path, &n);
	odd = malloc(n + 64);
	assert_non_null(odd);
	memcpy(odd, png, 33);
	m = 33 + put_chunk(odd + 33, "tEXt", (const uint8_t *)"k\0vv", 4, 1);
	memcpy(odd + m, png + 33, n - 33);
	m += n - 33;

	fflush(stderr);
	saved = dup(2);
	fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0600);
	assert_true(saved >= 0 && fd >= 0);
	dup2(fd, 2);

	fx_write_file(path, odd, m);
	vox_err_clear(&err);
	assert_int_equal(vox_png_read(path, &out, &w, &h, &ch, &err), 0);
	assert_memory_equal(in, out, 256);
	vox_free(out);
	fx_write_file(path, odd, m - 20);                  /* and a fatal error */
	assert_int_equal(vox_png_read(path, &out, &w, &h, &ch, NULL), -EPROTO);

	fflush(stderr);
	dup2(saved, 2);
	close(saved);
	close(fd);
	assert_int_equal(stat(log, &st), 0);
	assert_int_equal(st.st_size, 0);
	assert_non_null(strstr(err.warn, path));
	assert_non_null(strstr(err.warn, "CRC"));
	free(odd);
	free(png);
	free(in);
}

int main(void)
{
#define T(f) cmocka_unit_test_setup_teardown(f, fx_setup, fx_teardown)
	const struct CMUnitTest tests[] = {
		T(test_png_write_grey_round_trips),
		T(test_png_write_one_pixel_and_wide_images_round_trip),
		T(test_png_write_lut_through_grey_writes_one_channel),
		T(test_png_write_lut_through_colour_round_trips_as_rgb),
		T(test_png_write_replaces_an_existing_file_and_leaves_no_temporary),
		T(test_png_read_accepts_interlaced_grey_and_rgb),
		T(test_png_write_rejects_empty_and_oversized_images),
		T(test_png_write_into_a_missing_directory_fails_cleanly),
		T(test_png_write_fails_cleanly_at_every_allocation),
		T(test_png_read_of_a_missing_file_is_enoent),
		T(test_png_read_rejects_a_non_png_file),
		T(test_png_read_rejects_a_truncated_file),
		T(test_png_read_rejects_corrupt_image_data),
		T(test_png_read_rejects_kinds_other_than_8_bit_grey_and_rgb),
		T(test_png_read_rejects_huge_dimensions_before_allocating),
		T(test_png_read_fails_cleanly_at_every_allocation),
		T(test_png_libpng_errors_and_warnings_never_reach_stderr),
	};
#undef T

	return cmocka_run_group_tests(tests, NULL, NULL);
}
