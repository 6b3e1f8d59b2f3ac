/*
 * shading.c - gradient shading of the first surface (shading.h).
 *
 * Why the gradient is interpolated rather than taken at the nearest voxel:
 * a first-hit surface on noisy data is a staircase of voxel faces, and the
 * depth of the hit (what the shade mode shows) terraces with it; the
 * gradient varies smoothly across the staircase, so interpolating it at
 * the hit point gives normals that vary continuously from pixel to pixel.
 * Every index is clamped into the readable box, which is what makes a slab
 * holding its neighbour slices shade exactly as the whole volume.
 */
#include "shading.h"

#include <math.h>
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

/* Central differences at voxel (x, y, z), doubled (the halving cancels in the normal). */
static inline void sh_voxel_gradient(const struct vox_shading *s, int32_t x, int32_t y, int32_t z,
				     double g[3])
{
	g[0] = sh_voxel(s, x + 1, y, z) - sh_voxel(s, x - 1, y, z);
	g[1] = sh_voxel(s, x, y + 1, z) - sh_voxel(s, x, y - 1, z);
	g[2] = sh_voxel(s, x, y, z + 1) - sh_voxel(s, x, y, z - 1);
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

uint8_t vox_shading_at(const struct vox_shading *s, const double q[3])
{
	double g[3], n[3], nl, nh, i;

	vox_shading_gradient(s, q, g);
	for (int k = 0; k < 3; k++)
		n[k] = -(s->r[k][0] * g[0] + s->r[k][1] * g[1] + s->r[k][2] * g[2]);
	if (n[0] == 0 && n[1] == 0 && n[2] == 0)
		n[2] = -1;
	sh_normalise(n);
	if (n[2] > 0)   /* facing away from the viewer: two-sided light */
		for (int k = 0; k < 3; k++)
			n[k] = -n[k];
	nl = n[0] * s->l[0] + n[1] * s->l[1] + n[2] * s->l[2];
	nh = n[0] * s->hv[0] + n[1] * s->hv[1] + n[2] * s->hv[2];
	i = VOX_SHADING_AMBIENT + VOX_SHADING_DIFFUSE * (nl > 0 ? nl : 0) +
	    VOX_SHADING_SPECULAR * (nh > 0 ? pow(nh, VOX_SHADING_SHININESS) : 0);
	i = floor(255 * i + 0.5);
	return i >= 255 ? 255 : (uint8_t)i;
}

void vox_shading_voxel(const struct vox_view *v, const double r[3][3], uint32_t col,
		       uint32_t row, uint32_t packed, double q[3])
{
	const double c[3] = { v->dx / 2, v->dy / 2, v->dz / 2 };
	double vv[3];

	/* each packed field is floor(position * 32); + 1/64 takes the middle of its step */
	vv[0] = (double)col + (((packed >> 5) & 31) + 0.5) / 32 - 0.5 - (double)(v->w / 2);
	vv[1] = (double)row + ((packed & 31) + 0.5) / 32 - 0.5 - (double)(v->h / 2);
	vv[2] = ((packed >> 10) + 0.5) / 32 - 0.5 - (double)(v->id / 2);
	for (int a = 0; a < 3; a++)
		q[a] = floor(c[a] + r[0][a] * vv[0] + r[1][a] * vv[1] + r[2][a] * vv[2] + 0.5);
}

void vox_shading_image(const struct vox_shading *s, const struct vox_view *v,
		       struct vox_image *img)
{
	for (uint32_t row = 0; row < img->h; row++)
		for (uint32_t col = 0; col < img->w; col++) {
			size_t i = (size_t)row * img->w + col;
			double q[3];

			if (!img->mask[i])
				continue;
			vox_shading_voxel(v, s->r, col, row, img->depth[i], q);
			img->val[i] = vox_shading_at(s, q);
		}
}
