/*
 * render.c - the hot loop: incremental 16.16 forward projection, painter's
 * order.
 *
 * Every voxel position is origin + x*sx + y*sy + z*sz in 32-bit integers
 * (geometry.h); walking a row adds the x step once per voxel.  Each axis is
 * walked in the direction that goes from far to near (vox_view_forward), so
 * a nearer voxel landing on the same pixel is written later and wins: the
 * painter's algorithm with no depth buffer.  Slice z is the outer loop, so
 * slabs composite exactly (image.h).
 *
 * Work is limited to what the scene needs, never changing a pixel:
 *  - rows (y, z) whose largest value is <= threshold are skipped, and only
 *    the row's non-zero extent is walked (struct vox_rowspan);
 *  - inside a row, 8 voxels are tested at once and skipped if none is
 *    above the threshold (the seed tested 4 for zero);
 *  - the VOI, the image bounds and the z-cut each cut the row to an
 *    interval of x computed once per row (positions are linear in x), so
 *    the inner loop has no per-voxel clip or cut test.
 * The first two are switched off by p->skip_empty = false, which is how the
 * tests prove they change nothing.
 */
#include "render.h"

#include <string.h>

#include "shading.h"

#define RENDER_ID_MAX 7200u /* > vox_image_id(4096, 4096, 4096) */

struct render_row {
	const uint8_t *d;       /* first voxel to visit */
	int dir;                /* +1 or -1 along x */
	uint32_t n;             /* voxels to visit */
	int32_t px, py, pz;     /* 16.16 position of the first voxel */
	int32_t sx, sy, sz;     /* 16.16 steps per visited voxel (dir applied) */
};

/*
 * When the x step moves less than about half a pixel, consecutive voxels
 * of a row mostly land on the same pixel, and a read-modify-write per voxel
 * (mip, integrate) waits on the previous store.  These variants fold a run
 * of voxels on one pixel in a register and write once per run.
 */
enum {
	RENDER_MIP_RUN = VOX_MODE_COUNT,
	RENDER_INTEGRATE_RUN,
};

struct render_run {
	size_t i;       /* pixel of the pending run */
	uint32_t acc;   /* its max (mip) or count (integrate); 0 = nothing pending */
};

struct render_ctx {
	int mode;                       /* enum vox_mode or a RENDER_*_RUN variant */
	uint8_t threshold;
	uint32_t w;
	uint8_t *val, *mask;
	uint32_t *count, *sum;
	uint8_t layer;                  /* current slice's layer value */
	const uint8_t *shade;           /* shade[depth] */
	const uint32_t *cue;            /* cue[depth]: 16.16 depth-cue weight */
	bool skip;
};

/* Some byte of @w is > @t (exact for t < 128; for t >= 128 may say yes wrongly, never no). */
static inline bool render_any_above(uint64_t w, uint8_t t)
{
	const uint64_t ones = 0x0101010101010101ull, highs = 0x8080808080808080ull;

	if (t == 0)
		return w != 0;
	if (t < 128)
		return (((w + ones * (uint64_t)(127 - t)) | w) & highs) != 0;
	return (w & highs) != 0;
}

/*
 * The image pointers, width and threshold are copied into locals first: the
 * byte stores below may alias anything reachable through a pointer, and
 * would otherwise force a reload of every field after each voxel.
 */
struct render_out {
	uint8_t *val, *mask;
	uint32_t *count, *sum;
	const uint8_t *shade;
	const uint32_t *cue;
	size_t w;
	uint8_t threshold, layer;
};

static inline __attribute__((always_inline)) void
render_run_flush(const struct render_out o, int mode, struct render_run *run)
{
	if (!run->acc)
		return;
	if (mode == RENDER_MIP_RUN) {
		if (run->acc > o.val[run->i])
			o.val[run->i] = (uint8_t)run->acc;
	} else {
		o.count[run->i] += run->acc;
	}
}

static inline __attribute__((always_inline)) void
render_voxel(const struct render_out o, int mode, struct render_run *run, uint8_t v,
	     int32_t px, int32_t py, int32_t pz)
{
	size_t i;

	if (v <= o.threshold)
		return;
	i = (size_t)(uint32_t)(py >> VOX_FIX_SHIFT) * o.w + (uint32_t)(px >> VOX_FIX_SHIFT);
	switch (mode) {
	case VOX_MODE_VIEW:
		o.val[i] = v;
		break;
	case VOX_MODE_MIP: {
		uint8_t old = o.val[i];
		o.val[i] = v > old ? v : old; /* branch-free: the comparison is unpredictable */
		break;
	}
	case VOX_MODE_SHADE:
		o.val[i] = o.shade[pz >> VOX_FIX_SHIFT];
		o.mask[i] = 1;
		break;
	case VOX_MODE_LAYER:
		o.val[i] = o.layer;
		o.mask[i] = 1;
		break;
	case VOX_MODE_INTEGRATE:
		o.count[i]++;
		break;
	case VOX_MODE_MINIP: {
		/* 0 is "nothing yet" (drawn values are > threshold >= 0); minus one wraps it to 255 */
		uint8_t old1 = (uint8_t)(o.val[i] - 1), v1 = (uint8_t)(v - 1);
		o.val[i] = (uint8_t)((v1 < old1 ? v1 : old1) + 1);
		break;
	}
	case VOX_MODE_MEAN:
		o.count[i]++;
		o.sum[i] += v;
		break;
	case VOX_MODE_CUE:
		o.val[i] = vox_cue_value(v, o.cue[pz >> VOX_FIX_SHIFT]);
		o.mask[i] = 1;
		break;
	case VOX_MODE_LIT:
		o.count[i] = vox_shading_pack(px, py, pz); /* the depth plane: shaded afterwards */
		break;
	case RENDER_MIP_RUN:
	case RENDER_INTEGRATE_RUN:
		if (i == run->i) {
			if (mode == RENDER_INTEGRATE_RUN)
				run->acc++;
			else if (v > run->acc)
				run->acc = v;
		} else {
			render_run_flush(o, mode, run);
			run->i = i;
			run->acc = mode == RENDER_INTEGRATE_RUN ? 1 : v;
		}
		break;
	default:
		break;
	}
}

static inline __attribute__((always_inline)) void
render_row_mode(const struct render_ctx *c, const struct render_row *r, int mode,
		const int dir)
{
	struct render_run run = { 0, 0 };
	const struct render_out o = { c->val, c->mask, c->count, c->sum, c->shade, c->cue, c->w,
				      c->threshold, c->layer };
	const uint8_t *d = r->d;
	int32_t px = r->px, py = r->py, pz = r->pz;
	const int32_t sx = r->sx, sy = r->sy, sz = r->sz;
	uint32_t n = r->n;

	if (c->skip) {
		for (; n >= 8; n -= 8) {
			uint64_t w;

			memcpy(&w, dir > 0 ? d : d - 7, sizeof(w));
			if (render_any_above(w, o.threshold)) {
				for (int k = 0; k < 8; k++) {
					render_voxel(o, mode, &run, d[k * dir], px, py, pz);
					px += sx;
					py += sy;
					pz += sz;
				}
			} else {
				px += 8 * sx;
				py += 8 * sy;
				pz += 8 * sz;
			}
			d += 8 * dir;
		}
	}
	for (; n > 0; n--) {
		render_voxel(o, mode, &run, *d, px, py, pz);
		d += dir;
		px += sx;
		py += sy;
		pz += sz;
	}
	render_run_flush(o, mode, &run);
}

/* One copy of the row loop per mode and direction, so each is straight code. */
static void render_row(const struct render_ctx *c, const struct render_row *r)
{
#define ROW(m) (r->dir > 0 ? render_row_mode(c, r, m, 1) : render_row_mode(c, r, m, -1))
	switch (c->mode) {
	case VOX_MODE_VIEW:
		ROW(VOX_MODE_VIEW);
		break;
	case VOX_MODE_SHADE:
		ROW(VOX_MODE_SHADE);
		break;
	case VOX_MODE_INTEGRATE:
		ROW(VOX_MODE_INTEGRATE);
		break;
	case VOX_MODE_LAYER:
		ROW(VOX_MODE_LAYER);
		break;
	case VOX_MODE_MIP:
		ROW(VOX_MODE_MIP);
		break;
	case VOX_MODE_MINIP:
		ROW(VOX_MODE_MINIP);
		break;
	case VOX_MODE_MEAN:
		ROW(VOX_MODE_MEAN);
		break;
	case VOX_MODE_CUE:
		ROW(VOX_MODE_CUE);
		break;
	case VOX_MODE_LIT:
		ROW(VOX_MODE_LIT);
		break;
	case RENDER_MIP_RUN:
		ROW(RENDER_MIP_RUN);
		break;
	case RENDER_INTEGRATE_RUN:
		ROW(RENDER_INTEGRATE_RUN);
		break;
	default:
		break;
	}
#undef ROW
}

static int64_t floor_div(int64_t a, int64_t b)
{
	int64_t q = a / b;

	if ((a % b != 0) && ((a < 0) != (b < 0)))
		q--;
	return q;
}

static int64_t ceil_div(int64_t a, int64_t b)
{
	return -floor_div(-a, b);
}

/*
 * Narrow [*lo, *hi) to the x with min <= a + b*x <= max.  The ends are
 * checked first: a linear function inside at both ends is inside between.
 */
static void render_clip(int64_t a, int64_t b, int64_t min, int64_t max,
			int64_t *lo, int64_t *hi)
{
	int64_t f0, f1;

	if (*lo >= *hi)
		return;
	f0 = a + b * *lo;
	f1 = a + b * (*hi - 1);
	if (f0 >= min && f0 <= max && f1 >= min && f1 <= max)
		return;
	if (b == 0) {
		if (a < min || a > max)
			*hi = *lo;
		return;
	}
	if (b > 0) {
		int64_t xa = ceil_div(min - a, b), xb = floor_div(max - a, b) + 1;
		if (xa > *lo)
			*lo = xa;
		if (xb < *hi)
			*hi = xb;
	} else {
		int64_t xa = ceil_div(a - max, -b), xb = floor_div(a - min, -b) + 1;
		if (xa > *lo)
			*lo = xa;
		if (xb < *hi)
			*hi = xb;
	}
	if (*lo > *hi)
		*hi = *lo;
}

static void render_finish_mask(struct vox_image *img)
{
	size_t n = (size_t)img->w * img->h;

	if (img->mode == VOX_MODE_INTEGRATE || img->mode == VOX_MODE_MEAN) {
		for (size_t i = 0; i < n; i++)
			img->mask[i] = img->count[i] != 0;
	} else if (img->mode == VOX_MODE_LIT) {
		for (size_t i = 0; i < n; i++)
			img->mask[i] = img->depth[i] != 0; /* vox_shading_pack is never 0 */
	} else if (img->mode == VOX_MODE_VIEW || img->mode == VOX_MODE_MIP ||
		   img->mode == VOX_MODE_MINIP) {
		/* values drawn are > threshold >= 0, so 0 means nothing landed */
		for (size_t i = 0; i < n; i++)
			img->mask[i] = img->val[i] != 0;
	}
}

/* Lit: shade the depth plane's hits (node/shading.h) with the rotation the steps stand for. */
static int render_lit(const struct vox_render_params *p, const struct vox_volume *vol,
		      uint32_t zbase, struct vox_image *img, struct vox_err *err)
{
	struct vox_shading s;
	double r[3][3];
	int ret;

	vox_shading_rotation(&p->view, r);
	ret = vox_shading_init(&s, p, r, vol, zbase, err);
	if (ret == 0)
		vox_shading_image(&s, &p->view, img);
	return ret;
}

int vox_render_slab(const struct vox_render_params *p, const struct vox_volume *vol,
		    uint32_t zbase, uint32_t z0, uint32_t z1, struct vox_image *img,
		    struct vox_err *err)
{
	const struct vox_view *v = &p->view;
	uint8_t shade[RENDER_ID_MAX];
	uint32_t cue[RENDER_ID_MAX];
	struct render_ctx c;
	int32_t ys;
	int64_t xlo0, xhi0;
	uint32_t ylo, yhi, zlo, zhi;
	bool fx = vox_view_forward(v, 0), fy = vox_view_forward(v, 1), fz = vox_view_forward(v, 2);

	/*
	 * A wire's view: |step| <= VOX_FIX_ONE (vox_view_check, which proves
	 * the bounds) keeps every position below in range for any origin.
	 */
	int rc = vox_view_check(v, err);

	if (rc)
		return rc;
	if (vol->dx != v->dx || vol->dy != v->dy)
		return vox_err_set(err, -EINVAL, "render: volume %ux%u slices, view expects %ux%u",
				   vol->dx, vol->dy, v->dx, v->dy);
	if (z0 > z1 || z0 < zbase || z1 > zbase + vol->dz || z1 > v->dz)
		return vox_err_set(err, -EINVAL,
				   "render: slices [%u,%u) outside the slab [%u,%u) or volume depth %u",
				   z0, z1, zbase, zbase + vol->dz, v->dz);
	if (img->w != v->w || img->h != v->h || img->mode != p->mode)
		return vox_err_set(err, -EINVAL, "render: image %ux%u %s, request %ux%u %s",
				   img->w, img->h, vox_mode_name(img->mode), v->w, v->h,
				   vox_mode_name(p->mode));
	if ((unsigned)p->mode >= VOX_MODE_COUNT || v->id > RENDER_ID_MAX || v->id < 2 ||
	    p->cue > 100)
		return vox_err_set(err, -EINVAL, "render: bad mode %d, ID-cube %u or depth cue %u%%",
				   p->mode, v->id, p->cue);
	if (vox_voi_check(&p->voi, v->dx, v->dy, v->dz, err))
		return err ? err->code : -EINVAL;

	vox_image_clear(img, z0, z1);
	memset(&c, 0, sizeof(c));
	c.mode = p->mode;
	c.threshold = p->threshold;
	c.w = v->w;
	c.val = img->val;
	c.mask = img->mask;
	c.count = p->mode == VOX_MODE_LIT ? img->depth : img->count;
	c.sum = img->sum;
	c.skip = p->skip_empty;
	if (p->mode == VOX_MODE_MIP || p->mode == VOX_MODE_INTEGRATE) {
		/* x step shorter than half a pixel: fold runs (see RENDER_MIP_RUN) */
		int64_t sx = v->step[0][0], sy = v->step[0][1];
		if (sx * sx + sy * sy < (int64_t)VOX_FIX_ONE * VOX_FIX_ONE / 4)
			c.mode = p->mode == VOX_MODE_MIP ? RENDER_MIP_RUN : RENDER_INTEGRATE_RUN;
	}
	if (p->mode == VOX_MODE_SHADE) {
		for (uint32_t d = 0; d < v->id; d++)
			shade[d] = vox_shade_value(d, v->id);
		c.shade = shade;
	}
	if (p->mode == VOX_MODE_CUE) {
		for (uint32_t d = 0; d < v->id; d++)
			cue[d] = vox_cue_weight(d, v->id, p->cue);
		c.cue = cue;
	}

	zlo = z0 > p->voi.z0 ? z0 : p->voi.z0;
	zhi = z1 < p->voi.z1 ? z1 : p->voi.z1;
	ylo = p->voi.y0;
	yhi = p->voi.y1;
	xlo0 = p->voi.x0;
	xhi0 = p->voi.x1;
	ys = fy ? 1 : -1;

	const int64_t colmax = (int64_t)v->w * VOX_FIX_ONE - 1;
	const int64_t rowmax = (int64_t)v->h * VOX_FIX_ONE - 1;
	const int64_t depmin = (int64_t)p->zcut * VOX_FIX_ONE;
	const int64_t depmax = (int64_t)v->id * VOX_FIX_ONE - 1;

	for (uint32_t zi = 0; zlo < zhi && zi < zhi - zlo; zi++) {
		uint32_t z = fz ? zlo + zi : zhi - 1 - zi;
		const uint8_t *slice = vol->dst + (size_t)(z - zbase) * vol->dy * vol->dx;
		const struct vox_rowspan *spans = vol->span + (size_t)(z - zbase) * vol->dy;

		c.layer = vox_layer_value(z, v->dz);
		for (uint32_t yi = 0; yi < yhi - ylo; yi++) {
			uint32_t y = ys > 0 ? ylo + yi : yhi - 1 - yi;
			int64_t lo = xlo0, hi = xhi0;
			int64_t a[3];
			struct render_row r;

			if (c.skip) {
				const struct vox_rowspan *s = &spans[y];
				if (s->max <= p->threshold)
					continue;
				if (s->lo > lo)
					lo = s->lo;
				if (s->hi < hi)
					hi = s->hi;
			}
			for (int k = 0; k < 3; k++)
				a[k] = (int64_t)v->origin[k] + (int64_t)y * v->step[1][k] +
				       (int64_t)z * v->step[2][k];
			render_clip(a[0], v->step[0][0], 0, colmax, &lo, &hi);
			render_clip(a[1], v->step[0][1], 0, rowmax, &lo, &hi);
			render_clip(a[2], v->step[0][2], depmin, depmax, &lo, &hi);
			if (lo >= hi)
				continue;

			int64_t x = fx ? lo : hi - 1;
			r.dir = fx ? 1 : -1;
			r.n = (uint32_t)(hi - lo);
			r.d = slice + (size_t)y * vol->dx + x;
			r.px = (int32_t)(a[0] + x * v->step[0][0]);
			r.py = (int32_t)(a[1] + x * v->step[0][1]);
			r.pz = (int32_t)(a[2] + x * v->step[0][2]);
			r.sx = r.dir * v->step[0][0];
			r.sy = r.dir * v->step[0][1];
			r.sz = r.dir * v->step[0][2];
			render_row(&c, &r);
		}
	}
	render_finish_mask(img);
	return p->mode == VOX_MODE_LIT ? render_lit(p, vol, zbase, img, err) : 0;
}
