/*
 * compare.c - accuracy metrics (compare.h).
 *
 * The union of coverages, not the whole image: a picture is mostly blank
 * surround where two renderers trivially agree, and counting it would lift
 * every PSNR by the log of the blank share.
 */
#include "compare.h"

#include <math.h>
#include <string.h>

static inline int cmp_covered(const uint8_t *pix, const uint8_t *mask, size_t i)
{
	return mask ? mask[i] != 0 : pix[i] != 0;
}

int vox_compare_images(const uint8_t *ref, const uint8_t *ref_mask, const uint8_t *img,
		       const uint8_t *img_mask, uint32_t w, uint32_t h, struct vox_compare *out,
		       struct vox_err *err)
{
	size_t n = (size_t)w * h, within = 0;
	uint64_t sq = 0, abs_sum = 0;

	if (!ref || !img || !out || w == 0 || h == 0)
		return vox_err_set(err, -EINVAL, "compare: empty picture (%ux%u) or NULL buffer",
				   w, h);
	memset(out, 0, sizeof(*out));
	for (size_t i = 0; i < n; i++) {
		int rc = cmp_covered(ref, ref_mask, i), ic = cmp_covered(img, img_mask, i);
		unsigned a, d;

		if (!rc && !ic)
			continue;
		out->pixels++;
		out->both += rc && ic;
		out->holes += rc && !ic;
		out->extra += ic && !rc;
		a = rc ? ref[i] : 0;
		d = ic ? img[i] : 0;
		d = a > d ? a - d : d - a;
		sq += (uint64_t)d * d;
		abs_sum += d;
		within += d <= 1;
		if (d > out->max_abs)
			out->max_abs = d;
	}
	if (out->pixels == 0) {
		out->psnr = INFINITY;
		out->within1 = 1;
		return 0;
	}
	out->psnr = sq == 0 ? INFINITY
			    : 10.0 * log10(255.0 * 255.0 * (double)out->pixels / (double)sq);
	out->mean_abs = (double)abs_sum / (double)out->pixels;
	out->within1 = (double)within / (double)out->pixels;
	return 0;
}

int vox_compare_depth(const float *ref_depth, const uint8_t *ref_mask, const float *img_depth,
		      const uint8_t *img_mask, uint32_t w, uint32_t h, struct vox_compare *out,
		      struct vox_err *err)
{
	size_t n = (size_t)w * h, k = 0;
	double sum = 0, max = 0;

	if (!ref_depth || !img_depth || !ref_mask || !img_mask || !out || w == 0 || h == 0)
		return vox_err_set(err, -EINVAL, "compare: empty depth map (%ux%u) or NULL buffer",
				   w, h);
	for (size_t i = 0; i < n; i++) {
		double d;

		if (!ref_mask[i] || !img_mask[i])
			continue;
		d = fabs((double)ref_depth[i] - (double)img_depth[i]);
		sum += d;
		if (d > max)
			max = d;
		k++;
	}
	out->depth_pixels = k;
	out->depth_mean = k ? sum / (double)k : 0;
	out->depth_max = max;
	return 0;
}

int vox_compare_shade_depth(const uint8_t *ref, const uint8_t *ref_mask, const uint8_t *img,
			    const uint8_t *img_mask, uint32_t w, uint32_t h, uint32_t id,
			    struct vox_compare *out, struct vox_err *err)
{
	size_t n = (size_t)w * h, k = 0;
	double sum = 0, max = 0, scale = (double)(id - 1) / 255.0;

	if (!ref || !img || !out || w == 0 || h == 0 || id < 2)
		return vox_err_set(err, -EINVAL,
				   "compare: empty shade picture (%ux%u), NULL buffer or ID-cube %u",
				   w, h, id);
	for (size_t i = 0; i < n; i++) {
		double d;

		if (!cmp_covered(ref, ref_mask, i) || !cmp_covered(img, img_mask, i))
			continue;
		d = fabs((double)ref[i] - (double)img[i]) * scale;
		sum += d;
		if (d > max)
			max = d;
		k++;
	}
	out->depth_pixels = k;
	out->depth_mean = k ? sum / (double)k : 0;
	out->depth_max = max;
	return 0;
}
