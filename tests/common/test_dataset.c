/*
 * test_dataset.c - spec strings (dataset.c) in both directions: round trips
 * through every output spec, bad specs named, phantom specs, failure
 * isolation and allocation walks of whole loads and saves.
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

static const uint32_t trip_dims[][3] = { { 7, 5, 3 }, { 1, 1, 1 }, { 64, 3, 2 }, { 3, 64, 5 } };

/*
 * Save a patterned volume under @name (spec prefix "raw:" if @raw), load it
 * back with @load_fmt ("%s" for NRRD, "raw:%ux%ux%u:%s" for raw) and compare.
 */
static void round_trip(void **state, const char *name, bool raw, bool gzip)
{
	for (size_t i = 0; i < sizeof(trip_dims) / sizeof(trip_dims[0]); i++) {
		const uint32_t *d = trip_dims[i];
		char path[PATH_LEN], spec[PATH_LEN + 64];
		struct vox_volume *v = vf_pattern_volume(d[0], d[1], d[2], (unsigned)i + 1);
		struct vox_volume *w;
		struct vox_err err;
		size_t n = (size_t)d[0] * d[1] * d[2];
		int rc;

		fx_path(state, name, path);
		snprintf(spec, sizeof(spec), "%s%s", raw ? "raw:" : "", path);
		vox_err_clear(&err);
		rc = vox_dataset_save(v, spec, gzip, &err);
		if (rc)
			fail_msg("save %s: %d %s", spec, rc, err.msg);
		if (raw)
			snprintf(spec, sizeof(spec), "raw:%ux%ux%u:%s", d[0], d[1], d[2], path);
		else
			snprintf(spec, sizeof(spec), "%s", path);
		w = vf_load_ok(spec, &err);
		assert_string_equal(err.warn, "");
		assert_int_equal(w->dx, d[0]);
		assert_int_equal(w->dy, d[1]);
		assert_int_equal(w->dz, d[2]);
		assert_memory_equal(w->dst, v->dst, n);
		assert_memory_equal(w->src, v->dst, n);
		vf_assert_spans(w);
		assert_memory_equal(w->span, v->span, (size_t)d[1] * d[2] * sizeof(*w->span));
		vox_volume_free(w);
		vox_volume_free(v);
		assert_int_equal(fx_count_files(state), 1); /* no temporary left */
	}
}

static void test_dataset_round_trips_raw(void **state)
{
	round_trip(state, "vol.raw", true, false);
}

static void test_dataset_round_trips_raw_gz(void **state)
{
	round_trip(state, "vol.raw.gz", true, false);
}

static void test_dataset_round_trips_nrrd_raw(void **state)
{
	round_trip(state, "vol.nrrd", false, false);
}

static void test_dataset_round_trips_nrrd_gzip_by_flag(void **state)
{
	round_trip(state, "vol.nrrd", false, true);
}

static void test_dataset_round_trips_nrrd_gzip_by_suffix(void **state)
{
	round_trip(state, "vol.nrrd.gz", false, false);
}

static void test_dataset_save_replaces_previous_file(void **state)
{
	struct vox_volume *a = vf_pattern_volume(7, 5, 3, 1), *b = vf_pattern_volume(3, 2, 1, 2), *w;
	char path[PATH_LEN];
	struct vox_err err;

	fx_path(state, "v.nrrd", path);
	vox_err_clear(&err);
	assert_int_equal(vox_dataset_save(a, path, false, &err), 0);
	assert_int_equal(vox_dataset_save(b, path, true, &err), 0);
	w = vf_load_ok(path, &err);
	assert_int_equal(w->dx, 3);
	assert_memory_equal(w->dst, b->dst, 6);
	assert_int_equal(fx_count_files(state), 1);
	vox_volume_free(w);
	vox_volume_free(a);
	vox_volume_free(b);
}

static void test_dataset_save_rejects_missing_directory(void **state)
{
	struct vox_volume *v = vf_pattern_volume(7, 5, 3, 1);
	char path[PATH_LEN], spec[PATH_LEN + 8];
	struct vox_err err;

	fx_path(state, "nodir/v.nrrd", path);
	vox_err_clear(&err);
	assert_int_equal(vox_dataset_save(v, path, false, &err), -ENOENT);
	vf_assert_msg_names(&err, path);
	snprintf(spec, sizeof(spec), "raw:%s", path);
	assert_int_equal(vox_dataset_save(v, spec, false, &err), -ENOENT);
	vf_assert_msg_names(&err, path);
	assert_int_equal(fx_count_files(state), 0);
	vox_volume_free(v);
}

static void test_dataset_save_rejects_bad_specs(void **state)
{
	struct vox_volume *v = vf_pattern_volume(7, 5, 3, 1);
	char path[PATH_LEN], spec[PATH_LEN + 8];
	struct vox_err err;

	fx_path(state, "v.raw", path);
	snprintf(spec, sizeof(spec), "raw:%s", path);
	vox_err_clear(&err);
	assert_int_equal(vox_dataset_save(v, spec, true, &err), -EINVAL);
	vf_assert_msg_names(&err, path);
	assert_int_equal(vox_dataset_save(v, "raw:", false, &err), -EINVAL);
	vf_assert_msg_names(&err, "raw:");
	assert_int_equal(vox_dataset_save(NULL, path, false, &err), -EINVAL);
	assert_int_equal(fx_count_files(state), 0);
	vox_volume_free(v);
}

static void test_dataset_save_survives_allocation_failures_keeping_previous_file(void **state)
{
	static const struct {
		const char *file;
		bool raw;
	} outs[] = { { "v.nrrd", false }, { "v.nrrd.gz", false }, { "v.raw", true },
		     { "v.raw.gz", true } };
	struct vox_volume *old = vf_pattern_volume(7, 5, 3, 1), *v = vf_pattern_volume(7, 5, 3, 2), *w;
	unsigned failed = 0, passed = 0;

	for (size_t k = 0; k < sizeof(outs) / sizeof(outs[0]); k++) {
		char path[PATH_LEN], spec[PATH_LEN + 8], load[PATH_LEN + 32];

		fx_path(state, outs[k].file, path);
		snprintf(spec, sizeof(spec), "%s%s", outs[k].raw ? "raw:" : "", path);
		snprintf(load, sizeof(load), "%s%s", outs[k].raw ? "raw:7x5x3:" : "", path);
		for (unsigned long n = 1; n <= 8; n++) {
			struct vox_err err;
			int rc;

			vox_err_clear(&err);
			assert_int_equal(vox_dataset_save(old, spec, false, &err), 0);
			vox_alloc_fail_after(n);
			rc = vox_dataset_save(v, spec, false, &err);
			vox_alloc_fail_after(0);
			if (rc) {
				assert_int_equal(rc, -ENOMEM);
				vf_assert_msg_names(&err, path);
			}
			w = vf_load_ok(load, &err);
			if (rc == 0) {
				passed++;
				assert_memory_equal(w->dst, v->dst, 105);
			} else {
				failed++;
				assert_memory_equal(w->dst, old->dst, 105);
			}
			vox_volume_free(w);
			assert_int_equal(fx_count_files(state), k + 1); /* no temporary left */
		}
	}
	assert_true(failed > 0);
	assert_true(passed > 0);
	vox_volume_free(v);
	vox_volume_free(old);
}

/*
 * Every load path of the new formats (typed NRRD with window and
 * resampling, TIFF, NIfTI, slices) and the saves to TIFF and NIfTI, with
 * the N-th allocation failing for every N until the call succeeds: each
 * failure is -ENOMEM, leaks nothing (ASan) and leaves the caller's volume.
 */
static void test_dataset_new_formats_survive_every_allocation_failure(void **state)
{
	static const char *const files[] = { "w.tif", "w.nii", "w.nii.gz", "w.nrrd" };
	struct vox_volume *v = vf_pattern_volume(6, 5, 4, 3);
	struct vox_err err = { 0 };
	char path[PATH_LEN], spec[PATH_LEN + 32], dir[PATH_LEN];
	uint16_t typed[6 * 5 * 2];

	for (int i = 0; i < 3; i++)
		v->spacing[i] = 0.5;
	for (size_t k = 0; k < sizeof(files) / sizeof(files[0]); k++) {
		fx_path(state, files[k], path);
		assert_int_equal(vox_dataset_save(v, path, false, &err), 0);
	}
	for (size_t i = 0; i < 60; i++)
		typed[i] = (uint16_t)(i * 1000);
	fx_path(state, "t.nrrd", path);
	vf_write_nrrd(path, "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 6 5 2\n"
		      "spacings: 1 1 2.5\nendian: little\nencoding: raw\n", typed, sizeof(typed));
	fx_path(state, "sl", dir);
	assert_int_equal(mkdir(dir, 0755), 0);
	for (int k = 0; k < 2; k++) {
		snprintf(spec, sizeof(spec), "%s/s%d.tif", dir, k);
		assert_int_equal(vox_dataset_save(v, spec, false, &err), 0);
	}
	/* the slices are 4-page stacks: make them one page each */
	for (int k = 0; k < 2; k++) {
		struct vox_volume *one = vf_pattern_volume(6, 5, 1, (unsigned)k);

		snprintf(spec, sizeof(spec), "%s/s%d.tif", dir, k);
		assert_int_equal(vox_dataset_save(one, spec, false, &err), 0);
		vox_volume_free(one);
	}
	const char *loads[] = { "w.tif", "w.nii", "w.nii.gz", "w.nrrd", "t.nrrd", NULL };
	for (size_t k = 0; k < sizeof(loads) / sizeof(loads[0]); k++) {
		unsigned long n;

		if (loads[k])
			fx_path(state, loads[k], path);
		snprintf(spec, sizeof(spec), "%s%s", loads[k] ? "" : "slices:", loads[k] ? path : dir);
		for (n = 1; n < 200; n++) {
			struct vox_volume *keep = v, *got = v;
			int rc;

			vox_err_clear(&err);
			vox_alloc_fail_after(n);
			rc = vox_dataset_load(spec, &got, &err);
			vox_alloc_fail_after(0);
			if (rc == 0) {
				assert_ptr_not_equal(got, keep);
				vox_volume_free(got);
				break;
			}
			if (rc != -ENOMEM)
				fail_msg("%s, allocation %lu failing: %d %s", spec, n, rc, err.msg);
			assert_ptr_equal(got, keep);
		}
		assert_true(n > 1 && n < 200);
	}
	/* saves: a failed one leaves no file behind */
	for (size_t k = 0; k < 3; k++) {
		for (unsigned long n = 1; n < 50; n++) {
			int rc;

			snprintf(path, sizeof(path), "%s/x%s", ((struct fx *)*state)->dir,
				 strchr(files[k], '.'));
			vox_alloc_fail_after(n);
			rc = vox_dataset_save(v, path, false, &err);
			vox_alloc_fail_after(0);
			if (rc == 0) {
				remove(path);
				break;
			}
			assert_int_equal(rc, -ENOMEM);
			assert_int_equal(access(path, F_OK), -1);
		}
	}
	vox_volume_free(v);
}

/* A pipe is read once: it is taken as NRRD, the streaming format, without a look first. */
static void test_dataset_loads_nrrd_from_a_pipe(void **state)
{
	static const char hdr[] = VF_HDR_443 "encoding: raw\n\n";
	uint8_t data[48];
	char path[64];
	struct vox_volume *v;
	struct vox_err err;
	int fd[2];

	(void)state;
	vf_fill_pattern(data, 4, 4, 3, 8);
	assert_int_equal(pipe(fd), 0);
	assert_int_equal(write(fd[1], hdr, sizeof(hdr) - 1), (ssize_t)(sizeof(hdr) - 1));
	assert_int_equal(write(fd[1], data, sizeof(data)), (ssize_t)sizeof(data));
	close(fd[1]);
	snprintf(path, sizeof(path), "/proc/self/fd/%d", fd[0]);
	v = vf_load_ok(path, &err);
	assert_memory_equal(v->src, data, sizeof(data));
	vox_volume_free(v);
	close(fd[0]);
}

static void test_dataset_load_rejects_malformed_raw_spec(void **state)
{
	static const char *const specs[] = {
		"raw:7x5:f.raw", "raw:7x5x3", "raw:7x5x3:", "raw:axbxc:f.raw", "raw:7x5x-3:f.raw",
		"raw:7*5*3:f.raw", "raw:",
	};

	(void)state;
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++)
		vf_expect_load_error(specs[i], -EINVAL, specs[i], true);
}

static void test_dataset_load_rejects_empty_spec(void **state)
{
	struct vox_volume *v = NULL;
	struct vox_err err;

	(void)state;
	vox_err_clear(&err);
	assert_int_equal(vox_dataset_load("", &v, &err), -EINVAL);
	assert_int_equal(vox_dataset_load(NULL, &v, &err), -EINVAL);
	assert_null(v);
}

static void test_dataset_load_rejects_bad_phantom_options(void **state)
{
	static const char *const specs[] = {
		"phantom:", "phantom:,noise=3", "phantom:head,noise=256", "phantom:head,noise=x",
		"phantom:head,noise=3x", "phantom:head,seed=4294967296", "phantom:head,colour=red",
		"phantom:an-unreasonably-long-phantom-name-for-the-buffer",
	};

	(void)state;
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++)
		vf_expect_load_error(specs[i], -EINVAL, specs[i], true);
}

/* The marker phantom's voxels are a contract (phantom.h); here only the spec is under test. */
static void test_dataset_load_passes_phantom_spec_through(void **state)
{
	static const char *const specs[] = { "phantom:marker", "phantom:marker,seed=7,noise=0" };
	struct vox_volume *v;
	struct vox_err err;

	(void)state;
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++) {
		v = vf_load_ok(specs[i], &err);
		assert_int_equal(v->dx, 16);
		assert_int_equal(v->dy, 12);
		assert_int_equal(v->dz, 8);
		assert_int_equal(*vox_volume_dst_at(v, 2, 3, 1), 100);
		assert_int_equal(*vox_volume_dst_at(v, 12, 3, 1), 150);
		assert_memory_equal(v->src, v->dst, 16 * 12 * 8);
		vf_assert_spans(v);
		vox_volume_free(v);
	}
	vf_expect_load_error("phantom:nosuch", -EINVAL, "nosuch", true);
}

static void test_dataset_load_failure_keeps_loaded_volume_intact(void **state)
{
	struct vox_volume *v = vf_pattern_volume(7, 5, 3, 4), *held, *keep;
	char good[PATH_LEN], bad[PATH_LEN];
	uint8_t copy[105];
	struct vox_err err;

	fx_path(state, "good.nrrd", good);
	fx_path(state, "bad.nrrd", bad);
	vox_err_clear(&err);
	assert_int_equal(vox_dataset_save(v, good, true, &err), 0);
	vf_write_nrrd(bad, "NRRD0004\ntype: short\ndimension: 3\nsizes: 7 5 3\nencoding: raw\n",
		   v->dst, 105);

	held = vf_load_ok(good, &err);
	keep = held;
	memcpy(copy, held->dst, sizeof(copy));
	assert_int_equal(vox_dataset_load(bad, &held, &err), -EINVAL);
	assert_ptr_equal(held, keep);
	assert_int_equal(held->dx, 7);
	assert_memory_equal(held->dst, copy, sizeof(copy));
	assert_memory_equal(held->src, copy, sizeof(copy));
	vf_assert_spans(held);

	vf_write_nrrd(bad, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 7 5 3\nencoding: gzip\n",
		   "\x1f\x8b\x08\0\0\0\0\0\0\3garbage", 18);
	assert_int_equal(vox_dataset_load(bad, &held, &err), -EPROTO);
	assert_ptr_equal(held, keep);
	assert_memory_equal(held->dst, copy, sizeof(copy));
	vox_volume_free(held);
	vox_volume_free(v);
}

/* Every allocation of a load may fail: -ENOMEM and nothing leaked (ASan checks). */
static void alloc_walk(const char *spec, const uint8_t *want, size_t n)
{
	unsigned failed = 0;
	bool passed = false;

	for (unsigned long k = 1; k <= 16 && !passed; k++) {
		struct vox_volume *v = NULL;
		struct vox_err err;
		int rc;

		vox_err_clear(&err);
		vox_alloc_fail_after(k);
		rc = vox_dataset_load(spec, &v, &err);
		vox_alloc_fail_after(0);
		if (rc == 0) {
			passed = true;
			assert_memory_equal(v->dst, want, n);
			assert_memory_equal(v->src, want, n);
			vf_assert_spans(v);
			vox_volume_free(v);
		} else {
			if (rc != -ENOMEM)
				fail_msg("%s with allocation %lu failing: %d %s", spec, k, rc, err.msg);
			assert_null(v);
			vf_assert_msg_names(&err, spec[0] == 'r' ? strrchr(spec, ':') + 1 : spec);
			failed++;
		}
	}
	assert_true(passed);
	assert_true(failed >= 4);
}

static void test_dataset_load_survives_allocation_failures(void **state)
{
	struct vox_volume *v = vf_pattern_volume(7, 5, 3, 8);
	char path[PATH_LEN], spec[PATH_LEN + 32];
	struct vox_err err;

	vox_err_clear(&err);
	fx_path(state, "v.nrrd.gz", path);
	assert_int_equal(vox_dataset_save(v, path, false, &err), 0);
	alloc_walk(path, v->dst, 105);

	fx_path(state, "v.nrrd", path);
	assert_int_equal(vox_dataset_save(v, path, false, &err), 0);
	alloc_walk(path, v->dst, 105);

	fx_path(state, "v.raw", path);
	snprintf(spec, sizeof(spec), "raw:%s", path);
	assert_int_equal(vox_dataset_save(v, spec, false, &err), 0);
	snprintf(spec, sizeof(spec), "raw:7x5x3:%s", path);
	alloc_walk(spec, v->dst, 105);

	fx_path(state, "v.raw.gz", path);
	snprintf(spec, sizeof(spec), "raw:%s", path);
	assert_int_equal(vox_dataset_save(v, spec, false, &err), 0);
	snprintf(spec, sizeof(spec), "raw:7x5x3:%s", path);
	alloc_walk(spec, v->dst, 105);
	vox_volume_free(v);
}

static void test_dataset_load_rejects_zero_dimension(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];

	fx_path(state, "vol.raw", path);
	vf_write_file(path, "x", 1, NULL, 0);
	snprintf(spec, sizeof(spec), "raw:0x1x1:%s", path);
	vf_expect_load_error(spec, -EINVAL, path, true);
	snprintf(spec, sizeof(spec), "raw:1x1x0:%s", path);
	vf_expect_load_error(spec, -EINVAL, path, true);
}

static void test_dataset_load_rejects_dimension_above_4096(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 64];

	fx_path(state, "vol.raw", path);
	vf_write_file(path, "x", 1, NULL, 0);
	snprintf(spec, sizeof(spec), "raw:4097x1x1:%s", path);
	vf_expect_load_error(spec, -EINVAL, path, true);
	snprintf(spec, sizeof(spec), "raw:1x1x99999999999999999999999:%s", path);
	vf_expect_load_error(spec, -EINVAL, path, true);
}

static void test_dataset_load_rejects_overflowing_dims_without_allocating(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];

	fx_path(state, "vol.raw", path);
	vf_write_file(path, "x", 1, NULL, 0);
	snprintf(spec, sizeof(spec), "raw:4096x4096x4096:%s", path);
	vf_expect_load_error(spec, -EOVERFLOW, path, true);
	snprintf(spec, sizeof(spec), "raw:4096x4096x4096:%s.gz", path);
	vf_expect_load_error(spec, -EOVERFLOW, path, true);
}

/* ---- parsing, both directions ----------------------------------------- */

static void test_dataset_parse_reads_every_input_spec(void **state)
{
	struct vox_dataset ds;
	struct vox_err err = { 0 };

	(void)state;
	/* a file load goes by its content, not by its name */
	assert_int_equal(vox_dataset_parse("a/vol.nrrd", VOX_DATASET_IN, &ds, &err), 0);
	assert_int_equal(ds.kind, VOX_DATASET_FILE);
	assert_string_equal(ds.path, "a/vol.nrrd");
	assert_false(ds.gzip);
	assert_int_equal(vox_dataset_parse("vol.nrrd.gz", VOX_DATASET_IN, &ds, &err), 0);
	assert_int_equal(ds.kind, VOX_DATASET_FILE);
	assert_false(ds.gzip);
	assert_int_equal(vox_dataset_parse("slices:a/s*.png", VOX_DATASET_IN, &ds, &err), 0);
	assert_int_equal(ds.kind, VOX_DATASET_SLICES);
	assert_string_equal(ds.path, "a/s*.png");

	assert_int_equal(vox_dataset_parse("raw:16x12x8:a.raw", VOX_DATASET_IN, &ds, &err), 0);
	assert_int_equal(ds.kind, VOX_DATASET_RAW);
	assert_string_equal(ds.path, "a.raw");
	assert_true(ds.have_dims);
	assert_int_equal(ds.dims[0], 16);
	assert_int_equal(ds.dims[1], 12);
	assert_int_equal(ds.dims[2], 8);
	assert_false(ds.gzip);
	assert_int_equal(vox_dataset_parse("raw:1x2x3:b:c.raw.gz", VOX_DATASET_IN, &ds, &err), 0);
	assert_string_equal(ds.path, "b:c.raw.gz");
	assert_true(ds.gzip);

	assert_int_equal(vox_dataset_parse("phantom:head,noise=3,seed=9", VOX_DATASET_IN, &ds, &err),
			 0);
	assert_int_equal(ds.kind, VOX_DATASET_PHANTOM);
	assert_string_equal(ds.name, "head");
	assert_int_equal(ds.phantom.noise, 3);
	assert_int_equal(ds.phantom.seed, 9);
	assert_int_equal(vox_dataset_parse("phantom:ic", VOX_DATASET_IN, &ds, &err), 0);
	assert_string_equal(ds.name, "ic");
	assert_int_equal(ds.phantom.noise, 0);
	assert_int_equal(ds.phantom.seed, 0);
	assert_int_equal(err.code, 0);
}

static void test_dataset_parse_reads_every_output_spec(void **state)
{
	static const struct {
		const char *spec;
		enum vox_dataset_kind kind;
		const char *path;
		bool gzip, have_dims;
	} cases[] = {
		{ "out.nrrd", VOX_DATASET_NRRD, "out.nrrd", false, false },
		{ "out.nrrd.gz", VOX_DATASET_NRRD, "out.nrrd.gz", true, false },
		{ "OUT.NRRD", VOX_DATASET_NRRD, "OUT.NRRD", false, false },
		{ "-", VOX_DATASET_NRRD, "-", false, false },
		{ "a/out.tif", VOX_DATASET_TIFF, "a/out.tif", false, false },
		{ "out.tiff", VOX_DATASET_TIFF, "out.tiff", false, false },
		{ "out.nii", VOX_DATASET_NIFTI, "out.nii", false, false },
		{ "out.nii.gz", VOX_DATASET_NIFTI, "out.nii.gz", true, false },
		{ "raw:out.raw", VOX_DATASET_RAW, "out.raw", false, false },
		{ "raw:out.raw.gz", VOX_DATASET_RAW, "out.raw.gz", true, false },
		{ "raw:16x12x8:out.raw", VOX_DATASET_RAW, "out.raw", false, true },
		{ "raw:16x12x8:out.gz", VOX_DATASET_RAW, "out.gz", true, true },
		/* names that merely start like dimensions stay names */
		{ "raw:12x3.raw", VOX_DATASET_RAW, "12x3.raw", false, false },
		{ "raw:16x12:c", VOX_DATASET_RAW, "16x12:c", false, false },
		{ "raw:1x2x3", VOX_DATASET_RAW, "1x2x3", false, false },
		{ "raw:16x-1x3:f", VOX_DATASET_RAW, "16x-1x3:f", false, false },
	};
	struct vox_dataset ds;
	struct vox_err err = { 0 };

	(void)state;
	for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		if (vox_dataset_parse(cases[i].spec, VOX_DATASET_OUT, &ds, &err))
			fail_msg("%s: %s", cases[i].spec, err.msg);
		assert_int_equal(ds.kind, cases[i].kind);
		assert_string_equal(ds.path, cases[i].path);
		assert_int_equal(ds.gzip, cases[i].gzip);
		assert_int_equal(ds.have_dims, cases[i].have_dims);
		assert_ptr_equal(ds.spec, cases[i].spec);
	}
}

static void test_dataset_parse_names_every_bad_spec(void **state)
{
	static const struct {
		const char *spec;
		enum vox_dataset_dir dir;
		int code;
		const char *says;
	} bad[] = {
		{ NULL, VOX_DATASET_IN, -EINVAL, "no input given" },
		{ "", VOX_DATASET_IN, -EINVAL, "no input given" },
		{ NULL, VOX_DATASET_OUT, -EINVAL, "no output given" },
		{ "", VOX_DATASET_OUT, -EINVAL, "no PATH to save to" },
		{ "raw:a.raw", VOX_DATASET_IN, -EINVAL, "raw:a.raw: bad spec, expected raw:WxHxD:PATH" },
		{ "raw:4x4x4:", VOX_DATASET_IN, -EINVAL, "raw:4x4x4:: bad spec, no PATH" },
		{ "raw:0x4x4:f.raw", VOX_DATASET_IN, -EINVAL, "f.raw: dimensions 0x4x4 out of range" },
		{ "raw:4096x4096x4096:f", VOX_DATASET_IN, -EOVERFLOW, "f: 4096x4096x4096" },
		{ "raw:", VOX_DATASET_OUT, -EINVAL, "raw:: no PATH to save to" },
		{ "raw:1x2x3:", VOX_DATASET_OUT, -EINVAL, "raw:1x2x3:: no PATH to save to" },
		{ "phantom:head", VOX_DATASET_OUT, -EINVAL, "phantom:head: a phantom is an input only" },
		{ "phantom:", VOX_DATASET_IN, -EINVAL, "phantom:: bad spec" },
		{ "out.gz", VOX_DATASET_OUT, -EINVAL, "out.gz: cannot write a volume under this name" },
		{ "out.jpg", VOX_DATASET_OUT, -EINVAL, "out.jpg: cannot write a volume" },
		{ "out.png", VOX_DATASET_OUT, -EINVAL, "(.nrrd, .nrrd.gz, .tif, .tiff, .nii, .nii.gz" },
		{ "out", VOX_DATASET_OUT, -EINVAL, "out: cannot write" },
		{ "a.nrrd/.nrrd", VOX_DATASET_OUT, -EINVAL, "cannot write" },
		{ "slices:d", VOX_DATASET_OUT, -EINVAL, "slices:d: slices are an input only" },
		{ "slices:", VOX_DATASET_IN, -EINVAL, "slices:: bad spec" },
		{ "phantom:head,noise=300", VOX_DATASET_IN, -EINVAL, "noise must be 0..255" },
		{ "phantom:head,seed=-1", VOX_DATASET_IN, -EINVAL, "seed must be 0..4294967295" },
		{ "phantom:head,size=3", VOX_DATASET_IN, -EINVAL, "unknown phantom option 'size=3'" },
	};
	struct vox_dataset ds;
	struct vox_err err;

	(void)state;
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		vox_err_clear(&err);
		if (vox_dataset_parse(bad[i].spec, bad[i].dir, &ds, &err) != bad[i].code)
			fail_msg("case %zu: got \"%s\"", i, err.msg);
		assert_int_equal(err.code, bad[i].code);
		if (!strstr(err.msg, bad[i].says))
			fail_msg("case %zu: got \"%s\", want \"%s\"", i, err.msg, bad[i].says);
	}
}

static void test_dataset_check_refuses_raw_dims_other_than_the_volume(void **state)
{
	struct vox_volume *v = vf_pattern_volume(16, 12, 8, 3);
	struct vox_dataset ds;
	struct vox_err err = { 0 };

	(void)state;
	assert_int_equal(vox_dataset_parse("raw:16x12x8:f.raw", VOX_DATASET_OUT, &ds, &err), 0);
	assert_int_equal(vox_dataset_check(&ds, v, &err), 0);
	assert_int_equal(vox_dataset_parse("raw:f.raw", VOX_DATASET_OUT, &ds, &err), 0);
	assert_int_equal(vox_dataset_check(&ds, v, &err), 0);
	assert_int_equal(vox_dataset_parse("raw:16x12x9:f.raw", VOX_DATASET_OUT, &ds, &err), 0);
	assert_int_equal(vox_dataset_check(&ds, v, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "raw:16x12x9:f.raw: the result is 16x12x8, not 16x12x9"));
	assert_int_equal(vox_dataset_write(&ds, v, &err), -EINVAL);
	vox_volume_free(v);
}

static void test_dataset_saves_to_an_input_spec_and_loads_it_back(void **state)
{
	struct vox_volume *v = vf_pattern_volume(9, 7, 5, 11), *w;
	char path[PATH_LEN], spec[PATH_LEN + 32];
	struct vox_err err = { 0 };
	const char *names[] = { "v.raw", "v.raw.gz" };

	for (size_t i = 0; i < 2; i++) {
		fx_path(state, names[i], path);
		snprintf(spec, sizeof(spec), "raw:9x7x5:%s", path);
		assert_int_equal(vox_dataset_save(v, spec, i == 1, &err), 0);
		w = vf_load_ok(spec, &err);
		assert_memory_equal(w->dst, v->dst, 9 * 7 * 5);
		vox_volume_free(w);
	}
	snprintf(spec, sizeof(spec), "raw:9x7x6:%s", path);
	assert_int_equal(vox_dataset_save(v, spec, false, &err), -EINVAL);
	assert_int_equal(fx_count_files(state), 2);
	vox_volume_free(v);
}

static void test_dataset_save_refuses_a_phantom_and_writes_nothing(void **state)
{
	struct vox_volume *v = vf_pattern_volume(4, 4, 3, 1);
	struct vox_err err = { 0 };
	char cwd[PATH_LEN];

	assert_non_null(getcwd(cwd, sizeof(cwd)));
	assert_int_equal(chdir(((struct fx *)*state)->dir), 0);
	assert_int_equal(vox_dataset_save(v, "phantom:head", false, &err), -EINVAL);
	vf_assert_msg_names(&err, "phantom:head");
	assert_int_equal(chdir(cwd), 0);
	assert_int_equal(fx_count_files(state), 0);
	vox_volume_free(v);
}

static void test_dataset_read_of_a_parsed_phantom_equals_the_phantom(void **state)
{
	struct vox_volume *a = NULL, *b = NULL;
	struct vox_phantom_opts o = { 5, 42 };
	struct vox_dataset ds;
	struct vox_err err = { 0 };

	(void)state;
	assert_int_equal(vox_dataset_parse("phantom:marker,seed=42,noise=5", VOX_DATASET_IN, &ds,
					   &err), 0);
	assert_int_equal(vox_dataset_read(&ds, &a, &err), 0);
	assert_int_equal(vox_phantom_new("marker", &o, &b, &err), 0);
	assert_memory_equal(a->src, b->src, 16 * 12 * 8);
	vox_volume_free(a);
	vox_volume_free(b);
}

static void test_dataset_help_lists_every_phantom(void **state)
{
	char names[256] = "";

	(void)state;
	for (size_t i = 0; vox_phantom_names[i]; i++) {
		if (i)
			strcat(names, " ");
		strcat(names, vox_phantom_names[i]);
	}
	assert_string_equal(names, VOX_DATASET_PHANTOMS_HELP);
}

#define T(name) cmocka_unit_test_setup_teardown(name, fx_setup, fx_teardown)

int main(void)
{
	const struct CMUnitTest tests[] = {
		T(test_dataset_round_trips_raw),
		T(test_dataset_round_trips_raw_gz),
		T(test_dataset_round_trips_nrrd_raw),
		T(test_dataset_round_trips_nrrd_gzip_by_flag),
		T(test_dataset_round_trips_nrrd_gzip_by_suffix),
		T(test_dataset_save_replaces_previous_file),
		T(test_dataset_save_rejects_missing_directory),
		T(test_dataset_save_rejects_bad_specs),
		T(test_dataset_save_survives_allocation_failures_keeping_previous_file),
		T(test_dataset_new_formats_survive_every_allocation_failure),
		T(test_dataset_loads_nrrd_from_a_pipe),
		T(test_dataset_load_rejects_malformed_raw_spec),
		T(test_dataset_load_rejects_empty_spec),
		T(test_dataset_load_rejects_bad_phantom_options),
		T(test_dataset_load_passes_phantom_spec_through),
		T(test_dataset_load_failure_keeps_loaded_volume_intact),
		T(test_dataset_load_survives_allocation_failures),
		T(test_dataset_load_rejects_zero_dimension),
		T(test_dataset_load_rejects_dimension_above_4096),
		T(test_dataset_load_rejects_overflowing_dims_without_allocating),
		T(test_dataset_parse_reads_every_input_spec),
		T(test_dataset_parse_reads_every_output_spec),
		T(test_dataset_parse_names_every_bad_spec),
		T(test_dataset_check_refuses_raw_dims_other_than_the_volume),
		T(test_dataset_saves_to_an_input_spec_and_loads_it_back),
		T(test_dataset_save_refuses_a_phantom_and_writes_nothing),
		T(test_dataset_read_of_a_parsed_phantom_equals_the_phantom),
		T(test_dataset_help_lists_every_phantom),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
