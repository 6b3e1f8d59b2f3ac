#include "image.h"

#include <string.h>

#include "alloc.h"

struct vox_image *vox_image_new(uint32_t w, uint32_t h, enum vox_mode mode)
{
	struct vox_image *img;
	size_t n;

	if (!w || !h || w > VOX_IMAGE_MAX || h > VOX_IMAGE_MAX ||
	    (unsigned)mode >= VOX_MODE_COUNT) {
		errno = EINVAL;
		return NULL;
	}
	n = (size_t)w * h;
	img = vox_calloc(1, sizeof(*img));
	if (!img)
		return NULL;
	img->w = w;
	img->h = h;
	img->mode = mode;
	img->mask = vox_calloc(n, 1);
	if (!img->mask)
		goto err_free_img;
	if (mode == VOX_MODE_INTEGRATE || mode == VOX_MODE_MEAN) {
		img->count = vox_calloc(n, sizeof(*img->count));
		if (!img->count)
			goto err_free_mask;
		if (mode == VOX_MODE_MEAN) {
			img->sum = vox_calloc(n, sizeof(*img->sum));
			if (!img->sum)
				goto err_free_count;
		}
	} else {
		img->val = vox_calloc(n, 1);
		if (!img->val)
			goto err_free_mask;
	}
	return img;

err_free_count:
	vox_free(img->count);
err_free_mask:
	vox_free(img->mask);
err_free_img:
	vox_free(img);
	errno = ENOMEM;
	return NULL;
}

size_t vox_image_pixel_bytes(enum vox_mode mode)
{
	if (mode == VOX_MODE_INTEGRATE)
		return 1 + 4;
	if (mode == VOX_MODE_MEAN)
		return 1 + 4 + 4;
	return 1 + 1;
}

void vox_image_free(struct vox_image *img)
{
	if (!img)
		return;
	vox_free(img->val);
	vox_free(img->mask);
	vox_free(img->count);
	vox_free(img->sum);
	vox_free(img);
}

void vox_image_clear(struct vox_image *img, uint32_t z0, uint32_t z1)
{
	size_t n = (size_t)img->w * img->h;

	memset(img->mask, 0, n);
	if (img->val)
		memset(img->val, 0, n);
	if (img->count)
		memset(img->count, 0, n * sizeof(*img->count));
	if (img->sum)
		memset(img->sum, 0, n * sizeof(*img->sum));
	img->z0 = z0;
	img->z1 = z1;
}

/*
 * The per-pixel loops below are written without branches (byte masks of
 * 0x00/0xff) so the compiler turns them into vector code: a merger runs
 * them over whole images for every frame.
 */

/* Pixels of @near win over @far where @near covers them. */
static void image_overwrite(uint8_t *restrict val, uint8_t *restrict mask,
			    const uint8_t *restrict nval, const uint8_t *restrict nmask, size_t n)
{
	for (size_t i = 0; i < n; i++) {
		uint8_t m = (uint8_t)-(nmask[i] != 0);

		val[i] = (uint8_t)((nval[i] & m) | (val[i] & ~m));
		mask[i] = (uint8_t)(mask[i] | (m & 1));
	}
}

/* Pixels of @far show where @near (in val/mask) covers nothing. */
static void image_underlay(uint8_t *restrict val, uint8_t *restrict mask,
			   const uint8_t *restrict fval, const uint8_t *restrict fmask, size_t n)
{
	for (size_t i = 0; i < n; i++) {
		uint8_t m = (uint8_t)-((fmask[i] != 0) & (mask[i] == 0));

		val[i] = (uint8_t)((fval[i] & m) | (val[i] & ~m));
		mask[i] = (uint8_t)(mask[i] | (m & 1));
	}
}

static void image_max(uint8_t *restrict val, uint8_t *restrict mask,
		      const uint8_t *restrict oval, const uint8_t *restrict omask, size_t n)
{
	for (size_t i = 0; i < n; i++) {
		uint8_t a = val[i] & (uint8_t)-(mask[i] != 0);
		uint8_t b = oval[i] & (uint8_t)-(omask[i] != 0);

		val[i] = a > b ? a : b;
		mask[i] = (uint8_t)((mask[i] != 0) | (omask[i] != 0));
	}
}

/* Uncovered pixels count as 255 (above any value), so a cover of the other side wins. */
static void image_min(uint8_t *restrict val, uint8_t *restrict mask,
		      const uint8_t *restrict oval, const uint8_t *restrict omask, size_t n)
{
	for (size_t i = 0; i < n; i++) {
		uint8_t a = val[i] | (uint8_t)-(mask[i] == 0);
		uint8_t b = oval[i] | (uint8_t)-(omask[i] == 0);
		uint8_t m = (uint8_t)((mask[i] != 0) | (omask[i] != 0));

		val[i] = (uint8_t)((a < b ? a : b) & (uint8_t)-m);
		mask[i] = m;
	}
}

int vox_image_combine(struct vox_image *acc, const struct vox_image *other,
		      const struct vox_view *view, struct vox_err *err)
{
	return vox_image_combine_rows(acc, other, view, 0, acc->h, err);
}

int vox_image_combine_rows(struct vox_image *acc, const struct vox_image *other,
			   const struct vox_view *view, uint32_t row0, uint32_t nrows,
			   struct vox_err *err)
{
	size_t n, off;
	bool other_after, other_empty = other->z0 == other->z1;

	if (acc->w != other->w || acc->h != other->h || acc->mode != other->mode)
		return vox_err_set(err, -EINVAL,
				   "partial images differ: %ux%u %s vs %ux%u %s",
				   acc->w, acc->h, vox_mode_name(acc->mode),
				   other->w, other->h, vox_mode_name(other->mode));
	if (row0 > acc->h || nrows > acc->h - row0)
		return vox_err_set(err, -EINVAL, "rows [%u,%u+%u) outside a %u-row image",
				   row0, row0, nrows, acc->h);
	if (other_empty)
		return 0;
	off = (size_t)row0 * acc->w;
	n = (size_t)nrows * acc->w;
	if (acc->z0 == acc->z1) {
		other_after = true; /* acc holds nothing: take other whole */
	} else if (acc->z1 == other->z0) {
		other_after = vox_view_forward(view, 2); /* other has higher z */
	} else if (other->z1 == acc->z0) {
		other_after = !vox_view_forward(view, 2);
	} else {
		return vox_err_set(err, -EINVAL,
				   "partial images cover slices [%u,%u) and [%u,%u): not adjacent",
				   acc->z0, acc->z1, other->z0, other->z1);
	}

	switch (acc->mode) {
	case VOX_MODE_INTEGRATE:
		for (size_t i = off; i < off + n; i++) {
			acc->count[i] += other->count[i];
			acc->mask[i] = (uint8_t)((acc->mask[i] != 0) | (other->mask[i] != 0));
		}
		break;
	case VOX_MODE_MEAN:
		for (size_t i = off; i < off + n; i++) {
			acc->sum[i] += other->sum[i];
			acc->count[i] += other->count[i];
			acc->mask[i] = (uint8_t)((acc->mask[i] != 0) | (other->mask[i] != 0));
		}
		break;
	case VOX_MODE_MIP:
		image_max(acc->val + off, acc->mask + off, other->val + off, other->mask + off, n);
		break;
	case VOX_MODE_MINIP:
		image_min(acc->val + off, acc->mask + off, other->val + off, other->mask + off, n);
		break;
	default:
		if (other_after) {
			image_overwrite(acc->val + off, acc->mask + off, other->val + off,
					other->mask + off, n);
		} else {
			/* acc is nearer: other shows only where acc has nothing */
			image_underlay(acc->val + off, acc->mask + off, other->val + off,
				       other->mask + off, n);
		}
		break;
	}
	if (acc->z0 == acc->z1) {
		acc->z0 = other->z0;
		acc->z1 = other->z1;
	} else {
		acc->z0 = acc->z0 < other->z0 ? acc->z0 : other->z0;
		acc->z1 = acc->z1 > other->z1 ? acc->z1 : other->z1;
	}
	return 0;
}

void vox_image_final(const struct vox_image *img, uint8_t *out)
{
	size_t n = (size_t)img->w * img->h;

	if (img->mode == VOX_MODE_INTEGRATE) {
		for (size_t i = 0; i < n; i++)
			out[i] = img->count[i] > 255 ? 255 : (uint8_t)img->count[i];
		return;
	}
	if (img->mode == VOX_MODE_MEAN) {
		for (size_t i = 0; i < n; i++) {
			uint64_t c = img->count[i];
			out[i] = img->mask[i] && c ? (uint8_t)((2 * (uint64_t)img->sum[i] + c) / (2 * c)) : 0;
		}
		return;
	}
	for (size_t i = 0; i < n; i++)
		out[i] = img->mask[i] ? img->val[i] : 0;
}
