/*
 * histogram.h - the seed's global operations: the histogram of the VOI
 * above a threshold, merged by summation up the tree; the tables the root
 * derives (histogram equalisation, gamma); the grey-scale transform of the
 * VOI through a 256-entry table.  docs/filters.md gives the formulas.
 *
 * Slabs: the counting and the transform take a buffer of global slices
 * [z0, z1) (a node's slab, or the whole volume with z0 = 0) and act on the
 * part of the VOI inside it, so per-slab results merge into the
 * whole-volume result exactly.  No halo is needed: both are per voxel.
 *
 * Threading: no shared state; functions only write their outputs.
 */
#ifndef VOX_HISTOGRAM_H
#define VOX_HISTOGRAM_H

#include <stdint.h>

#include "common/error.h"
#include "common/geometry.h"
#include "common/volume.h"

struct vox_histogram {
	uint64_t bin[256];   /* bin[v]: voxels of value v counted */
};

/*
 * Add to @h the voxels of @voi inside global slices [z0, z1) whose value is
 * above @threshold.  @data holds those slices of a dx*dy*dz volume, slice
 * z0 first.  @h is not cleared (zero it first for a fresh count).  Returns
 * 0 or -EINVAL (bad VOI, or [z0, z1) not inside [0, dz)) with a message.
 */
int vox_histogram_count(struct vox_histogram *h, const uint8_t *data, uint32_t dx,
			uint32_t dy, uint32_t dz, uint32_t z0, uint32_t z1,
			const struct vox_voi *voi, uint8_t threshold, struct vox_err *err);

/* The merge: @acc += @part, bin by bin (64-bit bins cannot overflow for VOX_VOXELS_MAX). */
void vox_histogram_merge(struct vox_histogram *acc, const struct vox_histogram *part);

/* Total count over all bins. */
uint64_t vox_histogram_total(const struct vox_histogram *h);

/*
 * Histogram equalisation table for a histogram of values above
 * @threshold: values <= threshold map to themselves; the others spread
 * over threshold+1..255 by their cumulative count, the lowest present
 * value going to threshold+1 and the highest to 255 (docs/filters.md).  An
 * empty histogram, or one with a single present value, gives the identity
 * table.  Bins at or below @threshold are ignored.
 */
void vox_histogram_equalise(const struct vox_histogram *h, uint8_t threshold,
			    uint8_t table[256]);

/*
 * Write @h as text to @path (atomically, outfile.h): a '#' line naming the
 * VOI, the threshold and the total, then 256 lines "V COUNT".  Returns 0
 * or a negative errno naming the file.
 */
int vox_histogram_save(const char *path, const struct vox_histogram *h, const struct vox_voi *voi,
		       unsigned threshold, struct vox_err *err);

/*
 * Gamma table: table[v] = floor(255 (v/255)^gamma + 1/2).  @gamma must be
 * finite and in [0.01, 100] (else -EINVAL with a message).
 */
int vox_histogram_gamma(double gamma, uint8_t table[256], struct vox_err *err);

/*
 * Grey-scale transform of one slab: for the voxels of @voi inside global
 * slices [z0, z1), dst = table[src]; other voxels of @dst are not written.
 * @src and @dst both hold those slices, slice z0 first (they may be the
 * same buffer).  Returns 0 or -EINVAL as vox_histogram_count.
 */
int vox_histogram_transform_slab(const uint8_t *src, uint8_t *dst, uint32_t dx, uint32_t dy,
				 uint32_t dz, uint32_t z0, uint32_t z1,
				 const struct vox_voi *voi, const uint8_t table[256],
				 struct vox_err *err);

/*
 * The same over a whole volume: v->dst = table[v->src] inside @voi (NULL:
 * everything), the rest of v->dst kept, row summary rebuilt.
 */
int vox_histogram_transform(struct vox_volume *v, const struct vox_voi *voi,
			    const uint8_t table[256], struct vox_err *err);

#endif
