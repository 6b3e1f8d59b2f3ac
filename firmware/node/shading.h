/*
 * shading.h - lit surfaces: the first surface above the threshold shaded
 * by the volume's gradient (the lit mode, docs/geometry.md "Lit surfaces").
 *
 * The normal at an object-space point q is -g/|g|, g the 3x3x3 Sobel
 * gradient of the voxels (the central difference (f(i+1) - f(i-1)) / 2
 * smoothed 1-2-1 across the other two axes), trilinearly interpolated
 * between the eight voxel centres around q (at a voxel centre: that voxel's
 * gradient; the forward and nearest methods shade at voxel centres).  A voxel outside the VOI or the held slices is replaced by the
 * nearest one inside, so a slab that holds one slice past each face (the
 * render halo) shades exactly as the whole volume does.  The light is
 * two-sided (a normal facing away from the viewer is turned round) and
 *   I = ka + kd max(0, n.L) + ks max(0, n.H)^VOX_SHADING_SHININESS
 * with L the direction towards the light, H = (L + V)/|L + V|, V towards the
 * viewer, all in view space; the pixel is min(255, floor(255 I + 0.5)).  L is
 * V (a headlight, fixed to the viewer) when p->light is 0,0,0, else R
 * times p->light normalised: a light fixed to the object, turning with it.
 * A zero gradient (flat data) is taken as facing the viewer.
 *
 * Threading: a vox_shading is read-only once made; any number of renders
 * may use one.
 */
#ifndef VOX_SHADING_H
#define VOX_SHADING_H

#include <stdint.h>

#include "common/error.h"
#include "common/geometry.h"
#include "common/image.h"
#include "common/volume.h"

#define VOX_SHADING_AMBIENT   0.10
#define VOX_SHADING_DIFFUSE   0.75
#define VOX_SHADING_SPECULAR  0.25
#define VOX_SHADING_SHININESS 24

struct vox_shading {
	double r[3][3];          /* object -> view */
	double l[3], hv[3];      /* view-space unit light and half vectors */
	const uint8_t *dst;      /* voxels of global slices [zbase, ...) */
	size_t sy, sz;           /* index strides of y and z */
	int32_t zbase;
	int32_t lo[3], hi[3];    /* readable voxels (global z), half-open, non-empty */
};

/*
 * Shading for a render of @p over @vol (holding global slices [zbase,
 * zbase + vol->dz)) with rotation @r (object -> view: vox_rotation's, or
 * vox_shading_rotation's for the forward method).  Returns 0, or -EINVAL
 * with a message if the VOI and the held slices do not meet.
 */
int vox_shading_init(struct vox_shading *s, const struct vox_render_params *p,
		     const double r[3][3], const struct vox_volume *vol, uint32_t zbase,
		     struct vox_err *err);

/* The rotation the 16.16 steps of @v stand for (step / 65536): what every node derives alike. */
void vox_shading_rotation(const struct vox_view *v, double r[3][3]);

/* The object-space gradient at @q (voxel units, global z) into @g. */
void vox_shading_gradient(const struct vox_shading *s, const double q[3], double g[3]);

/* The lit value of the surface at object-space point @q. */
uint8_t vox_shading_at(const struct vox_shading *s, const double q[3]);

/*
 * The forward method's depth plane: for the nearest voxel of a pixel, its
 * 16.16 view position (px, py, pz) packed into 28 bits (depth with 5
 * fraction bits, the fractions of column and row with 5 bits each) and
 * bit 31 set, so that 0 is "no voxel" (the plane is the mask too), which
 * is enough to find that voxel again: its centre is the nearest voxel
 * centre to the unpacked point (off by under 0.15 voxel: 1/64 for the
 * truncation, the fixed-point drift bound, the rounded rotation).
 */
static inline uint32_t vox_shading_pack(int32_t px, int32_t py, int32_t pz)
{
	return 1u << 31 | ((uint32_t)pz >> 11) << 10 | (((uint32_t)px >> 11) & 31) << 5 |
	       (((uint32_t)py >> 11) & 31);
}

/* The object-space centre of the voxel vox_shading_pack @packed of pixel (@col, @row) stands for. */
void vox_shading_voxel(const struct vox_view *v, const double r[3][3], uint32_t col,
		       uint32_t row, uint32_t packed, double q[3]);

/*
 * The forward method's lit pixels: each covered pixel of @img is shaded at
 * the centre of its nearest voxel (vox_shading_voxel of img->depth[i]),
 * the value written to img->val.
 */
void vox_shading_image(const struct vox_shading *s, const struct vox_view *v,
		       struct vox_image *img);

#endif
