/*
 * method.h - the render methods (docs/accuracy.md compares them) and the
 * parameters a render takes beyond struct vox_render_params: what a local
 * render, the wire's pe.render.method (docs/protocol.md) and a node's
 * dispatch (node/method.h) share.
 */
#ifndef VOX_METHOD_H
#define VOX_METHOD_H

#include <stdbool.h>
#include <stdint.h>

/* Values are the wire's (pe.render.method): append, never renumber. */
enum vox_method {
	VOX_METHOD_FORWARD,           /* node/render.h, the default */
	VOX_METHOD_REFERENCE,         /* node/reference.h, nearest sampling */
	VOX_METHOD_REFERENCE_LINEAR,  /* node/reference.h, trilinear sampling */
	VOX_METHOD_RAYCAST,           /* node/raycast.h, nearest sampling, brick skipping */
	VOX_METHOD_RAYCAST_LINEAR,    /* node/raycast.h, trilinear sampling, brick skipping */
	VOX_METHOD_SPLAT,             /* node/splat.h, hole-free footprints (not integrate) */
	VOX_METHOD_SHEARWARP,         /* node/shearwarp.h, shear, composite, warp once */
	VOX_METHOD_FORWARD_HALF,      /* node/render.h, forward over every other voxel, 2x2 pixels */
	VOX_METHOD_COUNT
};

/* Samples per unit of depth of the ray casters when none is asked for, and the most. */
#define VOX_METHOD_RATE_DEFAULT 2u
#define VOX_METHOD_RATE_MAX 64u

/* The largest |angle| in degrees a render request carries (far past any turn count in use). */
#define VOX_METHOD_ANGLE_MAX 1e9

/* How one render is made, beyond the view (which the angles must have made). */
struct vox_render_method {
	enum vox_method method;
	uint32_t rate;          /* ray casters: samples per unit of depth, 0 = the default */
	double rot[3];          /* the angles in degrees p->view was made from */
};

/* Name of @m ("forward", "reference", "reference-linear", "raycast", "raycast-linear",
 * "splat", "shear-warp", "forward-half"), NULL if out of range. */
const char *vox_method_name(enum vox_method m);
/* Method for @name, or -EINVAL. */
int vox_method_parse(const char *name);

/*
 * Whether @m's samples read past the slices a slab renders (the ray casters,
 * the reference, shear-warp: one slice each side), so a node needs the
 * render halo.
 */
bool vox_method_needs_halo(enum vox_method m);

#endif
