/*
 * splat.h - the hole-free forward projection: the seed's painter's-order
 * walk (render.h) with each voxel drawn over its footprint instead of one
 * pixel.
 *
 * The footprint of a voxel is every pixel whose centre lies in the
 * bounding box of the voxel's cell (the unit cube around its centre) as
 * the rotation projects it: half-widths (|Rxx| + |Rxy| + |Rxz|) / 2 across
 * the columns and likewise across the rows, taken from the 16.16 steps.
 * Any pixel whose ray passes through a drawn voxel's cell is therefore
 * drawn (a hole is impossible where the reference, which samples inside
 * the cells, sees the voxel); at axis-aligned angles the box is exactly
 * one pixel and the pictures are the forward renderer's, byte for byte.
 * The price is the box's corners: pixels up to half a pixel beyond a
 * silhouette are drawn too.
 *
 * Modes: view, shade, layer, cue, mip, minip and mean.  Not integrate: a
 * voxel drawn on several pixels would be counted on each, so the count is
 * no longer a length of ray (mean divides that multiplicity out).
 * Slabs composite exactly (image.h): slice z is the outer loop and every
 * position is the global 16.16 one, as in render.c.
 *
 * Threading: vox_splat_slab() only reads its inputs and writes @img.
 */
#ifndef VOX_SPLAT_H
#define VOX_SPLAT_H

#include <stdbool.h>
#include <stdint.h>

#include "common/error.h"
#include "common/geometry.h"
#include "common/image.h"
#include "common/volume.h"

/* The modes vox_splat_slab() renders. */
bool vox_splat_supports(enum vox_mode mode);

/*
 * As vox_render_slab() (render.h): the same arguments, contract and
 * errors, plus -EINVAL for integrate.
 */
int vox_splat_slab(const struct vox_render_params *p, const struct vox_volume *vol,
		   uint32_t zbase, uint32_t z0, uint32_t z1, struct vox_image *img,
		   struct vox_err *err);

#endif
