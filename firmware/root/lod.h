/*
 * lod.h - the level of detail of voxroot's rotate state (docs/root.md
 * "Level of detail"): while a rotate key is held, each frame is made by a
 * cheaper method for the same view (same image size, same geometry), and
 * the full one follows once the keys stop.
 *
 * The coarse method is the next cheaper step down the chart's speed
 * ladder (docs/accuracy.md): a ray caster at rate R > 1 samples at rate 1,
 * raycast-linear at rate 1 becomes raycast (nearest) at rate 1, raycast at
 * rate 1, splat and shear-warp become forward, the two references become
 * their ray caster at rate 1, forward becomes forward-half (every other
 * voxel into 2x2 pixels, node/render.h) except in lit, which forward-half
 * lacks.  forward-half is the cheapest method there is and has no coarse
 * step: its frame is always the full one.
 */
#ifndef VOX_LOD_H
#define VOX_LOD_H

#include <stdbool.h>
#include <stdint.h>

#include "common/geometry.h"
#include "common/method.h"

/*
 * The coarse render for @method at the ray casters' @rate (0: the
 * default) in @mode into *@cm and *@crate.  Returns true if it is cheaper
 * than the full one; false (and @cm, @crate the full ones) if there is
 * none.
 */
bool vox_lod_coarse(enum vox_method method, uint32_t rate, enum vox_mode mode,
		    enum vox_method *cm, uint32_t *crate);

#endif
