/*
 * ray.h - the rays of the inverse-mapping renderers (reference.c,
 * raycast.c): one per pixel, from the exact rotation in doubles, and the
 * depth intervals of each that can hold a readable sample.  The geometry
 * is docs/geometry.md's "Reference renderer"; the renderers differ only in
 * how they walk a ray.
 *
 * Threading: the functions only read their inputs and write their outputs.
 */
#ifndef VOX_RAY_H
#define VOX_RAY_H

#include <stdbool.h>
#include <stdint.h>

#include "common/error.h"
#include "common/geometry.h"
#include "common/image.h"
#include "common/volume.h"

/* What every ray of one slab render shares. */
struct vox_ray_geom {
	double r[3][3];         /* the rotation of the view's angles; object = c + R^T view */
	double c[3];            /* the volume's centre (dx/2, dy/2, dz/2, integer halves) */
	double half;            /* id / 2 (integer half): depth t + half runs over [0, id) */
	int32_t lo[3], hi[3];   /* readable voxels: VOI within the held slices (global z), half-open */
	int32_t z0, z1;         /* the slices whose depth intervals this image takes */
	int32_t dz;             /* the volume's global depth */
	uint32_t id, zcut;
	double inv_eye;         /* perspective: 1 / the eye distance (p->eye), 0 parallel */
	double eye_x;           /* stereo: the eye's view x (p->eye_x / 16), 0 centred */
};

/*
 * Check a slab render request and fill @g: @p's view, VOI, mode, cue and
 * z-cut, @rot the angles in degrees p->view was made from, @vol holding
 * global slices [zbase, zbase + vol->dz) of which [z0, z1) are rendered
 * into @img.  @who starts the messages ("raycast").  Returns 0, or -EINVAL
 * with a message naming what does not fit (sizes, slices, mode, ID-cube,
 * cue, image, VOI, angles not finite or not those of the view).
 */
int vox_ray_init(struct vox_ray_geom *g, const char *who, const struct vox_render_params *p,
		 const double rot[3], const struct vox_volume *vol, uint32_t zbase, uint32_t z0,
		 uint32_t z1, const struct vox_image *img, struct vox_err *err);

/* Whether the rotation @r (vox_rotation) rounds to @v's 16.16 steps: the same view. */
bool vox_ray_rot_matches(const struct vox_view *v, const double r[3][3]);

/*
 * The ray of view point (@vx, @vy): object position base + t * dir at view
 * depth t.  With perspective (eye distance E) the ray runs from the eye at
 * view (0, 0, -E) through (vx, vy, 0): at depth t it is at view
 * (vx (1 + t/E), vy (1 + t/E), t), still linear in t, so depth intervals,
 * slab ownership and brick skipping work unchanged along it.  A stereo eye
 * at view (ex, 0, -E) sees (vx, vy, 0) along x + (vx - ex) t/E.
 */
static inline void vox_ray_at(const struct vox_ray_geom *g, double vx, double vy, double base[3],
			      double dir[3])
{
	for (int a = 0; a < 3; a++) {
		base[a] = g->c[a] + g->r[0][a] * vx + g->r[1][a] * vy;
		dir[a] = g->r[2][a] + g->inv_eye * (g->r[0][a] * (vx - g->eye_x) + g->r[1][a] * vy);
	}
}

/*
 * The depth intervals [*mlo, *mhi] of the ray @base + t*@dir that can hold
 * a readable sample, cut to the z-cut and the ID-cube; false if none.
 * Conservative by a voxel on each side: whether a sample counts is the
 * renderer's decision.
 */
bool vox_ray_bounds(const struct vox_ray_geom *g, const double base[3], const double dir[3],
		    int64_t *mlo, int64_t *mhi);

#endif
