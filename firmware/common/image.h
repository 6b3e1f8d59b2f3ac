/*
 * image.h - partial images and the compositing contract (the merger's core).
 *
 * A partial image is what a renderer produces for a contiguous range of
 * slices [z0, z1): per pixel a coverage flag (some voxel passed the tests
 * and landed there) and a value, or for integrate a 32-bit count, or for
 * mean a 32-bit sum and a 32-bit count.  A value
 * of 0 is not "no voxel" (depth shading of the farthest layer is 0, layer
 * view of slice 0 is 0), hence the mask.
 *
 * Two partial images of adjacent slice ranges combine into one covering
 * the union:
 *   view, shade, layer, cue, lit: the nearer range wins where it covers a pixel;
 *                       the nearer range is the one the renderer walks later
 *                       (vox_view_forward(view, 2)), exactly as painting
 *                       the slabs back to front in one pass would
 *   mip, minip:         maximum, minimum where both cover
 *   integrate:          sum of counts (clipped to 255 only by vox_image_final)
 *   mean:               sums and counts add (divided only by vox_image_final)
 *   alpha:              the nearer "over" the farther, on premultiplied float
 *                       RGBA: C = Cn + (1 - An) Cf, A = An + (1 - An) Af
 * This is exact (byte-identical to an unsplit render) because slabs are
 * separated by planes of constant z and every node uses the same integer
 * positions (geometry.h).  Alpha is the exception: over is associative in
 * exact arithmetic only, so a split render differs from the unsplit one by
 * float rounding and the rays' early stop (docs/geometry.md states and
 * tests/node/test_alpha.c asserts the tolerance: one 8-bit level).
 */
#ifndef VOX_IMAGE_H
#define VOX_IMAGE_H

#include <stddef.h>
#include <stdint.h>

#include "error.h"
#include "geometry.h"

struct vox_image {
	uint32_t w, h;
	enum vox_mode mode;
	uint32_t z0, z1;     /* slices covered, half-open; z0 == z1: nothing yet */
	uint8_t *val;        /* w*h values (all modes but integrate and mean, else NULL) */
	uint8_t *mask;       /* w*h coverage, 0 or 1 */
	uint32_t *count;     /* w*h counts (integrate and mean, else NULL) */
	uint32_t *sum;       /* w*h sums of values (mean only, else NULL) */
	uint32_t *depth;     /* w*h lit only: the forward renderer's 16.16 depth of the nearest
				voxel, its own scratch (never combined, never sent), else NULL */
	/* -- issue 18 item 2: transparency -- */
	float *rgba;         /* 4*w*h alpha only: premultiplied r, g, b, a of each pixel, 0..1
				(uncovered: all 0), else NULL; never sent (alpha renders locally) */
};

/*
 * New empty partial image (nothing covered).  Returns NULL with errno
 * EINVAL (size 0 or above VOX_IMAGE_MAX, bad mode) or ENOMEM.  Caller frees
 * with vox_image_free().
 */
struct vox_image *vox_image_new(uint32_t w, uint32_t h, enum vox_mode mode);

/* Bytes per pixel of a partial image of @mode: the mask and the value or 32-bit planes. */
size_t vox_image_pixel_bytes(enum vox_mode mode);

/* Free @img; NULL is a no-op. */
void vox_image_free(struct vox_image *img);

/* Reset to nothing covered over slices [z0, z1). */
void vox_image_clear(struct vox_image *img, uint32_t z0, uint32_t z1);

/*
 * Composite @other into @acc.  Both must have the same size and mode and
 * cover adjacent slice ranges (acc->z1 == other->z0 or other->z1 ==
 * acc->z0; an empty range is adjacent to anything).  Afterwards @acc covers
 * the union.  Returns 0, or -EINVAL with a message if the images do not fit
 * together.
 */
int vox_image_combine(struct vox_image *acc, const struct vox_image *other,
		      const struct vox_view *view, struct vox_err *err);

/*
 * The same for rows [row0, row0 + nrows) only (a merger's band): pixels of
 * other rows are left alone, the slice range is updated as above.  A
 * merger combining band after band resets acc's z0/z1 to its own range
 * before each band.
 */
int vox_image_combine_rows(struct vox_image *acc, const struct vox_image *other,
			   const struct vox_view *view, uint32_t row0, uint32_t nrows,
			   struct vox_err *err);

/*
 * One band of a partial image as runs of covered pixels (what merge.spans
 * carries, docs/protocol.md): rows [y0, y0 + ny) of the band [row0, row0 +
 * nrows) have runs; row y0 + r has the next rowruns[r] of the nruns runs
 * (16-bit little-endian counts), each run a pair of 16-bit little-endian
 * x0, x1: columns [x0, x1) covered, runs of a row left to right and apart.
 * Every other pixel of the band is uncovered.  The samples of the runs
 * follow packed in run order, npix of each plane: the value (modes with
 * one), or the count and sum (integrate, mean) of count_bytes/sum_bytes
 * (1, 2 or 4) little-endian bytes each.  No mask travels: inside a run
 * every pixel is covered.  Every pointer points into someone else's
 * buffer (a received payload): a patch owns nothing.
 */
struct vox_image_patch {
	uint32_t w, h;
	enum vox_mode mode;
	uint32_t z0, z1;
	uint32_t row0, nrows;          /* the band */
	uint32_t y0, ny;               /* rows with runs */
	uint32_t nruns, npix;          /* runs, and their pixels (the sum of x1 - x0) */
	const uint8_t *rowruns;        /* ny u16: runs of each row */
	const uint8_t *runs;           /* nruns x (x0, x1), u16 */
	const uint8_t *val;            /* NULL for integrate and mean */
	const uint8_t *count, *sum;    /* NULL where the mode has none */
	unsigned count_bytes, sum_bytes;
};

/*
 * The runs of covered pixels of row @y of @img (its mask 0 or 1), written
 * to @runs as (x0, x1) pairs of 16-bit little-endian columns (room for
 * (w + 1) / 2 runs, 4 bytes each; w <= 65535).  Returns the number of runs
 * and adds their pixels to *@npix.
 */
uint32_t vox_image_row_runs(const struct vox_image *img, uint32_t y, uint8_t *runs,
			    uint32_t *npix);

/*
 * Composite @p into @acc as vox_image_combine_rows does for the band
 * [p->row0, p->row0 + p->nrows), reading the samples straight from the
 * patch (no copy first).  Returns 0, or -EINVAL with a message (and
 * @acc untouched) if the patch does not fit @acc or its runs are
 * inconsistent (outside the row, overlapping, other than nruns or npix).
 */
int vox_image_combine_patch(struct vox_image *acc, const struct vox_image_patch *p,
			    const struct vox_view *view, struct vox_err *err);

/*
 * Set the band of @img to @p (uncovered outside the runs) and img->z0/z1
 * to the patch's, as vox_msg_image_apply does for a whole band.  Returns
 * 0 or -EINVAL as vox_image_combine_patch.
 */
int vox_image_patch_apply(struct vox_image *img, const struct vox_image_patch *p,
			  struct vox_err *err);

/*
 * The final 8-bit picture: uncovered pixels 0, integrate counts clipped to
 * 255, mean the sum over the count rounded to nearest (halves up), alpha
 * the composite over black, 255 r (a grey function's) or for colour the
 * luma 0.299 r + 0.587 g + 0.114 b, rounded.  @out holds w*h bytes.
 */
void vox_image_final(const struct vox_image *img, uint8_t *out);

/*
 * The final colour picture of an alpha image: per pixel the rounded 255 r,
 * 255 g, 255 b over black; of any other mode, vox_image_final's value in
 * all three.  @out holds 3*w*h bytes (png.h's RGB layout).
 */
void vox_image_final_rgb(const struct vox_image *img, uint8_t *out);

/* The 8-bit level of a premultiplied channel @c (0..1): round(255 c), clamped. */
static inline uint8_t vox_image_level(float c)
{
	float v = c * 255.0f + 0.5f;

	return v <= 0 ? 0 : v >= 255 ? 255 : (uint8_t)v;
}

#endif
