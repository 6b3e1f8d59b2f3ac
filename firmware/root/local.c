#include "local.h"

#include <string.h>

#include "common/names.h"
#include "common/slab.h"
#include "node/reference.h"
#include "node/render.h"

static const char *const method_names[VOX_METHOD_COUNT] = {
	[VOX_METHOD_FORWARD] = "forward",
	[VOX_METHOD_REFERENCE] = "reference",
	[VOX_METHOD_REFERENCE_LINEAR] = "reference-linear",
};

const char *vox_method_name(enum vox_method m)
{
	return vox_name_of(method_names, VOX_METHOD_COUNT, (unsigned)m);
}

int vox_method_parse(const char *name)
{
	return vox_name_find(method_names, VOX_METHOD_COUNT, name);
}

static int local_slab(const struct vox_render_params *p, enum vox_method method,
		      const double rot[3], const struct vox_volume *vol, uint32_t z0, uint32_t z1,
		      struct vox_image *img, struct vox_err *err)
{
	if (method == VOX_METHOD_FORWARD)
		return vox_render_slab(p, vol, 0, z0, z1, img, err);
	return vox_reference_slab(p, rot,
				  method == VOX_METHOD_REFERENCE ? VOX_SAMPLING_NEAREST
								 : VOX_SAMPLING_LINEAR,
				  vol, 0, z0, z1, img, err);
}

int vox_local_render_method(const struct vox_render_params *p, enum vox_method method,
			    const double rot[3], const struct vox_volume *vol, uint32_t nslabs,
			    struct vox_image *out, struct vox_err *err)
{
	struct vox_image *part;
	uint32_t z0, z1;
	int ret;

	if ((unsigned)method >= VOX_METHOD_COUNT)
		return vox_err_set(err, -EINVAL, "render method %d unknown", method);
	if (nslabs == 0 || nslabs > vol->dz)
		return vox_err_set(err, -EINVAL, "slabs %u: must be 1..%u (the volume's depth)",
				   nslabs, vol->dz);
	vox_slab_bounds(vol->dz, nslabs, nslabs - 1, &z0, &z1);
	ret = local_slab(p, method, rot, vol, z0, z1, out, err);
	if (ret || nslabs == 1)
		return ret;

	part = vox_image_new(out->w, out->h, out->mode);
	if (!part)
		return vox_err_set(err, -ENOMEM, "out of memory for a %ux%u partial image",
				   out->w, out->h);
	for (uint32_t i = nslabs - 1; i-- > 0;) {
		vox_slab_bounds(vol->dz, nslabs, i, &z0, &z1);
		ret = local_slab(p, method, rot, vol, z0, z1, part, err);
		if (ret)
			break;
		ret = vox_image_combine(out, part, &p->view, err);
		if (ret)
			break;
	}
	vox_image_free(part);
	return ret;
}

int vox_local_render(const struct vox_render_params *p, const struct vox_volume *vol,
		     uint32_t nslabs, struct vox_image *out, struct vox_err *err)
{
	static const double unused[3] = { 0, 0, 0 };

	return vox_local_render_method(p, VOX_METHOD_FORWARD, unused, vol, nslabs, out, err);
}
