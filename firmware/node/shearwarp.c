/*
 * shearwarp.c - the shear-warp factorisation (shearwarp.h).
 *
 * The ray of view point (vx, vy) is p = c + R^T (vx, vy, t) (as the ray
 * casters', docs/geometry.md).  Projecting along its direction d = R^T e_z
 * onto the plane x_k = 0 of the principal axis k (|d_k| >= 1/sqrt(3), the
 * largest component) maps slice s's point (x_i, x_j) to the intermediate
 * point (x_i + s*si, x_j + s*sj) with si = -d_i/d_k, sj = -d_j/d_k: the
 * shear.  The projection keeps the view's (vx, vy), so the final picture
 * is an affine image of the intermediate one: the warp, whose 2x2 part
 * is R's rows 0-1 on columns i, j (determinant +-d_k, never small).
 *
 * Each intermediate pixel of each slice takes one bilinear sample of the
 * slice, which reads two rows; a sample above the threshold needs a voxel
 * above it among the four it reads, so a slice row's runs of voxels above
 * the threshold (widened by one on the low side) bound the pixels of an
 * intermediate row that can draw anything: the run-length encoding skips
 * the rest.  It depends on the voxels, the threshold, the VOI and the
 * principal axis only, not on the angle within the axis's range, so it is
 * kept with the volume (struct vox_volume_runs, one per principal axis,
 * dropped when .dst changes) and a turntable builds it once per axis; it
 * spans the VOI within the held slices, so every slab of one volume
 * shares it.  First-hit modes
 * go front to back and skip covered pixels.
 */
#include "shearwarp.h"

#include <math.h>
#include <stdbool.h>
#include <string.h>

#include "common/alloc.h"
#include "ray.h"

static inline int32_t sw_floor(double x)
{
	int32_t i = (int32_t)x;

	return i - (x < (double)i);
}

static inline int32_t sw_clamp(int32_t v, int32_t lo, int32_t hi)
{
	return v < lo ? lo : v > hi ? hi : v;
}

int vox_shearwarp_plan(const struct vox_render_params *p, const double rot[3],
		       struct vox_sw_plan *plan, struct vox_err *err)
{
	const struct vox_view *v = &p->view;
	const uint32_t n[3] = { v->dx, v->dy, v->dz };
	double lo, hi;

	if (!isfinite(rot[0]) || !isfinite(rot[1]) || !isfinite(rot[2]))
		return vox_err_set(err, -EINVAL, "shear-warp: rotation angles must be finite");
	memset(plan, 0, sizeof(*plan));
	vox_rotation(rot[0], rot[1], rot[2], plan->r);
	if (!vox_ray_rot_matches(v, plan->r))
		return vox_err_set(err, -EINVAL,
				   "shear-warp: angles (%g,%g,%g) are not those of the view",
				   rot[0], rot[1], rot[2]);
	plan->k = 0;
	for (int a = 1; a < 3; a++)
		if (fabs(plan->r[2][a]) > fabs(plan->r[2][plan->k]))
			plan->k = a;
	plan->i = plan->k == 0 ? 1 : 0;
	plan->j = plan->k == 2 ? 1 : 2;
	plan->si = -plan->r[2][plan->i] / plan->r[2][plan->k];
	plan->sj = -plan->r[2][plan->j] / plan->r[2][plan->k];
	plan->scale = 1 / fabs(plan->r[2][plan->k]);
	for (int a = 0; a < 3; a++)
		plan->c[a] = n[a] / 2;
	/* every sample that can be drawn: x in [-1, n] plus the shear over the slices */
	lo = -1 + fmin(0, (n[plan->k] - 1) * plan->si);
	hi = n[plan->i] + fmax(0, (n[plan->k] - 1) * plan->si);
	plan->u0 = floor(lo);
	plan->iw = (uint32_t)(ceil(hi) - plan->u0) + 1;
	lo = -1 + fmin(0, (n[plan->k] - 1) * plan->sj);
	hi = n[plan->j] + fmax(0, (n[plan->k] - 1) * plan->sj);
	plan->v0 = floor(lo);
	plan->ih = (uint32_t)(ceil(hi) - plan->v0) + 1;
	if (plan->iw > VOX_IMAGE_MAX || plan->ih > VOX_IMAGE_MAX)
		return vox_err_set(err, -EINVAL, "shear-warp: intermediate image %ux%u too large",
				   plan->iw, plan->ih);
	return 0;
}

/* The runs of voxels above the threshold of every held slice row (along axis i). */
struct sw_rle {
	const uint32_t *off;    /* nslices * nrows + 1 offsets into runs */
	const uint32_t *runs;   /* pairs [x0, x1) */
	int32_t s0, r0;         /* first held slice and row (global) */
	uint32_t nrows;
};

/* What one slab render shares. */
struct sw_ctx {
	const struct vox_render_params *p;
	const struct vox_sw_plan *pl;
	const uint8_t *dst;
	size_t st[3];           /* index strides per axis */
	int32_t zbase;
	int32_t lo[3], hi[3];   /* readable voxels: the VOI within the held slices (global) */
	int32_t z0, z1;         /* the slices whose samples this slab owns */
	bool first_hit;
	struct sw_rle rle;
};

static inline size_t sw_index(const struct sw_ctx *c, const int32_t x[3])
{
	return (size_t)x[0] * c->st[0] + (size_t)x[1] * c->st[1] +
	       (size_t)(x[2] - c->zbase) * c->st[2];
}

static inline uint8_t sw_voxel(const struct sw_ctx *c, int32_t xi, int32_t xj, int32_t s)
{
	int32_t x[3];

	x[c->pl->i] = xi;
	x[c->pl->j] = xj;
	x[c->pl->k] = s;
	return c->dst[sw_index(c, x)];
}

/* Count (@runs NULL) or write the runs of row @r of slice @s; returns their number. */
static uint32_t sw_row_runs(const struct sw_ctx *c, int32_t s, int32_t r, uint32_t *runs)
{
	uint32_t n = 0;
	int32_t x = c->lo[c->pl->i], end = c->hi[c->pl->i];

	while (x < end) {
		while (x < end && sw_voxel(c, x, r, s) <= c->p->threshold)
			x++;
		if (x == end)
			break;
		int32_t a = x;
		while (x < end && sw_voxel(c, x, r, s) > c->p->threshold)
			x++;
		if (runs) {
			runs[2 * n] = (uint32_t)a;
			runs[2 * n + 1] = (uint32_t)x;
		}
		n++;
	}
	return n;
}

static void sw_rle_drop(struct vox_volume_runs *e)
{
	vox_free(e->off);
	vox_free(e->runs);
	memset(e, 0, sizeof(*e));
}

/* The runs of every row of the box c->lo, c->hi into @e (empty), keyed by it. */
static int sw_rle_build(const struct sw_ctx *c, const uint8_t *dst, struct vox_volume_runs *e,
			struct vox_err *err)
{
	const struct vox_sw_plan *pl = c->pl;
	uint32_t ns = (uint32_t)(c->hi[pl->k] - c->lo[pl->k]), total = 0;
	uint32_t nrows = (uint32_t)(c->hi[pl->j] - c->lo[pl->j]);
	size_t rows = (size_t)ns * nrows;

	e->dst = dst;
	e->zbase = c->zbase;
	e->k = pl->k;
	e->threshold = c->p->threshold;
	memcpy(e->lo, c->lo, sizeof(e->lo));
	memcpy(e->hi, c->hi, sizeof(e->hi));
	e->off = vox_malloc((rows + 1) * sizeof(*e->off));
	if (!e->off)
		return vox_err_set(err, -ENOMEM, "shear-warp: out of memory for the run index");
	for (size_t q = 0; q < rows; q++) {
		e->off[q] = total;
		total += sw_row_runs(c, c->lo[pl->k] + (int32_t)(q / nrows),
				     c->lo[pl->j] + (int32_t)(q % nrows), NULL);
	}
	e->off[rows] = total;
	e->runs = vox_malloc(2 * (size_t)(total ? total : 1) * sizeof(*e->runs));
	if (!e->runs)
		return vox_err_set(err, -ENOMEM, "shear-warp: out of memory for %u runs", total);
	for (size_t q = 0; q < rows; q++)
		sw_row_runs(c, c->lo[pl->k] + (int32_t)(q / nrows), c->lo[pl->j] + (int32_t)(q % nrows),
			    e->runs + 2 * (size_t)e->off[q]);
	return 0;
}

/* Whether @e was made from @dst for the box and threshold of @c. */
static bool sw_rle_fits(const struct sw_ctx *c, const uint8_t *dst,
			const struct vox_volume_runs *e)
{
	return e->off && e->dst == dst && e->zbase == c->zbase && e->k == c->pl->k &&
	       e->threshold == c->p->threshold && !memcmp(e->lo, c->lo, sizeof(e->lo)) &&
	       !memcmp(e->hi, c->hi, sizeof(e->hi));
}

/*
 * The encoding of @vol's box c->lo, c->hi (the VOI within the held slices,
 * before a slab's own clip, so every slab of the volume shares it): the
 * one kept in @vol for the principal axis if it fits, else built and
 * kept there; built into @own when @vol keeps none.
 */
static int sw_rle_get(struct sw_ctx *c, const struct vox_volume *vol, struct vox_volume_runs *own,
		      struct vox_err *err)
{
	struct vox_volume_runs *e = vol->runs ? &vol->runs[c->pl->k] : own;
	int ret = 0;

	if (!sw_rle_fits(c, vol->dst, e)) {
		sw_rle_drop(e);
		ret = sw_rle_build(c, vol->dst, e, err);
		if (ret) {
			sw_rle_drop(e);
			return ret;
		}
	}
	c->rle = (struct sw_rle){ e->off, e->runs, e->lo[c->pl->k], e->lo[c->pl->j],
				  (uint32_t)(e->hi[c->pl->j] - e->lo[c->pl->j]) };
	return 0;
}

/* One sample: slice @s at (xi, xj); false if not drawn. */
static bool sw_draw(const struct sw_ctx *c, struct vox_image *img, size_t px, int32_t s, double xi,
		    double xj)
{
	const struct vox_sw_plan *pl = c->pl;
	const struct vox_render_params *p = c->p;
	int32_t ni = sw_floor(xi + 0.5), nj = sw_floor(xj + 0.5);
	int32_t i0, i1, j0, j1, fl;
	double fi, fj, t = 0, q[3];
	uint8_t a, b, d, e;
	int v;

	if (ni < c->lo[pl->i] || ni >= c->hi[pl->i] || nj < c->lo[pl->j] || nj >= c->hi[pl->j])
		return false;
	fl = sw_floor(xi);
	fi = xi - fl;
	i0 = sw_clamp(fl, c->lo[pl->i], c->hi[pl->i] - 1);
	i1 = sw_clamp(fl + 1, c->lo[pl->i], c->hi[pl->i] - 1);
	fl = sw_floor(xj);
	fj = xj - fl;
	j0 = sw_clamp(fl, c->lo[pl->j], c->hi[pl->j] - 1);
	j1 = sw_clamp(fl + 1, c->lo[pl->j], c->hi[pl->j] - 1);
	a = sw_voxel(c, i0, j0, s);
	b = sw_voxel(c, i1, j0, s);
	d = sw_voxel(c, i0, j1, s);
	e = sw_voxel(c, i1, j1, s);
	double top = a + fi * (b - a), bot = d + fi * (e - d);
	v = (int)(top + fj * (bot - top) + 0.5);
	if (v <= (int)p->threshold)
		return false;
	q[pl->i] = xi;
	q[pl->j] = xj;
	q[pl->k] = s;
	for (int ax = 0; ax < 3; ax++)
		t += pl->r[2][ax] * (q[ax] - pl->c[ax]);
	int32_t m = sw_clamp(sw_floor(t + p->view.id / 2 + 0.5), 0, (int32_t)p->view.id - 1);
	if (m < (int32_t)p->zcut)
		return false;
	if (c->first_hit) {
		uint8_t near = sw_voxel(c, ni, nj, s), val = near, best = a;
		int32_t z = pl->k == 2 ? s : pl->j == 2 ? nj : ni;

		best = b > best ? b : best;
		best = d > best ? d : best;
		best = e > best ? e : best;
		val = near > p->threshold ? near : best;
		switch (p->mode) {
		case VOX_MODE_SHADE: val = vox_shade_value((uint32_t)m, p->view.id); break;
		case VOX_MODE_LAYER: val = vox_layer_value((uint32_t)z, p->view.dz); break;
		case VOX_MODE_CUE:
			val = vox_cue_value(val, vox_cue_weight((uint32_t)m, p->view.id, p->cue));
			break;
		default: break;
		}
		img->val[px] = val;
	} else if (p->mode == VOX_MODE_MIP) {
		img->val[px] = !img->mask[px] || v > img->val[px] ? (uint8_t)v : img->val[px];
	} else if (p->mode == VOX_MODE_MINIP) {
		img->val[px] = !img->mask[px] || v < img->val[px] ? (uint8_t)v : img->val[px];
	} else {
		img->count[px]++;
		if (img->sum)
			img->sum[px] += (uint32_t)v;
	}
	img->mask[px] = 1;
	return true;
}

/* Pixels [U0, U1) of row @V from slice @s, where x_i runs from the union of @runs widened by one. */
static void sw_span(const struct sw_ctx *c, struct vox_image *img, uint32_t V, int32_t s,
		    double xj, double a, double b)
{
	const struct vox_sw_plan *pl = c->pl;
	double off = pl->u0 - s * pl->si; /* x_i of pixel U is U + off */
	int32_t U0 = sw_clamp((int32_t)ceil(a - off), 0, (int32_t)img->w);
	int32_t U1 = sw_clamp((int32_t)ceil(b - off), 0, (int32_t)img->w);

	if (pl->i == 2) { /* the owned samples: nearest z in [z0, z1) */
		U0 = U0 > (int32_t)ceil(c->z0 - 0.5 - off) ? U0 : (int32_t)ceil(c->z0 - 0.5 - off);
		U1 = U1 < (int32_t)ceil(c->z1 - 0.5 - off) ? U1 : (int32_t)ceil(c->z1 - 0.5 - off);
	}
	for (int32_t U = U0 > 0 ? U0 : 0; U < U1; U++) {
		size_t px = (size_t)V * img->w + (size_t)U;

		if (c->first_hit && img->mask[px])
			continue;
		sw_draw(c, img, px, s, U + off, xj);
	}
}

/* Row @V of the intermediate image from slice @s: the union of its two slice rows' runs. */
static void sw_row(const struct sw_ctx *c, struct vox_image *img, uint32_t V, int32_t s)
{
	const struct vox_sw_plan *pl = c->pl;
	const struct sw_rle *e = &c->rle;
	double xj = V + pl->v0 - s * pl->sj;
	int32_t nj = sw_floor(xj + 0.5), fl = sw_floor(xj), r[2];
	const uint32_t *run[2], *end[2];
	double a = 0, b = -1;

	if (nj < c->lo[pl->j] || nj >= c->hi[pl->j])
		return;
	if (pl->j == 2 && (nj < c->z0 || nj >= c->z1))
		return;
	r[0] = sw_clamp(fl, c->lo[pl->j], c->hi[pl->j] - 1);
	r[1] = sw_clamp(fl + 1, c->lo[pl->j], c->hi[pl->j] - 1);
	for (int q = 0; q < 2; q++) {
		size_t row = (size_t)(s - e->s0) * e->nrows + (size_t)(r[q] - e->r0);

		run[q] = e->runs + 2 * (size_t)e->off[row];
		end[q] = e->runs + 2 * (size_t)e->off[row + 1];
	}
	if (r[1] == r[0])
		end[1] = run[1];
	/* merge the two sorted run lists into disjoint spans [x0 - 1, x1) */
	while (run[0] < end[0] || run[1] < end[1]) {
		int q = run[1] >= end[1] || (run[0] < end[0] && run[0][0] <= run[1][0]) ? 0 : 1;
		double x0 = (double)run[q][0] - 1, x1 = run[q][1];

		run[q] += 2;
		if (x0 <= b) {
			b = x1 > b ? x1 : b;
			continue;
		}
		if (b > a)
			sw_span(c, img, V, s, xj, a, b);
		a = x0;
		b = x1;
	}
	if (b > a)
		sw_span(c, img, V, s, xj, a, b);
}

static int sw_check(const struct vox_render_params *p, const struct vox_sw_plan *pl,
		    const struct vox_volume *vol, uint32_t zbase, uint32_t z0, uint32_t z1,
		    const struct vox_image *inter, struct vox_err *err)
{
	if (vol->dx != p->view.dx || vol->dy != p->view.dy)
		return vox_err_set(err, -EINVAL, "shear-warp: volume %ux%u slices, view expects %ux%u",
				   vol->dx, vol->dy, p->view.dx, p->view.dy);
	if (z0 > z1 || z0 < zbase || z1 > zbase + vol->dz || z1 > p->view.dz)
		return vox_err_set(err, -EINVAL,
				   "shear-warp: slices [%u,%u) outside the slab [%u,%u) or depth %u",
				   z0, z1, zbase, zbase + vol->dz, p->view.dz);
	if ((unsigned)p->mode >= VOX_MODE_COUNT || p->cue > 100 || p->view.id < 2)
		return vox_err_set(err, -EINVAL, "shear-warp: bad mode %d, ID-cube %u or cue %u%%",
				   p->mode, p->view.id, p->cue);
	if (p->mode == VOX_MODE_LIT)
		return vox_err_set(err, -EINVAL, "shear-warp: no lit mode (forward and the ray casters)");
	if (p->mode == VOX_MODE_ALPHA)
		return vox_err_set(err, -EINVAL, "shear-warp: no alpha mode (forward and the ray "
				   "casters)");
	if (inter->w != pl->iw || inter->h != pl->ih || inter->mode != p->mode)
		return vox_err_set(err, -EINVAL, "shear-warp: intermediate image %ux%u, plan %ux%u",
				   inter->w, inter->h, pl->iw, pl->ih);
	return vox_voi_check(&p->voi, p->view.dx, p->view.dy, p->view.dz, err);
}

int vox_shearwarp_slab(const struct vox_render_params *p, const struct vox_sw_plan *pl,
		       const struct vox_volume *vol, uint32_t zbase, uint32_t z0, uint32_t z1,
		       struct vox_image *inter, struct vox_err *err)
{
	struct sw_ctx c = { .p = p, .pl = pl, .dst = vol->dst };
	struct vox_volume_runs own = { 0 };
	int ret = sw_check(p, pl, vol, zbase, z0, z1, inter, err);
	int32_t s0, s1, step;

	if (ret)
		return ret;
	vox_image_clear(inter, z0, z1);
	c.st[0] = 1;
	c.st[1] = vol->dx;
	c.st[2] = (size_t)vol->dx * vol->dy;
	c.zbase = (int32_t)zbase;
	c.lo[0] = (int32_t)p->voi.x0;
	c.hi[0] = (int32_t)p->voi.x1;
	c.lo[1] = (int32_t)p->voi.y0;
	c.hi[1] = (int32_t)p->voi.y1;
	c.lo[2] = (int32_t)(p->voi.z0 > zbase ? p->voi.z0 : zbase);
	c.hi[2] = (int32_t)(p->voi.z1 < zbase + vol->dz ? p->voi.z1 : zbase + vol->dz);
	c.z0 = (int32_t)z0;
	c.z1 = (int32_t)z1;
	c.first_hit = p->mode == VOX_MODE_VIEW || p->mode == VOX_MODE_SHADE ||
		      p->mode == VOX_MODE_LAYER || p->mode == VOX_MODE_CUE;
	if (z0 == z1 || c.lo[2] >= c.hi[2])
		return 0;
	ret = sw_rle_get(&c, vol, &own, err);
	if (ret)
		return ret;
	if (pl->k == 2) { /* the slab's own slices only */
		c.lo[2] = c.lo[2] > c.z0 ? c.lo[2] : c.z0;
		c.hi[2] = c.hi[2] < c.z1 ? c.hi[2] : c.z1;
		if (c.lo[2] >= c.hi[2])
			goto out_drop_own;
	}
	/* front to back: depth grows along +k when the ray's k component is positive */
	step = pl->r[2][pl->k] > 0 ? 1 : -1;
	s0 = step > 0 ? c.lo[pl->k] : c.hi[pl->k] - 1;
	s1 = step > 0 ? c.hi[pl->k] : c.lo[pl->k] - 1;
	for (int32_t s = s0; s != s1; s += step)
		for (uint32_t V = 0; V < inter->h; V++)
			sw_row(&c, inter, V, s);
out_drop_own:
	sw_rle_drop(&own);
	return 0;
}

/* The intermediate image's final values (integrate scaled to ray length). */
static int sw_inter_final(const struct vox_sw_plan *pl, const struct vox_image *inter,
			  uint8_t **out, struct vox_err *err)
{
	size_t n = (size_t)inter->w * inter->h;

	*out = vox_malloc(n);
	if (!*out)
		return vox_err_set(err, -ENOMEM, "shear-warp: out of memory for the warp");
	vox_image_final(inter, *out);
	if (inter->mode == VOX_MODE_INTEGRATE)
		for (size_t q = 0; q < n; q++) {
			double v = inter->count[q] * pl->scale + 0.5;

			(*out)[q] = inter->mask[q] ? (uint8_t)(v > 255 ? 255 : v) : 0;
		}
	return 0;
}

int vox_shearwarp_warp(const struct vox_render_params *p, const struct vox_sw_plan *pl,
		       const struct vox_image *inter, struct vox_image *out, struct vox_err *err)
{
	const double (*r)[3] = pl->r;
	const double det = r[0][pl->i] * r[1][pl->j] - r[0][pl->j] * r[1][pl->i];
	uint8_t *fin;
	int ret;

	if (out->w != p->view.w || out->h != p->view.h || out->mode != p->mode ||
	    inter->w != pl->iw || inter->h != pl->ih || inter->mode != p->mode)
		return vox_err_set(err, -EINVAL, "shear-warp: images do not fit the view and plan");
	ret = sw_inter_final(pl, inter, &fin, err);
	if (ret)
		return ret;
	vox_image_clear(out, 0, p->view.dz);
	for (uint32_t row = 0; row < out->h; row++)
		for (uint32_t col = 0; col < out->w; col++) {
			double bx = (double)col - (double)(out->w / 2) + r[0][pl->k] * pl->c[pl->k];
			double by = (double)row - (double)(out->h / 2) + r[1][pl->k] * pl->c[pl->k];
			double u = (bx * r[1][pl->j] - by * r[0][pl->j]) / det + pl->c[pl->i] - pl->u0;
			double v = (by * r[0][pl->i] - bx * r[1][pl->i]) / det + pl->c[pl->j] - pl->v0;
			int32_t U = sw_floor(u), V = sw_floor(v);
			double fu = u - U, fv = v - V, wsum = 0, acc = 0;
			size_t px = (size_t)row * out->w + col;

			for (int q = 0; q < 4; q++) {
				int32_t x = U + (q & 1), y = V + (q >> 1);
				double w = ((q & 1) ? fu : 1 - fu) * ((q >> 1) ? fv : 1 - fv);
				size_t ip;

				if (x < 0 || y < 0 || x >= (int32_t)inter->w || y >= (int32_t)inter->h)
					continue;
				ip = (size_t)y * inter->w + (size_t)x;
				if (inter->mask[ip]) {
					wsum += w;
					acc += w * fin[ip];
				}
			}
			if (wsum < 0.5)
				continue;
			uint8_t val = (uint8_t)(acc / wsum + 0.5);
			out->mask[px] = 1;
			if (out->val)
				out->val[px] = val;
			else
				out->count[px] = val;
			if (out->sum) {
				out->sum[px] = val;
				out->count[px] = 1;
			}
		}
	vox_free(fin);
	return 0;
}
