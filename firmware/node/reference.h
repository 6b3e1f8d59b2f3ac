/*
 * reference.h - the exact reference renderer: inverse mapping, one ray per
 * pixel, sampled finely.  Slow on purpose; it is the yardstick the forward
 * renderer (render.h) is measured against.  docs/geometry.md ("Reference
 * renderer") defines every mode for it.
 *
 * It produces the same partial images (image.h) as the forward renderer,
 * so slabs rendered here composite with vox_image_combine() exactly as the
 * forward ones do, and at axis-aligned angles nearest sampling gives the
 * forward renderer's pixels exactly, in every mode.
 *
 * Threading: vox_reference_slab() only reads its inputs and writes @img.
 */
#ifndef VOX_REFERENCE_H
#define VOX_REFERENCE_H

#include <stdint.h>

#include "common/error.h"
#include "common/geometry.h"
#include "common/image.h"
#include "common/volume.h"

/* Samples per pixel of depth along each ray (even: see reference.c). */
#define VOX_REF_STEPS 8

enum vox_sampling {
	VOX_SAMPLING_NEAREST, /* the value of the nearest voxel centre */
	VOX_SAMPLING_LINEAR,  /* trilinear between the eight nearest centres */
};

/*
 * Render global slices [z0, z1) of @vol into @img (cleared first; it then
 * covers [z0, z1)), with the mode, view, VOI, threshold and z-cut of @p
 * (p->skip_empty is ignored).  @rot are the angles in degrees p->view was
 * made from (the rays use the rotation in doubles, never the 16.16 steps).
 * @vol holds global slices [zbase, zbase + vol->dz); a sample near the
 * slab's faces may read one slice beyond [z0, z1) on each side (with
 * either sampling: docs/protocol.md, "The render halo"), and slices @vol does not hold count as outside the volume, so
 * for slabs to composite exactly @vol must hold those neighbours (a whole
 * volume, zbase 0, always does).  Allocates nothing.
 * Returns 0, or -EINVAL with a message (sizes, slices, mode or image that
 * do not fit, or @rot not the angles of p->view).
 */
int vox_reference_slab(const struct vox_render_params *p, const double rot[3],
		       enum vox_sampling sampling, const struct vox_volume *vol, uint32_t zbase,
		       uint32_t z0, uint32_t z1, struct vox_image *img, struct vox_err *err);

#endif
