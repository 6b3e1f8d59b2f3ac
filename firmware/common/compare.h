/*
 * compare.h - accuracy metrics of a rendered picture against a reference.
 *
 * Both pictures are final 8-bit images (image.h's vox_image_final) of the
 * same size, each with a coverage mask: which pixels some voxel or sample
 * landed on.  A NULL mask means "non-zero pixels are covered", which is
 * all a PNG on disk can say (a covered pixel of value 0, e.g. the far end
 * of a depth shade, then counts as empty).
 *
 * Every figure is taken over the union of both coverages (the blank
 * surround would only inflate PSNR), an uncovered pixel counting as 0:
 *   psnr       10 log10(255^2 / MSE) in dB, INFINITY when equal there
 *   mean_abs   mean absolute difference, grey levels
 *   max_abs    largest absolute difference
 *   within1    share of the union within one grey level, 0..1
 *   holes      pixels the reference covers and the picture does not
 *   extra      pixels the picture covers and the reference does not
 * An empty union gives psnr INFINITY, within1 1 and zeros elsewhere.
 *
 * Depth error (vox_compare_depth): for front-view renders whose depth is
 * known per pixel, in voxels, over the pixels both cover.  A shade picture
 * encodes depth d as 255 - d*255/(id-1) (geometry.h), so
 * vox_compare_shade_depth() recovers it to within (id-1)/255 voxels.
 *
 * Pure functions: no allocation, reentrant.
 */
#ifndef VOX_COMPARE_H
#define VOX_COMPARE_H

#include <stddef.h>
#include <stdint.h>

#include "error.h"

struct vox_compare {
	size_t pixels;        /* union of the two coverages */
	size_t both;          /* covered by both */
	size_t holes, extra;  /* reference only, picture only */
	double psnr;          /* dB; INFINITY if no pixel differs */
	double mean_abs;
	unsigned max_abs;
	double within1;       /* 0..1 */
	size_t depth_pixels;  /* pixels the depth figures are over (0: none computed) */
	double depth_mean;    /* mean |depth difference|, voxels */
	double depth_max;     /* largest, voxels */
};

/*
 * Compare the @w x @h picture @img (coverage @img_mask, may be NULL)
 * against @ref (coverage @ref_mask, may be NULL) into *@out; the depth
 * fields are zeroed.  Returns 0, or -EINVAL if a size is 0 or a picture
 * NULL.
 */
int vox_compare_images(const uint8_t *ref, const uint8_t *ref_mask, const uint8_t *img,
		       const uint8_t *img_mask, uint32_t w, uint32_t h, struct vox_compare *out,
		       struct vox_err *err);

/*
 * Fill the depth fields of *@out from the depth maps @ref_depth and
 * @img_depth (voxels per pixel) over the pixels both masks cover (masks
 * required here).  Returns 0 or -EINVAL.
 */
int vox_compare_depth(const float *ref_depth, const uint8_t *ref_mask, const float *img_depth,
		      const uint8_t *img_mask, uint32_t w, uint32_t h, struct vox_compare *out,
		      struct vox_err *err);

/*
 * The same for two shade pictures of an ID-cube of edge @id (>= 2), the
 * depth recovered from the shade value; NULL masks mean non-zero pixels.
 */
int vox_compare_shade_depth(const uint8_t *ref, const uint8_t *ref_mask, const uint8_t *img,
			    const uint8_t *img_mask, uint32_t w, uint32_t h, uint32_t id,
			    struct vox_compare *out, struct vox_err *err);

#endif
