/*
 * shading.c - gradient shading of the first surface (shading.h).
 *
 * Why a gradient rather than the depth: a first-hit surface on noisy data
 * is a staircase of voxel faces, and the depth of the hit (what the shade
 * mode shows) terraces with it; the smoothed gradient varies smoothly
 * across the staircase.
 * Every index is clamped into the readable box, which is what makes a slab
 * holding its neighbour slices shade exactly as the whole volume.
 */
#include "shading.h"

#include <math.h>
#include <stdbool.h>
#include <string.h>

static inline int32_t sh_clamp(int32_t v, int32_t lo, int32_t hi)
{
	return v < lo ? lo : v > hi ? hi : v;
}

static inline int32_t sh_floor(double x)
{
	int32_t i = (int32_t)x;

	return i - (x < (double)i);
}

static void sh_normalise(double v[3])
{
	double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);

	if (n > 0)
		for (int k = 0; k < 3; k++)
			v[k] /= n;
}

int vox_shading_init(struct vox_shading *s, const struct vox_render_params *p,
		     const double r[3][3], const struct vox_volume *vol, uint32_t zbase,
		     struct vox_err *err)
{
	double l[3] = { p->light[0], p->light[1], p->light[2] };

	memset(s, 0, sizeof(*s));
	memcpy(s->r, r, sizeof(s->r));
	s->dst = vol->dst;
	s->sy = vol->dx;
	s->sz = (size_t)vol->dx * vol->dy;
	s->zbase = (int32_t)zbase;
	s->lo[0] = (int32_t)p->voi.x0;
	s->hi[0] = (int32_t)(p->voi.x1 < vol->dx ? p->voi.x1 : vol->dx);
	s->lo[1] = (int32_t)p->voi.y0;
	s->hi[1] = (int32_t)(p->voi.y1 < vol->dy ? p->voi.y1 : vol->dy);
	s->lo[2] = (int32_t)(p->voi.z0 > zbase ? p->voi.z0 : zbase);
	s->hi[2] = (int32_t)(p->voi.z1 < zbase + vol->dz ? p->voi.z1 : zbase + vol->dz);
	for (int a = 0; a < 3; a++)
		if (s->lo[a] >= s->hi[a])
			return vox_err_set(err, -EINVAL,
					   "lit: the VOI and the held slices [%u,%u) do not meet",
					   zbase, zbase + vol->dz);
	if (l[0] == 0 && l[1] == 0 && l[2] == 0) {
		s->l[2] = -1;   /* view z points away from the viewer */
	} else {
		sh_normalise(l);
		for (int k = 0; k < 3; k++)
			s->l[k] = r[k][0] * l[0] + r[k][1] * l[1] + r[k][2] * l[2];
		sh_normalise(s->l);
	}
	memcpy(s->hv, s->l, sizeof(s->hv));
	s->hv[2] -= 1;
	if (s->hv[0] == 0 && s->hv[1] == 0 && s->hv[2] == 0)
		s->hv[2] = -1;  /* light from straight behind: no highlight seen, any H */
	sh_normalise(s->hv);
	return 0;
}

void vox_shading_rotation(const struct vox_view *v, double r[3][3])
{
	for (int a = 0; a < 3; a++)
		for (int k = 0; k < 3; k++)
			r[k][a] = (double)v->step[a][k] / VOX_FIX_ONE;
}

static inline int sh_voxel(const struct vox_shading *s, int32_t x, int32_t y, int32_t z)
{
	x = sh_clamp(x, s->lo[0], s->hi[0] - 1);
	y = sh_clamp(y, s->lo[1], s->hi[1] - 1);
	z = sh_clamp(z, s->lo[2], s->hi[2] - 1);
	return s->dst[(size_t)(uint32_t)(z - s->zbase) * s->sz + (size_t)(uint32_t)y * s->sy +
		      (uint32_t)x];
}

/*
 * The 3x3x3 Sobel gradient at voxel (x, y, z): the central difference
 * along each axis, smoothed 1-2-1 across the other two (x16 and doubled;
 * the scale cancels in the normal).  The smoothing is what keeps noisy
 * MRI from speckling: a plain central difference of voxels with noise of
 * a few grey levels turns the normal by tens of degrees.
 */
static void sh_voxel_gradient(const struct vox_shading *s, int32_t x, int32_t y, int32_t z,
			      double g[3])
{
	static const int w[3] = { 1, 2, 1 };
	int n[3][3][3], gx = 0, gy = 0, gz = 0;

	if (x > s->lo[0] && x + 1 < s->hi[0] && y > s->lo[1] && y + 1 < s->hi[1] &&
	    z > s->lo[2] && z + 1 < s->hi[2]) {
		/* inside: no clamping (nearly every hit) */
		const uint8_t *c = s->dst + (size_t)(uint32_t)(z - s->zbase) * s->sz +
				   (size_t)(uint32_t)y * s->sy + (uint32_t)x;

		for (int k = 0; k < 3; k++)
			for (int j = 0; j < 3; j++) {
				const uint8_t *r = c + ((ptrdiff_t)k - 1) * (ptrdiff_t)s->sz +
						   ((ptrdiff_t)j - 1) * (ptrdiff_t)s->sy;

				n[k][j][0] = r[-1];
				n[k][j][1] = r[0];
				n[k][j][2] = r[1];
			}
	} else {
		for (int k = 0; k < 3; k++)
			for (int j = 0; j < 3; j++)
				for (int i = 0; i < 3; i++)
					n[k][j][i] = sh_voxel(s, x + i - 1, y + j - 1, z + k - 1);
	}
	for (int a = 0; a < 3; a++)
		for (int b = 0; b < 3; b++) {
			int wab = w[a] * w[b];

			gx += wab * (n[a][b][2] - n[a][b][0]);
			gy += wab * (n[a][2][b] - n[a][0][b]);
			gz += wab * (n[2][a][b] - n[0][a][b]);
		}
	g[0] = gx / 16.0;
	g[1] = gy / 16.0;
	g[2] = gz / 16.0;
}

void vox_shading_gradient(const struct vox_shading *s, const double q[3], double g[3])
{
	int32_t i0[3];
	double f[3], c[3];

	for (int a = 0; a < 3; a++) {
		double qa = q[a] < s->lo[a] ? s->lo[a] : q[a] > s->hi[a] - 1 ? s->hi[a] - 1 : q[a];

		i0[a] = sh_floor(qa);
		f[a] = qa - i0[a];
		g[a] = 0;
	}
	for (int k = 0; k < 8; k++) {
		double w = ((k & 1) ? f[0] : 1 - f[0]) * ((k & 2) ? f[1] : 1 - f[1]) *
			   ((k & 4) ? f[2] : 1 - f[2]);

		if (w == 0)
			continue;
		sh_voxel_gradient(s, i0[0] + (k & 1), i0[1] + !!(k & 2), i0[2] + !!(k & 4), c);
		for (int a = 0; a < 3; a++)
			g[a] += w * c[a];
	}
	for (int a = 0; a < 3; a++)
		g[a] *= 0.5;
}

/* x^VOX_SHADING_SHININESS (24) by squaring: pow() would be most of a pixel's time. */
static inline double sh_pow_shininess(double x)
{
	double x2 = x * x, x4 = x2 * x2, x8 = x4 * x4, x16 = x8 * x8;

	_Static_assert(VOX_SHADING_SHININESS == 24, "sh_pow_shininess computes x^24");
	return x16 * x8;
}

/* The lit value of object-space gradient @g (the model of shading.h). */
static inline uint8_t sh_light(const struct vox_shading *s, const double g[3])
{
	double n[3], len2, nl, nh, i;

	for (int k = 0; k < 3; k++)
		n[k] = -(s->r[k][0] * g[0] + s->r[k][1] * g[1] + s->r[k][2] * g[2]);
	len2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
	if (len2 == 0) {
		n[2] = -1;      /* flat: facing the viewer */
	} else {
		/* two-sided: a normal facing away from the viewer is turned round */
		double inv = (n[2] > 0 ? -1 : 1) / sqrt(len2);

		for (int k = 0; k < 3; k++)
			n[k] *= inv;
	}
	nl = n[0] * s->l[0] + n[1] * s->l[1] + n[2] * s->l[2];
	nh = n[0] * s->hv[0] + n[1] * s->hv[1] + n[2] * s->hv[2];
	i = VOX_SHADING_AMBIENT + VOX_SHADING_DIFFUSE * (nl > 0 ? nl : 0) +
	    VOX_SHADING_SPECULAR * (nh > 0 ? sh_pow_shininess(nh) : 0);
	i = 255 * i + 0.5;
	return i >= 255 ? 255 : (uint8_t)i;
}

/* Voxel (x, y, z) inside the readable box: its own gradient, what the interpolation gives there. */
static inline uint8_t sh_shade_voxel(const struct vox_shading *s, int32_t x, int32_t y,
				     int32_t z)
{
	double g[3];

	sh_voxel_gradient(s, x, y, z, g);
	for (int a = 0; a < 3; a++)
		g[a] *= 0.5;
	return sh_light(s, g);
}

static inline bool sh_inside(const struct vox_shading *s, int32_t x, int32_t y, int32_t z)
{
	return x >= s->lo[0] && x < s->hi[0] && y >= s->lo[1] && y < s->hi[1] && z >= s->lo[2] &&
	       z < s->hi[2];
}

uint8_t vox_shading_at(const struct vox_shading *s, const double q[3])
{
	int32_t x = sh_floor(q[0]), y = sh_floor(q[1]), z = sh_floor(q[2]);
	double g[3];

	if (q[0] == x && q[1] == y && q[2] == z && sh_inside(s, x, y, z))
		return sh_shade_voxel(s, x, y, z);
	vox_shading_gradient(s, q, g);
	return sh_light(s, g);
}

/* The voxel vox_shading_pack @packed of pixel (@col, @row) stands for, as integers. */
static inline void sh_voxel_of(const struct vox_view *v, const double r[3][3], uint32_t col,
			       uint32_t row, uint32_t packed, int32_t q[3])
{
	const double c[3] = { v->dx / 2, v->dy / 2, v->dz / 2 };
	double vv[3];

	/* each packed field is floor(position * 32); + 1/64 takes the middle of its step */
	vv[0] = (double)col + (((packed >> 5) & 31) + 0.5) / 32 - 0.5 - (double)(v->w / 2);
	vv[1] = (double)row + ((packed & 31) + 0.5) / 32 - 0.5 - (double)(v->h / 2);
	vv[2] = (((packed & ~(1u << 31)) >> 10) + 0.5) / 32 - 0.5 - (double)(v->id / 2);
	for (int a = 0; a < 3; a++)
		q[a] = sh_floor(c[a] + r[0][a] * vv[0] + r[1][a] * vv[1] + r[2][a] * vv[2] + 0.5);
}

void vox_shading_voxel(const struct vox_view *v, const double r[3][3], uint32_t col,
		       uint32_t row, uint32_t packed, double q[3])
{
	int32_t iq[3];

	sh_voxel_of(v, r, col, row, packed, iq);
	for (int a = 0; a < 3; a++)
		q[a] = iq[a];
}

void vox_shading_image(const struct vox_shading *s, const struct vox_view *v,
		       struct vox_image *img)
{
	for (uint32_t row = 0; row < img->h; row++)
		for (uint32_t col = 0; col < img->w; col++) {
			size_t i = (size_t)row * img->w + col;
			int32_t q[3];

			if (!img->mask[i])
				continue;
			sh_voxel_of(v, s->r, col, row, img->depth[i], q);
			if (sh_inside(s, q[0], q[1], q[2])) {
				img->val[i] = sh_shade_voxel(s, q[0], q[1], q[2]);
			} else {
				const double d[3] = { q[0], q[1], q[2] };

				img->val[i] = vox_shading_at(s, d);
			}
		}
}
