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
	} else if (mode == VOX_MODE_ALPHA) {
		img->rgba = vox_calloc(4 * n, sizeof(*img->rgba));
		if (!img->rgba)
			goto err_free_mask;
	} else {
		img->val = vox_calloc(n, 1);
		if (!img->val)
			goto err_free_mask;
		if (mode == VOX_MODE_LIT && !(img->depth = vox_calloc(n, sizeof(*img->depth))))
			goto err_free_val;
	}
	return img;

err_free_val:
	vox_free(img->val);
err_free_count:
	vox_free(img->count);   /* NULL past err_free_val */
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
	if (mode == VOX_MODE_LIT)
		return 1 + 1 + 4;
	if (mode == VOX_MODE_ALPHA)
		return 1 + 4 * sizeof(float);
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
	vox_free(img->depth);
	vox_free(img->rgba);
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
	if (img->depth)
		memset(img->depth, 0, n * sizeof(*img->depth));
	if (img->rgba)
		memset(img->rgba, 0, 4 * n * sizeof(*img->rgba));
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

/*
 * Alpha: @near over @far into @out (which is one of them), premultiplied.
 * Uncovered pixels are all 0, so they need no mask here.
 */
static void image_over(float *out, const float *near, const float *far, size_t n)
{
	for (size_t i = 0; i < 4 * n; i += 4) {
		float t = 1.0f - near[i + 3];

		for (int k = 0; k < 4; k++)
			out[i + k] = near[i + k] + t * far[i + k];
	}
}

int vox_image_combine(struct vox_image *acc, const struct vox_image *other,
		      const struct vox_view *view, struct vox_err *err)
{
	return vox_image_combine_rows(acc, other, view, 0, acc->h, err);
}

/*
 * Whether @other's slices [z0, z1) lie behind-to-front after @acc's
 * (*@after: @other is nearer, it wins where it covers), or -EINVAL if the
 * ranges are not adjacent.  An empty @acc takes @other whole.
 */
static int image_order(const struct vox_image *acc, uint32_t z0, uint32_t z1,
		       const struct vox_view *view, bool *after, struct vox_err *err)
{
	if (acc->z0 == acc->z1)
		*after = true;
	else if (acc->z1 == z0)
		*after = vox_view_forward(view, 2); /* other has higher z */
	else if (z1 == acc->z0)
		*after = !vox_view_forward(view, 2);
	else
		return vox_err_set(err, -EINVAL,
				   "partial images cover slices [%u,%u) and [%u,%u): not adjacent",
				   acc->z0, acc->z1, z0, z1);
	return 0;
}

static void image_extend(struct vox_image *acc, uint32_t z0, uint32_t z1)
{
	if (acc->z0 == acc->z1) {
		acc->z0 = z0;
		acc->z1 = z1;
	} else {
		acc->z0 = acc->z0 < z0 ? acc->z0 : z0;
		acc->z1 = acc->z1 > z1 ? acc->z1 : z1;
	}
}

static void image_or_mask(uint8_t *restrict mask, const uint8_t *restrict omask, size_t n)
{
	for (size_t i = 0; i < n; i++)
		mask[i] = (uint8_t)((mask[i] != 0) | (omask[i] != 0));
}

/* The 8-bit planes of @n pixels combined by @mode; @after: the other side is nearer. */
static void image_combine_u8(enum vox_mode mode, bool after, uint8_t *val, uint8_t *mask,
			     const uint8_t *oval, const uint8_t *omask, size_t n)
{
	if (mode == VOX_MODE_MIP)
		image_max(val, mask, oval, omask, n);
	else if (mode == VOX_MODE_MINIP)
		image_min(val, mask, oval, omask, n);
	else if (after)
		image_overwrite(val, mask, oval, omask, n);
	else
		image_underlay(val, mask, oval, omask, n); /* acc is nearer */
}

int vox_image_combine_rows(struct vox_image *acc, const struct vox_image *other,
			   const struct vox_view *view, uint32_t row0, uint32_t nrows,
			   struct vox_err *err)
{
	size_t n, off;
	bool other_after = true;
	int rc;

	if (acc->w != other->w || acc->h != other->h || acc->mode != other->mode)
		return vox_err_set(err, -EINVAL,
				   "partial images differ: %ux%u %s vs %ux%u %s",
				   acc->w, acc->h, vox_mode_name(acc->mode),
				   other->w, other->h, vox_mode_name(other->mode));
	if (row0 > acc->h || nrows > acc->h - row0)
		return vox_err_set(err, -EINVAL, "rows [%u,%u+%u) outside a %u-row image",
				   row0, row0, nrows, acc->h);
	if (other->z0 == other->z1)
		return 0;
	rc = image_order(acc, other->z0, other->z1, view, &other_after, err);
	if (rc)
		return rc;
	off = (size_t)row0 * acc->w;
	n = (size_t)nrows * acc->w;
	switch (acc->mode) {
	case VOX_MODE_INTEGRATE:
		for (size_t i = off; i < off + n; i++)
			acc->count[i] += other->count[i];
		image_or_mask(acc->mask + off, other->mask + off, n);
		break;
	case VOX_MODE_MEAN:
		for (size_t i = off; i < off + n; i++) {
			acc->sum[i] += other->sum[i];
			acc->count[i] += other->count[i];
		}
		image_or_mask(acc->mask + off, other->mask + off, n);
		break;
	case VOX_MODE_ALPHA:
		if (other_after)
			image_over(acc->rgba + 4 * off, other->rgba + 4 * off, acc->rgba + 4 * off, n);
		else
			image_over(acc->rgba + 4 * off, acc->rgba + 4 * off, other->rgba + 4 * off, n);
		image_or_mask(acc->mask + off, other->mask + off, n);
		break;
	default:
		image_combine_u8(acc->mode, other_after, acc->val + off, acc->mask + off,
				 other->val + off, other->mask + off, n);
		break;
	}
	image_extend(acc, other->z0, other->z1);
	return 0;
}

/*
 * Patches: inside a run every pixel is covered, so each run composites
 * without a mask of its own: the loops below take the run's samples and
 * set the mask.  Count and sum samples come in 1, 2 or 4 little-endian
 * bytes, so each width has its own loop (byte loads the compiler widens in
 * vector registers; the wire gives no alignment).
 */
static void run_add(uint32_t *restrict acc, const uint8_t *restrict p, unsigned bytes, size_t n)
{
	if (bytes == 1) {
		for (size_t i = 0; i < n; i++)
			acc[i] += p[i];
	} else if (bytes == 2) {
		for (size_t i = 0; i < n; i++)
			acc[i] += (uint32_t)p[2 * i] | (uint32_t)p[2 * i + 1] << 8;
	} else {
		for (size_t i = 0; i < n; i++)
			acc[i] += (uint32_t)p[4 * i] | (uint32_t)p[4 * i + 1] << 8 |
				  (uint32_t)p[4 * i + 2] << 16 | (uint32_t)p[4 * i + 3] << 24;
	}
}

/* The acc side is nearer: the run shows where acc covers nothing. */
static void run_underlay(uint8_t *restrict val, const uint8_t *restrict mask,
			 const uint8_t *restrict src, size_t n)
{
	for (size_t i = 0; i < n; i++) {
		uint8_t m = (uint8_t)-(mask[i] != 0);

		val[i] = (uint8_t)((val[i] & m) | (src[i] & ~m));
	}
}

static void run_max(uint8_t *restrict val, const uint8_t *restrict mask,
		    const uint8_t *restrict src, size_t n)
{
	for (size_t i = 0; i < n; i++) {
		uint8_t a = val[i] & (uint8_t)-(mask[i] != 0);

		val[i] = a > src[i] ? a : src[i];
	}
}

static void run_min(uint8_t *restrict val, const uint8_t *restrict mask,
		    const uint8_t *restrict src, size_t n)
{
	for (size_t i = 0; i < n; i++) {
		uint8_t a = val[i] | (uint8_t)-(mask[i] == 0);

		val[i] = a < src[i] ? a : src[i];
	}
}

/* One run of @n covered pixels at @i of @acc, samples from @p at sample @k. */
static void run_combine(struct vox_image *acc, const struct vox_image_patch *p, bool after,
			size_t i, size_t k, size_t n)
{
	if (acc->count) {
		run_add(acc->count + i, p->count + k * p->count_bytes, p->count_bytes, n);
		if (acc->sum)
			run_add(acc->sum + i, p->sum + k * p->sum_bytes, p->sum_bytes, n);
	} else if (acc->mode == VOX_MODE_MIP) {
		run_max(acc->val + i, acc->mask + i, p->val + k, n);
	} else if (acc->mode == VOX_MODE_MINIP) {
		run_min(acc->val + i, acc->mask + i, p->val + k, n);
	} else if (after) {
		memcpy(acc->val + i, p->val + k, n);
	} else {
		run_underlay(acc->val + i, acc->mask + i, p->val + k, n);
	}
	memset(acc->mask + i, 1, n);
}

static uint32_t patch_u16(const uint8_t *p)
{
	return (uint32_t)p[0] | (uint32_t)p[1] << 8;
}

static bool patch_bytes_ok(unsigned b, bool needed)
{
	return needed ? b == 1 || b == 2 || b == 4 : true;
}

static int patch_check(const struct vox_image *img, const struct vox_image_patch *p,
		       struct vox_err *err)
{
	bool counts = img->count != NULL, sums = img->sum != NULL;

	if (img->mode == VOX_MODE_ALPHA)
		return vox_err_set(err, -EINVAL, "alpha images have no patches (alpha renders locally)");
	if (p->w != img->w || p->h != img->h || p->mode != img->mode)
		return vox_err_set(err, -EINVAL, "patch %ux%u %s does not fit %ux%u %s",
				   p->w, p->h, vox_mode_name(p->mode), img->w, img->h,
				   vox_mode_name(img->mode));
	if (p->row0 > img->h || p->nrows > img->h - p->row0 || p->y0 < p->row0 ||
	    p->y0 > p->row0 + p->nrows || p->ny > p->row0 + p->nrows - p->y0)
		return vox_err_set(err, -EINVAL, "patch rows [%u,%u) outside its band [%u,%u)",
				   p->y0, p->y0 + p->ny, p->row0, p->row0 + p->nrows);
	if ((p->ny && !p->rowruns) || (p->nruns && !p->runs) || (img->val && !p->val) ||
	    (counts && !p->count) || (sums && !p->sum) ||
	    !patch_bytes_ok(p->count_bytes, counts) || !patch_bytes_ok(p->sum_bytes, sums))
		return vox_err_set(err, -EINVAL, "patch lacks a plane of %s",
				   vox_mode_name(img->mode));
	return 0;
}

/*
 * Every run inside its row and after the one before, nruns runs and npix
 * pixels in all: checked before anything is written.
 */
static int patch_runs_check(const struct vox_image_patch *p, struct vox_err *err)
{
	uint64_t pix = 0, run = 0;

	for (uint32_t r = 0; r < p->ny; r++) {
		uint32_t n = patch_u16(p->rowruns + 2 * (size_t)r), end = 0;

		if (n > p->nruns - run)
			return vox_err_set(err, -EINVAL, "patch row %u: more runs than %u",
					   p->y0 + r, p->nruns);
		for (uint32_t k = 0; k < n; k++, run++) {
			uint32_t x0 = patch_u16(p->runs + 4 * run), x1 = patch_u16(p->runs + 4 * run + 2);

			if (x0 < end || x0 >= x1 || x1 > p->w)
				return vox_err_set(err, -EINVAL, "patch row %u: run [%u,%u) out of place",
						   p->y0 + r, x0, x1);
			end = x1;
			pix += x1 - x0;
		}
	}
	if (run != p->nruns || pix != p->npix)
		return vox_err_set(err, -EINVAL, "patch runs hold %llu runs of %llu pixels, not %u of %u",
				   (unsigned long long)run, (unsigned long long)pix, p->nruns,
				   p->npix);
	return 0;
}

int vox_image_combine_patch(struct vox_image *acc, const struct vox_image_patch *p,
			    const struct vox_view *view, struct vox_err *err)
{
	bool after = true;
	size_t k = 0, run = 0;
	int rc = patch_check(acc, p, err);

	if (!rc)
		rc = patch_runs_check(p, err);
	if (rc || p->z0 == p->z1)
		return rc;
	rc = image_order(acc, p->z0, p->z1, view, &after, err);
	if (rc)
		return rc;
	for (uint32_t r = 0; r < p->ny; r++) {
		size_t row = (size_t)(p->y0 + r) * acc->w;

		for (uint32_t n = patch_u16(p->rowruns + 2 * (size_t)r); n; n--, run++) {
			uint32_t x0 = patch_u16(p->runs + 4 * run), x1 = patch_u16(p->runs + 4 * run + 2);

			run_combine(acc, p, after, row + x0, k, x1 - x0);
			k += x1 - x0;
		}
	}
	image_extend(acc, p->z0, p->z1);
	return 0;
}

/* Clear rows [row0, row0 + nrows) of @img. */
static void image_clear_rows(struct vox_image *img, uint32_t row0, uint32_t nrows)
{
	size_t off = (size_t)row0 * img->w, n = (size_t)nrows * img->w;

	memset(img->mask + off, 0, n);
	if (img->val)
		memset(img->val + off, 0, n);
	if (img->count)
		memset(img->count + off, 0, n * sizeof(*img->count));
	if (img->sum)
		memset(img->sum + off, 0, n * sizeof(*img->sum));
}

int vox_image_patch_apply(struct vox_image *img, const struct vox_image_patch *p,
			  struct vox_err *err)
{
	int rc = patch_check(img, p, err);

	if (!rc)
		rc = patch_runs_check(p, err);
	if (rc)
		return rc;
	image_clear_rows(img, p->row0, p->nrows);
	/* into a band with nothing covered, a patch's pixels land as they are */
	img->z0 = img->z1 = 0;
	rc = vox_image_combine_patch(img, p, NULL, err);
	img->z0 = p->z0;
	img->z1 = p->z1;
	return rc;
}

uint32_t vox_image_row_runs(const struct vox_image *img, uint32_t y, uint8_t *runs,
			    uint32_t *npix)
{
	const uint8_t *row = img->mask + (size_t)y * img->w, *end = row + img->w, *p = row;
	uint32_t n = 0;

	/* runs are few and long: glibc's memchr finds each edge a vector at a time */
	while (p < end && (p = memchr(p, 1, (size_t)(end - p))) != NULL) {
		const uint8_t *q = memchr(p, 0, (size_t)(end - p));
		uint32_t x0 = (uint32_t)(p - row), x1 = q ? (uint32_t)(q - row) : img->w;

		runs[4 * n] = (uint8_t)x0;
		runs[4 * n + 1] = (uint8_t)(x0 >> 8);
		runs[4 * n + 2] = (uint8_t)x1;
		runs[4 * n + 3] = (uint8_t)(x1 >> 8);
		*npix += x1 - x0;
		n++;
		p = row + x1;
	}
	return n;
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
	if (img->mode == VOX_MODE_ALPHA) {
		for (size_t i = 0; i < n; i++) {
			const float *c = img->rgba + 4 * i;

			out[i] = vox_image_level(c[0] == c[1] && c[1] == c[2]
						 ? c[0] : 0.299f * c[0] + 0.587f * c[1] + 0.114f * c[2]);
		}
		return;
	}
	for (size_t i = 0; i < n; i++)
		out[i] = img->mask[i] ? img->val[i] : 0;
}

void vox_image_final_rgb(const struct vox_image *img, uint8_t *out)
{
	size_t n = (size_t)img->w * img->h;

	if (img->mode != VOX_MODE_ALPHA) {
		vox_image_final(img, out + 2 * n); /* in the last third: read before overwritten */
		for (size_t i = 0; i < n; i++)
			out[3 * i] = out[3 * i + 1] = out[3 * i + 2] = out[2 * n + i];
		return;
	}
	for (size_t i = 0; i < 3 * n; i++)
		out[i] = vox_image_level(img->rgba[i + i / 3]);
}
