/*
 * ray.c - the rays shared by the inverse-mapping renderers (ray.h).
 *
 * The angles must be those the view's 16.16 steps were made from: the rays
 * and the forward renderer then share one geometry, and a request whose
 * angles and steps disagree is refused instead of rendering another view.
 */
#include "ray.h"

#include <math.h>
#include <string.h>

bool vox_ray_rot_matches(const struct vox_view *v, const double r[3][3])
{
	for (int a = 0; a < 3; a++)
		for (int k = 0; k < 3; k++)
			if (lround(r[k][a] * VOX_FIX_ONE) != v->step[a][k])
				return false;
	return true;
}

static int ray_check(const char *who, const struct vox_render_params *p, const double rot[3],
		     const struct vox_volume *vol, uint32_t zbase, uint32_t z0, uint32_t z1,
		     const struct vox_image *img, struct vox_err *err)
{
	const struct vox_view *v = &p->view;

	if (vol->dx != v->dx || vol->dy != v->dy)
		return vox_err_set(err, -EINVAL, "%s: volume %ux%u slices, view expects %ux%u", who,
				   vol->dx, vol->dy, v->dx, v->dy);
	if (z0 > z1 || z0 < zbase || z1 > zbase + vol->dz || z1 > v->dz)
		return vox_err_set(err, -EINVAL,
				   "%s: slices [%u,%u) outside the slab [%u,%u) or volume depth %u",
				   who, z0, z1, zbase, zbase + vol->dz, v->dz);
	if ((unsigned)p->mode >= VOX_MODE_COUNT || v->id < 2 || p->cue > 100)
		return vox_err_set(err, -EINVAL, "%s: bad mode %d, ID-cube %u or depth cue %u%%",
				   who, p->mode, v->id, p->cue);
	if (img->w != v->w || img->h != v->h || img->mode != p->mode)
		return vox_err_set(err, -EINVAL, "%s: image %ux%u %s, request %ux%u %s", who,
				   img->w, img->h, vox_mode_name(img->mode), v->w, v->h,
				   vox_mode_name(p->mode));
	if (vox_voi_check(&p->voi, v->dx, v->dy, v->dz, err))
		return err ? err->code : -EINVAL;
	if (!isfinite(rot[0]) || !isfinite(rot[1]) || !isfinite(rot[2]))
		return vox_err_set(err, -EINVAL, "%s: rotation angles must be finite", who);
	if (p->eye && p->eye <= v->id / 2)
		return vox_err_set(err, -EINVAL,
				   "%s: eye distance %u inside the ID-cube (it must exceed %u)", who,
				   p->eye, v->id / 2);
	return 0;
}

int vox_ray_init(struct vox_ray_geom *g, const char *who, const struct vox_render_params *p,
		 const double rot[3], const struct vox_volume *vol, uint32_t zbase, uint32_t z0,
		 uint32_t z1, const struct vox_image *img, struct vox_err *err)
{
	const struct vox_view *v = &p->view;
	int ret = ray_check(who, p, rot, vol, zbase, z0, z1, img, err);

	if (ret)
		return ret;
	memset(g, 0, sizeof(*g));
	vox_rotation(rot[0], rot[1], rot[2], g->r);
	if (!vox_ray_rot_matches(v, g->r))
		return vox_err_set(err, -EINVAL, "%s: angles (%g,%g,%g) are not those of the view",
				   who, rot[0], rot[1], rot[2]);
	g->lo[0] = (int32_t)p->voi.x0;
	g->hi[0] = (int32_t)p->voi.x1;
	g->lo[1] = (int32_t)p->voi.y0;
	g->hi[1] = (int32_t)p->voi.y1;
	g->lo[2] = (int32_t)(p->voi.z0 > zbase ? p->voi.z0 : zbase);
	g->hi[2] = (int32_t)(p->voi.z1 < zbase + vol->dz ? p->voi.z1 : zbase + vol->dz);
	g->z0 = (int32_t)z0;
	g->z1 = (int32_t)z1;
	g->dz = (int32_t)v->dz;
	g->id = v->id;
	g->zcut = p->zcut;
	g->c[0] = v->dx / 2;
	g->c[1] = v->dy / 2;
	g->c[2] = v->dz / 2;
	g->half = v->id / 2;
	g->inv_eye = p->eye ? 1.0 / p->eye : 0;
	g->eye_x = p->eye ? p->eye_x / 16.0 : 0;
	return 0;
}

bool vox_ray_bounds(const struct vox_ray_geom *g, const double base[3], const double dir[3],
		    int64_t *mlo, int64_t *mhi)
{
	double tmin = -1e300, tmax = 1e300;

	for (int a = 0; a < 3; a++) {
		double lo = g->lo[a] - 1.5, hi = g->hi[a] + 0.5;

		if (fabs(dir[a]) < 1e-9) {
			if (base[a] < lo || base[a] > hi)
				return false;
			continue;
		}
		double t1 = (lo - base[a]) / dir[a], t2 = (hi - base[a]) / dir[a];
		if (t1 > t2) {
			double s = t1;
			t1 = t2;
			t2 = s;
		}
		tmin = t1 > tmin ? t1 : tmin;
		tmax = t2 < tmax ? t2 : tmax;
	}
	if (tmin > tmax)
		return false;
	*mlo = (int64_t)floor(tmin + g->half) - 1;
	*mhi = (int64_t)ceil(tmax + g->half) + 1;
	if (*mlo < (int64_t)g->zcut)
		*mlo = g->zcut;
	if (*mhi > (int64_t)g->id - 1)
		*mhi = (int64_t)g->id - 1;
	return *mlo <= *mhi;
}
