/*
 * lod.c - the coarse render of each method (lod.h).
 *
 * Each step roughly halves the frame time or better on head 128^3
 * (docs/accuracy.md's chart): raycast-linear r2 49 ms -> r1 34 ms ->
 * raycast r1 23 ms -> forward 1 ms; shear-warp 23 ms and splat 4 ms ->
 * forward 1 ms.  The view is not touched, so the coarse frame is the
 * image the coarse method gives by itself, byte for byte.
 */
#include "lod.h"

bool vox_lod_coarse(enum vox_method method, uint32_t rate, enum vox_method *cm,
		    uint32_t *crate)
{
	uint32_t r = rate ? rate : VOX_METHOD_RATE_DEFAULT;

	*cm = method;
	*crate = rate;
	switch (method) {
	case VOX_METHOD_RAYCAST_LINEAR:
		if (r == 1)
			*cm = VOX_METHOD_RAYCAST;
		*crate = 1;
		return true;
	case VOX_METHOD_RAYCAST:
		*cm = r == 1 ? VOX_METHOD_FORWARD : VOX_METHOD_RAYCAST;
		*crate = r == 1 ? 0 : 1;
		return true;
	case VOX_METHOD_REFERENCE:
		*cm = VOX_METHOD_RAYCAST;
		*crate = 1;
		return true;
	case VOX_METHOD_REFERENCE_LINEAR:
		*cm = VOX_METHOD_RAYCAST_LINEAR;
		*crate = 1;
		return true;
	case VOX_METHOD_SPLAT:
	case VOX_METHOD_SHEARWARP:
		*cm = VOX_METHOD_FORWARD;
		*crate = 0;
		return true;
	default:
		return false;
	}
}
