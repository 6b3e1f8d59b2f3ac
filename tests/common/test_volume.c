/*
 * test_volume.c - volumes, their row summary, and every file format's
 * writer, reader and rejection paths.  Each test gets its own directory
 * under /tmp, removed afterwards.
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
#include "support/fixture.h"
#include "common/error.h"
#include "common/volume.h"

/* ---- helpers ---------------------------------------------------------- */

static void write_file(const char *path, const void *a, size_t na, const void *b, size_t nb)
{
	FILE *f = fopen(path, "wb");

	assert_non_null(f);
	if (na)
		assert_int_equal(fwrite(a, 1, na, f), na);
	if (nb)
		assert_int_equal(fwrite(b, 1, nb, f), nb);
	assert_int_equal(fclose(f), 0);
}

/* One gzip member holding @data; caller frees. */
static uint8_t *gzip_bytes(const uint8_t *data, size_t n, size_t *len)
{
	z_stream zs;
	uint8_t *out;
	size_t cap;

	memset(&zs, 0, sizeof(zs));
	assert_int_equal(deflateInit2(&zs, 9, Z_DEFLATED, 16 + MAX_WBITS, 8, Z_DEFAULT_STRATEGY),
			 Z_OK);
	cap = deflateBound(&zs, n);
	out = malloc(cap);
	assert_non_null(out);
	zs.next_in = (Bytef *)data;
	zs.avail_in = (uInt)n;
	zs.next_out = out;
	zs.avail_out = (uInt)cap;
	assert_int_equal(deflate(&zs, Z_FINISH), Z_STREAM_END);
	*len = cap - zs.avail_out;
	assert_int_equal(deflateEnd(&zs), Z_OK);
	return out;
}

/*
 * Rows of every kind the summary must handle: all zero, zero margins of
 * various widths, full width, zeros inside the extent.
 */
static void fill_pattern(uint8_t *p, uint32_t dx, uint32_t dy, uint32_t dz, unsigned seed)
{
	for (uint32_t z = 0; z < dz; z++)
		for (uint32_t y = 0; y < dy; y++) {
			uint32_t r = z * dy + y;

			for (uint32_t x = 0; x < dx; x++) {
				uint8_t v = (uint8_t)((x * 31 + y * 17 + z * 7 + seed) % 256);

				if (r % 4 == 3 || x < r % 3 || x + r % 2 >= dx)
					v = 0;
				*p++ = v;
			}
		}
	if (dx * dy * dz == 1)
		p[-1] = (uint8_t)(seed | 1);
}

static void random_bytes(uint8_t *p, size_t n, uint32_t seed)
{
	for (size_t i = 0; i < n; i++) {
		seed = seed * 1103515245u + 12345u;
		p[i] = (uint8_t)(seed >> 16);
	}
}

static void assert_spans(const struct vox_volume *v)
{
	for (uint32_t z = 0; z < v->dz; z++)
		for (uint32_t y = 0; y < v->dy; y++) {
			const uint8_t *row = v->dst + ((size_t)z * v->dy + y) * v->dx;
			const struct vox_rowspan *s = &v->span[(size_t)z * v->dy + y];
			unsigned lo = 0, hi = 0, max = 0;
			bool any = false;

			for (uint32_t x = 0; x < v->dx; x++) {
				if (!row[x])
					continue;
				if (!any)
					lo = x;
				any = true;
				hi = x + 1;
				if (row[x] > max)
					max = row[x];
			}
			assert_int_equal(s->lo, lo);
			assert_int_equal(s->hi, hi);
			assert_int_equal(s->max, max);
		}
}

static void assert_msg_names(const struct vox_err *err, const char *name)
{
	if (!strstr(err->msg, name))
		fail_msg("message '%s' does not name '%s'", err->msg, name);
}

/* Load @spec, expect @code, no volume, a message naming @name, and (if @no_alloc) no allocation. */
static void expect_load_error(const char *spec, int code, const char *name, bool no_alloc)
{
	struct vox_volume *v = NULL;
	struct vox_err err;
	unsigned long before = vox_alloc_count();
	int rc;

	vox_err_clear(&err);
	rc = vox_volume_load(spec, &v, &err);
	if (rc != code)
		fail_msg("%s: got %d (%s), expected %d", spec, rc, err.msg, code);
	assert_null(v);
	assert_int_equal(err.code, code);
	assert_msg_names(&err, name);
	if (no_alloc)
		assert_int_equal(vox_alloc_count(), before);
}

static struct vox_volume *pattern_volume(uint32_t dx, uint32_t dy, uint32_t dz, unsigned seed)
{
	struct vox_volume *v = vox_volume_new(dx, dy, dz);

	assert_non_null(v);
	fill_pattern(v->dst, dx, dy, dz, seed);
	vox_volume_dst_changed(v);
	return v;
}

static struct vox_volume *load_ok(const char *spec, struct vox_err *err)
{
	struct vox_volume *v = NULL;
	int rc;

	vox_err_clear(err);
	rc = vox_volume_load(spec, &v, err);
	if (rc)
		fail_msg("%s: %d %s", spec, rc, err->msg);
	assert_non_null(v);
	return v;
}

/* Write "<header>\n" then @data to @path. */
static void write_nrrd(const char *path, const char *header, const void *data, size_t n)
{
	char hdr[4096];
	int len = snprintf(hdr, sizeof(hdr), "%s\n", header);

	assert_true(len > 0 && (size_t)len < sizeof(hdr));
	write_file(path, hdr, (size_t)len, data, n);
}

#define HDR_443 "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 3\n"

/* ---- dimensions and the object ---------------------------------------- */

static void test_volume_count_accepts_limits_and_rejects_outside(void **state)
{
	(void)state;
	assert_int_equal(vox_volume_count(7, 5, 3), 105);
	assert_int_equal(vox_volume_count(1, 1, 1), 1);
	assert_int_equal(vox_volume_count(4096, 4096, 64), (size_t)1 << 30);
	assert_int_equal(vox_volume_count(4096, 4096, 65), 0);
	assert_int_equal(vox_volume_count(4096, 4096, 4096), 0);
	assert_int_equal(vox_volume_count(0, 5, 3), 0);
	assert_int_equal(vox_volume_count(7, 4097, 3), 0);
	assert_int_equal(vox_volume_count(7, 5, UINT64_MAX), 0);
}

static void test_volume_check_dims_names_what_and_sizes(void **state)
{
	struct vox_err err;

	(void)state;
	vox_err_clear(&err);
	assert_int_equal(vox_volume_check_dims(7, 5, 3, "x.raw", &err), 0);
	assert_int_equal(err.code, 0);
	assert_int_equal(vox_volume_check_dims(7, 0, 3, "x.raw", &err), -EINVAL);
	assert_msg_names(&err, "x.raw");
	assert_msg_names(&err, "7x0x3");
	assert_int_equal(vox_volume_check_dims(4096, 4096, 4096, "big.nrrd", &err), -EOVERFLOW);
	assert_msg_names(&err, "big.nrrd");
	assert_msg_names(&err, "4096x4096x4096");
	assert_int_equal(vox_volume_check_dims(5000, 1, 1, NULL, NULL), -EINVAL);
}

static void test_volume_new_is_zeroed_with_empty_spans(void **state)
{
	struct vox_volume *v = vox_volume_new(7, 5, 3);

	(void)state;
	assert_non_null(v);
	assert_int_equal(v->dx, 7);
	assert_int_equal(v->dy, 5);
	assert_int_equal(v->dz, 3);
	for (size_t i = 0; i < 105; i++) {
		assert_int_equal(v->src[i], 0);
		assert_int_equal(v->dst[i], 0);
	}
	for (size_t r = 0; r < 15; r++) {
		assert_int_equal(v->span[r].lo, 0);
		assert_int_equal(v->span[r].hi, 0);
		assert_int_equal(v->span[r].max, 0);
	}
	vox_volume_free(v);
}

static void test_volume_new_rejects_bad_dims_with_errno_and_no_allocation(void **state)
{
	unsigned long before = vox_alloc_count();

	(void)state;
	errno = 0;
	assert_null(vox_volume_new(0, 5, 3));
	assert_int_equal(errno, EINVAL);
	errno = 0;
	assert_null(vox_volume_new(7, 4097, 3));
	assert_int_equal(errno, EINVAL);
	errno = 0;
	assert_null(vox_volume_new(4096, 4096, 4096));
	assert_int_equal(errno, EOVERFLOW);
	assert_int_equal(vox_alloc_count(), before);
}

static void test_volume_new_reports_enomem_without_leaking(void **state)
{
	(void)state;
	for (unsigned long n = 1; n <= 4; n++) {
		vox_alloc_fail_after(n);
		errno = 0;
		assert_null(vox_volume_new(7, 5, 3));
		assert_int_equal(errno, ENOMEM);
	}
	vox_alloc_fail_after(0);
}

static void test_volume_free_null_is_noop(void **state)
{
	(void)state;
	vox_volume_free(NULL);
}

static void test_volume_dst_changed_finds_row_extent_and_max(void **state)
{
	struct vox_volume *v = vox_volume_new(10, 4, 1);

	(void)state;
	assert_non_null(v);
	*vox_volume_dst_at(v, 0, 0, 0) = 5;            /* row 0: only x = 0 */
	*vox_volume_dst_at(v, 9, 1, 0) = 200;          /* row 1: only the last x */
	*vox_volume_dst_at(v, 2, 2, 0) = 3;            /* row 2: zeros inside */
	*vox_volume_dst_at(v, 5, 2, 0) = 255;
	*vox_volume_dst_at(v, 7, 2, 0) = 1;
	vox_volume_dst_changed(v);                     /* row 3: all zero */
	assert_int_equal(v->span[0].lo, 0);
	assert_int_equal(v->span[0].hi, 1);
	assert_int_equal(v->span[0].max, 5);
	assert_int_equal(v->span[1].lo, 9);
	assert_int_equal(v->span[1].hi, 10);
	assert_int_equal(v->span[1].max, 200);
	assert_int_equal(v->span[2].lo, 2);
	assert_int_equal(v->span[2].hi, 8);
	assert_int_equal(v->span[2].max, 255);
	assert_int_equal(v->span[3].lo, 0);
	assert_int_equal(v->span[3].hi, 0);
	assert_int_equal(v->span[3].max, 0);

	memset(v->dst, 0, 40);                         /* stale spans are replaced */
	vox_volume_dst_changed(v);
	assert_int_equal(v->span[2].hi, 0);
	assert_int_equal(v->span[2].max, 0);
	vox_volume_free(v);
}

static void test_volume_dst_changed_handles_full_width_rows(void **state)
{
	struct vox_volume *v = vox_volume_new(4096, 2, 1);

	(void)state;
	assert_non_null(v);
	memset(v->dst, 7, 4096);
	v->dst[4095] = 9;
	vox_volume_dst_changed(v);
	assert_int_equal(v->span[0].lo, 0);
	assert_int_equal(v->span[0].hi, 4096);
	assert_int_equal(v->span[0].max, 9);
	assert_int_equal(v->span[1].hi, 0);
	vox_volume_free(v);
}

static void test_volume_dst_changed_matches_a_plain_scan(void **state)
{
	static const uint32_t dims[][3] = { { 37, 11, 5 }, { 61, 40, 2 }, { 64, 33, 1 }, { 1, 9, 2 } };

	(void)state;
	for (size_t i = 0; i < sizeof(dims) / sizeof(dims[0]); i++) {
		uint32_t dx = dims[i][0], rows = dims[i][1] * dims[i][2];
		struct vox_volume *v = pattern_volume(dx, dims[i][1], dims[i][2], 3);

		assert_spans(v);
		/* Margins of every width, zeros and the maximum anywhere inside. */
		memset(v->dst, 0, (size_t)dx * rows);
		for (uint32_t r = 0; r < rows; r++) {
			uint8_t *row = v->dst + (size_t)r * dx;
			uint32_t lo = r % dx, hi = lo + 1 + (r * 7) % (dx - lo);

			random_bytes(row + lo, hi - lo, r);
			for (uint32_t x = lo; x < hi; x++)
				row[x] &= 0x7f;
			row[lo] |= 1;
			row[hi - 1] |= 1;
			row[lo + (r * 5) % (hi - lo)] = (uint8_t)(128 + r % 128);
		}
		vox_volume_dst_changed(v);
		assert_spans(v);
		vox_volume_free(v);
	}
}

static void test_volume_reload_orig_copies_src_and_rebuilds_spans(void **state)
{
	struct vox_volume *v = vox_volume_new(7, 5, 3);

	(void)state;
	assert_non_null(v);
	fill_pattern(v->src, 7, 5, 3, 1);
	memset(v->dst, 42, 105);
	vox_volume_dst_changed(v);
	vox_volume_reload_orig(v);
	assert_memory_equal(v->dst, v->src, 105);
	assert_spans(v);
	vox_volume_free(v);
}

static void test_volume_result_as_orig_copies_dst_to_src(void **state)
{
	struct vox_volume *v = pattern_volume(7, 5, 3, 2);

	(void)state;
	vox_volume_result_as_orig(v);
	assert_memory_equal(v->src, v->dst, 105);
	vox_volume_free(v);
}

/* ---- round trips ------------------------------------------------------ */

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
		struct vox_volume *v = pattern_volume(d[0], d[1], d[2], (unsigned)i + 1);
		struct vox_volume *w;
		struct vox_err err;
		size_t n = (size_t)d[0] * d[1] * d[2];
		int rc;

		fx_path(state, name, path);
		snprintf(spec, sizeof(spec), "%s%s", raw ? "raw:" : "", path);
		vox_err_clear(&err);
		rc = vox_volume_save(v, spec, gzip, &err);
		if (rc)
			fail_msg("save %s: %d %s", spec, rc, err.msg);
		if (raw)
			snprintf(spec, sizeof(spec), "raw:%ux%ux%u:%s", d[0], d[1], d[2], path);
		else
			snprintf(spec, sizeof(spec), "%s", path);
		w = load_ok(spec, &err);
		assert_string_equal(err.warn, "");
		assert_int_equal(w->dx, d[0]);
		assert_int_equal(w->dy, d[1]);
		assert_int_equal(w->dz, d[2]);
		assert_memory_equal(w->dst, v->dst, n);
		assert_memory_equal(w->src, v->dst, n);
		assert_spans(w);
		assert_memory_equal(w->span, v->span, (size_t)d[1] * d[2] * sizeof(*w->span));
		vox_volume_free(w);
		vox_volume_free(v);
		assert_int_equal(fx_count_files(state), 1); /* no temporary left */
	}
}

static void test_volume_round_trips_raw(void **state)
{
	round_trip(state, "vol.raw", true, false);
}

static void test_volume_round_trips_raw_gz(void **state)
{
	round_trip(state, "vol.raw.gz", true, false);
}

static void test_volume_round_trips_nrrd_raw(void **state)
{
	round_trip(state, "vol.nrrd", false, false);
}

static void test_volume_round_trips_nrrd_gzip_by_flag(void **state)
{
	round_trip(state, "vol.nrrd", false, true);
}

static void test_volume_round_trips_nrrd_gzip_by_suffix(void **state)
{
	round_trip(state, "vol.nrrd.gz", false, false);
}

static void test_volume_save_writes_expected_nrrd_header(void **state)
{
	struct vox_volume *v = pattern_volume(7, 5, 3, 9);
	static const char want[] =
		"NRRD0004\n# written by voxproc\ntype: uchar\ndimension: 3\nsizes: 7 5 3\n"
		"spacings: 1 1 1\nendian: little\nencoding: raw\n\n";
	char path[PATH_LEN];
	struct vox_err err;
	uint8_t *buf;
	size_t len;

	fx_path(state, "h.nrrd", path);
	vox_err_clear(&err);
	assert_int_equal(vox_volume_save(v, path, false, &err), 0);
	buf = fx_read_file(path, &len);
	assert_int_equal(len, sizeof(want) - 1 + 105);
	assert_memory_equal(buf, want, sizeof(want) - 1);
	assert_memory_equal(buf + sizeof(want) - 1, v->dst, 105);
	free(buf);

	fx_path(state, "h.nrrd.gz", path);
	assert_int_equal(vox_volume_save(v, path, false, &err), 0);
	buf = fx_read_file(path, &len);
	buf[len] = '\0';
	assert_non_null(strstr((char *)buf, "encoding: gzip\n\n\x1f\x8b"));
	free(buf);
	vox_volume_free(v);
}

static void test_volume_save_replaces_previous_file(void **state)
{
	struct vox_volume *a = pattern_volume(7, 5, 3, 1), *b = pattern_volume(3, 2, 1, 2), *w;
	char path[PATH_LEN];
	struct vox_err err;

	fx_path(state, "v.nrrd", path);
	vox_err_clear(&err);
	assert_int_equal(vox_volume_save(a, path, false, &err), 0);
	assert_int_equal(vox_volume_save(b, path, true, &err), 0);
	w = load_ok(path, &err);
	assert_int_equal(w->dx, 3);
	assert_memory_equal(w->dst, b->dst, 6);
	assert_int_equal(fx_count_files(state), 1);
	vox_volume_free(w);
	vox_volume_free(a);
	vox_volume_free(b);
}

static void test_volume_save_rejects_missing_directory(void **state)
{
	struct vox_volume *v = pattern_volume(7, 5, 3, 1);
	char path[PATH_LEN], spec[PATH_LEN + 8];
	struct vox_err err;

	fx_path(state, "nodir/v.nrrd", path);
	vox_err_clear(&err);
	assert_int_equal(vox_volume_save(v, path, false, &err), -ENOENT);
	assert_msg_names(&err, path);
	snprintf(spec, sizeof(spec), "raw:%s", path);
	assert_int_equal(vox_volume_save(v, spec, false, &err), -ENOENT);
	assert_msg_names(&err, path);
	assert_int_equal(fx_count_files(state), 0);
	vox_volume_free(v);
}

static void test_volume_save_rejects_bad_specs(void **state)
{
	struct vox_volume *v = pattern_volume(7, 5, 3, 1);
	char path[PATH_LEN], spec[PATH_LEN + 8];
	struct vox_err err;

	fx_path(state, "v.raw", path);
	snprintf(spec, sizeof(spec), "raw:%s", path);
	vox_err_clear(&err);
	assert_int_equal(vox_volume_save(v, spec, true, &err), -EINVAL);
	assert_msg_names(&err, path);
	assert_int_equal(vox_volume_save(v, "raw:", false, &err), -EINVAL);
	assert_msg_names(&err, "raw:");
	assert_int_equal(vox_volume_save(NULL, path, false, &err), -EINVAL);
	assert_int_equal(fx_count_files(state), 0);
	vox_volume_free(v);
}

static void test_volume_save_survives_allocation_failures_keeping_previous_file(void **state)
{
	static const struct {
		const char *file;
		bool raw;
	} outs[] = { { "v.nrrd", false }, { "v.nrrd.gz", false }, { "v.raw", true },
		     { "v.raw.gz", true } };
	struct vox_volume *old = pattern_volume(7, 5, 3, 1), *v = pattern_volume(7, 5, 3, 2), *w;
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
			assert_int_equal(vox_volume_save(old, spec, false, &err), 0);
			vox_alloc_fail_after(n);
			rc = vox_volume_save(v, spec, false, &err);
			vox_alloc_fail_after(0);
			if (rc) {
				assert_int_equal(rc, -ENOMEM);
				assert_msg_names(&err, path);
			}
			w = load_ok(load, &err);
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

/* ---- raw loads -------------------------------------------------------- */

static void test_volume_load_rejects_raw_too_short(void **state)
{
	uint8_t data[4096] = { 0 };
	char path[PATH_LEN], spec[PATH_LEN + 32];
	struct vox_err err;
	struct vox_volume *v = NULL;

	fx_path(state, "vol.raw", path);
	write_file(path, data, 1000, NULL, 0);
	snprintf(spec, sizeof(spec), "raw:16x16x16:%s", path);
	vox_err_clear(&err);
	assert_int_equal(vox_volume_load(spec, &v, &err), -EPROTO);
	assert_null(v);
	assert_msg_names(&err, path);
	assert_msg_names(&err, "1000");
	assert_msg_names(&err, "4096");
	expect_load_error(spec, -EPROTO, path, true);
}

static void test_volume_load_rejects_raw_too_long(void **state)
{
	uint8_t data[4097] = { 0 };
	char path[PATH_LEN], spec[PATH_LEN + 32];

	fx_path(state, "vol.raw", path);
	write_file(path, data, sizeof(data), NULL, 0);
	snprintf(spec, sizeof(spec), "raw:16x16x16:%s", path);
	expect_load_error(spec, -EPROTO, path, true);
	write_file(path, NULL, 0, NULL, 0);
	expect_load_error(spec, -EPROTO, path, true);
}

static void test_volume_load_rejects_endless_and_empty_streams(void **state)
{
	(void)state;
	expect_load_error("raw:4x4x4:/dev/zero", -EPROTO, "/dev/zero", false);
	expect_load_error("raw:4x4x4:/dev/null", -EPROTO, "/dev/null", false);
}

static void test_volume_load_rejects_zero_dimension(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];

	fx_path(state, "vol.raw", path);
	write_file(path, "x", 1, NULL, 0);
	snprintf(spec, sizeof(spec), "raw:0x1x1:%s", path);
	expect_load_error(spec, -EINVAL, path, true);
	snprintf(spec, sizeof(spec), "raw:1x1x0:%s", path);
	expect_load_error(spec, -EINVAL, path, true);
}

static void test_volume_load_rejects_dimension_above_4096(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 64];

	fx_path(state, "vol.raw", path);
	write_file(path, "x", 1, NULL, 0);
	snprintf(spec, sizeof(spec), "raw:4097x1x1:%s", path);
	expect_load_error(spec, -EINVAL, path, true);
	snprintf(spec, sizeof(spec), "raw:1x1x99999999999999999999999:%s", path);
	expect_load_error(spec, -EINVAL, path, true);
}

static void test_volume_load_rejects_overflowing_dims_without_allocating(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];

	fx_path(state, "vol.raw", path);
	write_file(path, "x", 1, NULL, 0);
	snprintf(spec, sizeof(spec), "raw:4096x4096x4096:%s", path);
	expect_load_error(spec, -EOVERFLOW, path, true);
	snprintf(spec, sizeof(spec), "raw:4096x4096x4096:%s.gz", path);
	expect_load_error(spec, -EOVERFLOW, path, true);
}

static void test_volume_load_rejects_malformed_raw_spec(void **state)
{
	static const char *const specs[] = {
		"raw:7x5:f.raw", "raw:7x5x3", "raw:7x5x3:", "raw:axbxc:f.raw", "raw:7x5x-3:f.raw",
		"raw:7*5*3:f.raw", "raw:",
	};

	(void)state;
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++)
		expect_load_error(specs[i], -EINVAL, specs[i], true);
}

static void test_volume_load_rejects_missing_file(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];

	fx_path(state, "absent.raw", path);
	snprintf(spec, sizeof(spec), "raw:2x2x2:%s", path);
	expect_load_error(spec, -ENOENT, path, true);
	fx_path(state, "absent.nrrd", path);
	expect_load_error(path, -ENOENT, path, true);
}

static void test_volume_load_rejects_directory(void **state)
{
	const struct fx *f = *state;

	expect_load_error(f->dir, -EISDIR, f->dir, true);
}

static void test_volume_load_rejects_empty_spec(void **state)
{
	struct vox_volume *v = NULL;
	struct vox_err err;

	(void)state;
	vox_err_clear(&err);
	assert_int_equal(vox_volume_load("", &v, &err), -EINVAL);
	assert_int_equal(vox_volume_load(NULL, &v, &err), -EINVAL);
	assert_null(v);
}

static void test_volume_load_rejects_bad_phantom_options(void **state)
{
	static const char *const specs[] = {
		"phantom:", "phantom:,noise=3", "phantom:head,noise=256", "phantom:head,noise=x",
		"phantom:head,noise=3x", "phantom:head,seed=4294967296", "phantom:head,colour=red",
		"phantom:an-unreasonably-long-phantom-name-for-the-buffer",
	};

	(void)state;
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++)
		expect_load_error(specs[i], -EINVAL, specs[i], true);
}

/* The marker phantom's voxels are a contract (phantom.h); here only the spec is under test. */
static void test_volume_load_passes_phantom_spec_through(void **state)
{
	static const char *const specs[] = { "phantom:marker", "phantom:marker,seed=7,noise=0" };
	struct vox_volume *v;
	struct vox_err err;

	(void)state;
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++) {
		v = load_ok(specs[i], &err);
		assert_int_equal(v->dx, 16);
		assert_int_equal(v->dy, 12);
		assert_int_equal(v->dz, 8);
		assert_int_equal(*vox_volume_dst_at(v, 2, 3, 1), 100);
		assert_int_equal(*vox_volume_dst_at(v, 12, 3, 1), 150);
		assert_memory_equal(v->src, v->dst, 16 * 12 * 8);
		assert_spans(v);
		vox_volume_free(v);
	}
	expect_load_error("phantom:nosuch", -EINVAL, "nosuch", true);
}

/* ---- gzip ------------------------------------------------------------- */

/* A 16x16x16 volume of incompressible bytes, gzipped, written to @name. */
static uint8_t *write_gz_volume(void **state, const char *name, char *path, size_t *gzlen,
				uint8_t *data)
{
	uint8_t *gz;

	random_bytes(data, 4096, 77);
	gz = gzip_bytes(data, 4096, gzlen);
	fx_path(state, name, path);
	write_file(path, gz, *gzlen, NULL, 0);
	return gz;
}

static void test_volume_load_rejects_truncated_gzip(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];
	uint8_t data[4096];
	size_t len;
	uint8_t *gz = write_gz_volume(state, "vol.raw.gz", path, &len, data);
	const size_t cuts[] = { len - 1, len - 4, len - 8, len / 2, 10, 2, 1 };

	snprintf(spec, sizeof(spec), "raw:16x16x16:%s", path);
	for (size_t i = 0; i < sizeof(cuts) / sizeof(cuts[0]); i++) {
		write_file(path, gz, cuts[i], NULL, 0);
		expect_load_error(spec, -EPROTO, path, false);
	}
	free(gz);
}

static void test_volume_load_rejects_corrupt_gzip(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];
	uint8_t data[4096];
	size_t len;
	uint8_t *gz = write_gz_volume(state, "vol.raw.gz", path, &len, data);

	snprintf(spec, sizeof(spec), "raw:16x16x16:%s", path);
	gz[len / 2] ^= 0x40;
	write_file(path, gz, len, NULL, 0);
	expect_load_error(spec, -EPROTO, path, false);
	gz[len / 2] ^= 0x40;
	gz[len - 2] ^= 0x01; /* the length in the trailer */
	write_file(path, gz, len, NULL, 0);
	expect_load_error(spec, -EPROTO, path, false);
	free(gz);
}

static void test_volume_load_rejects_gz_name_that_is_not_gzip(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];
	uint8_t data[4096] = { 0 };

	fx_path(state, "vol.raw.gz", path);
	write_file(path, data, sizeof(data), NULL, 0);
	snprintf(spec, sizeof(spec), "raw:16x16x16:%s", path);
	expect_load_error(spec, -EPROTO, path, false);
	write_file(path, NULL, 0, NULL, 0);
	snprintf(spec, sizeof(spec), "raw:1x1x1:%s", path);
	expect_load_error(spec, -EPROTO, path, false);
}

static void test_volume_load_rejects_gzip_with_trailing_garbage(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];
	uint8_t data[4096];
	size_t len;
	uint8_t *gz = write_gz_volume(state, "vol.raw.gz", path, &len, data);

	snprintf(spec, sizeof(spec), "raw:16x16x16:%s", path);
	write_file(path, gz, len, "junk", 4);
	expect_load_error(spec, -EPROTO, path, false);
	write_file(path, gz, len, "\0", 1);
	expect_load_error(spec, -EPROTO, path, false);
	write_file(path, gz, len, "\x1f", 1);
	expect_load_error(spec, -EPROTO, path, false);
	free(gz);
}

static void test_volume_load_rejects_gzip_decompressing_short(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];
	uint8_t data[4096];
	size_t len;
	uint8_t *gz = write_gz_volume(state, "vol.raw.gz", path, &len, data);

	snprintf(spec, sizeof(spec), "raw:16x16x17:%s", path);
	expect_load_error(spec, -EPROTO, path, false);
	free(gz);
}

static void test_volume_load_rejects_gzip_decompressing_long(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];
	uint8_t data[4096];
	size_t len, len2;
	uint8_t *gz = write_gz_volume(state, "vol.raw.gz", path, &len, data);
	uint8_t *extra;

	snprintf(spec, sizeof(spec), "raw:16x16x15:%s", path);
	expect_load_error(spec, -EPROTO, path, false);
	/* A second member that adds one byte to an otherwise exact stream. */
	extra = gzip_bytes((const uint8_t *)"z", 1, &len2);
	write_file(path, gz, len, extra, len2);
	snprintf(spec, sizeof(spec), "raw:16x16x16:%s", path);
	expect_load_error(spec, -EPROTO, path, false);
	free(extra);
	free(gz);
}

static void test_volume_load_accepts_concatenated_gzip_members(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];
	uint8_t data[4096];
	size_t la, lb;
	uint8_t *a, *b;
	struct vox_volume *v;
	struct vox_err err;

	random_bytes(data, sizeof(data), 5);
	a = gzip_bytes(data, 1000, &la);
	b = gzip_bytes(data + 1000, 3096, &lb);
	fx_path(state, "vol.raw.gz", path);
	write_file(path, a, la, b, lb);
	snprintf(spec, sizeof(spec), "raw:16x16x16:%s", path);
	v = load_ok(spec, &err);
	assert_memory_equal(v->src, data, sizeof(data));
	assert_spans(v);
	vox_volume_free(v);
	free(a);
	free(b);
}

static void test_volume_load_rejects_tiny_gzip_claiming_huge_volume_without_allocating(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 32];
	uint8_t data[4096];
	size_t len;
	uint8_t *gz = write_gz_volume(state, "vol.raw.gz", path, &len, data);

	snprintf(spec, sizeof(spec), "raw:4096x4096x64:%s", path);
	expect_load_error(spec, -EPROTO, path, true);
	free(gz);
}

/* ---- NRRD ------------------------------------------------------------- */

static void nrrd_expect(void **state, const char *header, const void *data, size_t n, int code,
			bool no_alloc)
{
	char path[PATH_LEN];

	fx_path(state, "vol.nrrd", path);
	write_nrrd(path, header, data, n);
	expect_load_error(path, code, path, no_alloc);
}

static void test_volume_load_rejects_nrrd_type_short(void **state)
{
	uint8_t data[96] = { 0 };
	struct vox_err err;
	struct vox_volume *v = NULL;
	char path[PATH_LEN];

	nrrd_expect(state, "NRRD0004\ntype: short\ndimension: 3\nsizes: 4 4 3\nencoding: raw\n",
		    data, 96, -EINVAL, true);
	fx_path(state, "vol.nrrd", path);
	vox_err_clear(&err);
	assert_int_equal(vox_volume_load(path, &v, &err), -EINVAL);
	assert_msg_names(&err, "'short'");
	nrrd_expect(state, "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 4 3\nencoding: raw\n",
		    data, 96, -EINVAL, true);
}

static void test_volume_load_rejects_nrrd_dimension_2(void **state)
{
	uint8_t data[16] = { 0 };

	nrrd_expect(state, "NRRD0004\ntype: uchar\ndimension: 2\nsizes: 4 4\nencoding: raw\n",
		    data, 16, -EINVAL, true);
	nrrd_expect(state, "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 1 4 4 1\nencoding: raw\n",
		    data, 16, -EINVAL, true);
}

static void test_volume_load_rejects_nrrd_detached_data_file(void **state)
{
	nrrd_expect(state, HDR_443 "encoding: raw\ndata file: vol.raw\n", NULL, 0, -EINVAL, true);
	nrrd_expect(state, HDR_443 "encoding: raw\ndatafile: vol.raw\n", NULL, 0, -EINVAL, true);
}

static void test_volume_load_rejects_nrrd_unknown_encodings(void **state)
{
	static const char *const enc[] = { "ascii", "text", "hex", "bzip2", "bz2", "zstd" };
	uint8_t data[48] = { 0 };

	for (size_t i = 0; i < sizeof(enc) / sizeof(enc[0]); i++) {
		char hdr[256];

		snprintf(hdr, sizeof(hdr), HDR_443 "encoding: %s\n", enc[i]);
		nrrd_expect(state, hdr, data, sizeof(data), -EINVAL, true);
	}
}

static void test_volume_load_rejects_nrrd_missing_required_fields(void **state)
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
		assert_int_equal(vox_volume_load(path, &v, &err), -EINVAL);
		assert_msg_names(&err, field[i]);
	}
}

static void test_volume_load_rejects_nrrd_huge_sizes_without_allocating(void **state)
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

static void test_volume_load_rejects_nrrd_lying_sizes_without_allocating(void **state)
{
	uint8_t data[64] = { 0 };
	size_t len;
	uint8_t *gz = gzip_bytes(data, sizeof(data), &len);

	nrrd_expect(state, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4096 4096 64\n"
		    "encoding: raw\n", data, sizeof(data), -EPROTO, true);
	nrrd_expect(state, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4096 4096 64\n"
		    "encoding: gzip\n", gz, len, -EPROTO, true);
	free(gz);
}

static void test_volume_load_rejects_nrrd_header_without_blank_line(void **state)
{
	nrrd_expect(state, HDR_443 "encoding: raw", NULL, 0, -EPROTO, true);
	nrrd_expect(state, "NRRD0004", NULL, 0, -EPROTO, true);
}

static void test_volume_load_rejects_truncated_nrrd_header(void **state)
{
	static const char cut[] = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4";
	char path[PATH_LEN];

	fx_path(state, "vol.nrrd", path);
	write_file(path, cut, sizeof(cut) - 1, NULL, 0);
	expect_load_error(path, -EPROTO, path, true);
	write_file(path, cut, 8, NULL, 0); /* magic without its newline */
	expect_load_error(path, -EPROTO, path, true);
}

static void test_volume_load_rejects_garbage_file(void **state)
{
	uint8_t junk[3000];
	char path[PATH_LEN];

	random_bytes(junk, sizeof(junk), 99);
	fx_path(state, "junk.nrrd", path);
	write_file(path, junk, sizeof(junk), NULL, 0);
	expect_load_error(path, -EINVAL, path, true);
	write_file(path, "hello world\n", 12, NULL, 0);
	expect_load_error(path, -EINVAL, path, true);
	write_file(path, "NRRD", 4, NULL, 0);
	expect_load_error(path, -EINVAL, path, true);
	write_file(path, NULL, 0, NULL, 0);
	expect_load_error(path, -EINVAL, path, true);
}

static void test_volume_load_rejects_whole_file_gzip_nrrd(void **state)
{
	static const char text[] = HDR_443 "encoding: raw\n\n";
	size_t len;
	uint8_t *gz = gzip_bytes((const uint8_t *)text, sizeof(text) - 1, &len);
	char path[PATH_LEN];

	fx_path(state, "vol.nrrd.gz", path);
	write_file(path, gz, len, NULL, 0);
	expect_load_error(path, -EINVAL, path, true);
	free(gz);
}

static void test_volume_load_rejects_nrrd_line_too_long(void **state)
{
	char hdr[2048];

	snprintf(hdr, sizeof(hdr), "NRRD0004\n# %01500d\n" HDR_443 "encoding: raw\n", 0);
	nrrd_expect(state, hdr, NULL, 0, -EPROTO, true);
}

static void test_volume_load_rejects_nrrd_header_too_big(void **state)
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
	fputs(HDR_443 "encoding: raw\n\n", f);
	assert_int_equal(fclose(f), 0);
	expect_load_error(path, -EPROTO, path, true);
}

static void test_volume_load_rejects_malformed_nrrd_lines(void **state)
{
	static const char *const hdr[] = {
		HDR_443 "encoding: raw\nno colon here\n",
		HDR_443 "encoding: raw\n: value without field\n",
		HDR_443 "encoding: raw\n \n",
	};

	for (size_t i = 0; i < sizeof(hdr) / sizeof(hdr[0]); i++)
		nrrd_expect(state, hdr[i], NULL, 0, -EPROTO, true);
}

static void test_volume_load_rejects_nrrd_bad_or_duplicate_fields(void **state)
{
	static const char *const hdr[] = {
		"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4\nencoding: raw\n",
		"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 3 1\nencoding: raw\n",
		"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 x\nencoding: raw\n",
		"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 -3\nencoding: raw\n",
		"NRRD0004\ntype: uchar\ndimension: three\nsizes: 4 4 3\nencoding: raw\n",
		HDR_443 "sizes: 4 4 3\nencoding: raw\n",
		HDR_443 "encoding: raw\nencoding: raw\n",
		HDR_443 "type: uchar\nencoding: raw\n",
		HDR_443 "encoding: raw\nbyte skip: 16\n",
		HDR_443 "encoding: raw\nline skip: 1\n",
		"NRRD0006\ntype: uchar\ndimension: 3\nsizes: 4 4 3\nencoding: raw\n",
	};
	uint8_t data[48] = { 0 };

	for (size_t i = 0; i < sizeof(hdr) / sizeof(hdr[0]); i++)
		nrrd_expect(state, hdr[i], data, sizeof(data), -EINVAL, true);
}

static void test_volume_load_rejects_nrrd_raw_data_short_and_long(void **state)
{
	uint8_t data[49] = { 0 };

	nrrd_expect(state, HDR_443 "encoding: raw\n", data, 47, -EPROTO, true);
	nrrd_expect(state, HDR_443 "encoding: raw\n", data, 49, -EPROTO, true);
	nrrd_expect(state, HDR_443 "encoding: raw\n", NULL, 0, -EPROTO, true);
}

static void test_volume_load_rejects_nrrd_bad_gzip_data(void **state)
{
	uint8_t data[48];
	size_t len;
	uint8_t *gz;

	random_bytes(data, sizeof(data), 4);
	gz = gzip_bytes(data, sizeof(data), &len);
	nrrd_expect(state, HDR_443 "encoding: gzip\n", gz, len - 3, -EPROTO, false);
	nrrd_expect(state, HDR_443 "encoding: gzip\n", data, sizeof(data), -EPROTO, false);
	gz[len / 2] ^= 0x10;
	nrrd_expect(state, HDR_443 "encoding: gzip\n", gz, len, -EPROTO, false);
	free(gz);
	gz = gzip_bytes(data, 47, &len);
	nrrd_expect(state, HDR_443 "encoding: gzip\n", gz, len, -EPROTO, false);
	free(gz);
}

static void test_volume_load_warns_on_nrrd_spacing_2(void **state)
{
	uint8_t data[48];
	char path[PATH_LEN];
	struct vox_volume *v;
	struct vox_err err;

	fill_pattern(data, 4, 4, 3, 1);
	fx_path(state, "vol.nrrd", path);
	write_nrrd(path, HDR_443 "encoding: raw\nspacings: 1 1 2\n", data, sizeof(data));
	v = load_ok(path, &err);
	assert_int_equal(err.code, 0);
	assert_string_equal(err.msg, "");
	if (!strstr(err.warn, path))
		fail_msg("warning '%s' does not name %s", err.warn, path);
	assert_memory_equal(v->dst, data, sizeof(data));
	vox_volume_free(v);

	write_nrrd(path, HDR_443 "encoding: raw\nspace dimension: 3\n"
		   "space directions: (1,0,0) (0,1,0) (0,0,2.5)\n", data, sizeof(data));
	v = load_ok(path, &err);
	assert_non_null(strstr(err.warn, path));
	vox_volume_free(v);
}

static void test_volume_load_accepts_nrrd_variants(void **state)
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

	fill_pattern(data, 4, 4, 3, 6);
	gz = gzip_bytes(data, sizeof(data), &len);
	fx_path(state, "vol.nrrd", path);
	for (size_t i = 0; i < sizeof(hdr) / sizeof(hdr[0]); i++) {
		struct vox_volume *v;
		struct vox_err err;
		bool is_gz = strstr(hdr[i], "encoding: g") != NULL;

		write_nrrd(path, hdr[i], is_gz ? gz : data, is_gz ? len : sizeof(data));
		v = load_ok(path, &err);
		assert_string_equal(err.warn, "");
		assert_int_equal(v->dx, 4);
		assert_int_equal(v->dy, 4);
		assert_int_equal(v->dz, 3);
		assert_memory_equal(v->src, data, sizeof(data));
		assert_spans(v);
		vox_volume_free(v);
	}
	free(gz);
}

/* ---- failure isolation and allocation walks ---------------------------- */

static void test_volume_load_failure_keeps_loaded_volume_intact(void **state)
{
	struct vox_volume *v = pattern_volume(7, 5, 3, 4), *held, *keep;
	char good[PATH_LEN], bad[PATH_LEN];
	uint8_t copy[105];
	struct vox_err err;

	fx_path(state, "good.nrrd", good);
	fx_path(state, "bad.nrrd", bad);
	vox_err_clear(&err);
	assert_int_equal(vox_volume_save(v, good, true, &err), 0);
	write_nrrd(bad, "NRRD0004\ntype: short\ndimension: 3\nsizes: 7 5 3\nencoding: raw\n",
		   v->dst, 105);

	held = load_ok(good, &err);
	keep = held;
	memcpy(copy, held->dst, sizeof(copy));
	assert_int_equal(vox_volume_load(bad, &held, &err), -EINVAL);
	assert_ptr_equal(held, keep);
	assert_int_equal(held->dx, 7);
	assert_memory_equal(held->dst, copy, sizeof(copy));
	assert_memory_equal(held->src, copy, sizeof(copy));
	assert_spans(held);

	write_nrrd(bad, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 7 5 3\nencoding: gzip\n",
		   "\x1f\x8b\x08\0\0\0\0\0\0\3garbage", 18);
	assert_int_equal(vox_volume_load(bad, &held, &err), -EPROTO);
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
		rc = vox_volume_load(spec, &v, &err);
		vox_alloc_fail_after(0);
		if (rc == 0) {
			passed = true;
			assert_memory_equal(v->dst, want, n);
			assert_memory_equal(v->src, want, n);
			assert_spans(v);
			vox_volume_free(v);
		} else {
			if (rc != -ENOMEM)
				fail_msg("%s with allocation %lu failing: %d %s", spec, k, rc, err.msg);
			assert_null(v);
			assert_msg_names(&err, spec[0] == 'r' ? strrchr(spec, ':') + 1 : spec);
			failed++;
		}
	}
	assert_true(passed);
	assert_true(failed >= 4);
}

static void test_volume_load_survives_allocation_failures(void **state)
{
	struct vox_volume *v = pattern_volume(7, 5, 3, 8);
	char path[PATH_LEN], spec[PATH_LEN + 32];
	struct vox_err err;

	vox_err_clear(&err);
	fx_path(state, "v.nrrd.gz", path);
	assert_int_equal(vox_volume_save(v, path, false, &err), 0);
	alloc_walk(path, v->dst, 105);

	fx_path(state, "v.nrrd", path);
	assert_int_equal(vox_volume_save(v, path, false, &err), 0);
	alloc_walk(path, v->dst, 105);

	fx_path(state, "v.raw", path);
	snprintf(spec, sizeof(spec), "raw:%s", path);
	assert_int_equal(vox_volume_save(v, spec, false, &err), 0);
	snprintf(spec, sizeof(spec), "raw:7x5x3:%s", path);
	alloc_walk(spec, v->dst, 105);

	fx_path(state, "v.raw.gz", path);
	snprintf(spec, sizeof(spec), "raw:%s", path);
	assert_int_equal(vox_volume_save(v, spec, false, &err), 0);
	snprintf(spec, sizeof(spec), "raw:7x5x3:%s", path);
	alloc_walk(spec, v->dst, 105);
	vox_volume_free(v);
}

#define T(name) cmocka_unit_test_setup_teardown(name, fx_setup, fx_teardown)

int main(void)
{
	const struct CMUnitTest tests[] = {
		T(test_volume_count_accepts_limits_and_rejects_outside),
		T(test_volume_check_dims_names_what_and_sizes),
		T(test_volume_new_is_zeroed_with_empty_spans),
		T(test_volume_new_rejects_bad_dims_with_errno_and_no_allocation),
		T(test_volume_new_reports_enomem_without_leaking),
		T(test_volume_free_null_is_noop),
		T(test_volume_dst_changed_finds_row_extent_and_max),
		T(test_volume_dst_changed_handles_full_width_rows),
		T(test_volume_dst_changed_matches_a_plain_scan),
		T(test_volume_reload_orig_copies_src_and_rebuilds_spans),
		T(test_volume_result_as_orig_copies_dst_to_src),
		T(test_volume_round_trips_raw),
		T(test_volume_round_trips_raw_gz),
		T(test_volume_round_trips_nrrd_raw),
		T(test_volume_round_trips_nrrd_gzip_by_flag),
		T(test_volume_round_trips_nrrd_gzip_by_suffix),
		T(test_volume_save_writes_expected_nrrd_header),
		T(test_volume_save_replaces_previous_file),
		T(test_volume_save_rejects_missing_directory),
		T(test_volume_save_rejects_bad_specs),
		T(test_volume_save_survives_allocation_failures_keeping_previous_file),
		T(test_volume_load_rejects_raw_too_short),
		T(test_volume_load_rejects_raw_too_long),
		T(test_volume_load_rejects_endless_and_empty_streams),
		T(test_volume_load_rejects_zero_dimension),
		T(test_volume_load_rejects_dimension_above_4096),
		T(test_volume_load_rejects_overflowing_dims_without_allocating),
		T(test_volume_load_rejects_malformed_raw_spec),
		T(test_volume_load_rejects_missing_file),
		T(test_volume_load_rejects_directory),
		T(test_volume_load_rejects_empty_spec),
		T(test_volume_load_rejects_bad_phantom_options),
		T(test_volume_load_passes_phantom_spec_through),
		T(test_volume_load_rejects_truncated_gzip),
		T(test_volume_load_rejects_corrupt_gzip),
		T(test_volume_load_rejects_gz_name_that_is_not_gzip),
		T(test_volume_load_rejects_gzip_with_trailing_garbage),
		T(test_volume_load_rejects_gzip_decompressing_short),
		T(test_volume_load_rejects_gzip_decompressing_long),
		T(test_volume_load_accepts_concatenated_gzip_members),
		T(test_volume_load_rejects_tiny_gzip_claiming_huge_volume_without_allocating),
		T(test_volume_load_rejects_nrrd_type_short),
		T(test_volume_load_rejects_nrrd_dimension_2),
		T(test_volume_load_rejects_nrrd_detached_data_file),
		T(test_volume_load_rejects_nrrd_unknown_encodings),
		T(test_volume_load_rejects_nrrd_missing_required_fields),
		T(test_volume_load_rejects_nrrd_huge_sizes_without_allocating),
		T(test_volume_load_rejects_nrrd_lying_sizes_without_allocating),
		T(test_volume_load_rejects_nrrd_header_without_blank_line),
		T(test_volume_load_rejects_truncated_nrrd_header),
		T(test_volume_load_rejects_garbage_file),
		T(test_volume_load_rejects_whole_file_gzip_nrrd),
		T(test_volume_load_rejects_nrrd_line_too_long),
		T(test_volume_load_rejects_nrrd_header_too_big),
		T(test_volume_load_rejects_malformed_nrrd_lines),
		T(test_volume_load_rejects_nrrd_bad_or_duplicate_fields),
		T(test_volume_load_rejects_nrrd_raw_data_short_and_long),
		T(test_volume_load_rejects_nrrd_bad_gzip_data),
		T(test_volume_load_warns_on_nrrd_spacing_2),
		T(test_volume_load_accepts_nrrd_variants),
		T(test_volume_load_failure_keeps_loaded_volume_intact),
		T(test_volume_load_survives_allocation_failures),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
