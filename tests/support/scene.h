/*
 * scene.h - test helpers: small volumes and one-call renders.
 * Every helper fails the running cmocka test on error.
 */
#ifndef VOX_TEST_SCENE_H
#define VOX_TEST_SCENE_H

#include <stdbool.h>
#include <stdint.h>

#include "common/geometry.h"
#include "common/method.h"
#include "common/volume.h"

struct scene {
	enum vox_mode mode;
	double rot[3];
	uint8_t threshold;
	uint32_t zcut;
	bool have_voi;
	struct vox_voi voi;
	uint32_t size;        /* 0 = ID */
	bool no_skip;         /* true: empty-space skip off */
	uint8_t cue;          /* cue mode's percentage 1..100; 0 = 100, the CLI's default */
	enum vox_method method; /* scene_render's method: 0 = forward */
};

/* A zeroed volume (test fails if it cannot be made); free with vox_volume_free. */
struct vox_volume *scene_volume(uint32_t dx, uint32_t dy, uint32_t dz);

/* Fill with sparse pseudo-random data: about @percent % non-zero voxels, values 1..255. */
void scene_fill_random(struct vox_volume *v, uint32_t seed, unsigned percent);

/* Set one voxel of both sets (call vox_volume_dst_changed after the last). */
void scene_set(struct vox_volume *v, uint32_t x, uint32_t y, uint32_t z, uint8_t val);

/*
 * Render @s of @v in @nslabs slabs; returns the final w*h picture (free
 * with free()) and its size.
 */
uint8_t *scene_render(const struct vox_volume *v, const struct scene *s, uint32_t nslabs,
		      uint32_t *w, uint32_t *h);

/* Pixel (col, row) of a picture of width @w. */
static inline uint8_t scene_px(const uint8_t *img, uint32_t w, uint32_t col, uint32_t row)
{
	return img[(size_t)row * w + col];
}

/* Number of pixels that differ; prints the first few to help debugging. */
size_t scene_diff(const uint8_t *a, const uint8_t *b, uint32_t w, uint32_t h, const char *what);

/*
 * As scene_render, with the reference renderer (node/reference.h) and
 * @sampling 0 (nearest) or 1 (trilinear); slabs composite as in local.c.
 */
uint8_t *scene_render_ref(const struct vox_volume *v, const struct scene *s, int sampling,
			  uint32_t nslabs, uint32_t *w, uint32_t *h);

/*
 * A phantom (phantom.h) reduced by keeping every @fx-th, @fy-th, @fz-th
 * voxel along x, y, z, e.g. ("head", 2, 2, 2): 64^3; free with
 * vox_volume_free.
 */
struct vox_volume *scene_phantom_reduced(const char *name, uint32_t fx, uint32_t fy,
					 uint32_t fz);

/*
 * PSNR in dB of @b against @a, 10 log10(255^2 / MSE), over the pixels
 * where at least one of them is non-zero (the blank surround would only
 * inflate it); INFINITY when they are equal there, and *@n (may be NULL)
 * gets the number of pixels compared.
 */
double scene_psnr(const uint8_t *a, const uint8_t *b, uint32_t w, uint32_t h, size_t *n);

/*
 * Depth maps of two shade-mode pictures of the same view (ID-cube @id,
 * id <= 256 so the shade value identifies the depth), compared: pixels
 * covered by both, by only one, and over those covered by both the mean
 * absolute depth difference, the largest one, and how many differ by at
 * most one pixel.
 */
struct scene_depth_cmp {
	size_t both, only_a, only_b, within1;
	double mean_abs;
	unsigned max_abs;
};
void scene_depth_compare(const uint8_t *a, const uint8_t *b, uint32_t w, uint32_t h,
			 uint32_t id, struct scene_depth_cmp *out);

#endif
