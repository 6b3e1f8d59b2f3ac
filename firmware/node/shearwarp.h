/*
 * shearwarp.h - the shear-warp factorisation (Lacroute & Levoy 1994): the
 * volume's slices perpendicular to the principal axis (the object axis
 * most nearly along the rays) are sheared into an intermediate image
 * aligned with them, one bilinear sample per slice and intermediate pixel,
 * over run-length encoded slices, then that image is warped once into the
 * final picture (one 2D affine map).
 *
 * Slabs: a slab's intermediate image holds the samples it owns: with the
 * principal axis z, its slices; else the samples whose slice row rounds to
 * one of its z's (reading one slice past the slab on each side, as the ray
 * casters).  The slabs' intermediate images composite exactly
 * (vox_image_combine) and are warped once; warping each slab first would
 * not be exact, so shear-warp runs where the whole intermediate image
 * meets (a local render; the cluster does not carry it yet).
 *
 * Modes: all eight.  A sample is drawn when its bilinear value is above
 * the threshold and its nearest voxel is inside the VOI; first-hit modes
 * stop at the first drawn slice, front to back; depth (shade, cue, the
 * z-cut) is the sample's view depth rounded as the reference's intervals;
 * integrate counts the drawn slices and the warp scales the count by the
 * ray length per slice (1 / |cos| of the ray to the principal axis).
 *
 * Threading: the functions only read their inputs and write their outputs,
 * but for the run-length encodings vox_shearwarp_slab keeps in the volume
 * (vol->runs): two renders of one volume at once need outside locking.
 */
#ifndef VOX_SHEARWARP_H
#define VOX_SHEARWARP_H

#include <stdint.h>

#include "common/error.h"
#include "common/geometry.h"
#include "common/image.h"
#include "common/volume.h"

/* The factorisation of one view. */
struct vox_sw_plan {
	int k, i, j;            /* principal axis, and the intermediate image's column and row axes */
	double si, sj;          /* a voxel of slice s lands at (x_i + s*si, x_j + s*sj) */
	double u0, v0;          /* object (x_i, x_j) at intermediate pixel (0, 0) of slice 0 */
	uint32_t iw, ih;        /* intermediate image size */
	double r[3][3], c[3];   /* the rotation and the volume's centre, as the ray casters' */
	double scale;           /* ray length per slice: 1 / |r[2][k]| */
};

/*
 * The plan for @p's view made from the angles @rot (degrees; they must be
 * those of p->view).  Returns 0 or -EINVAL with a message.
 */
int vox_shearwarp_plan(const struct vox_render_params *p, const double rot[3],
		       struct vox_sw_plan *plan, struct vox_err *err);

/*
 * Shear global slices [z0, z1) of @vol (holding [zbase, zbase + vol->dz))
 * into @inter (plan->iw x plan->ih, mode p->mode; cleared first, then
 * covering [z0, z1)).  The run-length encoding of the slices for the
 * principal axis is the one kept in vol->runs when it was made from the
 * same .dst, threshold and VOI, else built and kept there (vol->runs NULL:
 * built for the call).  Returns 0, -EINVAL or -ENOMEM with a message.
 */
int vox_shearwarp_slab(const struct vox_render_params *p, const struct vox_sw_plan *plan,
		       const struct vox_volume *vol, uint32_t zbase, uint32_t z0, uint32_t z1,
		       struct vox_image *inter, struct vox_err *err);

/*
 * Warp the composited intermediate image @inter into @out (p->view.w x h,
 * mode p->mode): each pixel the bilinear mean of the covered intermediate
 * pixels around its preimage, covered when they weigh at least half.
 * @out then holds final values (mean: sum = value over count 1; integrate:
 * count = the scaled count), so vox_image_final gives the picture.
 * Returns 0 or -EINVAL with a message.
 */
int vox_shearwarp_warp(const struct vox_render_params *p, const struct vox_sw_plan *plan,
		       const struct vox_image *inter, struct vox_image *out, struct vox_err *err);

#endif
