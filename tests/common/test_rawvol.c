/*
 * test_rawvol.c - raw voxel data (rawvol.c): plain data of the wrong size,
 * files that cannot be read, and every gzip rejection path.  Loaded through
 * their raw:WxHxD:PATH spec, as the front ends load them.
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
#include "common/volume.h"
#include "support/fixture.h"
#include "support/volfile.h"

static void test_rawvol_load_rejects_raw_too_short(void **state)
{
	uint8_t data[4096] = { 0 };
	char path[PATH_LEN], spec[PATH_LEN + 32];
	struct vox_err err;
	struct vox_volume *v = NULL;

	fx_path(state, "vol.raw", path);
	vf_write_file(path, data, 1000, NULL, 0);
	snprintf(spec, sizeof(spec), "raw:16x16x16:%s", path);
	vox_err_clear(&err);
	assert_int_equal(vox_dataset_load(spec, &v, &err), -EPROTO);
	assert_null(v);
	vf_assert_msg_names(&err, path);
	vf_assert_msg_names(&err, "1000");
	vf_assert_msg_names(&err, "4096");
	vf_expect_load_error(spec, -EPROTO, path, true);
}

static void test_rawvol_load_rejects_raw_too_long(void **state)
{
	uint8_t data[4097] = { 0 };
	char path[PATH_LEN], spec[PATH_LEN + 32];

	fx_path(state, "vol.raw", path);
	vf_write_file(path, data, sizeof(data), NULL, 0);
	snprintf(spec, sizeof(spec), "raw:16x16x16:%s", path);
	vf_expect_load_error(spec, -EPROTO, path, true);
	vf_write_file(path, NULL, 0, NULL, 0);
	vf_expect_load_error(spec, -EPROTO, path, true);
}

static void test_rawvol_load_rejects_endless_and_empty_streams(void **state)
{
	(void)state;
	vf_expect_load_error("raw:4x4x4:/dev/zero", -EPROTO, "/dev/zero", false);
	vf_expect_load_error("raw:4x4x4:/dev/null", -EPROTO, "/dev/null", false);
}

static void test_rawvol_load_rejects_missing_file(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];

	fx_path(state, "absent.raw", path);
	snprintf(spec, sizeof(spec), "raw:2x2x2:%s", path);
	vf_expect_load_error(spec, -ENOENT, path, true);
	fx_path(state, "absent.nrrd", path);
	vf_expect_load_error(path, -ENOENT, path, true);
}

static void test_rawvol_load_rejects_directory(void **state)
{
	const struct fx *f = *state;

	vf_expect_load_error(f->dir, -EISDIR, f->dir, true);
}

/* A 16x16x16 volume of incompressible bytes, gzipped, written to @name. */
static uint8_t *write_gz_volume(void **state, const char *name, char *path, size_t *gzlen,
				uint8_t *data)
{
	uint8_t *gz;

	vf_random_bytes(data, 4096, 77);
	gz = vf_gzip_bytes(data, 4096, gzlen);
	fx_path(state, name, path);
	vf_write_file(path, gz, *gzlen, NULL, 0);
	return gz;
}

static void test_rawvol_load_rejects_truncated_gzip(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];
	uint8_t data[4096];
	size_t len;
	uint8_t *gz = write_gz_volume(state, "vol.raw.gz", path, &len, data);
	const size_t cuts[] = { len - 1, len - 4, len - 8, len / 2, 10, 2, 1 };

	snprintf(spec, sizeof(spec), "raw:16x16x16:%s", path);
	for (size_t i = 0; i < sizeof(cuts) / sizeof(cuts[0]); i++) {
		vf_write_file(path, gz, cuts[i], NULL, 0);
		vf_expect_load_error(spec, -EPROTO, path, false);
	}
	free(gz);
}

static void test_rawvol_load_rejects_corrupt_gzip(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];
	uint8_t data[4096];
	size_t len;
	uint8_t *gz = write_gz_volume(state, "vol.raw.gz", path, &len, data);

	snprintf(spec, sizeof(spec), "raw:16x16x16:%s", path);
	gz[len / 2] ^= 0x40;
	vf_write_file(path, gz, len, NULL, 0);
	vf_expect_load_error(spec, -EPROTO, path, false);
	gz[len / 2] ^= 0x40;
	gz[len - 2] ^= 0x01; /* the length in the trailer */
	vf_write_file(path, gz, len, NULL, 0);
	vf_expect_load_error(spec, -EPROTO, path, false);
	free(gz);
}

static void test_rawvol_load_rejects_gz_name_that_is_not_gzip(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];
	uint8_t data[4096] = { 0 };

	fx_path(state, "vol.raw.gz", path);
	vf_write_file(path, data, sizeof(data), NULL, 0);
	snprintf(spec, sizeof(spec), "raw:16x16x16:%s", path);
	vf_expect_load_error(spec, -EPROTO, path, false);
	vf_write_file(path, NULL, 0, NULL, 0);
	snprintf(spec, sizeof(spec), "raw:1x1x1:%s", path);
	vf_expect_load_error(spec, -EPROTO, path, false);
}

static void test_rawvol_load_rejects_gzip_with_trailing_garbage(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];
	uint8_t data[4096];
	size_t len;
	uint8_t *gz = write_gz_volume(state, "vol.raw.gz", path, &len, data);

	snprintf(spec, sizeof(spec), "raw:16x16x16:%s", path);
	vf_write_file(path, gz, len, "junk", 4);
	vf_expect_load_error(spec, -EPROTO, path, false);
	vf_write_file(path, gz, len, "\0", 1);
	vf_expect_load_error(spec, -EPROTO, path, false);
	vf_write_file(path, gz, len, "\x1f", 1);
	vf_expect_load_error(spec, -EPROTO, path, false);
	free(gz);
}

static void test_rawvol_load_rejects_gzip_decompressing_short(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];
	uint8_t data[4096];
	size_t len;
	uint8_t *gz = write_gz_volume(state, "vol.raw.gz", path, &len, data);

	snprintf(spec, sizeof(spec), "raw:16x16x17:%s", path);
	vf_expect_load_error(spec, -EPROTO, path, false);
	free(gz);
}

static void test_rawvol_load_rejects_gzip_decompressing_long(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];
	uint8_t data[4096];
	size_t len, len2;
	uint8_t *gz = write_gz_volume(state, "vol.raw.gz", path, &len, data);
	uint8_t *extra;

	snprintf(spec, sizeof(spec), "raw:16x16x15:%s", path);
	vf_expect_load_error(spec, -EPROTO, path, false);
	/* A second member that adds one byte to an otherwise exact stream. */
	extra = vf_gzip_bytes((const uint8_t *)"z", 1, &len2);
	vf_write_file(path, gz, len, extra, len2);
	snprintf(spec, sizeof(spec), "raw:16x16x16:%s", path);
	vf_expect_load_error(spec, -EPROTO, path, false);
	free(extra);
	free(gz);
}

static void test_rawvol_load_accepts_concatenated_gzip_members(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];
	uint8_t data[4096];
	size_t la, lb;
	uint8_t *a, *b;
	struct vox_volume *v;
	struct vox_err err;

	vf_random_bytes(data, sizeof(data), 5);
	a = vf_gzip_bytes(data, 1000, &la);
	b = vf_gzip_bytes(data + 1000, 3096, &lb);
	fx_path(state, "vol.raw.gz", path);
	vf_write_file(path, a, la, b, lb);
	snprintf(spec, sizeof(spec), "raw:16x16x16:%s", path);
	v = vf_load_ok(spec, &err);
	assert_memory_equal(v->src, data, sizeof(data));
	vf_assert_spans(v);
	vox_volume_free(v);
	free(a);
	free(b);
}

static void test_rawvol_load_rejects_tiny_gzip_claiming_huge_volume_without_allocating(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];
	uint8_t data[4096];
	size_t len;
	uint8_t *gz = write_gz_volume(state, "vol.raw.gz", path, &len, data);

	snprintf(spec, sizeof(spec), "raw:4096x4096x64:%s", path);
	vf_expect_load_error(spec, -EPROTO, path, true);
	free(gz);
}

#define T(name) cmocka_unit_test_setup_teardown(name, fx_setup, fx_teardown)

int main(void)
{
	const struct CMUnitTest tests[] = {
		T(test_rawvol_load_rejects_raw_too_short),
		T(test_rawvol_load_rejects_raw_too_long),
		T(test_rawvol_load_rejects_endless_and_empty_streams),
		T(test_rawvol_load_rejects_missing_file),
		T(test_rawvol_load_rejects_directory),
		T(test_rawvol_load_rejects_truncated_gzip),
		T(test_rawvol_load_rejects_corrupt_gzip),
		T(test_rawvol_load_rejects_gz_name_that_is_not_gzip),
		T(test_rawvol_load_rejects_gzip_with_trailing_garbage),
		T(test_rawvol_load_rejects_gzip_decompressing_short),
		T(test_rawvol_load_rejects_gzip_decompressing_long),
		T(test_rawvol_load_accepts_concatenated_gzip_members),
		T(test_rawvol_load_rejects_tiny_gzip_claiming_huge_volume_without_allocating),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
