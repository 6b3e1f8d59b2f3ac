/*
 * measure.h - 3D measurements of a label set (region.h): voxel count,
 * volume, surface area, bounding box, centroid; and the distance between
 * two points (docs/geometry.md "Regions and measurements").
 *
 * Surface area is a Crofton estimate, not a voxel-face count: for each of
 * the 26 lattice directions d the voxels whose neighbour at +d is outside
 * are counted (the crossings of the lattice lines along d with the
 * surface); sum over directions of weight(d) * count(d) / |d|, times 4,
 * estimates the area of the smooth surface the voxels digitise (Cauchy-
 * Crofton: the mean of |n.u| over the sphere is 1/2).  The weights are the
 * directions' Voronoi shares of the sphere (tools/gen_crofton_weights.py).
 * On a digitised ball it is within about 1 % of 4 pi r^2, where the face
 * count (also given: the area of the union of voxel cubes) is about 1.5x;
 * on faces parallel to the axes it reads about 7 % low (measured:
 * docs/geometry.md).
 *
 * Threading: the functions only read their inputs and write their outputs.
 */
#ifndef VOX_MEASURE_H
#define VOX_MEASURE_H

#include <stddef.h>
#include <stdint.h>

#include "error.h"

struct vox_measure {
	uint64_t voxels;
	double volume;           /* voxels * sx * sy * sz (unit^3) */
	double area;             /* Crofton estimate of the surface (unit^2) */
	double area_faces;       /* exposed voxel faces (unit^2): the union of the cubes */
	uint32_t bbox[6];        /* x0, x1, y0, y1, z0, z1: voxels, half-open (all 0 if empty) */
	double centroid[3];      /* mean voxel centre, in voxels (0, 0, 0 if empty) */
};

/*
 * Measure the voxels of @label (dx*dy*dz bytes, non-zero = in) with voxel
 * size @spacing (x, y, z; > 0).  The area needs cubic voxels (every loaded
 * volume has them): -EINVAL with a message for unequal spacings or sizes of
 * 0, else 0.
 */
int vox_measure_label(const uint8_t *label, uint32_t dx, uint32_t dy, uint32_t dz,
		      const double spacing[3], struct vox_measure *m, struct vox_err *err);

/*
 * One line of @m into @buf (@len bytes): voxels, volume, area (and the
 * face count), box, centroid, with @unit ("" = voxels).  Returns the
 * length, or -ENOSPC if it does not fit.
 */
int vox_measure_format(const struct vox_measure *m, const char *unit, char *buf, size_t len);

/*
 * The sums a measurement is made from, exact integers, so the sums of
 * slabs add up to the whole volume's (a cluster's nodes measure their
 * slabs, the root adds them: the same figures as one process).
 * cross[k-1]: line crossings along the directions with k non-zero
 * components; box inclusive, lo UINT32_MAX and hi 0 while empty.
 */
struct vox_measure_sums {
	uint64_t voxels, cross[3], faces, sum[3];
	uint32_t lo[3], hi[3];
};

/* @s as it is before any voxel. */
void vox_measure_sums_init(struct vox_measure_sums *s);

/* Add @b to @a. */
void vox_measure_sums_add(struct vox_measure_sums *a, const struct vox_measure_sums *b);

/*
 * Add the voxels of slices [@z0, @z1) of @label (dx*dy*nz bytes, non-zero =
 * in; slices and voxels beyond the buffer are outside) to @s, slice z at
 * global depth z - @z0 + @zoff.  Neighbours in slices outside [z0, z1) but
 * inside the buffer are read: a slab with one halo slice each side
 * (the neighbours' labels, or 0 at the volume's ends) gives the slab's
 * exact share of the volume's sums.
 */
void vox_measure_slab(const uint8_t *label, uint32_t dx, uint32_t dy, uint32_t nz, uint32_t z0,
		      uint32_t z1, uint32_t zoff, struct vox_measure_sums *s);

/*
 * The measurement of @s with voxel size @spacing (as vox_measure_label:
 * -EINVAL for unequal spacings, else 0).
 */
int vox_measure_finish(const struct vox_measure_sums *s, const double spacing[3],
		       struct vox_measure *m, struct vox_err *err);

/* Distance between voxel positions @a and @b with voxel size @spacing (unit). */
double vox_measure_distance(const double a[3], const double b[3], const double spacing[3]);

#endif
