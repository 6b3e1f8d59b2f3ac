/*
 * render.h - the seed's back-to-front incremental forward projection.
 *
 * Threading: vox_render_slab() only reads @p and @vol and writes @img; any
 * number may run at once on different images.
 */
#ifndef VOX_RENDER_H
#define VOX_RENDER_H

#include <stdint.h>

#include "common/error.h"
#include "common/geometry.h"
#include "common/image.h"
#include "common/volume.h"

/*
 * Render global slices [z0, z1) of @vol into @img, which is cleared first
 * and then covers [z0, z1).  @vol holds global slices [zbase, zbase +
 * vol->dz) (a node's slab; 0 for a whole volume); its dx, dy must equal the
 * view's and [z0, z1) must lie inside both it and the view's dz.  The VOI,
 * threshold and z-cut of @p restrict the voxels; pixels outside the image
 * are clipped.  @img must be p->view.w x p->view.h in mode p->mode.
 * Returns 0 or -EINVAL with a message.
 */
int vox_render_slab(const struct vox_render_params *p, const struct vox_volume *vol,
		    uint32_t zbase, uint32_t z0, uint32_t z1, struct vox_image *img,
		    struct vox_err *err);

/*
 * forward-half, the coarse step of forward (root/lod.h): as
 * vox_render_slab, but only the voxels whose global x, y and z are all
 * even are projected, into an image of half the view's edges (rounded up;
 * the view's columns and rows halved, its depths kept), and each of its
 * pixels then fills its 2x2 block of @img (p->view.w x h, mode p->mode;
 * cleared first, then covering [z0, z1)).  An eighth of the voxels: about
 * the picture of the volume subsampled 2x.  Integrate counts twice per
 * voxel (each stands for two along the ray).  A slab takes its own even
 * slices, so slabs composite exactly (image.h), before or after the 2x2
 * fill alike.  No lit mode.  Allocates the half image for the call.
 * Returns 0, -EINVAL or -ENOMEM with a message.
 */
int vox_render_half_slab(const struct vox_render_params *p, const struct vox_volume *vol,
			 uint32_t zbase, uint32_t z0, uint32_t z1, struct vox_image *img,
			 struct vox_err *err);

#endif
