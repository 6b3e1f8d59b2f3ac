/*
 * volfile.c - helpers for the tests of volume files and specs.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "support/volfile.h"

#include "common/alloc.h"
#include "common/dataset.h"

void vf_write_file(const char *path, const void *a, size_t na, const void *b, size_t nb)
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
uint8_t *vf_gzip_bytes(const uint8_t *data, size_t n, size_t *len)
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
void vf_fill_pattern(uint8_t *p, uint32_t dx, uint32_t dy, uint32_t dz, unsigned seed)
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

void vf_random_bytes(uint8_t *p, size_t n, uint32_t seed)
{
	for (size_t i = 0; i < n; i++) {
		seed = seed * 1103515245u + 12345u;
		p[i] = (uint8_t)(seed >> 16);
	}
}

void vf_assert_spans(const struct vox_volume *v)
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

void vf_assert_msg_names(const struct vox_err *err, const char *name)
{
	if (!strstr(err->msg, name))
		fail_msg("message '%s' does not name '%s'", err->msg, name);
}

/* Load @spec, expect @code, no volume, a message naming @name, and (if @no_alloc) no allocation. */
void vf_expect_load_error(const char *spec, int code, const char *name, bool no_alloc)
{
	struct vox_volume *v = NULL;
	struct vox_err err;
	unsigned long before = vox_alloc_count();
	int rc;

	vox_err_clear(&err);
	rc = vox_dataset_load(spec, &v, &err);
	if (rc != code)
		fail_msg("%s: got %d (%s), expected %d", spec, rc, err.msg, code);
	assert_null(v);
	assert_int_equal(err.code, code);
	vf_assert_msg_names(&err, name);
	if (no_alloc)
		assert_int_equal(vox_alloc_count(), before);
}

struct vox_volume *vf_pattern_volume(uint32_t dx, uint32_t dy, uint32_t dz, unsigned seed)
{
	struct vox_volume *v = vox_volume_new(dx, dy, dz);

	assert_non_null(v);
	vf_fill_pattern(v->dst, dx, dy, dz, seed);
	vox_volume_dst_changed(v);
	return v;
}

struct vox_volume *vf_load_ok(const char *spec, struct vox_err *err)
{
	struct vox_volume *v = NULL;
	int rc;

	vox_err_clear(err);
	rc = vox_dataset_load(spec, &v, err);
	if (rc)
		fail_msg("%s: %d %s", spec, rc, err->msg);
	assert_non_null(v);
	return v;
}

/* Write "<header>\n" then @data to @path. */
void vf_write_nrrd(const char *path, const char *header, const void *data, size_t n)
{
	char hdr[4096];
	int len = snprintf(hdr, sizeof(hdr), "%s\n", header);

	assert_true(len > 0 && (size_t)len < sizeof(hdr));
	vf_write_file(path, hdr, (size_t)len, data, n);
}
