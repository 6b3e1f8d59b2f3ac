#include "method.h"

#include "raycast.h"
#include "reference.h"
#include "render.h"
#include "shearwarp.h"
#include "splat.h"

int vox_method_image_size(const struct vox_render_params *p, const struct vox_render_method *how,
			  uint32_t *w, uint32_t *h, struct vox_err *err)
{
	struct vox_sw_plan plan;
	int ret;

	*w = p->view.w;
	*h = p->view.h;
	if (how->method != VOX_METHOD_SHEARWARP)
		return 0;
	ret = vox_shearwarp_plan(p, how->rot, &plan, err);
	if (ret)
		return ret;
	*w = plan.iw;
	*h = plan.ih;
	return 0;
}

int vox_method_slab(const struct vox_render_params *p, const struct vox_render_method *how,
		    const struct vox_volume *vol, uint32_t zbase, uint32_t z0, uint32_t z1,
		    const struct vox_bricks *bricks, struct vox_image *img, struct vox_err *err)
{
	struct vox_raycast_opts rc = { VOX_SAMPLING_NEAREST, 0, NULL };

	if (p->eye && how->method != VOX_METHOD_RAYCAST && how->method != VOX_METHOD_RAYCAST_LINEAR &&
	    how->method != VOX_METHOD_REFERENCE && how->method != VOX_METHOD_REFERENCE_LINEAR)
		return vox_err_set(err, -EINVAL, "perspective (eye %u): the ray casters and the "
				   "reference only, not %s", p->eye, vox_method_name(how->method));
	switch (how->method) {
	case VOX_METHOD_FORWARD:
		return vox_render_slab(p, vol, zbase, z0, z1, img, err);
	case VOX_METHOD_FORWARD_HALF:
		return vox_render_half_slab(p, vol, zbase, z0, z1, img, err);
	case VOX_METHOD_SPLAT:
		return vox_splat_slab(p, vol, zbase, z0, z1, img, err);
	case VOX_METHOD_RAYCAST_LINEAR:
		rc.sampling = VOX_SAMPLING_LINEAR;
		/* fall through */
	case VOX_METHOD_RAYCAST:
		rc.rate = how->rate ? how->rate : VOX_METHOD_RATE_DEFAULT;
		rc.bricks = p->skip_empty ? bricks : NULL;
		return vox_raycast_slab(p, how->rot, &rc, vol, zbase, z0, z1, img, err);
	case VOX_METHOD_REFERENCE:
	case VOX_METHOD_REFERENCE_LINEAR:
		return vox_reference_slab(p, how->rot,
					  how->method == VOX_METHOD_REFERENCE ? VOX_SAMPLING_NEAREST
									      : VOX_SAMPLING_LINEAR,
					  vol, zbase, z0, z1, img, err);
	case VOX_METHOD_SHEARWARP: {
		struct vox_sw_plan plan;
		int ret = vox_shearwarp_plan(p, how->rot, &plan, err);

		return ret ? ret : vox_shearwarp_slab(p, &plan, vol, zbase, z0, z1, img, err);
	}
	default:
		return vox_err_set(err, -EINVAL, "render method %d unknown", how->method);
	}
}
