#include "local.h"

#include <string.h>

#include "common/names.h"
#include "common/slab.h"
#include "node/bricks.h"
#include "node/raycast.h"
#include "node/reference.h"
#include "node/render.h"
#include "node/splat.h"

static const char *const method_names[VOX_METHOD_COUNT] = {
	[VOX_METHOD_FORWARD] = "forward",
	[VOX_METHOD_REFERENCE] = "reference",
	[VOX_METHOD_REFERENCE_LINEAR] = "reference-linear",
	[VOX_METHOD_RAYCAST] = "raycast",
	[VOX_METHOD_RAYCAST_LINEAR] = "raycast-linear",
	[VOX_METHOD_SPLAT] = "splat",
};

const char *vox_method_name(enum vox_method m)
{
	return vox_name_of(method_names, VOX_METHOD_COUNT, (unsigned)m);
}

int vox_method_parse(const char *name)
{
	return vox_name_find(method_names, VOX_METHOD_COUNT, name);
}

/* What every slab of one render shares. */
struct local_job {
	const struct vox_render_params *p;
	enum vox_method method;
	const double *rot;
	const struct vox_volume *vol;
	struct vox_raycast_opts rc;
};

static int local_slab(const struct local_job *j, uint32_t z0, uint32_t z1, struct vox_image *img,
		      struct vox_err *err)
{
	switch (j->method) {
	case VOX_METHOD_FORWARD:
		return vox_render_slab(j->p, j->vol, 0, z0, z1, img, err);
	case VOX_METHOD_SPLAT:
		return vox_splat_slab(j->p, j->vol, 0, z0, z1, img, err);
	case VOX_METHOD_RAYCAST:
	case VOX_METHOD_RAYCAST_LINEAR:
		return vox_raycast_slab(j->p, j->rot, &j->rc, j->vol, 0, z0, z1, img, err);
	default:
		return vox_reference_slab(j->p, j->rot,
					  j->method == VOX_METHOD_REFERENCE ? VOX_SAMPLING_NEAREST
									    : VOX_SAMPLING_LINEAR,
					  j->vol, 0, z0, z1, img, err);
	}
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

int vox_local_render_rate(const struct vox_render_params *p, enum vox_method method,
			  uint32_t rate, const double rot[3], const struct vox_volume *vol,
			  uint32_t nslabs, struct vox_image *out, struct vox_err *err)
{
	struct local_job j = { p, method, rot, vol, { VOX_SAMPLING_NEAREST, 0, NULL } };
	struct vox_bricks *bricks = NULL;
	int ret;

	if ((unsigned)method >= VOX_METHOD_COUNT)
		return vox_err_set(err, -EINVAL, "render method %d unknown", method);
	if (nslabs == 0 || nslabs > vol->dz)
		return vox_err_set(err, -EINVAL, "slabs %u: must be 1..%u (the volume's depth)",
				   nslabs, vol->dz);
	if (method == VOX_METHOD_RAYCAST || method == VOX_METHOD_RAYCAST_LINEAR) {
		j.rc.sampling = method == VOX_METHOD_RAYCAST ? VOX_SAMPLING_NEAREST
							     : VOX_SAMPLING_LINEAR;
		j.rc.rate = rate ? rate : VOX_METHOD_RATE_DEFAULT;
		if (p->skip_empty) {
			bricks = vox_bricks_new(vol);
			if (!bricks)
				return vox_err_set(err, -ENOMEM, "out of memory for a brick grid");
			j.rc.bricks = bricks;
		}
	}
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
