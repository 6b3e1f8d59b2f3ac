#include "method.h"

#include "names.h"

static const char *const method_names[VOX_METHOD_COUNT] = {
	[VOX_METHOD_FORWARD] = "forward",
	[VOX_METHOD_REFERENCE] = "reference",
	[VOX_METHOD_REFERENCE_LINEAR] = "reference-linear",
	[VOX_METHOD_RAYCAST] = "raycast",
	[VOX_METHOD_RAYCAST_LINEAR] = "raycast-linear",
	[VOX_METHOD_SPLAT] = "splat",
	[VOX_METHOD_SHEARWARP] = "shear-warp",
	[VOX_METHOD_FORWARD_HALF] = "forward-half",
};

const char *vox_method_name(enum vox_method m)
{
	return vox_name_of(method_names, VOX_METHOD_COUNT, (unsigned)m);
}

int vox_method_parse(const char *name)
{
	return vox_name_find(method_names, VOX_METHOD_COUNT, name);
}

bool vox_method_needs_halo(enum vox_method m)
{
	return m == VOX_METHOD_REFERENCE || m == VOX_METHOD_REFERENCE_LINEAR ||
	       m == VOX_METHOD_RAYCAST || m == VOX_METHOD_RAYCAST_LINEAR ||
	       m == VOX_METHOD_SHEARWARP;
}
