#include "local.h"

#include "common/slab.h"
#include "node/render.h"

int vox_local_render(const struct vox_render_params *p, const struct vox_volume *vol,
		     uint32_t nslabs, struct vox_image *out, struct vox_err *err)
{
	struct vox_image *part;
	uint32_t z0, z1;
	int ret;

	if (nslabs == 0 || nslabs > vol->dz)
		return vox_err_set(err, -EINVAL, "slabs %u: must be 1..%u (the volume's depth)",
				   nslabs, vol->dz);
	vox_slab_bounds(vol->dz, nslabs, nslabs - 1, &z0, &z1);
	ret = vox_render_slab(p, vol, 0, z0, z1, out, err);
	if (ret || nslabs == 1)
		return ret;

	part = vox_image_new(out->w, out->h, out->mode);
	if (!part)
		return vox_err_set(err, -ENOMEM, "out of memory for a %ux%u partial image",
				   out->w, out->h);
	for (uint32_t i = nslabs - 1; i-- > 0;) {
		vox_slab_bounds(vol->dz, nslabs, i, &z0, &z1);
		ret = vox_render_slab(p, vol, 0, z0, z1, part, err);
		if (ret)
			break;
		ret = vox_image_combine(out, part, &p->view, err);
		if (ret)
			break;
	}
	vox_image_free(part);
	return ret;
}
