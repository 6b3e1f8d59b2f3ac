/*
 * geometry.h - the one geometry every render path uses, local or cluster.
 * docs/geometry.md is the long form; this header is the contract.
 *
 * Object space: voxel (x, y, z), x = fastest index, z = slice.  The volume
 * is centred on voxel c = (dx/2, dy/2, dz/2) (integer division), so voxel
 * positions relative to the centre are integers: p = (x, y, z) - c.
 *
 * View space: v = R p with R = Rz * Ry * Rx (degrees, right-handed, positive
 * angles counter-clockwise seen from the positive axis).  v.x is the image
 * column (left to right), v.y the image row (top row first), v.z the depth
 * (away from the viewer).  At angles (0,0,0) voxel (x, y, z) lands on
 * column x and row y (plus the centring offset) and slice 0 is nearest.
 *
 * Image: w x h pixels, by default id x id, where the ID-cube edge id holds
 * the whole volume at every angle.  The voxel centre c lands on pixel
 * (w/2, h/2) at depth id/2; a point lands on the pixel whose centre is
 * nearest (floor(v + half + 0.5)).  At axis-aligned angles every voxel
 * centre lands exactly on a pixel centre.
 *
 * Fixed point: R's columns become 16.16 integer steps once (step[a][k]:
 * change of view coordinate k per +1 along object axis a), and the origin
 * (the 16.16 view position of voxel (0,0,0), rounding offset included) is
 * derived from the rounded steps, so the position of any voxel is exactly
 *   origin + x*step[0] + y*step[1] + z*step[2]
 * in integers whatever the traversal order or slab split.
 */
#ifndef VOX_GEOMETRY_H
#define VOX_GEOMETRY_H

#include <stdbool.h>
#include <stdint.h>

#include "error.h"

#define VOX_FIX_SHIFT 16
#define VOX_FIX_ONE   (1 << VOX_FIX_SHIFT)
#define VOX_IMAGE_MAX 16384u
#define VOX_LIGHT_ONE 16384     /* a unit light direction's length (vox_render_params.light) */    /* largest image edge (16.16 positions stay in int32) */

enum vox_mode {
	VOX_MODE_VIEW,       /* grey value of the nearest voxel above threshold */
	VOX_MODE_SHADE,      /* depth of that voxel: near = 255, far end of the ID-cube = 0 */
	VOX_MODE_INTEGRATE,  /* count of voxels above threshold, clipped to 255 at the end */
	VOX_MODE_LAYER,      /* slice index of that voxel (scaled to 0..255 when dz > 256) */
	VOX_MODE_MIP,        /* maximum value above threshold */
	VOX_MODE_MINIP,      /* minimum value above threshold */
	VOX_MODE_MEAN,       /* mean value above threshold: 32-bit sum and count, divided at the end */
	VOX_MODE_CUE,        /* the view's value dimmed linearly with depth (vox_cue_weight) */
	VOX_MODE_LIT,        /* that voxel's surface lit by its gradient normal (node/shading.h) */
	/* -- issue 18 item 2: transparency -- */
	VOX_MODE_ALPHA,      /* front-to-back "over" through a transfer function (common/tf.h) */
	VOX_MODE_COUNT
};

struct vox_tf;

/* Name of @mode ("view", "shade", ...), NULL if out of range. */
const char *vox_mode_name(enum vox_mode mode);
/* Mode for @name, or -EINVAL. */
int vox_mode_parse(const char *name);

/* Volume of interest, 0-based and half-open: x0 <= x < x1 etc. */
struct vox_voi {
	uint32_t x0, x1, y0, y1, z0, z1;
};

struct vox_view {
	uint32_t dx, dy, dz;     /* volume dimensions */
	uint32_t id;             /* ID-cube edge: depth range [0, id) */
	uint32_t w, h;           /* image size */
	int32_t step[3][3];      /* 16.16; step[axis][0]=column, [1]=row, [2]=depth */
	int32_t origin[3];       /* 16.16 view position of voxel (0,0,0) */
};

/* Rotation matrix R = Rz*Ry*Rx for angles in degrees (multiples of 90 exact). */
void vox_rotation(double ax, double ay, double az, double r[3][3]);

/* The ID-cube edge for a volume: even, and holds it at every angle. */
uint32_t vox_image_id(uint32_t dx, uint32_t dy, uint32_t dz);

/*
 * Fill @view for a volume of dx*dy*dz at angles (ax, ay, az) degrees.
 * @size 0 means the default id x id image; otherwise a size x size image
 * (2..VOX_IMAGE_MAX) with the volume still centred, clipped where it does
 * not fit.  Returns 0 or -EINVAL with a message.
 */
int vox_view_init(struct vox_view *view, uint32_t dx, uint32_t dy, uint32_t dz,
		  double ax, double ay, double az, uint32_t size, struct vox_err *err);

/*
 * Check a view that came from elsewhere (a wire's pe.render): image edges
 * 1..VOX_IMAGE_MAX and every step within -VOX_FIX_ONE..VOX_FIX_ONE (all
 * vox_view_init makes), the bound under which the renderer's arithmetic
 * cannot overflow for any origin.  Returns 0 or -EINVAL with a message.
 */
int vox_view_check(const struct vox_view *view, struct vox_err *err);

/*
 * Back-to-front traversal direction along object axis @axis: true if the
 * renderer walks it from 0 upwards (depth does not increase along +axis).
 * Slab compositing uses the same rule for z: of two slabs, the one walked
 * later is the nearer and wins where it covers a pixel.
 */
static inline bool vox_view_forward(const struct vox_view *view, int axis)
{
	return view->step[axis][2] <= 0;
}

/* The full volume as a VOI. */
struct vox_voi vox_voi_all(uint32_t dx, uint32_t dy, uint32_t dz);

/*
 * Clamp-check @voi against the volume: every range must be non-empty and
 * inside it.  Returns 0 or -EINVAL with a message naming the axis.
 */
int vox_voi_check(const struct vox_voi *voi, uint32_t dx, uint32_t dy, uint32_t dz,
		  struct vox_err *err);

/* The eye's largest distance (voxels) and offset (1/16 voxel) a request may carry. */
#define VOX_EYE_MAX   1000000u
#define VOX_EYE_X_MAX (16 * 1000000)

/* Everything a render request carries (the wire's pe.render, in integers). */
struct vox_render_params {
	enum vox_mode mode;
	struct vox_view view;
	struct vox_voi voi;
	uint32_t zcut;       /* skip voxels whose depth (pixels from the front of the ID-cube) < zcut */
	uint8_t threshold;   /* skip voxels <= threshold */
	uint8_t cue;         /* cue mode: depth-cueing percentage 0..100 (0 = none, 100 = full) */
	int16_t light[3];    /* lit mode: object-space direction towards the light (any length,
				the front ends send unit VOX_LIGHT_ONE); all 0: a headlight,
				fixed to the viewer (node/shading.h) */
	bool skip_empty;     /* use the empty-data skip (changes no pixel; off for proof) */
	uint32_t eye;        /* perspective (ray casters and reference only): the eye's distance in
				voxels in front of the volume centre, > id/2; 0 = parallel */
	int32_t eye_x;       /* stereo (with eye): the eye's offset along view x, 1/16 voxel */
	/* -- issue 18 item 2: transparency -- */
	const struct vox_tf *tf; /* alpha mode: the transfer function (NULL: vox_tf_default);
				    the caller's, read only; not on the wire (alpha renders locally) */
	bool no_early_stop;  /* alpha mode: walk every ray to its end (for proof; changes a pixel
				by at most 1 - VOX_TF_OPAQUE of full brightness) */
};

/* Layer value of global slice @z for a volume of depth @dz. */
static inline uint8_t vox_layer_value(uint32_t z, uint32_t dz)
{
	return dz > 256 ? (uint8_t)((uint64_t)z * 255 / (dz - 1)) : (uint8_t)z;
}

/*
 * Depth cueing as in ImageJ's surface depth-cueing: @pct percent of the
 * brightness fades out linearly from the front of the ID-cube (d = 0, the
 * value unchanged) to its back (d = id - 1, (100 - pct) % left).  The
 * factor for integer depth @d in 16.16, floor(65536 (1 - pct d / (100 (id - 1)))),
 * and the cued value of @v, floor(v * weight / 65536).  @pct <= 100, @d < @id.
 */
static inline uint32_t vox_cue_weight(uint32_t d, uint32_t id, uint32_t pct)
{
	uint64_t den = 100 * (uint64_t)(id - 1);

	return (uint32_t)(((den - (uint64_t)pct * d) << 16) / den);
}

static inline uint8_t vox_cue_value(uint8_t v, uint32_t weight)
{
	return (uint8_t)(((uint32_t)v * weight) >> 16);
}

/* Depth-shade value of integer depth @d in an ID-cube of edge @id. */
static inline uint8_t vox_shade_value(uint32_t d, uint32_t id)
{
	return (uint8_t)(255 - (uint64_t)d * 255 / (id - 1));
}

#endif
