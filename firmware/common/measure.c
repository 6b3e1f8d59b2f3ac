/*
 * measure.c - measurements of a label set (measure.h).
 *
 * One pass over the voxels: count, coordinate sums, bounding box; and for
 * each voxel in the set, its 26 neighbours: an outside neighbour across a
 * face adds a face to the face count, and every outside neighbour adds a
 * line crossing to its direction's count.  Outside the volume is outside.
 * Every figure is an integer sum over the voxels (the centroid's too), so
 * slabs measured apart, each with its neighbours' border slices, add up
 * to exactly the whole's (vox_measure_slab).
 */
#include "measure.h"

#include <math.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

/* tools/gen_crofton_weights.py: the sphere's share of one direction of each kind */
#define CROFTON_AXIS  0.045780
#define CROFTON_FACE  0.036981
#define CROFTON_BODY  0.035194

/* The crossings of voxel (x, y, z), which is in; d[2] is the buffer's depth. */
static void ms_voxel(const uint8_t *label, const uint32_t d[3], uint32_t x, uint32_t y, uint32_t z,
		     struct vox_measure_sums *a)
{
	const size_t sy = d[0], sz = (size_t)d[0] * d[1];
	const size_t i = (size_t)z * sz + (size_t)y * sy + x;
	const uint32_t p[3] = { x, y, z };

	for (int dz = -1; dz <= 1; dz++)
		for (int dy = -1; dy <= 1; dy++)
			for (int dx = -1; dx <= 1; dx++) {
				const int off[3] = { dx, dy, dz };
				int k = (dx != 0) + (dy != 0) + (dz != 0);
				bool out = false;

				if (k == 0)
					continue;
				for (int ax = 0; ax < 3; ax++)
					out |= (off[ax] < 0 && p[ax] == 0) ||
					       (off[ax] > 0 && p[ax] + 1 == d[ax]);
				if (!out)
					out = !label[(ptrdiff_t)i + dz * (ptrdiff_t)sz +
						     dy * (ptrdiff_t)sy + dx];
				if (out) {
					a->cross[k - 1]++;
					a->faces += k == 1;
				}
			}
}

/* Whether voxel @i (at x, y, z) has all 26 neighbours in: no crossing to count. */
static bool ms_interior(const uint8_t *label, const uint32_t d[3], size_t i, uint32_t x,
			uint32_t y, uint32_t z)
{
	const size_t sy = d[0], sz = (size_t)d[0] * d[1];

	if (x == 0 || y == 0 || z == 0 || x + 1 == d[0] || y + 1 == d[1] || z + 1 == d[2])
		return false;
	/* the six face neighbours first: most boundary voxels fail there */
	if (!label[i - 1] || !label[i + 1] || !label[i - sy] || !label[i + sy] || !label[i - sz] ||
	    !label[i + sz])
		return false;
	for (int dz = -1; dz <= 1; dz++)
		for (int dy = -1; dy <= 1; dy++)
			if (!label[(ptrdiff_t)i + dz * (ptrdiff_t)sz + dy * (ptrdiff_t)sy - 1] ||
			    !label[(ptrdiff_t)i + dz * (ptrdiff_t)sz + dy * (ptrdiff_t)sy + 1] ||
			    !label[(ptrdiff_t)i + dz * (ptrdiff_t)sz + dy * (ptrdiff_t)sy])
				return false;
	return true;
}

void vox_measure_sums_init(struct vox_measure_sums *s)
{
	memset(s, 0, sizeof(*s));
	for (int ax = 0; ax < 3; ax++)
		s->lo[ax] = UINT32_MAX;
}

void vox_measure_sums_add(struct vox_measure_sums *a, const struct vox_measure_sums *b)
{
	a->voxels += b->voxels;
	a->faces += b->faces;
	for (int k = 0; k < 3; k++) {
		a->cross[k] += b->cross[k];
		a->sum[k] += b->sum[k];
		a->lo[k] = b->lo[k] < a->lo[k] ? b->lo[k] : a->lo[k];
		a->hi[k] = b->hi[k] > a->hi[k] ? b->hi[k] : a->hi[k];
	}
}

void vox_measure_slab(const uint8_t *label, uint32_t dx, uint32_t dy, uint32_t nz, uint32_t z0,
		      uint32_t z1, uint32_t zoff, struct vox_measure_sums *a)
{
	const uint32_t d[3] = { dx, dy, nz };

	for (uint32_t z = z0; z < z1 && z < nz; z++) {
		size_t i = (size_t)z * dx * dy;

		for (uint32_t y = 0; y < dy; y++)
			for (uint32_t x = 0; x < dx; x++, i++) {
				const uint32_t p[3] = { x, y, z - z0 + zoff };

				if (!label[i])
					continue;
				a->voxels++;
				for (int ax = 0; ax < 3; ax++) {
					a->sum[ax] += p[ax];
					a->lo[ax] = p[ax] < a->lo[ax] ? p[ax] : a->lo[ax];
					a->hi[ax] = p[ax] > a->hi[ax] ? p[ax] : a->hi[ax];
				}
				if (!ms_interior(label, d, i, x, y, z))
					ms_voxel(label, d, x, y, z, a);
			}
	}
}

static int ms_check_spacing(const double sp[3], struct vox_err *err)
{
	if (!(sp[0] > 0) || sp[0] != sp[1] || sp[0] != sp[2])
		return vox_err_set(err, -EINVAL,
				   "measure: voxel size %g,%g,%g: the area needs cubic voxels",
				   sp[0], sp[1], sp[2]);
	return 0;
}

int vox_measure_finish(const struct vox_measure_sums *a, const double sp[3],
		       struct vox_measure *m, struct vox_err *err)
{
	double s = sp[0];
	int ret = ms_check_spacing(sp, err);

	if (ret)
		return ret;
	memset(m, 0, sizeof(*m));
	m->voxels = a->voxels;
	if (!a->voxels)
		return 0;
	m->volume = (double)a->voxels * sp[0] * sp[1] * sp[2];
	/* 6 axis directions at |d| 1, 12 face diagonals at sqrt 2, 8 body diagonals at sqrt 3 */
	m->area = 4 * s * s *
		  (CROFTON_AXIS * (double)a->cross[0] + CROFTON_FACE * (double)a->cross[1] / sqrt(2) +
		   CROFTON_BODY * (double)a->cross[2] / sqrt(3));
	m->area_faces = (double)a->faces * s * s;
	for (int ax = 0; ax < 3; ax++) {
		m->bbox[2 * ax] = a->lo[ax];
		m->bbox[2 * ax + 1] = a->hi[ax] + 1;
		m->centroid[ax] = (double)a->sum[ax] / (double)a->voxels;
	}
	return 0;
}

int vox_measure_label(const uint8_t *label, uint32_t dx, uint32_t dy, uint32_t dz,
		      const double spacing[3], struct vox_measure *m, struct vox_err *err)
{
	struct vox_measure_sums a;
	int ret;

	if (!dx || !dy || !dz)
		return vox_err_set(err, -EINVAL, "measure: empty volume %ux%ux%u", dx, dy, dz);
	ret = ms_check_spacing(spacing, err);
	if (ret)
		return ret;
	vox_measure_sums_init(&a);
	vox_measure_slab(label, dx, dy, dz, 0, dz, 0, &a);
	return vox_measure_finish(&a, spacing, m, err);
}

double vox_measure_distance(const double a[3], const double b[3], const double spacing[3])
{
	double s = 0;

	for (int ax = 0; ax < 3; ax++) {
		double d = (a[ax] - b[ax]) * spacing[ax];

		s += d * d;
	}
	return sqrt(s);
}

int vox_measure_format(const struct vox_measure *m, const char *unit, char *buf, size_t len)
{
	const char *u = unit && unit[0] ? unit : "voxel";
	int n = snprintf(buf, len,
			 "region: %llu voxels, volume %.6g %s^3, area %.6g %s^2 (voxel faces %.6g), "
			 "box x %u:%u y %u:%u z %u:%u, centroid %.3f,%.3f,%.3f",
			 (unsigned long long)m->voxels, m->volume, u, m->area, u, m->area_faces,
			 m->bbox[0], m->bbox[1], m->bbox[2], m->bbox[3], m->bbox[4], m->bbox[5],
			 m->centroid[0], m->centroid[1], m->centroid[2]);

	return n < 0 || (size_t)n >= len ? -ENOSPC : n;
}
