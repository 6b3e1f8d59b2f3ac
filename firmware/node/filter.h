/*
 * filter.h - the seed's 3x3x3 neighbourhood filters (docs/filters.md
 * defines each one exactly); their operations and parameters live in
 * common/filter_params.h.
 *
 * Every filter reads the source set and writes the destination set; each
 * output voxel depends on the 3x3x3 source neighbourhood around it, with
 * the edge voxels replicated at the volume boundary (SciPy's
 * mode='nearest': a coordinate outside [0, d) is clamped to 0 or d-1).
 *
 * Slabs.  vox_filter_slab() is the unit a node runs: it computes global
 * slices [z0, z1) from a source buffer holding global slices [src_z0,
 * src_z1), which must include the halo, the slice above and the slice
 * below wherever they exist:
 *     src_z0 <= (z0 > 0 ? z0 - 1 : 0)   and   src_z1 >= min(z1 + 1, dz).
 * The clamping happens at the volume's boundary (0 and dz-1), never at the
 * buffer's, so slab results joined in order equal the whole-volume result
 * byte for byte for any split.  A node holding slices [a, b) of a volume
 * receives one halo slice from each neighbour (VOX_FILTER_HALO), lays out
 * [a-1, b+1) contiguously and calls vox_filter_slab(..., a-1, b+1, a, b,
 * ...), clipped at 0 and dz.
 *
 * Threading: the functions only read their inputs and write @dst; any
 * number may run at once on different outputs.  Work buffers are allocated
 * per call (vox_malloc) and freed before return.
 */
#ifndef VOX_FILTER_H
#define VOX_FILTER_H

#include <stdbool.h>
#include <stdint.h>

#include "common/error.h"
#include "common/filter_params.h"
#include "common/geometry.h"
#include "common/volume.h"

/*
 * Filter global slices [z0, z1) of a dx*dy*dz volume (see "Slabs" above).
 * @src holds global slices [src_z0, src_z1), dx*dy bytes each, slice
 * src_z0 first; @dst receives (z1 - z0) slices, slice z0 first, and must
 * not overlap @src.  Returns 0, -EINVAL (bad parameters, dimensions, an
 * empty or out-of-range [z0, z1), or a source range missing the halo) or
 * -ENOMEM, with a message; @dst is undefined after a failure.
 */
int vox_filter_slab(const struct vox_filter_params *p, uint32_t dx, uint32_t dy, uint32_t dz,
		    const uint8_t *src, uint32_t src_z0, uint32_t src_z1, uint32_t z0,
		    uint32_t z1, uint8_t *dst, struct vox_err *err);

/*
 * vox_filter_slab() writing only the voxels of @voi (already checked
 * against the volume by the caller or here): @dst holds global slices
 * [z0, z1) and is left as it was outside the VOI.  This is what a node
 * runs for pe.filter.  Returns 0, -EINVAL or -ENOMEM with a message.
 */
int vox_filter_slab_voi(const struct vox_filter_params *p, uint32_t dx, uint32_t dy,
			uint32_t dz, const uint8_t *src, uint32_t src_z0, uint32_t src_z1,
			uint32_t z0, uint32_t z1, const struct vox_voi *voi, uint8_t *dst,
			struct vox_err *err);

/*
 * Filter @v: v->src is read, the voxels of @voi (NULL: the whole volume) in
 * v->dst are replaced, the rest of v->dst is left as it was, and the row
 * summary is rebuilt (vox_volume_dst_changed).  The neighbourhoods of
 * voxels at the VOI's faces read source voxels outside it.  Returns 0 or a
 * negative errno as vox_filter_slab (and -EINVAL for a bad VOI); v->dst is
 * unchanged after a failure.
 */
int vox_filter_volume(const struct vox_filter_params *p, struct vox_volume *v,
		      const struct vox_voi *voi, struct vox_err *err);

#endif
