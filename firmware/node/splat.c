/*
 * splat.c - the hole-free forward projection (splat.h).
 *
 * The walk is render.c's (far to near along every axis, slice z outer, the
 * row summary and the VOI cutting rows), written plainly: per drawn voxel
 * the footprint's column and row ranges come from its 16.16 position by
 * two shifts each, and at most 2 x 2 pixels are written (the box is at
 * most sqrt(3) pixels wide).  Arithmetic right shift of a negative int32
 * is floor division here (gcc and clang define it so).
 */
#include "splat.h"

#include <stdlib.h>
#include <string.h>

#define SPLAT_ID_MAX 7200u

bool vox_splat_supports(enum vox_mode mode)
{
	return (unsigned)mode < VOX_MODE_COUNT && mode != VOX_MODE_INTEGRATE && mode != VOX_MODE_LIT &&
	       mode != VOX_MODE_ALPHA;
}

struct splat_ctx {
	enum vox_mode mode;
	uint8_t threshold;
	uint32_t w, h;
	int32_t hx, hy;         /* footprint half-widths, 16.16 */
	int64_t zcut;           /* 16.16 */
	uint8_t layer;
	uint8_t *val, *mask;
	uint32_t *count, *sum;
	const uint8_t *shade;
	const uint32_t *cue;
};

static inline __attribute__((always_inline)) void
splat_pixel(const struct splat_ctx *c, enum vox_mode mode, size_t i, uint8_t v, int32_t pz)
{
	switch (mode) {
	case VOX_MODE_VIEW:
		c->val[i] = v;
		break;
	case VOX_MODE_MIP:
		c->val[i] = v > c->val[i] ? v : c->val[i];
		break;
	case VOX_MODE_SHADE:
		c->val[i] = c->shade[pz >> VOX_FIX_SHIFT];
		c->mask[i] = 1;
		break;
	case VOX_MODE_LAYER:
		c->val[i] = c->layer;
		c->mask[i] = 1;
		break;
	case VOX_MODE_MINIP: {
		uint8_t old1 = (uint8_t)(c->val[i] - 1), v1 = (uint8_t)(v - 1);
		c->val[i] = (uint8_t)((v1 < old1 ? v1 : old1) + 1);
		break;
	}
	case VOX_MODE_MEAN:
		c->count[i]++;
		c->sum[i] += v;
		break;
	case VOX_MODE_CUE:
		c->val[i] = vox_cue_value(v, c->cue[pz >> VOX_FIX_SHIFT]);
		c->mask[i] = 1;
		break;
	default:
		break;
	}
}

/* Draw a voxel of value @v at 16.16 position (px, py, pz) over its footprint. */
static inline __attribute__((always_inline)) void
splat_voxel(const struct splat_ctx *c, enum vox_mode mode, uint8_t v, int32_t px, int32_t py,
	    int32_t pz)
{
	const int32_t half = VOX_FIX_ONE / 2;
	int32_t c0, c1, r0, r1;

	if (v <= c->threshold || pz < c->zcut)
		return;
	/* pixel k's centre is at position k + 1/2 */
	c0 = -((half + c->hx - px) >> VOX_FIX_SHIFT);
	c1 = (px + c->hx - half) >> VOX_FIX_SHIFT;
	r0 = -((half + c->hy - py) >> VOX_FIX_SHIFT);
	r1 = (py + c->hy - half) >> VOX_FIX_SHIFT;
	if (c0 < 0)
		c0 = 0;
	if (r0 < 0)
		r0 = 0;
	if (c1 >= (int32_t)c->w)
		c1 = (int32_t)c->w - 1;
	if (r1 >= (int32_t)c->h)
		r1 = (int32_t)c->h - 1;
	for (int32_t r = r0; r <= r1; r++)
		for (int32_t col = c0; col <= c1; col++)
			splat_pixel(c, mode, (size_t)r * c->w + (size_t)col, v, pz);
}

static void splat_finish_mask(struct vox_image *img)
{
	size_t n = (size_t)img->w * img->h;

	if (img->mode == VOX_MODE_MEAN) {
		for (size_t i = 0; i < n; i++)
			img->mask[i] = img->count[i] != 0;
	} else if (img->mode == VOX_MODE_VIEW || img->mode == VOX_MODE_MIP ||
		   img->mode == VOX_MODE_MINIP) {
		for (size_t i = 0; i < n; i++)
			img->mask[i] = img->val[i] != 0;
	}
}

static int splat_check(const struct vox_render_params *p, const struct vox_volume *vol,
		       uint32_t zbase, uint32_t z0, uint32_t z1, const struct vox_image *img,
		       struct vox_err *err)
{
	const struct vox_view *v = &p->view;

	if (vol->dx != v->dx || vol->dy != v->dy)
		return vox_err_set(err, -EINVAL, "splat: volume %ux%u slices, view expects %ux%u",
				   vol->dx, vol->dy, v->dx, v->dy);
	if (z0 > z1 || z0 < zbase || z1 > zbase + vol->dz || z1 > v->dz)
		return vox_err_set(err, -EINVAL,
				   "splat: slices [%u,%u) outside the slab [%u,%u) or volume depth %u",
				   z0, z1, zbase, zbase + vol->dz, v->dz);
	if (!vox_splat_supports(p->mode))
		return vox_err_set(err, -EINVAL,
				   "splat: mode %s not supported (a footprint would count a voxel on several pixels)",
				   vox_mode_name(p->mode) ? vox_mode_name(p->mode) : "?");
	if (img->w != v->w || img->h != v->h || img->mode != p->mode)
		return vox_err_set(err, -EINVAL, "splat: image %ux%u %s, request %ux%u %s", img->w,
				   img->h, vox_mode_name(img->mode), v->w, v->h,
				   vox_mode_name(p->mode));
	if (v->id > SPLAT_ID_MAX || v->id < 2 || p->cue > 100)
		return vox_err_set(err, -EINVAL, "splat: bad ID-cube %u or depth cue %u%%", v->id,
				   p->cue);
	return vox_voi_check(&p->voi, v->dx, v->dy, v->dz, err);
}

/* One row (y, z) of the slab, walked far to near, in @mode (a constant in each copy). */
static inline __attribute__((always_inline)) void
splat_row_mode(const struct splat_ctx *c, enum vox_mode mode, const struct vox_view *v,
	       const uint8_t *row, uint32_t y, uint32_t z, int64_t lo, int64_t hi, bool fx)
{
	int32_t a[3];
	const int32_t s0 = v->step[0][0], s1 = v->step[0][1], s2 = v->step[0][2];

	for (int k = 0; k < 3; k++)
		a[k] = (int32_t)((int64_t)v->origin[k] + (int64_t)y * v->step[1][k] +
				 (int64_t)z * v->step[2][k]);
	for (int64_t i = 0; i < hi - lo; i++) {
		int32_t x = (int32_t)(fx ? lo + i : hi - 1 - i);
		uint8_t val = row[x];

		if (val > c->threshold)
			splat_voxel(c, mode, val, a[0] + x * s0, a[1] + x * s1, a[2] + x * s2);
	}
}

/* One copy of the row loop per mode, so each is straight code. */
static void splat_row(const struct splat_ctx *c, const struct vox_view *v, const uint8_t *row,
		      uint32_t y, uint32_t z, int64_t lo, int64_t hi, bool fx)
{
	switch (c->mode) {
	case VOX_MODE_VIEW: splat_row_mode(c, VOX_MODE_VIEW, v, row, y, z, lo, hi, fx); break;
	case VOX_MODE_SHADE: splat_row_mode(c, VOX_MODE_SHADE, v, row, y, z, lo, hi, fx); break;
	case VOX_MODE_LAYER: splat_row_mode(c, VOX_MODE_LAYER, v, row, y, z, lo, hi, fx); break;
	case VOX_MODE_MIP: splat_row_mode(c, VOX_MODE_MIP, v, row, y, z, lo, hi, fx); break;
	case VOX_MODE_MINIP: splat_row_mode(c, VOX_MODE_MINIP, v, row, y, z, lo, hi, fx); break;
	case VOX_MODE_MEAN: splat_row_mode(c, VOX_MODE_MEAN, v, row, y, z, lo, hi, fx); break;
	case VOX_MODE_CUE: splat_row_mode(c, VOX_MODE_CUE, v, row, y, z, lo, hi, fx); break;
	default: break;
	}
}

int vox_splat_slab(const struct vox_render_params *p, const struct vox_volume *vol,
		   uint32_t zbase, uint32_t z0, uint32_t z1, struct vox_image *img,
		   struct vox_err *err)
{
	const struct vox_view *v = &p->view;
	uint8_t shade[SPLAT_ID_MAX];
	uint32_t cue[SPLAT_ID_MAX];
	struct splat_ctx c;
	bool fx = vox_view_forward(v, 0), fy = vox_view_forward(v, 1), fz = vox_view_forward(v, 2);
	uint32_t zlo, zhi;
	int ret = splat_check(p, vol, zbase, z0, z1, img, err);

	if (ret)
		return ret;
	vox_image_clear(img, z0, z1);
	memset(&c, 0, sizeof(c));
	c.mode = p->mode;
	c.threshold = p->threshold;
	c.w = v->w;
	c.h = v->h;
	c.hx = (abs(v->step[0][0]) + abs(v->step[1][0]) + abs(v->step[2][0])) / 2;
	c.hy = (abs(v->step[0][1]) + abs(v->step[1][1]) + abs(v->step[2][1])) / 2;
	c.zcut = (int64_t)p->zcut * VOX_FIX_ONE;
	c.val = img->val;
	c.mask = img->mask;
	c.count = img->count;
	c.sum = img->sum;
	for (uint32_t d = 0; d < v->id; d++) {
		shade[d] = vox_shade_value(d, v->id);
		cue[d] = vox_cue_weight(d, v->id, p->cue);
	}
	c.shade = shade;
	c.cue = cue;
	zlo = z0 > p->voi.z0 ? z0 : p->voi.z0;
	zhi = z1 < p->voi.z1 ? z1 : p->voi.z1;
	for (uint32_t zi = 0; zlo < zhi && zi < zhi - zlo; zi++) {
		uint32_t z = fz ? zlo + zi : zhi - 1 - zi;
		const uint8_t *slice = vol->dst + (size_t)(z - zbase) * vol->dy * vol->dx;
		const struct vox_rowspan *spans = vol->span + (size_t)(z - zbase) * vol->dy;

		c.layer = vox_layer_value(z, v->dz);
		for (uint32_t yi = 0; yi < p->voi.y1 - p->voi.y0; yi++) {
			uint32_t y = fy ? p->voi.y0 + yi : p->voi.y1 - 1 - yi;
			int64_t lo = p->voi.x0, hi = p->voi.x1;

			if (p->skip_empty) {
				if (spans[y].max <= p->threshold)
					continue;
				lo = spans[y].lo > lo ? spans[y].lo : lo;
				hi = spans[y].hi < hi ? spans[y].hi : hi;
			}
			if (lo < hi)
				splat_row(&c, v, slice + (size_t)y * vol->dx, y, z, lo, hi, fx);
		}
	}
	splat_finish_mask(img);
	return 0;
}
