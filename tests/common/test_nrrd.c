/*
 * test_nrrd.c - NRRD files (nrrd.c): the header written, every header and
 * data rejection path, the variants accepted.  Loaded through their spec
 * (a plain path), as the front ends load them.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "common/alloc.h"
#include "common/dataset.h"
#include "common/error.h"
#include "common/grid.h"
#include "common/nrrd.h"
#include "common/volume.h"
#include "support/fixture.h"
#include "support/volfile.h"

static void test_nrrd_save_writes_expected_nrrd_header(void **state)
{
	struct vox_volume *v = vf_pattern_volume(7, 5, 3, 9);
	static const char want[] =
		"NRRD0004\n# written by voxproc\ntype: uchar\ndimension: 3\nsizes: 7 5 3\n"
		"spacings: 1 1 1\nendian: little\nencoding: raw\n\n";
	char path[PATH_LEN];
	struct vox_err err;
	uint8_t *buf;
	size_t len;

	fx_path(state, "h.nrrd", path);
	vox_err_clear(&err);
	assert_int_equal(vox_dataset_save(v, path, false, &err), 0);
	buf = fx_read_file(path, &len);
	assert_int_equal(len, sizeof(want) - 1 + 105);
	assert_memory_equal(buf, want, sizeof(want) - 1);
	assert_memory_equal(buf + sizeof(want) - 1, v->dst, 105);
	free(buf);

	fx_path(state, "h.nrrd.gz", path);
	assert_int_equal(vox_dataset_save(v, path, false, &err), 0);
	buf = fx_read_file(path, &len);
	buf[len] = '\0';
	assert_non_null(strstr((char *)buf, "encoding: gzip\n\n\x1f\x8b"));
	free(buf);
	vox_volume_free(v);
}

static void nrrd_expect(void **state, const char *header, const void *data, size_t n, int code,
			bool no_alloc)
{
	char path[PATH_LEN];

	fx_path(state, "vol.nrrd", path);
	vf_write_nrrd(path, header, data, n);
	vf_expect_load_error(path, code, path, no_alloc);
}

static void test_nrrd_load_rejects_nrrd_types_we_do_not_read(void **state)
{
	uint8_t data[384] = { 0 };
	struct vox_err err;
	struct vox_volume *v = NULL;
	char path[PATH_LEN];

	nrrd_expect(state, "NRRD0004\ntype: long long\ndimension: 3\nsizes: 4 4 3\n"
		    "endian: little\nencoding: raw\n", data, 384, -EINVAL, true);
	fx_path(state, "vol.nrrd", path);
	vox_err_clear(&err);
	assert_int_equal(vox_dataset_load(path, &v, &err), -EINVAL);
	vf_assert_msg_names(&err, "'long long'");
	nrrd_expect(state, "NRRD0004\ntype: block\ndimension: 3\nsizes: 4 4 3\nencoding: raw\n",
		    data, 48, -EINVAL, true);
	/* a type wider than a byte needs its byte order */
	nrrd_expect(state, "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 4 3\nencoding: raw\n",
		    data, 96, -EINVAL, true);
	vox_err_clear(&err);
	assert_int_equal(vox_dataset_load(path, &v, &err), -EINVAL);
	vf_assert_msg_names(&err, "endian");
}

static void test_nrrd_load_rejects_nrrd_dimension_2(void **state)
{
	uint8_t data[16] = { 0 };

	nrrd_expect(state, "NRRD0004\ntype: uchar\ndimension: 2\nsizes: 4 4\nencoding: raw\n",
		    data, 16, -EINVAL, true);
	nrrd_expect(state, "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 1 4 4 1\nencoding: raw\n",
		    data, 16, -EINVAL, true);
}

static void test_nrrd_load_reads_detached_data_and_names_a_missing_file(void **state)
{
	uint8_t data[48];
	char path[PATH_LEN], raw[PATH_LEN];
	struct vox_volume *v;
	struct vox_err err;

	vf_fill_pattern(data, 4, 4, 3, 4);
	fx_path(state, "vol.nhdr", path);
	vf_write_nrrd(path, VF_HDR_443 "encoding: raw\ndata file: missing.raw\n", NULL, 0);
	vf_expect_load_error(path, -ENOENT, "missing.raw", true);
	fx_path(state, "vol.raw", raw);
	vf_write_file(raw, data, sizeof(data), NULL, 0);
	vf_write_nrrd(path, VF_HDR_443 "encoding: raw\ndatafile: vol.raw\n", NULL, 0);
	v = vf_load_ok(path, &err);
	assert_memory_equal(v->src, data, sizeof(data));
	vox_volume_free(v);
	/* the data file must hold the data exactly */
	vf_write_file(raw, data, 40, NULL, 0);
	vf_expect_load_error(path, -EPROTO, raw, true);
	/* data after a detached header is not read, and lists of files are refused */
	vf_write_nrrd(path, VF_HDR_443 "encoding: raw\ndata file: LIST\n", NULL, 0);
	vf_expect_load_error(path, -EINVAL, path, true);
}

static void test_nrrd_load_rejects_nrrd_unknown_encodings(void **state)
{
	static const char *const enc[] = { "ascii", "text", "hex", "bzip2", "bz2", "zstd" };
	uint8_t data[48] = { 0 };

	for (size_t i = 0; i < sizeof(enc) / sizeof(enc[0]); i++) {
		char hdr[256];

		snprintf(hdr, sizeof(hdr), VF_HDR_443 "encoding: %s\n", enc[i]);
		nrrd_expect(state, hdr, data, sizeof(data), -EINVAL, true);
	}
}

static void test_nrrd_load_rejects_nrrd_missing_required_fields(void **state)
{
	static const char *const hdr[] = {
		"NRRD0004\ntype: uchar\ndimension: 3\nencoding: raw\n",        /* sizes */
		"NRRD0004\ndimension: 3\nsizes: 4 4 3\nencoding: raw\n",       /* type */
		"NRRD0004\ntype: uchar\nsizes: 4 4 3\nencoding: raw\n",        /* dimension */
		"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 3\n",         /* encoding */
	};
	static const char *const field[] = { "'sizes'", "'type'", "'dimension'", "'encoding'" };
	uint8_t data[48] = { 0 };
	char path[PATH_LEN];

	fx_path(state, "vol.nrrd", path);
	for (size_t i = 0; i < sizeof(hdr) / sizeof(hdr[0]); i++) {
		struct vox_volume *v = NULL;
		struct vox_err err;

		nrrd_expect(state, hdr[i], data, sizeof(data), -EINVAL, true);
		vox_err_clear(&err);
		assert_int_equal(vox_dataset_load(path, &v, &err), -EINVAL);
		vf_assert_msg_names(&err, field[i]);
	}
}

static void test_nrrd_load_rejects_nrrd_huge_sizes_without_allocating(void **state)
{
	uint8_t data[64] = { 0 };

	nrrd_expect(state, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4096 4096 4096\n"
		    "encoding: raw\n", data, sizeof(data), -EOVERFLOW, true);
	nrrd_expect(state, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4096 4096 4096\n"
		    "encoding: gzip\n", data, sizeof(data), -EOVERFLOW, true);
	nrrd_expect(state, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 0 4\n"
		    "encoding: raw\n", data, sizeof(data), -EINVAL, true);
	nrrd_expect(state, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4097\n"
		    "encoding: raw\n", data, sizeof(data), -EINVAL, true);
}

static void test_nrrd_load_rejects_nrrd_lying_sizes_without_allocating(void **state)
{
	uint8_t data[64] = { 0 };
	size_t len;
	uint8_t *gz = vf_gzip_bytes(data, sizeof(data), &len);

	nrrd_expect(state, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4096 4096 64\n"
		    "encoding: raw\n", data, sizeof(data), -EPROTO, true);
	nrrd_expect(state, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4096 4096 64\n"
		    "encoding: gzip\n", gz, len, -EPROTO, true);
	free(gz);
}

static void test_nrrd_load_rejects_nrrd_header_without_blank_line(void **state)
{
	nrrd_expect(state, VF_HDR_443 "encoding: raw", NULL, 0, -EPROTO, true);
	nrrd_expect(state, "NRRD0004", NULL, 0, -EPROTO, true);
}

static void test_nrrd_load_rejects_truncated_nrrd_header(void **state)
{
	static const char cut[] = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4";
	char path[PATH_LEN];

	fx_path(state, "vol.nrrd", path);
	vf_write_file(path, cut, sizeof(cut) - 1, NULL, 0);
	vf_expect_load_error(path, -EPROTO, path, true);
	vf_write_file(path, cut, 8, NULL, 0); /* magic without its newline */
	vf_expect_load_error(path, -EPROTO, path, true);
}

static void test_nrrd_load_rejects_garbage_file(void **state)
{
	uint8_t junk[3000];
	char path[PATH_LEN];

	vf_random_bytes(junk, sizeof(junk), 99);
	fx_path(state, "junk.nrrd", path);
	vf_write_file(path, junk, sizeof(junk), NULL, 0);
	vf_expect_load_error(path, -EINVAL, path, true);
	vf_write_file(path, "hello world\n", 12, NULL, 0);
	vf_expect_load_error(path, -EINVAL, path, true);
	vf_write_file(path, "NRRD", 4, NULL, 0);
	vf_expect_load_error(path, -EINVAL, path, true);
	vf_write_file(path, NULL, 0, NULL, 0);
	vf_expect_load_error(path, -EINVAL, path, true);
}

static void test_nrrd_load_rejects_whole_file_gzip_nrrd(void **state)
{
	static const char text[] = VF_HDR_443 "encoding: raw\n\n";
	size_t len;
	uint8_t *gz = vf_gzip_bytes((const uint8_t *)text, sizeof(text) - 1, &len);
	char path[PATH_LEN];

	fx_path(state, "vol.nrrd.gz", path);
	vf_write_file(path, gz, len, NULL, 0);
	vf_expect_load_error(path, -EINVAL, path, true);
	free(gz);
}

static void test_nrrd_load_rejects_nrrd_line_too_long(void **state)
{
	char hdr[2048];

	snprintf(hdr, sizeof(hdr), "NRRD0004\n# %01500d\n" VF_HDR_443 "encoding: raw\n", 0);
	nrrd_expect(state, hdr, NULL, 0, -EPROTO, true);
}

static void test_nrrd_load_rejects_nrrd_header_too_big(void **state)
{
	static const char line[] = "# padding padding padding padding padding padding\n";
	char path[PATH_LEN];
	FILE *f;

	fx_path(state, "vol.nrrd", path);
	f = fopen(path, "wb");
	assert_non_null(f);
	fputs("NRRD0004\n", f);
	for (int i = 0; i < 2000; i++)
		fputs(line, f);
	fputs(VF_HDR_443 "encoding: raw\n\n", f);
	assert_int_equal(fclose(f), 0);
	vf_expect_load_error(path, -EPROTO, path, true);
}

static void test_nrrd_load_rejects_malformed_nrrd_lines(void **state)
{
	static const char *const hdr[] = {
		VF_HDR_443 "encoding: raw\nno colon here\n",
		VF_HDR_443 "encoding: raw\n: value without field\n",
		VF_HDR_443 "encoding: raw\n \n",
	};

	for (size_t i = 0; i < sizeof(hdr) / sizeof(hdr[0]); i++)
		nrrd_expect(state, hdr[i], NULL, 0, -EPROTO, true);
}

static void test_nrrd_load_rejects_nrrd_bad_or_duplicate_fields(void **state)
{
	static const char *const hdr[] = {
		"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4\nencoding: raw\n",
		"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 3 1\nencoding: raw\n",
		"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 x\nencoding: raw\n",
		"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 -3\nencoding: raw\n",
		"NRRD0004\ntype: uchar\ndimension: three\nsizes: 4 4 3\nencoding: raw\n",
		VF_HDR_443 "sizes: 4 4 3\nencoding: raw\n",
		VF_HDR_443 "encoding: raw\nencoding: raw\n",
		VF_HDR_443 "type: uchar\nencoding: raw\n",
		VF_HDR_443 "encoding: raw\nbyte skip: -2\n",
		VF_HDR_443 "encoding: gzip\nbyte skip: 4\n",
		VF_HDR_443 "encoding: raw\nendian: middle\n",
		VF_HDR_443 "encoding: raw\nspacings: 1 0 1\n",
		VF_HDR_443 "encoding: raw\nspace directions: (1,0,0) (0,1 (0,0,1)\n",
		VF_HDR_443 "encoding: raw\nline skip: 1\n",
		"NRRD0006\ntype: uchar\ndimension: 3\nsizes: 4 4 3\nencoding: raw\n",
	};
	uint8_t data[48] = { 0 };

	for (size_t i = 0; i < sizeof(hdr) / sizeof(hdr[0]); i++)
		nrrd_expect(state, hdr[i], data, sizeof(data), -EINVAL, true);
}

static void test_nrrd_load_rejects_nrrd_raw_data_short_and_long(void **state)
{
	uint8_t data[49] = { 0 };

	nrrd_expect(state, VF_HDR_443 "encoding: raw\n", data, 47, -EPROTO, true);
	nrrd_expect(state, VF_HDR_443 "encoding: raw\n", data, 49, -EPROTO, true);
	nrrd_expect(state, VF_HDR_443 "encoding: raw\n", NULL, 0, -EPROTO, true);
}

static void test_nrrd_load_rejects_nrrd_bad_gzip_data(void **state)
{
	uint8_t data[48];
	size_t len;
	uint8_t *gz;

	vf_random_bytes(data, sizeof(data), 4);
	gz = vf_gzip_bytes(data, sizeof(data), &len);
	nrrd_expect(state, VF_HDR_443 "encoding: gzip\n", gz, len - 3, -EPROTO, false);
	nrrd_expect(state, VF_HDR_443 "encoding: gzip\n", data, sizeof(data), -EPROTO, false);
	gz[len / 2] ^= 0x10;
	nrrd_expect(state, VF_HDR_443 "encoding: gzip\n", gz, len, -EPROTO, false);
	free(gz);
	gz = vf_gzip_bytes(data, 47, &len);
	nrrd_expect(state, VF_HDR_443 "encoding: gzip\n", gz, len, -EPROTO, false);
	free(gz);
}

static void test_nrrd_load_resamples_anisotropic_spacing_to_cubic_voxels(void **state)
{
	uint8_t data[48];
	char path[PATH_LEN];
	struct vox_volume *v;
	struct vox_err err;

	vf_fill_pattern(data, 4, 4, 3, 1);
	fx_path(state, "vol.nrrd", path);
	vf_write_nrrd(path, VF_HDR_443 "encoding: raw\nspacings: 0.5 0.5 1\n", data, sizeof(data));
	v = vf_load_ok(path, &err);
	assert_string_equal(err.warn, "");
	assert_int_equal(v->dx, 4);
	assert_int_equal(v->dy, 4);
	assert_int_equal(v->dz, 6);
	for (int i = 0; i < 3; i++)
		assert_true(v->spacing[i] == 0.5);
	/* the new slices 0 and 5 hold the old edge slices 0 and 2 */
	assert_memory_equal(v->src, data, 16);
	assert_memory_equal(v->src + 5 * 16, data + 2 * 16, 16);
	vf_assert_spans(v);
	vox_volume_free(v);

	vf_write_nrrd(path, VF_HDR_443 "encoding: raw\nspace: left-posterior-superior\n"
		   "space directions: (2,0,0) (0,2,0) (0,0,2)\nspace units: \"mm\" \"mm\" \"mm\"\n",
		   data, sizeof(data));
	v = vf_load_ok(path, &err);
	assert_int_equal(v->dz, 3);
	assert_true(v->spacing[2] == 2.0);
	assert_string_equal(v->unit, "mm");
	assert_memory_equal(v->src, data, sizeof(data));
	vox_volume_free(v);
}

static void test_nrrd_load_accepts_nrrd_variants(void **state)
{
	static const char *const hdr[] = {
		"NRRD0001\r\ntype: unsigned char\r\ndimension: 3\r\nsizes: 4 4 3\r\n"
		"encoding: raw\r\n\r",
		"NRRD0005\n# a comment\ntype: uint8\ndimension: 3\nsizes:   4  4\t3  \n"
		"encoding: gz\nendian: big\nkinds: domain domain domain\ncontent: test\n"
		"spacings: 1 1 1\nsome key:=some value\n",
		"NRRD0004\ntype: uint8_t\ndimension: 3\nsizes: 4 4 3\nencoding: gzip\n"
		"space: left-posterior-superior\nspace directions: (1,0,0) (0,1,0) (0,0,1)\n"
		"space origin: (0,0,0)\nspacings: nan nan nan\nbyte skip: 0\n",
	};
	uint8_t data[48];
	size_t len;
	uint8_t *gz;
	char path[PATH_LEN];

	vf_fill_pattern(data, 4, 4, 3, 6);
	gz = vf_gzip_bytes(data, sizeof(data), &len);
	fx_path(state, "vol.nrrd", path);
	for (size_t i = 0; i < sizeof(hdr) / sizeof(hdr[0]); i++) {
		struct vox_volume *v;
		struct vox_err err;
		bool is_gz = strstr(hdr[i], "encoding: g") != NULL;

		vf_write_nrrd(path, hdr[i], is_gz ? gz : data, is_gz ? len : sizeof(data));
		v = vf_load_ok(path, &err);
		assert_string_equal(err.warn, "");
		assert_int_equal(v->dx, 4);
		assert_int_equal(v->dy, 4);
		assert_int_equal(v->dz, 3);
		assert_memory_equal(v->src, data, sizeof(data));
		vf_assert_spans(v);
		vox_volume_free(v);
	}
	free(gz);
}

/* Every sample type, both byte orders, raw and gzip, attached and detached. */
static void test_nrrd_reads_every_type_and_byte_order(void **state)
{
	static const struct {
		const char *type;
		enum vox_sample t;
	} types[] = {
		{ "short", VOX_SAMPLE_I16 }, { "ushort", VOX_SAMPLE_U16 }, { "int", VOX_SAMPLE_I32 },
		{ "float", VOX_SAMPLE_F32 }, { "signed char", VOX_SAMPLE_I8 },
		{ "uint", VOX_SAMPLE_U32 }, { "double", VOX_SAMPLE_F64 },
	};
	uint8_t native[48 * 8], swapped[48 * 8], *gz;
	char path[PATH_LEN], hdr[256];
	struct vox_err err;
	struct vox_grid g;
	size_t len;

	fx_path(state, "typed.nrrd", path);
	for (size_t i = 0; i < sizeof(types) / sizeof(types[0]); i++) {
		size_t k = vox_sample_size(types[i].t), n = 48 * k;

		vf_random_bytes(native, n, (uint32_t)i + 1);
		for (size_t j = 0; j < 48; j++)  /* keep floats finite: clear the top exponent bit */
			if (types[i].t == VOX_SAMPLE_F32 || types[i].t == VOX_SAMPLE_F64)
				native[j * k + k - 1] &= 0x3f;
		for (size_t j = 0; j < n; j++)
			swapped[j] = native[(j / k) * k + (k - 1 - j % k)];
		for (int big = 0; big < 2; big++)
			for (int z = 0; z < 2; z++) {
				snprintf(hdr, sizeof(hdr), "NRRD0004\ntype: %s\ndimension: 3\n"
					 "sizes: 4 4 3\nendian: %s\nencoding: %s\n", types[i].type,
					 big ? "big" : "little", z ? "gzip" : "raw");
				gz = vf_gzip_bytes(big ? swapped : native, n, &len);
				vf_write_nrrd(path, hdr, z ? gz : big ? swapped : native, z ? len : n);
				free(gz);
				vox_grid_init(&g);
				vox_err_clear(&err);
				if (vox_nrrd_read(path, &g, &err))
					fail_msg("%s: %s", types[i].type, err.msg);
				assert_int_equal(g.type, types[i].t);
				assert_memory_equal(g.data, native, n);
				vox_grid_release(&g);
			}
	}
}

static void test_nrrd_save_keeps_the_spacing_and_unit(void **state)
{
	struct vox_volume *v = vf_pattern_volume(5, 4, 3, 2), *back;
	char path[PATH_LEN];
	struct vox_err err;
	uint8_t *buf;
	size_t len;

	for (int i = 0; i < 3; i++)
		v->spacing[i] = 0.3125;
	snprintf(v->unit, sizeof(v->unit), "um");
	fx_path(state, "s.nrrd", path);
	vox_err_clear(&err);
	assert_int_equal(vox_dataset_save(v, path, false, &err), 0);
	buf = fx_read_file(path, &len);
	buf[len] = '\0';
	assert_non_null(strstr((char *)buf, "spacings: 0.3125 0.3125 0.3125\nunits: \"um\" \"um\" \"um\"\n"));
	free(buf);
	back = vf_load_ok(path, &err);
	assert_memory_equal(back->dst, v->dst, 60);
	assert_true(back->spacing[0] == 0.3125 && back->spacing[2] == 0.3125);
	assert_string_equal(back->unit, "um");
	vox_volume_free(back);
	vox_volume_free(v);
}

#define T(name) cmocka_unit_test_setup_teardown(name, fx_setup, fx_teardown)

int main(void)
{
	const struct CMUnitTest tests[] = {
		T(test_nrrd_save_writes_expected_nrrd_header),
		T(test_nrrd_load_rejects_nrrd_types_we_do_not_read),
		T(test_nrrd_load_rejects_nrrd_dimension_2),
		T(test_nrrd_load_reads_detached_data_and_names_a_missing_file),
		T(test_nrrd_load_rejects_nrrd_unknown_encodings),
		T(test_nrrd_load_rejects_nrrd_missing_required_fields),
		T(test_nrrd_load_rejects_nrrd_huge_sizes_without_allocating),
		T(test_nrrd_load_rejects_nrrd_lying_sizes_without_allocating),
		T(test_nrrd_load_rejects_nrrd_header_without_blank_line),
		T(test_nrrd_load_rejects_truncated_nrrd_header),
		T(test_nrrd_load_rejects_garbage_file),
		T(test_nrrd_load_rejects_whole_file_gzip_nrrd),
		T(test_nrrd_load_rejects_nrrd_line_too_long),
		T(test_nrrd_load_rejects_nrrd_header_too_big),
		T(test_nrrd_load_rejects_malformed_nrrd_lines),
		T(test_nrrd_load_rejects_nrrd_bad_or_duplicate_fields),
		T(test_nrrd_load_rejects_nrrd_raw_data_short_and_long),
		T(test_nrrd_load_rejects_nrrd_bad_gzip_data),
		T(test_nrrd_load_resamples_anisotropic_spacing_to_cubic_voxels),
		T(test_nrrd_load_accepts_nrrd_variants),
		T(test_nrrd_reads_every_type_and_byte_order),
		T(test_nrrd_save_keeps_the_spacing_and_unit),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
