#include "local.h"

#include <string.h>

#include "common/slab.h"
#include "node/bricks.h"
#include "node/method.h"
#include "node/shearwarp.h"

/* What every slab of one render shares. */
struct local_job {
	const struct vox_render_params *p;
	struct vox_render_method how;
	const struct vox_volume *vol;
	const struct vox_bricks *bricks;
	const struct vox_sw_plan *plan;   /* shear-warp */
};

static int local_slab(const struct local_job *j, uint32_t z0, uint32_t z1, struct vox_image *img,
		      struct vox_err *err)
{
	if (j->how.method == VOX_METHOD_SHEARWARP)
		return vox_shearwarp_slab(j->p, j->plan, j->vol, 0, z0, z1, img, err);
	return vox_method_slab(j->p, &j->how, j->vol, 0, z0, z1, j->bricks, img, err);
}

/* The slabs of @j, the last first, each earlier one merged into @out (pipeline order). */
static int local_slabs(const struct local_job *j, uint32_t nslabs, struct vox_image *out,
		       struct vox_err *err)
{
	struct vox_image *part;
	uint32_t z0, z1;
	int ret;

	vox_slab_bounds(j->vol->dz, nslabs, nslabs - 1, &z0, &z1);
	ret = local_slab(j, z0, z1, out, err);
	if (ret || nslabs == 1)
		return ret;
	part = vox_image_new(out->w, out->h, out->mode);
	if (!part)
		return vox_err_set(err, -ENOMEM, "out of memory for a %ux%u partial image",
				   out->w, out->h);
	for (uint32_t i = nslabs - 1; i-- > 0;) {
		vox_slab_bounds(j->vol->dz, nslabs, i, &z0, &z1);
		ret = local_slab(j, z0, z1, part, err);
		if (ret)
			break;
		ret = vox_image_combine(out, part, &j->p->view, err);
		if (ret)
			break;
	}
	vox_image_free(part);
	return ret;
}

/* Shear-warp: the slabs shear into one intermediate image (composited as slabs), warped once. */
static int local_shearwarp(struct local_job *j, uint32_t nslabs, struct vox_image *out,
			   struct vox_err *err)
{
	struct vox_sw_plan plan;
	struct vox_image *inter;
	int ret = vox_shearwarp_plan(j->p, j->how.rot, &plan, err);

	if (ret)
		return ret;
	inter = vox_image_new(plan.iw, plan.ih, j->p->mode);
	if (!inter)
		return vox_err_set(err, -ENOMEM, "out of memory for a %ux%u intermediate image",
				   plan.iw, plan.ih);
	j->plan = &plan;
	ret = local_slabs(j, nslabs, inter, err);
	if (!ret)
		ret = vox_shearwarp_warp(j->p, &plan, inter, out, err);
	vox_image_free(inter);
	return ret;
}

int vox_local_render_rate(const struct vox_render_params *p, enum vox_method method,
			  uint32_t rate, const double rot[3], const struct vox_volume *vol,
			  uint32_t nslabs, struct vox_image *out, struct vox_err *err)
{
	struct local_job j = { p, { method, rate, { rot[0], rot[1], rot[2] } }, vol, NULL, NULL };
	struct vox_bricks *bricks = NULL;
	int ret;

	if ((unsigned)method >= VOX_METHOD_COUNT)
		return vox_err_set(err, -EINVAL, "render method %d unknown", method);
	if (nslabs == 0 || nslabs > vol->dz)
		return vox_err_set(err, -EINVAL, "slabs %u: must be 1..%u (the volume's depth)",
				   nslabs, vol->dz);
	if ((method == VOX_METHOD_RAYCAST || method == VOX_METHOD_RAYCAST_LINEAR) &&
	    p->skip_empty) {
		bricks = vox_bricks_new(vol);
		if (!bricks)
			return vox_err_set(err, -ENOMEM, "out of memory for a brick grid");
		j.bricks = bricks;
	}
	if (method == VOX_METHOD_SHEARWARP)
		ret = local_shearwarp(&j, nslabs, out, err);
	else
		ret = local_slabs(&j, nslabs, out, err);
	vox_bricks_free(bricks);
	return ret;
}

int vox_local_render_method(const struct vox_render_params *p, enum vox_method method,
			    const double rot[3], const struct vox_volume *vol, uint32_t nslabs,
			    struct vox_image *out, struct vox_err *err)
{
	return vox_local_render_rate(p, method, 0, rot, vol, nslabs, out, err);
}

int vox_local_render(const struct vox_render_params *p, const struct vox_volume *vol,
		     uint32_t nslabs, struct vox_image *out, struct vox_err *err)
{
	static const double unused[3] = { 0, 0, 0 };

	return vox_local_render_method(p, VOX_METHOD_FORWARD, unused, vol, nslabs, out, err);
}
