/*
 * resample.h - 8-bit voxels on an anisotropic grid to cubic voxels.
 *
 * The renderer and the filters assume cubic voxels (the seed's rule), so a
 * volume whose voxels are longer along one axis is resampled once, at
 * load, to the finest of its three spacings: an axis of N voxels of
 * spacing S becomes round(N * S / s) voxels of spacing s.  Values come
 * from trilinear interpolation between the original voxel centres (the
 * edges hold the edge voxel).  Geometry and rendering stay untouched, and
 * every angle shows the right proportions; the cost is memory (the voxel
 * count grows by the spacing ratio, e.g. 5x for a 0.2/0.2/1.0 stack) and
 * the interpolation's smoothing along the coarse axis.
 *
 * Threading: reentrant.
 */
#ifndef VOX_RESAMPLE_H
#define VOX_RESAMPLE_H

#include <stdbool.h>
#include <stdint.h>

#include "error.h"
#include "volume.h"

/* True if the three spacings agree to 1 part in 1000 (no resampling needed). */
bool vox_resample_is_cubic(const double sp[3]);

/*
 * The cubic grid for @dim voxels of spacing @sp: *@cube the finest spacing,
 * @out the new dimensions.  Returns 0, or -EINVAL/-EOVERFLOW (the new
 * dimensions are beyond the volume limits) with a message naming @what.
 */
int vox_resample_dims(const uint32_t dim[3], const double sp[3], uint32_t out[3], double *cube,
		      const char *what, struct vox_err *err);

/*
 * A new volume of cubic voxels (src = dst, row summary built, spacing set)
 * from the @dim voxels @in of spacing @sp.  Returns 0 and *@out (caller
 * frees with vox_volume_free), or a negative errno (as vox_resample_dims,
 * -ENOMEM) with *@out untouched.
 */
int vox_resample_cubic(const uint8_t *in, const uint32_t dim[3], const double sp[3],
		       struct vox_volume **out, const char *what, struct vox_err *err);

#endif
