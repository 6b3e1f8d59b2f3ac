/*
 * bricks.h - a min/max grid over a volume's .dst, for empty-space skipping.
 *
 * The volume is cut into bricks of VOX_BRICK^3 voxels.  Brick (bx, by, bz)
 * records the smallest and largest value of the voxels x in [bx*B,
 * bx*B + B + 1) (clipped to the volume), likewise for y and z: its own
 * voxels plus one more on the high side of each axis.  A sample whose
 * coordinates floor to voxel (x, y, z) in the brick (a trilinear sample
 * reads x and x + 1, a nearest one rounds to one of them) therefore
 * lies between the brick's min and max, whatever the sampling.
 *
 * Threading: built once, then read-only; any number of readers.
 */
#ifndef VOX_BRICKS_H
#define VOX_BRICKS_H

#include <stdint.h>

#include "common/volume.h"

#define VOX_BRICK_SHIFT 3
#define VOX_BRICK (1u << VOX_BRICK_SHIFT)

struct vox_bricks {
	uint32_t nx, ny, nz;   /* bricks per axis: ceil(dim / VOX_BRICK) */
	uint8_t *min, *max;    /* nx*ny*nz each, brick (bx, by, bz) at [(bz*ny + by)*nx + bx] */
};

/*
 * The grid of @vol's .dst (call again after .dst changes).  Returns NULL
 * with errno ENOMEM.  Caller frees with vox_bricks_free().
 */
struct vox_bricks *vox_bricks_new(const struct vox_volume *vol);

/* Free @b; NULL is a no-op. */
void vox_bricks_free(struct vox_bricks *b);

#endif
