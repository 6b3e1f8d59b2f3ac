/*
 * volume.c - the volume object: allocation with overflow checks, the two
 * voxel sets, and the row summary the renderer's empty-space skip uses.
 * The file formats live in nrrd.c and rawvol.c, the specs in dataset.c.
 */
#include "volume.h"

#include <inttypes.h>
#include <string.h>

#include "alloc.h"

_Static_assert(VOX_VOXELS_MAX <= SIZE_MAX / 2, "two voxel sets must fit in size_t");
_Static_assert(VOX_DIM_MAX <= UINT16_MAX, "struct vox_rowspan holds x in 16 bits");

/* ---- dimensions and the volume object ---------------------------------- */

static bool dim_ok(uint64_t d)
{
	return d >= 1 && d <= VOX_DIM_MAX;
}

size_t vox_volume_count(uint64_t dx, uint64_t dy, uint64_t dz)
{
	uint64_t n;

	if (!dim_ok(dx) || !dim_ok(dy) || !dim_ok(dz))
		return 0;
	n = dx * dy * dz; /* at most 2^36: no overflow in 64 bits */
	if (n > VOX_VOXELS_MAX)
		return 0;
	return (size_t)n;
}

int vox_volume_check_dims(uint64_t dx, uint64_t dy, uint64_t dz, const char *what,
			  struct vox_err *err)
{
	if (!what)
		what = "volume";
	if (!dim_ok(dx) || !dim_ok(dy) || !dim_ok(dz))
		return vox_err_set(err, -EINVAL,
				   "%s: dimensions %" PRIu64 "x%" PRIu64 "x%" PRIu64
				   " out of range (each 1..%u)", what, dx, dy, dz, VOX_DIM_MAX);
	if (!vox_volume_count(dx, dy, dz))
		return vox_err_set(err, -EOVERFLOW,
				   "%s: %" PRIu64 "x%" PRIu64 "x%" PRIu64 " = %" PRIu64
				   " voxels, more than the limit %lu", what, dx, dy, dz,
				   dx * dy * dz, (unsigned long)VOX_VOXELS_MAX);
	return 0;
}

struct vox_volume *vox_volume_new(uint32_t dx, uint32_t dy, uint32_t dz)
{
	struct vox_volume *v;
	size_t n;
	int rc;

	rc = vox_volume_check_dims(dx, dy, dz, NULL, NULL);
	if (rc) {
		errno = -rc;
		return NULL;
	}
	n = vox_volume_count(dx, dy, dz);

	v = vox_calloc(1, sizeof(*v));
	if (!v)
		goto err_nomem;
	v->dx = dx;
	v->dy = dy;
	v->dz = dz;
	for (int i = 0; i < 3; i++)
		v->spacing[i] = 1.0;
	v->src = vox_calloc(n, 1);
	if (!v->src)
		goto err_free_v;
	v->dst = vox_calloc(n, 1);
	if (!v->dst)
		goto err_free_src;
	v->span = vox_calloc((size_t)dy * dz, sizeof(*v->span));
	if (!v->span)
		goto err_free_dst;
	v->runs = vox_calloc(3, sizeof(*v->runs));
	if (!v->runs)
		goto err_free_span;
	return v;

err_free_span:
	vox_free(v->span);
err_free_dst:
	vox_free(v->dst);
err_free_src:
	vox_free(v->src);
err_free_v:
	vox_free(v);
err_nomem:
	errno = ENOMEM;
	return NULL;
}

void vox_volume_copy_spacing(struct vox_volume *to, const struct vox_volume *from)
{
	memcpy(to->spacing, from->spacing, sizeof(to->spacing));
	memcpy(to->unit, from->unit, sizeof(to->unit));
}

static void volume_drop_runs(struct vox_volume *v)
{
	for (int k = 0; v->runs && k < 3; k++) {
		vox_free(v->runs[k].off);
		vox_free(v->runs[k].runs);
		memset(&v->runs[k], 0, sizeof(v->runs[k]));
	}
}

void vox_volume_free(struct vox_volume *v)
{
	if (!v)
		return;
	volume_drop_runs(v);
	vox_free(v->runs);
	vox_free(v->span);
	vox_free(v->dst);
	vox_free(v->src);
	vox_free(v);
}

/*
 * The row summary runs after every load and every change to .dst, so it is
 * written for speed: the zero margins are skipped a 64-bit word at a time,
 * and the maximum is taken in blocks of 16, a fixed trip count gcc -O2
 * vectorises (SSE2 / NEON).  Measured on 512x512x128 at -O2 (x86-64): a
 * byte-at-a-time scan took 17-25 ms, this 7-16 ms depending on how much air
 * (and noise in it) the volume has.
 */
static uint32_t first_nonzero(const uint8_t *row, uint32_t dx)
{
	uint32_t x = 0;
	uint64_t w;

	for (; x + 8 <= dx; x += 8) {
		memcpy(&w, row + x, 8);
		if (w)
			break;
	}
	while (x < dx && row[x] == 0)
		x++;
	return x;
}

/* One past the last non-zero voxel; the row has one. */
static uint32_t end_nonzero(const uint8_t *row, uint32_t dx)
{
	uint32_t x = dx;
	uint64_t w;

	for (; x >= 8; x -= 8) {
		memcpy(&w, row + x - 8, 8);
		if (w)
			break;
	}
	while (row[x - 1] == 0)
		x--;
	return x;
}

static struct vox_rowspan span_of_row(const uint8_t *row, uint32_t dx)
{
	struct vox_rowspan s = { 0, 0, 0 };
	uint32_t lo, hi, x;
	uint8_t max = 0;

	lo = first_nonzero(row, dx);
	if (lo == dx)
		return s;
	hi = end_nonzero(row, dx);
	for (x = lo; x + 16 <= hi; x += 16) {
		const uint8_t *p = row + x; /* p[k], not row[x + k]: no unsigned wrap to rule out */

		for (int k = 0; k < 16; k++)
			max = p[k] > max ? p[k] : max;
	}
	for (; x < hi; x++)
		max = row[x] > max ? row[x] : max;
	s.lo = (uint16_t)lo;
	s.hi = (uint16_t)hi;
	s.max = max;
	return s;
}

void vox_volume_dst_changed(struct vox_volume *v)
{
	size_t rows = (size_t)v->dy * v->dz;
	const uint8_t *row = v->dst;

	volume_drop_runs(v);
	for (size_t r = 0; r < rows; r++, row += v->dx)
		v->span[r] = span_of_row(row, v->dx);
}

void vox_volume_reload_orig(struct vox_volume *v)
{
	memcpy(v->dst, v->src, vox_volume_count(v->dx, v->dy, v->dz));
	vox_volume_dst_changed(v);
}

void vox_volume_result_as_orig(struct vox_volume *v)
{
	memcpy(v->src, v->dst, vox_volume_count(v->dx, v->dy, v->dz));
}
