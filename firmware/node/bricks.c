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

/* Pass 1: per row (y, z) and x brick, into rmin/rmax[(z*dy + y)*nx + bx]. */
static void bricks_rows(const struct vox_volume *vol, uint32_t nx, uint8_t *rmin, uint8_t *rmax)
{
	for (size_t row = 0; row < (size_t)vol->dz * vol->dy; row++) {
		const uint8_t *d = vol->dst + row * vol->dx;

		for (uint32_t bx = 0; bx < nx; bx++) {
			uint32_t lo, hi;
			uint8_t mn = 255, mx = 0;

			bricks_range(bx, vol->dx, &lo, &hi);
			for (uint32_t x = lo; x < hi; x++) {
				mn = d[x] < mn ? d[x] : mn;
				mx = d[x] > mx ? d[x] : mx;
			}
			rmin[row * nx + bx] = mn;
			rmax[row * nx + bx] = mx;
		}
	}
}

/*
 * Fold @n lines of @len bricks (line i at [i*len]) over the index ranges
 * of @nb bricks along an axis of @dim lines into omin/omax[b*len ...].
 */
static void bricks_fold(const uint8_t *imin, const uint8_t *imax, uint32_t dim, uint32_t nb,
			size_t len, uint8_t *omin, uint8_t *omax)
{
	memset(omin, 255, (size_t)nb * len);
	memset(omax, 0, (size_t)nb * len);
	for (uint32_t b = 0; b < nb; b++) {
		uint32_t lo, hi;

		bricks_range(b, dim, &lo, &hi);
		for (uint32_t i = lo; i < hi; i++)
			for (size_t k = 0; k < len; k++) {
				uint8_t mn = imin[i * len + k], mx = imax[i * len + k];
				uint8_t *om = &omin[b * len + k], *oM = &omax[b * len + k];

				*om = mn < *om ? mn : *om;
				*oM = mx > *oM ? mx : *oM;
			}
	}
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
	if (!rmin || !rmax || !pmin || !pmax || !b->min || !b->max) {
		vox_bricks_free(b);
		b = NULL;
		errno = ENOMEM;
		goto out_free;
	}
	bricks_rows(vol, b->nx, rmin, rmax);
	/* pass 2, along y within each slice; pass 3, along z */
	for (uint32_t z = 0; z < vol->dz; z++)
		bricks_fold(rmin + (size_t)z * vol->dy * b->nx, rmax + (size_t)z * vol->dy * b->nx,
			    vol->dy, b->ny, b->nx, pmin + (size_t)z * b->ny * b->nx,
			    pmax + (size_t)z * b->ny * b->nx);
	bricks_fold(pmin, pmax, vol->dz, b->nz, (size_t)b->ny * b->nx, b->min, b->max);
out_free:
	vox_free(pmax);
	vox_free(pmin);
	vox_free(rmax);
	vox_free(rmin);
	return b;
}

void vox_bricks_free(struct vox_bricks *b)
{
	if (!b)
		return;
	vox_free(b->min);
	vox_free(b->max);
	vox_free(b);
}
