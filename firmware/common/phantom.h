/*
 * phantom.h - deterministic built-in datasets, modelled on the seed's cases.
 *
 *   head    128x128x128  CT-like head: skull shell 200..255, soft tissue
 *                        76..136, two ventricles 19..25, a calcified spot
 *                        187..193, air 0; ~39 % non-zero
 *   ic      256x256x32   IC-like layers, one value per layer (substrate 40 ..
 *                        pads 245); slice 0 is the air above the chip, the
 *                        substrate the last four slices; ~22 % non-zero
 *   pollen  256x256x32   pollen-like hollow grain: shell 170..190, interior
 *                        37..47, spines 222..255; ~28 % non-zero
 *   ct512   512x512x128  the head model at CT size (bench scene)
 *   marker  16x12x8      asymmetric marker volume for orientation tests
 * (phantom.c describes each model in full.)
 *
 * The same name, noise and seed always give the same bytes, on every
 * architecture (integer arithmetic and our own PRNG only; no floating point
 * in any voxel value).  The shapes are fixed; the seed drives only the noise.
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
	unsigned noise;  /* 0 = none; else 0..255: uniform integer noise in
			    [-noise, +noise] added to every non-zero voxel, the
			    result clamped to 1..255 (zero voxels stay zero and
			    non-zero ones stay non-zero) */
	uint32_t seed;   /* PRNG seed for the noise; ignored when noise is 0 */
};

/*
 * Build phantom @name into a new volume (src and dst both set, row summary
 * built).  @opts NULL means no noise.  Returns 0 and *@out (caller frees with
 * vox_volume_free), or a negative errno with *@out untouched:
 *   -EINVAL   unknown @name (the message lists the known ones) or noise > 255
 *   -ENOMEM
 * Reentrant; ct512 takes well under a second at -O2.
 */
int vox_phantom_new(const char *name, const struct vox_phantom_opts *opts,
		    struct vox_volume **out, struct vox_err *err);

/* NULL-terminated list of phantom names, for --help. */
extern const char *const vox_phantom_names[];

#endif
