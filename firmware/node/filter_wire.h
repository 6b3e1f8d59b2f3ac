/*
 * filter_wire.h - the neighbourhood filters with the parameters pe.filter
 * carries (docs/protocol.md), for the code that speaks the protocol.
 *
 * link/message.h and node/filter.h both define enum vox_filter_op (the
 * wire's 1-based codes, the filter's 0-based ones), so no file can include
 * both; this header includes neither and is the one bridge between them.
 * The wire code is the filter op + 1, in the same order (mean .. conv).
 *
 * Threading: as filter.h.
 */
#ifndef VOX_FILTER_WIRE_H
#define VOX_FILTER_WIRE_H

#include <stdbool.h>
#include <stdint.h>

#include "common/error.h"
#include "common/geometry.h"
#include "common/kernel.h"
#include "common/volume.h"

/* Slices a slab needs from each neighbour: filter.h's VOX_FILTER_HALO. */
#define VOX_FILTER_WIRE_HALO 1u

/* A pe.filter's parameters, decoded (struct vox_msg_filter without its request id). */
struct vox_filter_wire {
	uint8_t op;                 /* wire code 1..8 */
	bool add;                   /* VOX_FILTER_ADD */
	uint8_t kx, ky, kz;         /* conv: 3, 3, 3 */
	uint16_t nweights;          /* conv: 27, x fastest, then y, then z */
	const int16_t *weights;     /* borrowed */
	int32_t divisor;            /* 0 = 1 */
	int32_t bias;               /* must be 0 (the filters have none) */
};

/*
 * Fill @w for filter op @op (filter.h's 0-based code) with @add and, for
 * conv, @kernel (its weights in @weights, room for 27).  Returns 0, or
 * -EINVAL when the op is out of range or a kernel value does not fit the
 * wire's 16-bit weights.
 */
int vox_filter_wire_from(unsigned op, bool add, const struct vox_kernel *kernel,
			 int16_t weights[27], struct vox_filter_wire *w, struct vox_err *err);

/*
 * vox_filter_slab() with wire parameters, writing only the voxels of
 * @voi: @dst holds global slices [z0, z1) and is left as it was outside
 * the VOI.  Returns 0, -EINVAL (bad parameters, including any kernel
 * other than 3x3x3 without bias) or -ENOMEM, with a message.
 */
int vox_filter_wire_slab(const struct vox_filter_wire *w, uint32_t dx, uint32_t dy, uint32_t dz,
			 const uint8_t *src, uint32_t src_z0, uint32_t src_z1, uint32_t z0,
			 uint32_t z1, const struct vox_voi *voi, uint8_t *dst,
			 struct vox_err *err);

/* vox_filter_volume() with wire parameters. */
int vox_filter_wire_volume(const struct vox_filter_wire *w, struct vox_volume *v,
			   const struct vox_voi *voi, struct vox_err *err);

#endif
