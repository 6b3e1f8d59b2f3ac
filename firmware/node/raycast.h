/*
 * raycast.h - the fast ray caster: the reference's rays (reference.h,
 * docs/geometry.md "Reference renderer") at a chosen sampling rate, with
 * early ray termination and empty-space skipping through a min/max brick
 * grid (bricks.h).
 *
 * At rate S a ray samples each unit interval of depth at S points, exactly
 * where the reference samples with S = VOX_REF_STEPS; every mode is defined
 * as there, so at rate VOX_REF_STEPS with nearest sampling the pictures are
 * the reference's, byte for byte.  Slabs share each ray's depth intervals
 * as the reference's do (an interval belongs to the slab holding the slice
 * its centre rounds to), so slab images composite exactly (image.h); a
 * slab's samples read up to one slice past it on each side, with either
 * sampling (@vol must hold them for exactness: a node's render halo).
 *
 * Skipping changes no pixel: a brick is skipped only when none of the
 * samples whose voxel coordinates floor into it can change the ray (all
 * at or below the threshold; for mip none above the ray's maximum, for
 * minip none below its minimum).  Front-view modes (view, shade, layer,
 * cue) stop at the first drawn sample, mip at 255.
 *
 * Threading: vox_raycast_slab() only reads its inputs and writes @img.
 */
#ifndef VOX_RAYCAST_H
#define VOX_RAYCAST_H

#include <stdint.h>

#include "common/error.h"
#include "common/geometry.h"
#include "common/image.h"
#include "common/method.h"
#include "common/volume.h"
#include "bricks.h"
#include "reference.h"

#define VOX_RAYCAST_RATE_MAX VOX_METHOD_RATE_MAX

struct vox_raycast_opts {
	enum vox_sampling sampling;
	uint32_t rate;                    /* samples per unit of depth, 1..VOX_RAYCAST_RATE_MAX */
	const struct vox_bricks *bricks;  /* grid of @vol (vox_bricks_new), or NULL: no skipping */
};

/*
 * Render global slices [z0, z1) of @vol (holding global slices [zbase,
 * zbase + vol->dz)) into @img, cleared first, with the mode, view, VOI,
 * threshold and z-cut of @p (p->skip_empty is ignored: @o->bricks says)
 * and @rot, the angles p->view was made from, as vox_reference_slab().
 * Allocates nothing.  Returns 0 or -EINVAL with a message (as the
 * reference, plus a rate out of range or a grid not of @vol's size).
 */
int vox_raycast_slab(const struct vox_render_params *p, const double rot[3],
		     const struct vox_raycast_opts *o, const struct vox_volume *vol,
		     uint32_t zbase, uint32_t z0, uint32_t z1, struct vox_image *img,
		     struct vox_err *err);

#endif
