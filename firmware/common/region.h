/*
 * region.h - region growing: the voxels connected to a seed whose values
 * lie in [lo, hi] (docs/geometry.md "Regions and measurements").
 *
 * Connectivity 6 joins voxels sharing a face, 26 also those sharing an edge
 * or a corner.  Only voxels inside the VOI take part.  The result is a
 * label set: one byte per voxel of the volume, 1 in the region, 0 outside.
 *
 * Threading: vox_region_grow() only reads @vol and writes @label.
 */
#ifndef VOX_REGION_H
#define VOX_REGION_H

#include <stdbool.h>
#include <stdint.h>

#include "error.h"
#include "geometry.h"
#include "volume.h"

struct vox_region_params {
	uint32_t seed[3];        /* x, y, z: inside the VOI */
	uint8_t lo, hi;          /* values lo..hi (inclusive) belong to the region */
	unsigned connectivity;   /* 6 or 26 */
	struct vox_voi voi;      /* where the region may grow */
};

/*
 * Grow the region of @p over @vol's processed voxels (dst) into @label
 * (dx*dy*dz bytes, cleared first), its voxel count in *@count (0 when the
 * seed's own value is outside [lo, hi]).  Returns 0, -EINVAL with a
 * message (seed outside the VOI or the volume, lo > hi, connectivity not 6
 * or 26, bad VOI) or -ENOMEM.
 */
int vox_region_grow(const struct vox_volume *vol, const struct vox_region_params *p,
		    uint8_t *label, uint64_t *count, struct vox_err *err);

/*
 * Check @p against a volume of @dx x @dy x @dz: 0, or -EINVAL with the
 * message vox_region_grow gives.
 */
int vox_region_check(const struct vox_region_params *p, uint32_t dx, uint32_t dy, uint32_t dz,
		     struct vox_err *err);

/*
 * One slab's share of a region grown across slabs (a cluster node's round,
 * docs/geometry.md "Regions on a cluster").  @values and @label hold @nz
 * slices of @dx x @dy (the slab; @label is not cleared: it holds the
 * region found so far).  The region grows inside the slab and @p->voi
 * (here in slab coordinates: z relative to the slab, clipped to it) from
 * (a) @p->seed (slab coordinates) when @seed_here, and (b) every voxel of
 * the slab's first (last) slice that belongs and touches, under the
 * connectivity, a labelled voxel of @below (@above): the neighbours' border
 * slices of labels, NULL where there is none.  *@added is the number of
 * voxels labelled now.  Returns 0 or -ENOMEM (said in @err).
 */
int vox_region_grow_slab(const uint8_t *values, uint8_t *label, uint32_t dx, uint32_t dy,
			 uint32_t nz, const struct vox_region_params *p, bool seed_here,
			 const uint8_t *below, const uint8_t *above, uint64_t *added,
			 struct vox_err *err);

/* Parse "LO:HI" (0..255, LO <= HI) for --@opt.  Returns 0 or -EINVAL naming @opt. */
int vox_region_parse_range(const char *opt, const char *arg, uint8_t *lo, uint8_t *hi,
			   struct vox_err *err);

#endif
