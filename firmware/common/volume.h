/*
 * volume.h - 8-bit voxel volumes: two voxel sets, dimensions, row summary.
 *
 * Layout: x is the fastest index, then y, then z (slice):
 *   voxel (x, y, z) is at [(z * dy + y) * dx + x].
 * Every dimension is 1..VOX_DIM_MAX and the voxel count at most
 * VOX_VOXELS_MAX (the same limit on every architecture); both are checked
 * before any allocation.
 *
 * Two sets, as in the seed: .src holds the volume as loaded, .dst the
 * processed one.  Loading writes both; rendering reads .dst.  Code that
 * changes .dst calls vox_volume_dst_changed() so the row summary that the
 * renderer's empty-space skip relies on stays true (and shear-warp's kept
 * run-length encodings are dropped).
 *
 * Files and specs are not kept here: nrrd.h and rawvol.h read and write
 * the formats, dataset.h turns a spec string into a volume and back,
 * phantom.h builds the built-in datasets.
 *
 * Threading: the functions are reentrant; a volume needs outside locking
 * only if one thread changes it while another reads it.
 */
#ifndef VOX_VOLUME_H
#define VOX_VOLUME_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "error.h"

#define VOX_DIM_MAX 4096u
#define VOX_VOXELS_MAX (1u << 30)  /* 1 GiB per voxel set */

/*
 * Summary of one row (fixed y, z) of .dst: the half-open x range [lo, hi)
 * outside which every voxel is 0 (lo == hi == 0 for an all-zero row), and
 * the largest value in the row.  The renderer skips a row whose max is at
 * or below the threshold and walks only [lo, hi) of the others.
 */
struct vox_rowspan {
	uint16_t lo, hi;
	uint8_t max;
};

/*
 * Shear-warp's run-length encoding of .dst for one principal axis
 * (node/shearwarp.c builds and reads it; kept here so it lives and dies
 * with the voxels): the runs [x0, x1) of voxels above @threshold along
 * axis i of every row (slice s, row r) of the box [lo, hi), row (s, r) at
 * off[(s - lo[k]) * (hi[j] - lo[j]) + r - lo[j]].  @dst is the .dst it was
 * made from; off NULL: none kept.
 */
struct vox_volume_runs {
	const uint8_t *dst;
	int32_t zbase;          /* .dst's first global slice */
	int k;                  /* principal axis (i, j follow from it) */
	uint8_t threshold;
	int32_t lo[3], hi[3];
	uint32_t *off;          /* rows + 1 offsets into runs */
	uint32_t *runs;         /* pairs [x0, x1) */
};

/* Length of a unit name ("mm", "micron"), with its NUL. */
#define VOX_UNIT_LEN 16

struct vox_volume {
	uint32_t dx, dy, dz;
	/*
	 * Voxel size along x, y, z in .unit ("" = unknown unit); 1,1,1 from
	 * vox_volume_new.  Loading resamples to cubic voxels (dataset.h), so a
	 * loaded volume has three equal spacings; writers store them.
	 */
	double spacing[3];
	char unit[VOX_UNIT_LEN];
	uint8_t *src;               /* dx*dy*dz voxels as loaded */
	uint8_t *dst;               /* dx*dy*dz voxels, processed; rendered */
	struct vox_rowspan *span;   /* dy*dz entries, row (y, z) at [z*dy + y] */
	/*
	 * Shear-warp's encodings, one per principal axis, dropped by
	 * vox_volume_dst_changed; NULL in a volume not made by
	 * vox_volume_new (a stack copy): then none is kept.  A render fills
	 * them through a const volume, so two renders of one volume at once
	 * need outside locking.
	 */
	struct vox_volume_runs *runs;
};

/* Number of voxels, or 0 if a dimension is out of range or the product exceeds VOX_VOXELS_MAX. */
size_t vox_volume_count(uint64_t dx, uint64_t dy, uint64_t dz);

/*
 * Check dimensions; on failure return -EINVAL (a dimension is 0 or above
 * VOX_DIM_MAX) or -EOVERFLOW (product above VOX_VOXELS_MAX), with a message
 * naming @what (NULL: "volume") and the sizes.
 */
int vox_volume_check_dims(uint64_t dx, uint64_t dy, uint64_t dz, const char *what,
			  struct vox_err *err);

/*
 * New zero-filled volume (src, dst and span allocated; spacing 1,1,1, no
 * unit).  Returns NULL with
 * errno EINVAL/EOVERFLOW for bad dimensions or ENOMEM.  Caller frees with
 * vox_volume_free().
 */
struct vox_volume *vox_volume_new(uint32_t dx, uint32_t dy, uint32_t dz);

/* Copy the spacing and unit of @from to @to. */
void vox_volume_copy_spacing(struct vox_volume *to, const struct vox_volume *from);

/* Free @v and its sets; NULL is a no-op. */
void vox_volume_free(struct vox_volume *v);

/*
 * Recompute the row summary of .dst (after any change to .dst); O(voxels).
 * Drops the kept run-length encodings (.runs).
 */
void vox_volume_dst_changed(struct vox_volume *v);

/*
 * The seed's pe.reload.orig (src -> dst, then the row summary is rebuilt)
 * and pe.result.as.orig (dst -> src).
 */
void vox_volume_reload_orig(struct vox_volume *v);
void vox_volume_result_as_orig(struct vox_volume *v);

/* Voxel pointer helpers. */
static inline uint8_t *vox_volume_dst_at(const struct vox_volume *v, uint32_t x,
					 uint32_t y, uint32_t z)
{
	return v->dst + ((size_t)z * v->dy + y) * v->dx + x;
}

#endif
