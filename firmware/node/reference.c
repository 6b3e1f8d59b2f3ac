/*
 * reference.c - the exact reference renderer: one ray per pixel, inverse
 * mapping, fine sampling.  Written for clarity, not speed.
 *
 * The ray of pixel (col, row) is the line of view points
 * (col - w/2, row - h/2, t), mapped back to object space with the exact
 * rotation in doubles: p = c + R^T v (docs/geometry.md).  Its depth
 * t + id/2 runs over the ID-cube, [-1/2, id - 1/2), which is cut into id
 * unit intervals, one per integer depth d (the d a point at that depth
 * rounds to).  Interval d is sampled at the centres of S equal parts:
 *   depth = d - 1/2 + (j + 1/2) / S,   j = 0 .. S-1   (S = VOX_REF_STEPS).
 * A sample's integer depth is therefore its interval's d, and the z-cut,
 * depth shading and depth cueing use that d.  A sample is drawn when it is
 * inside the VOI and above the threshold; view, shade, layer and cue take
 * the first drawn sample, mip and minip the extremes, mean sums the drawn
 * samples (the final division cancels their number per voxel), and
 * integrate counts the intervals with at least half their samples drawn:
 * the length of ray inside the structure, which the forward renderer's
 * voxel count estimates (counting every cell a ray crosses would not: an
 * oblique ray crosses up to sqrt(3) times more cells than its length).
 *
 * Why this makes nearest sampling equal the forward renderer at
 * axis-aligned angles: R^T is then a signed permutation, the two
 * coordinates across the ray are integers (every ray runs through a row of
 * voxel centres) and along the ray the voxel cells [n - 1/2, n + 1/2) are
 * exactly the depth intervals, each holding S samples; S is even, so no
 * sample lies on a cell face and rounding to the nearest centre has no
 * ties.  Each interval then sees one voxel, at the forward renderer's
 * depth, and walking the intervals front to back finds the voxels in the
 * order of the painter's algorithm, reversed.
 *
 * Slabs: an interval belongs to the slab holding the slice its centre
 * rounds to (clamped into the volume), so the intervals of one ray are
 * shared out among slabs without overlap, in depth order, whatever the
 * angle; every sample is computed from global positions only.  That keeps
 * compositing exact (image.h) for every mode, provided each slab can read
 * the voxels its samples round to or interpolate from: one slice past the
 * slab on each side (a sample's z is within half a voxel of its interval
 * centre's, so in (z0 - 1, z1): trilinear reads z0 - 1 .. z1).
 *
 * The volume of interest is a set of voxels; a sample is inside when the
 * voxel nearest to it is, so the region a ray crosses is the union of the
 * VOI's voxel cells for both samplings.  Trilinear sampling treats voxels
 * outside the VOI (or outside the held slices) as absent and uses the
 * nearest one inside instead (edge replication), so a VOI face cuts
 * through a structure without darkening it.
 */
#include "reference.h"

#include <math.h>
#include <stdbool.h>
#include <string.h>

#include "ray.h"
#include "shading.h"

#define REF_S VOX_REF_STEPS

_Static_assert(REF_S >= 2 && REF_S % 2 == 0, "samples per pixel must be even (no ties)");

struct ref_ctx {
	enum vox_mode mode;
	enum vox_sampling sampling;
	uint8_t threshold;
	const struct vox_volume *vol;
	uint32_t zbase;
	uint8_t cue;            /* depth-cueing percentage */
	struct vox_ray_geom g;  /* the rays, readable voxels and owned slices (ray.h) */
	struct vox_shading sh;  /* lit mode only */
};

/* What one ray has met so far. */
struct ref_ray {
	bool hit;           /* a sample was drawn */
	uint8_t first;      /* the nearest drawn sample's value ... */
	uint32_t first_d;   /* ... its integer depth ... */
	int32_t first_z;    /* ... and the slice of its nearest voxel */
	uint8_t max, min;   /* largest and smallest drawn value */
	uint32_t sum, n;    /* sum and number of drawn samples */
	uint32_t groups;    /* depth intervals with at least half their samples drawn */
	double hitq[3];     /* lit: where the first drawn sample is shaded */
};

static inline uint8_t ref_voxel(const struct ref_ctx *c, int32_t x, int32_t y, int32_t z)
{
	const struct vox_volume *v = c->vol;

	return v->dst[((size_t)(uint32_t)(z - (int32_t)c->zbase) * v->dy + (uint32_t)y) * v->dx +
		      (uint32_t)x];
}

/* floor() for the coordinates here (|x| far below 2^31), without a libm call per sample. */
static inline int32_t ref_floor(double x)
{
	int32_t i = (int32_t)x;

	return i - (x < (double)i);
}

static inline int32_t ref_clamp(int32_t v, int32_t lo, int32_t hi)
{
	return v < lo ? lo : v > hi ? hi : v;
}

/*
 * Value of the sample at object position @q (0..255), or -1 if the voxel
 * nearest to it is outside the readable voxels; *@iz gets that voxel's
 * slice.
 */
static int ref_sample(const struct ref_ctx *c, const double q[3], int32_t *iz)
{
	int32_t n[3], i0[3], i1[3];
	double f[3], acc = 0;

	for (int a = 0; a < 3; a++) {
		n[a] = ref_floor(q[a] + 0.5);
		if (n[a] < c->g.lo[a] || n[a] >= c->g.hi[a])
			return -1;
	}
	*iz = n[2];
	if (c->sampling == VOX_SAMPLING_NEAREST)
		return ref_voxel(c, n[0], n[1], n[2]);

	for (int a = 0; a < 3; a++) {
		int32_t fl = ref_floor(q[a]);

		f[a] = q[a] - fl;
		i0[a] = ref_clamp(fl, c->g.lo[a], c->g.hi[a] - 1);
		i1[a] = ref_clamp(fl + 1, c->g.lo[a], c->g.hi[a] - 1);
	}
	for (int k = 0; k < 8; k++) {
		double wgt = ((k & 1) ? f[0] : 1 - f[0]) * ((k & 2) ? f[1] : 1 - f[1]) *
			     ((k & 4) ? f[2] : 1 - f[2]);

		if (wgt != 0)
			acc += wgt * ref_voxel(c, (k & 1) ? i1[0] : i0[0], (k & 2) ? i1[1] : i0[1],
					       (k & 4) ? i1[2] : i0[2]);
	}
	return (int)(acc + 0.5);
}

/*
 * The grey value a trilinear hit at @q shows: the voxel nearest to it if
 * that one is above the threshold, else the brightest of the eight it
 * interpolates (one of them is above, since their weighted mean is).  The
 * interpolated value itself would only repeat the threshold: the first
 * sample above it lies on the ramp into the structure.
 */
static uint8_t ref_surface_value(const struct ref_ctx *c, const double q[3])
{
	int32_t n[3], i0[3], i1[3];
	uint8_t best = 0, v;

	for (int a = 0; a < 3; a++) {
		int32_t fl = ref_floor(q[a]);

		n[a] = ref_floor(q[a] + 0.5);
		i0[a] = ref_clamp(fl, c->g.lo[a], c->g.hi[a] - 1);
		i1[a] = ref_clamp(fl + 1, c->g.lo[a], c->g.hi[a] - 1);
	}
	v = ref_voxel(c, n[0], n[1], n[2]);
	if (v > c->threshold)
		return v;
	for (int k = 0; k < 8; k++) {
		v = ref_voxel(c, (k & 1) ? i1[0] : i0[0], (k & 2) ? i1[1] : i0[1],
			      (k & 4) ? i1[2] : i0[2]);
		if (v > best)
			best = v;
	}
	return best;
}

static bool ref_first_hit_mode(enum vox_mode mode)
{
	return mode == VOX_MODE_VIEW || mode == VOX_MODE_SHADE || mode == VOX_MODE_LAYER ||
	       mode == VOX_MODE_CUE || mode == VOX_MODE_LIT;
}

/* Walk the ray of view point (vx, vy) front to back. */
static void ref_cast(const struct ref_ctx *c, double vx, double vy, struct ref_ray *ray)
{
	const double half = c->g.half;
	double base[3], dir[3];
	int64_t mlo, mhi;

	memset(ray, 0, sizeof(*ray));
	vox_ray_at(&c->g, vx, vy, base, dir);
	if (!vox_ray_bounds(&c->g, base, dir, &mlo, &mhi))
		return;
	for (int64_t m = mlo; m <= mhi; m++) {
		double tc = (double)m - half;
		int32_t zc = ref_floor(base[2] + dir[2] * tc + 0.5);
		unsigned drawn = 0;

		zc = ref_clamp(zc, 0, c->g.dz - 1);
		if (zc < c->g.z0 || zc >= c->g.z1)
			continue;
		for (int j = 0; j < REF_S; j++) {
			double t = tc - 0.5 + (j + 0.5) / REF_S, q[3];
			int32_t iz;
			int v;

			for (int a = 0; a < 3; a++)
				q[a] = base[a] + dir[a] * t;
			v = ref_sample(c, q, &iz);
			if (v <= (int)c->threshold)
				continue;
			drawn++;
			if (ref_first_hit_mode(c->mode)) {
				ray->hit = true;
				ray->first = c->sampling == VOX_SAMPLING_LINEAR ? ref_surface_value(c, q)
										: (uint8_t)v;
				ray->first_d = (uint32_t)m;
				ray->first_z = iz;
				/* lit: nearest shades the voxel it drew, trilinear the sample */
				for (int a = 0; a < 3; a++)
					ray->hitq[a] = c->sampling == VOX_SAMPLING_LINEAR
						       ? q[a] : ref_floor(q[a] + 0.5);
				return;
			}
			if (!ray->hit || v > ray->max)
				ray->max = (uint8_t)v;
			if (!ray->hit || v < ray->min)
				ray->min = (uint8_t)v;
			ray->sum += (uint32_t)v;
			ray->n++;
			ray->hit = true;
			if (c->mode == VOX_MODE_MIP && v == 255)
				return; /* nothing can change the pixel any more */
		}
		if (2 * drawn >= REF_S)
			ray->groups++;
	}
}

/* Store what @ray met into pixel @i of @img. */
static void ref_store(const struct ref_ctx *c, const struct ref_ray *ray, struct vox_image *img,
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
	default:
		break;
	}
	img->mask[i] = ray->hit;
}

int vox_reference_slab(const struct vox_render_params *p, const double rot[3],
		       enum vox_sampling sampling, const struct vox_volume *vol, uint32_t zbase,
		       uint32_t z0, uint32_t z1, struct vox_image *img, struct vox_err *err)
{
	const struct vox_view *v = &p->view;
	struct ref_ctx c;
	int ret;

	memset(&c, 0, sizeof(c));
	ret = vox_ray_init(&c.g, "reference", p, rot, vol, zbase, z0, z1, img, err);
	if (ret)
		return ret;
	if (sampling != VOX_SAMPLING_NEAREST && sampling != VOX_SAMPLING_LINEAR)
		return vox_err_set(err, -EINVAL, "reference: bad sampling %d", sampling);
	if (p->mode == VOX_MODE_ALPHA)
		return vox_err_set(err, -EINVAL, "reference: no alpha mode (forward and the ray "
				   "casters)");
	c.mode = p->mode;
	c.sampling = sampling;
	c.threshold = p->threshold;
	c.vol = vol;
	c.zbase = zbase;
	c.cue = p->cue;

	vox_image_clear(img, z0, z1);
	if (z0 == z1 || c.g.lo[2] >= c.g.hi[2])
		return 0;
	if (p->mode == VOX_MODE_LIT && (ret = vox_shading_init(&c.sh, p, c.g.r, vol, zbase, err)))
		return ret;
	for (uint32_t row = 0; row < v->h; row++) {
		for (uint32_t col = 0; col < v->w; col++) {
			struct ref_ray ray;

			ref_cast(&c, (double)col - (double)(v->w / 2), (double)row - (double)(v->h / 2),
				 &ray);
			ref_store(&c, &ray, img, (size_t)row * v->w + col);
		}
	}
	return 0;
}
