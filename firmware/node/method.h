/*
 * method.h - one call for every render method (common/method.h): what a
 * node runs for pe.render / pe.render.method and what a local render runs
 * per slab, so both give the same bytes.
 *
 * Threading: vox_method_slab() only reads its inputs and writes @img.
 */
#ifndef VOX_NODE_METHOD_H
#define VOX_NODE_METHOD_H

#include <stdint.h>

#include "common/error.h"
#include "common/geometry.h"
#include "common/image.h"
#include "common/method.h"
#include "common/volume.h"
#include "bricks.h"

/*
 * Render global slices [z0, z1) of @vol (holding global slices [zbase,
 * zbase + vol->dz)) into @img with @how's method as render.h, splat.h,
 * raycast.h or reference.h say.  @bricks is @vol's grid (the ray casters
 * skip with it when p->skip_empty; NULL: no skipping).  Methods that need
 * the render halo (vox_method_needs_halo) are exact only if @vol holds
 * slice z0-1 and z1 where they exist.  For shear-warp @img is the slab's
 * part of the intermediate image (vox_method_image_size; shearwarp.h):
 * the parts composite, then vox_shearwarp_warp makes the picture, once.
 * Returns 0 or -EINVAL with a message.
 */
int vox_method_slab(const struct vox_render_params *p, const struct vox_render_method *how,
		    const struct vox_volume *vol, uint32_t zbase, uint32_t z0, uint32_t z1,
		    const struct vox_bricks *bricks, struct vox_image *img, struct vox_err *err);

/*
 * The size of the image vox_method_slab fills: the view's, or shear-warp's
 * intermediate image.  Returns 0 or -EINVAL with a message.
 */
int vox_method_image_size(const struct vox_render_params *p, const struct vox_render_method *how,
			  uint32_t *w, uint32_t *h, struct vox_err *err);

#endif
