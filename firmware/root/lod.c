/*
 * lod.c - the coarse render of each method (lod.h).
 *
 * The steps follow the chart's speed ladder (docs/accuracy.md); measured
 * by tools/bench_lod on head 128^3 mip: raycast-linear r2 75 ms -> r1 54 ms
 * (1.4x, 32.5 dB against the full frame), raycast r2 -> r1 1.3x,
 * shear-warp 24 ms and splat 4.4 ms -> forward 0.9 ms, forward ->
 * forward-half (docs/accuracy.md "Level of detail" has its figures).  The
 * view is not touched (forward-half makes its half-size image inside the
 * render and fills the view's), so the coarse frame is the coarse method's
 * own image, byte for byte, here and on a cluster.
 */
#include "lod.h"

bool vox_lod_coarse(enum vox_method method, uint32_t rate, enum vox_mode mode,
		    enum vox_method *cm, uint32_t *crate)
{
	uint32_t r = rate ? rate : VOX_METHOD_RATE_DEFAULT;

	*cm = method;
	*crate = rate;
	switch (method) {
	case VOX_METHOD_FORWARD:
		if (mode == VOX_MODE_LIT || mode == VOX_MODE_ALPHA)
			return false;
		*cm = VOX_METHOD_FORWARD_HALF;
		*crate = 0;
		return true;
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
