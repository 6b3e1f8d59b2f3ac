/*
 * bricks.c - the min/max grid (bricks.h), built in three separable passes
 * (along x per row, then y, then z), each reading one brick plus its apron
 * voxel: O(voxels) with a factor of about (9/8) per pass.
 */
#include "bricks.h"

#include <errno.h>
#include <string.h>

#include "common/alloc.h"

/* Range [lo, hi) of voxel indices brick @b covers along an axis of @dim voxels, apron included. */
static void bricks_range(uint32_t b, uint32_t dim, uint32_t *lo, uint32_t *hi)
{
	*lo = b << VOX_BRICK_SHIFT;
	*hi = *lo + VOX_BRICK + 1;
	if (*hi > dim)
		*hi = dim;
}

struct vox_bricks *vox_bricks_new(const struct vox_volume *vol)
{
	struct vox_bricks *b = vox_calloc(1, sizeof(*b));
	uint8_t *rmin = NULL, *rmax = NULL, *pmin = NULL, *pmax = NULL;
	size_t nrow, nplane, n;

	if (!b)
		return NULL;
	b->nx = (vol->dx + VOX_BRICK - 1) >> VOX_BRICK_SHIFT;
	b->ny = (vol->dy + VOX_BRICK - 1) >> VOX_BRICK_SHIFT;
	b->nz = (vol->dz + VOX_BRICK - 1) >> VOX_BRICK_SHIFT;
	nrow = (size_t)vol->dz * vol->dy * b->nx;    /* per row (y, z), per x brick */
	nplane = (size_t)vol->dz * b->ny * b->nx;    /* per slice z, per (x, y) brick */
	n = (size_t)b->nz * b->ny * b->nx;
	rmin = vox_malloc(nrow);
	rmax = vox_malloc(nrow);
	pmin = vox_malloc(nplane);
	pmax = vox_malloc(nplane);
	b->min = vox_malloc(n);
	b->max = vox_malloc(n);
	if (!rmin || !rmax || !pmin || !pmax || !b->min || !b->max)
		goto err_free;

	for (size_t row = 0; row < (size_t)vol->dz * vol->dy; row++) {
		const uint8_t *d = vol->dst + row * vol->dx;
		for (uint32_t bx = 0; bx < b->nx; bx++) {
			uint32_t lo, hi;
			uint8_t mn = 255, mx = 0;

			bricks_range(bx, vol->dx, &lo, &hi);
			for (uint32_t x = lo; x < hi; x++) {
				mn = d[x] < mn ? d[x] : mn;
				mx = d[x] > mx ? d[x] : mx;
			}
			rmin[row * b->nx + bx] = mn;
			rmax[row * b->nx + bx] = mx;
		}
	}
	memset(pmin, 255, nplane);
	memset(pmax, 0, nplane);
	for (uint32_t z = 0; z < vol->dz; z++)
		for (uint32_t by = 0; by < b->ny; by++) {
			uint32_t lo, hi;
			uint8_t *omin = pmin + ((size_t)z * b->ny + by) * b->nx;
			uint8_t *omax = pmax + ((size_t)z * b->ny + by) * b->nx;

			bricks_range(by, vol->dy, &lo, &hi);
			for (uint32_t y = lo; y < hi; y++) {
				const uint8_t *imin = rmin + ((size_t)z * vol->dy + y) * b->nx;
				const uint8_t *imax = rmax + ((size_t)z * vol->dy + y) * b->nx;
				for (uint32_t bx = 0; bx < b->nx; bx++) {
					omin[bx] = imin[bx] < omin[bx] ? imin[bx] : omin[bx];
					omax[bx] = imax[bx] > omax[bx] ? imax[bx] : omax[bx];
				}
			}
		}
	memset(b->min, 255, n);
	memset(b->max, 0, n);
	for (uint32_t bz = 0; bz < b->nz; bz++) {
		uint32_t lo, hi;
		size_t plane = (size_t)b->ny * b->nx;

		bricks_range(bz, vol->dz, &lo, &hi);
		for (uint32_t z = lo; z < hi; z++)
			for (size_t k = 0; k < plane; k++) {
				uint8_t mn = pmin[z * plane + k], mx = pmax[z * plane + k];
				uint8_t *om = &b->min[bz * plane + k], *oM = &b->max[bz * plane + k];

				*om = mn < *om ? mn : *om;
				*oM = mx > *oM ? mx : *oM;
			}
	}
	vox_free(pmax);
	vox_free(pmin);
	vox_free(rmax);
	vox_free(rmin);
	return b;

err_free:
	vox_free(pmax);
	vox_free(pmin);
	vox_free(rmax);
	vox_free(rmin);
	vox_bricks_free(b);
	errno = ENOMEM;
	return NULL;
}

void vox_bricks_free(struct vox_bricks *b)
{
	if (!b)
		return;
	vox_free(b->min);
	vox_free(b->max);
	vox_free(b);
}
