/*
 * phantom.h - deterministic built-in datasets, modelled on the seed's cases.
 *
 *   head    128x128x128  CT-like head: skull shell, soft tissue, ventricles
 *   ic      256x256x32   IC-like layered structure (tracks, vias, pads)
 *   pollen  256x256x32   pollen-like hollow grain with spikes
 *   ct512   512x512x128  the head model at CT size (bench scene)
 *   marker  16x12x8      asymmetric marker volume for orientation tests
 *
 * The same name, noise and seed always give the same bytes, on every
 * architecture (integer arithmetic and our own PRNG only; no libm in the
 * voxel values' decisions that could round differently).
 *
 * The marker volume, all other voxels 0 (positions (x, y, z)):
 *   (2, 3, 1) = 100   (12, 3, 1) = 150   (2, 9, 5) = 200
 *   an L-shaped bar of value 250 in slice z = 3: x = 4..10 at y = 6,
 *   and y = 7..10 at x = 4.
 */
#ifndef VOX_PHANTOM_H
#define VOX_PHANTOM_H

#include <stdint.h>

#include "error.h"
#include "volume.h"

struct vox_phantom_opts {
	unsigned noise;  /* 0 = none; else additive noise amplitude (+-noise) on non-zero voxels */
	uint32_t seed;   /* PRNG seed for the noise */
};

/*
 * Build phantom @name into a new volume (src and dst both set, row summary
 * built).  Returns 0 and *@out (caller frees with vox_volume_free), or
 * -EINVAL for an unknown name (message lists the known ones) or -ENOMEM.
 */
int vox_phantom_new(const char *name, const struct vox_phantom_opts *opts,
		    struct vox_volume **out, struct vox_err *err);

/* NULL-terminated list of phantom names, for --help. */
extern const char *const vox_phantom_names[];

#endif
