/*
 * scene.h - test helpers: small volumes and one-call renders.
 * Every helper fails the running cmocka test on error.
 */
#ifndef VOX_TEST_SCENE_H
#define VOX_TEST_SCENE_H

#include <stdbool.h>
#include <stdint.h>

#include "common/geometry.h"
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

#endif
