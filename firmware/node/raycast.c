/*
 * raycast.c - the fast ray caster (raycast.h).
 *
 * Same rays, samples, tests and per-mode results as reference.c, so that
 * the figures of the reference carry over and rate VOX_REF_STEPS nearest is
 * its exact twin (tests/node/test_raycast.c).  What is different is the
 * work done per ray:
 *  - the depth intervals the slab owns are found by bisection (the slice an
 *    interval's centre rounds to is monotone along the ray), not tested one
 *    by one;
 *  - a sample is a function of its index k alone (never accumulated), so
 *    jumping over samples changes none of the others: that is what makes
 *    skipping provably pixel-neutral;
 *  - trilinear sampling is seven lerps over the eight neighbours;
 *  - bricks whose min/max says no sample in them can change the ray are
 *    jumped over to the first sample past the brick's exit face (minus a
 *    margin far above rounding, so a sample still inside is never jumped).
 */
#include "raycast.h"

#include <math.h>
#include <stdbool.h>
#include <string.h>

#include "common/tf.h"
#include "ray.h"
#include "shading.h"

struct rc_ctx {
	enum vox_mode mode;
	bool linear, first_hit;
	uint8_t threshold;
	const uint8_t *dst;
	size_t sy, sz;          /* voxel index strides of y and z */
	int32_t zbase;
	uint32_t S;
	uint8_t cue;
	struct vox_ray_geom g;  /* the rays, readable voxels and owned slices (ray.h) */
	double frac[VOX_RAYCAST_RATE_MAX];  /* (j + 0.5) / S */
	const struct vox_bricks *bricks;
	int32_t bdim[3];        /* held voxels per axis (z: the slab's) */
	struct vox_shading sh;  /* lit mode only */
	/* -- alpha mode -- */
	bool early_stop;
	struct vox_tf_samples ts;   /* per-sample opacity and premultiplied colour at rate S */
	uint16_t opaque[257];       /* values below v with opacity > 0 (a brick's clear test) */
};

struct rc_ray {
	bool hit;
	uint8_t first, max, min;
	uint32_t first_d;
	int32_t first_z;
	uint32_t sum, n, groups;
	double hitq[3];         /* lit: where the first drawn sample is shaded */
	float rgba[4];          /* alpha: premultiplied colour and opacity so far */
};

static inline int32_t rc_floor(double x)
{
	int32_t i = (int32_t)x;

	return i - (x < (double)i);
}

static inline int32_t rc_clamp(int32_t v, int32_t lo, int32_t hi)
{
	return v < lo ? lo : v > hi ? hi : v;
}

static inline size_t rc_index(const struct rc_ctx *c, int32_t x, int32_t y, int32_t z)
{
	return (size_t)(uint32_t)(z - c->zbase) * c->sz + (size_t)(uint32_t)y * c->sy + (uint32_t)x;
}

/* As ref_sample(): the value at @q, or -1 if its nearest voxel is not readable. */
static inline int rc_sample(const struct rc_ctx *c, const double q[3], int32_t *iz)
{
	int32_t n[3], fl[3], i0[3];
	size_t o[3];
	double f[3];

	for (int a = 0; a < 3; a++) {
		n[a] = rc_floor(q[a] + 0.5);
		if (n[a] < c->g.lo[a] || n[a] >= c->g.hi[a])
			return -1;
	}
	*iz = n[2];
	if (!c->linear)
		return c->dst[rc_index(c, n[0], n[1], n[2])];
	for (int a = 0; a < 3; a++) {
		fl[a] = rc_floor(q[a]);
		f[a] = q[a] - fl[a];
		i0[a] = rc_clamp(fl[a], c->g.lo[a], c->g.hi[a] - 1);
		o[a] = (size_t)(rc_clamp(fl[a] + 1, c->g.lo[a], c->g.hi[a] - 1) - i0[a]);
	}
	o[1] *= c->sy;
	o[2] *= c->sz;
	const uint8_t *p = c->dst + rc_index(c, i0[0], i0[1], i0[2]);
	double c00 = p[0] + f[0] * (p[o[0]] - p[0]);
	double c10 = p[o[1]] + f[0] * (p[o[1] + o[0]] - p[o[1]]);
	double c01 = p[o[2]] + f[0] * (p[o[2] + o[0]] - p[o[2]]);
	double c11 = p[o[2] + o[1]] + f[0] * (p[o[2] + o[1] + o[0]] - p[o[2] + o[1]]);
	double c0 = c00 + f[1] * (c10 - c00), c1 = c01 + f[1] * (c11 - c01);

	return (int)(c0 + f[2] * (c1 - c0) + 0.5);
}

/* As ref_surface_value(): the grey value a trilinear hit at @q shows. */
static uint8_t rc_surface_value(const struct rc_ctx *c, const double q[3])
{
	int32_t n[3], i0[3], i1[3];
	uint8_t best = 0, v;

	for (int a = 0; a < 3; a++) {
		int32_t fl = rc_floor(q[a]);

		n[a] = rc_floor(q[a] + 0.5);
		i0[a] = rc_clamp(fl, c->g.lo[a], c->g.hi[a] - 1);
		i1[a] = rc_clamp(fl + 1, c->g.lo[a], c->g.hi[a] - 1);
	}
	v = c->dst[rc_index(c, n[0], n[1], n[2])];
	if (v > c->threshold)
		return v;
	for (int k = 0; k < 8; k++) {
		v = c->dst[rc_index(c, (k & 1) ? i1[0] : i0[0], (k & 2) ? i1[1] : i0[1],
				    (k & 4) ? i1[2] : i0[2])];
		best = v > best ? v : best;
	}
	return best;
}

/* The slice interval @m's centre rounds to, clamped (the reference's owner rule). */
static inline int32_t rc_owner(const struct rc_ctx *c, double bz, double dirz, int64_t m)
{
	return rc_clamp(rc_floor(bz + dirz * ((double)m - c->g.half) + 0.5), 0, c->g.dz - 1);
}

/*
 * First m in [lo, hi] where "owner(m) is below the slab" (@below) or "is
 * above it" (!@below) equals @want, given that along m it changes at most
 * once, towards @want; hi + 1 if never.
 */
static int64_t rc_first(const struct rc_ctx *c, double bz, double dirz, int64_t lo, int64_t hi,
			bool below, bool want)
{
	hi++;
	while (lo < hi) {
		int64_t mid = lo + (hi - lo) / 2;
		int32_t z = rc_owner(c, bz, dirz, mid);
		bool side = below ? z < c->g.z0 : z >= c->g.z1;

		if (side != want)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo;
}

/* Narrow [*mlo, *mhi] to the intervals this slab owns (contiguous: owner is monotone in m). */
static bool rc_owned(const struct rc_ctx *c, double bz, double dirz, int64_t *mlo, int64_t *mhi)
{
	int64_t lo = *mlo, hi = *mhi;
	bool up = dirz >= 0; /* owner grows with m: the intervals below the slab come first */

	if (c->g.z0 == 0 && c->g.z1 == c->g.dz)
		return true;
	*mlo = rc_first(c, bz, dirz, lo, hi, up, false);
	*mhi = rc_first(c, bz, dirz, *mlo, hi, !up, true) - 1;
	return *mlo <= *mhi;
}

/*
 * The brick holding sample @q (index @k): the index of the first sample
 * past its exit face (> @k; @k + 1 outside the grid), and in *@skip
 * whether the samples up to there can be jumped over in the ray's state
 * @ray.  If not, they are sampled without asking again: a brick that
 * could not be skipped at its first sample may become skippable for mip
 * or minip later in it, and not skipping is always right.
 */
static int64_t rc_brick(const struct rc_ctx *c, const struct rc_ray *ray, const double base[3],
			const double inv[3], const double q[3], int64_t k, bool *skip)
{
	const struct vox_bricks *b = c->bricks;
	int32_t bi[3];
	double texit = 1e300;
	size_t i;

	*skip = false;
	for (int a = 0; a < 3; a++) {
		int32_t f = rc_floor(q[a]) - (a == 2 ? c->zbase : 0);

		if (f < -1 || f >= c->bdim[a])
			return k + 1;
		bi[a] = f < 0 ? 0 : f >> VOX_BRICK_SHIFT;
	}
	i = ((size_t)bi[2] * b->ny + (uint32_t)bi[1]) * b->nx + (uint32_t)bi[0];
	*skip = b->max[i] <= c->threshold ||
		(c->mode == VOX_MODE_ALPHA &&
		 c->opaque[b->max[i] + 1] == c->opaque[b->min[i] > c->threshold ? b->min[i]
										  : c->threshold + 1]) ||
		(ray->hit && c->mode == VOX_MODE_MIP && b->max[i] <= ray->max) ||
		(ray->hit && c->mode == VOX_MODE_MINIP && b->min[i] >= ray->min);
	for (int a = 0; a < 3; a++) {
		/* the brick's box in sample coordinates: floor(q) in it (brick 0 also takes -1) */
		double off = a == 2 ? c->zbase : 0;
		double lo = bi[a] == 0 ? off - 1 : off + ((double)bi[a] * VOX_BRICK);
		double hi = off + (double)(bi[a] + 1) * VOX_BRICK, t;

		if (inv[a] > 0)
			t = (hi - base[a]) * inv[a];
		else if (inv[a] < 0)
			t = (lo - base[a]) * inv[a];
		else
			continue;
		texit = t < texit ? t : texit;
	}
	/* sample k sits at t = (k + 0.5) / S - half - 0.5; the margin keeps rounding inside */
	double kx = ceil((texit + c->g.half + 0.5) * c->S - 0.5 - 1e-6);
	if (!(kx > (double)k))
		return k + 1;
	return kx > 9e15 ? INT64_MAX / 2 : (int64_t)kx;
}

/* Account for a drawn sample of value @v at @q, interval @m; true: the ray is done. */
static bool rc_draw(const struct rc_ctx *c, struct rc_ray *ray, int v, const double q[3],
		    int64_t m, int32_t iz)
{
	if (c->first_hit) {
		ray->hit = true;
		ray->first = c->linear ? rc_surface_value(c, q) : (uint8_t)v;
		ray->first_d = (uint32_t)m;
		ray->first_z = iz;
		/* lit: nearest sampling shades the voxel it drew, trilinear the sample itself */
		for (int a = 0; a < 3; a++)
			ray->hitq[a] = c->linear ? q[a] : rc_floor(q[a] + 0.5);
		return true;
	}
	if (c->mode == VOX_MODE_ALPHA) {
		/* front to back: what the sample adds shows through what lies before it */
		float t = 1.0f - ray->rgba[3];

		for (int k = 0; k < 3; k++)
			ray->rgba[k] += t * c->ts.c[k][v];
		ray->rgba[3] += t * c->ts.a[v];
		ray->hit = ray->rgba[3] > 0;
		return c->early_stop && ray->rgba[3] >= VOX_TF_OPAQUE;
	}
	if (!ray->hit || v > ray->max)
		ray->max = (uint8_t)v;
	if (!ray->hit || v < ray->min)
		ray->min = (uint8_t)v;
	ray->sum += (uint32_t)v;
	ray->n++;
	ray->hit = true;
	return c->mode == VOX_MODE_MIP && v == 255;
}

/* Walk the ray of view point (vx, vy) front to back over the intervals this slab owns. */
static void rc_cast(const struct rc_ctx *c, double vx, double vy, struct rc_ray *ray)
{
	const uint32_t S = c->S;
	double base[3], dir[3], inv[3];
	int64_t mlo, mhi, k, kend, m, kcheck;
	uint32_t j = 0, drawn = 0;

	memset(ray, 0, sizeof(*ray));
	vox_ray_at(&c->g, vx, vy, base, dir);
	for (int a = 0; a < 3; a++)
		inv[a] = dir[a] != 0 ? 1 / dir[a] : 0; /* 0: never leaves a brick across this axis */
	if (!vox_ray_bounds(&c->g, base, dir, &mlo, &mhi) || !rc_owned(c, base[2], dir[2], &mlo, &mhi))
		return;
	m = mlo;
	k = mlo * S;
	kend = (mhi + 1) * S;
	kcheck = c->bricks ? k : INT64_MAX;
	while (k < kend) {
		double t = ((double)m - c->g.half - 0.5) + c->frac[j], q[3];
		int32_t iz;
		int v;

		for (int a = 0; a < 3; a++)
			q[a] = base[a] + dir[a] * t;
		if (k >= kcheck) {
			bool skip;
			int64_t kn = rc_brick(c, ray, base, inv, q, k, &skip);

			kcheck = kn;
			if (skip) {
				kn = kn < kend ? kn : kend;
				if (kn / S != m) {
					ray->groups += 2 * drawn >= S;
					drawn = 0;
					m = kn / S;
				}
				j = (uint32_t)(kn - m * S);
				k = kn;
				continue;
			}
		}
		v = rc_sample(c, q, &iz);
		if (v > (int)c->threshold) {
			drawn++;
			if (rc_draw(c, ray, v, q, m, iz))
				return;
		}
		k++;
		if (++j == S) {
			ray->groups += 2 * drawn >= S;
			drawn = 0;
			j = 0;
			m++;
		}
	}
}

/* As ref_store(): what @ray met into pixel @i. */
static void rc_store(const struct rc_ctx *c, const struct rc_ray *ray, struct vox_image *img,
		     size_t i)
{
	switch (c->mode) {
	case VOX_MODE_INTEGRATE:
		img->count[i] = ray->groups;
		img->mask[i] = ray->groups != 0;
		return;
	case VOX_MODE_MEAN:
		img->sum[i] = ray->sum;
		img->count[i] = ray->n;
		break;
	case VOX_MODE_VIEW:
		img->val[i] = ray->first;
		break;
	case VOX_MODE_SHADE:
		img->val[i] = ray->hit ? vox_shade_value(ray->first_d, c->g.id) : 0;
		break;
	case VOX_MODE_LAYER:
		img->val[i] = ray->hit ? vox_layer_value((uint32_t)ray->first_z, (uint32_t)c->g.dz) : 0;
		break;
	case VOX_MODE_MIP:
		img->val[i] = ray->max;
		break;
	case VOX_MODE_MINIP:
		img->val[i] = ray->min;
		break;
	case VOX_MODE_CUE:
		img->val[i] = ray->hit ? vox_cue_value(ray->first,
						       vox_cue_weight(ray->first_d, c->g.id, c->cue))
				       : 0;
		break;
	case VOX_MODE_LIT:
		img->val[i] = ray->hit ? vox_shading_at(&c->sh, ray->hitq) : 0;
		break;
	case VOX_MODE_ALPHA:
		memcpy(img->rgba + 4 * i, ray->rgba, sizeof(ray->rgba));
		break;
	default:
		break;
	}
	img->mask[i] = ray->hit;
}

/* What the reference does not check: the sampling, the rate and the brick grid. */
static int rc_check(const struct vox_raycast_opts *o, const struct vox_volume *vol,
		    struct vox_err *err)
{
	if ((o->sampling != VOX_SAMPLING_NEAREST && o->sampling != VOX_SAMPLING_LINEAR) ||
	    o->rate < 1 || o->rate > VOX_RAYCAST_RATE_MAX)
		return vox_err_set(err, -EINVAL, "raycast: bad sampling %d or rate %u (1..%u)",
				   o->sampling, o->rate, VOX_RAYCAST_RATE_MAX);
	if (o->bricks && (o->bricks->nx != (vol->dx + VOX_BRICK - 1) >> VOX_BRICK_SHIFT ||
			  o->bricks->ny != (vol->dy + VOX_BRICK - 1) >> VOX_BRICK_SHIFT ||
			  o->bricks->nz != (vol->dz + VOX_BRICK - 1) >> VOX_BRICK_SHIFT))
		return vox_err_set(err, -EINVAL, "raycast: brick grid %ux%ux%u is not the volume's",
				   o->bricks->nx, o->bricks->ny, o->bricks->nz);
	return 0;
}

static void rc_init(struct rc_ctx *c, const struct vox_render_params *p,
		    const struct vox_raycast_opts *o, const struct vox_volume *vol, uint32_t zbase)
{
	c->mode = p->mode;
	c->linear = o->sampling == VOX_SAMPLING_LINEAR;
	c->first_hit = p->mode == VOX_MODE_VIEW || p->mode == VOX_MODE_SHADE ||
		       p->mode == VOX_MODE_LAYER || p->mode == VOX_MODE_CUE ||
		       p->mode == VOX_MODE_LIT;
	c->threshold = p->threshold;
	c->dst = vol->dst;
	c->sy = vol->dx;
	c->sz = (size_t)vol->dx * vol->dy;
	c->zbase = (int32_t)zbase;
	c->cue = p->cue;
	c->S = o->rate;
	for (uint32_t j = 0; j < o->rate; j++)
		c->frac[j] = (j + 0.5) / o->rate;
	c->bricks = o->bricks;
	c->bdim[0] = (int32_t)vol->dx;
	c->bdim[1] = (int32_t)vol->dy;
	c->bdim[2] = (int32_t)vol->dz;
	if (p->mode == VOX_MODE_ALPHA) {
		struct vox_tf def;
		const struct vox_tf *tf = p->tf;

		if (!tf) {
			vox_tf_default(&def);
			tf = &def;
		}
		vox_tf_samples(tf, o->rate, &c->ts);
		c->early_stop = !p->no_early_stop;
		for (unsigned v = 0; v < 256; v++)
			c->opaque[v + 1] = (uint16_t)(c->opaque[v] + (tf->a[v] != 0));
	}
}

int vox_raycast_slab(const struct vox_render_params *p, const double rot[3],
		     const struct vox_raycast_opts *o, const struct vox_volume *vol,
		     uint32_t zbase, uint32_t z0, uint32_t z1, struct vox_image *img,
		     struct vox_err *err)
{
	const struct vox_view *v = &p->view;
	struct rc_ctx c;
	int ret;

	memset(&c, 0, sizeof(c));
	ret = vox_ray_init(&c.g, "raycast", p, rot, vol, zbase, z0, z1, img, err);
	if (!ret)
		ret = rc_check(o, vol, err);
	if (ret)
		return ret;
	rc_init(&c, p, o, vol, zbase);
	vox_image_clear(img, z0, z1);
	if (z0 == z1 || c.g.lo[2] >= c.g.hi[2])
		return 0;
	if (p->mode == VOX_MODE_LIT && (ret = vox_shading_init(&c.sh, p, c.g.r, vol, zbase, err)))
		return ret;
	for (uint32_t row = 0; row < v->h; row++)
		for (uint32_t col = 0; col < v->w; col++) {
			struct rc_ray ray;

			rc_cast(&c, (double)col - (double)(v->w / 2), (double)row - (double)(v->h / 2),
				&ray);
			rc_store(&c, &ray, img, (size_t)row * v->w + col);
		}
	return 0;
}
