/*
 * volume.h - 8-bit voxel volumes: two voxel sets, files, dimensions.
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
 * renderer's empty-space skip relies on stays true.
 *
 * Files (vox_volume_load / vox_volume_save), chosen by the spec string:
 *   raw:WxHxD:PATH       raw bytes, exactly W*H*D of them
 *   raw:WxHxD:PATH.gz    the same, gzip-compressed (exact decompressed length)
 *   PATH                 NRRD with attached data (the self-describing
 *                        default): type uchar, dimension 3, encoding raw or gzip
 *   phantom:NAME[,noise=N][,seed=S]   a built-in dataset (phantom.h)
 *
 * Errors name the file and the problem in @err->msg.  A failed load returns
 * no volume and touches nothing the caller already holds.  @err is never
 * cleared by these functions; they only overwrite .code/.msg or .warn.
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

struct vox_volume {
	uint32_t dx, dy, dz;
	uint8_t *src;               /* dx*dy*dz voxels as loaded */
	uint8_t *dst;               /* dx*dy*dz voxels, processed; rendered */
	struct vox_rowspan *span;   /* dy*dz entries, row (y, z) at [z*dy + y] */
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
 * New zero-filled volume (src, dst and span allocated).  Returns NULL with
 * errno EINVAL/EOVERFLOW for bad dimensions or ENOMEM.  Caller frees with
 * vox_volume_free().
 */
struct vox_volume *vox_volume_new(uint32_t dx, uint32_t dy, uint32_t dz);

/* Free @v and its sets; NULL is a no-op. */
void vox_volume_free(struct vox_volume *v);

/* Recompute the row summary of .dst (after any change to .dst); O(voxels). */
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

/*
 * Load the volume named by @spec (see above) into a new volume whose src and
 * dst both hold the data and whose row summary is built.  On success *@out
 * receives it (caller frees with vox_volume_free) and 0 is returned; on
 * failure *@out is untouched, nothing stays allocated, and a negative errno
 * is returned:
 *   -ENOENT/-EACCES/-EISDIR/... the file cannot be opened or read
 *   -EINVAL   bad spec, impossible dimensions, not an NRRD file, an
 *             unsupported NRRD version (above 5), type, dimension, encoding,
 *             detached data or non-zero byte/line skip, a field given twice,
 *             a missing required field (type, dimension, sizes, encoding)
 *   -EOVERFLOW dimension product above VOX_VOXELS_MAX
 *   -EPROTO   size mismatch, malformed or truncated NRRD header (lines are
 *             at most 1024 bytes, the header at most 64 KiB), truncated or
 *             corrupt gzip data, a decompressed length other than W*H*D,
 *             bytes after the gzip stream (concatenated gzip members are
 *             fine)
 *   -ENOMEM
 * Sizes are checked against the file before allocating, so a header that
 * claims more voxels than the file can hold is rejected at no cost.
 * NRRD: type uchar (or "unsigned char", "uint8", "uint8_t"), dimension 3,
 * encoding raw or gzip ("gz"); endian, kinds, space fields and comments are
 * accepted and ignored.  A warning (spacings or space directions other than
 * unit length, which we ignore since voxels are treated as cubic) is left in
 * @err->warn.  "phantom:" errors are those of vox_phantom_new(), plus
 * -EINVAL for a bad option (noise 0..255, seed 0..2^32-1).
 */
int vox_volume_load(const char *spec, struct vox_volume **out, struct vox_err *err);

/*
 * Write .dst of @v.  @spec: "raw:PATH" (dimensions not stored; a ".gz"
 * suffix compresses, and @gzip without that suffix is -EINVAL since a raw
 * load decides by the suffix), or any other PATH: NRRD0004 with the header
 * plain and the data raw, or gzip-encoded when @gzip is set or PATH ends in
 * ".nrrd.gz".  The file is written to PATH.tmp.XXXXXX, fsynced and renamed
 * over PATH (mode 0644), so a failed save leaves any previous file intact and
 * no temporary behind.  Returns 0 or a negative errno (-EINVAL, -ENOMEM, or
 * that of the failing system call) with a message naming the file.
 */
int vox_volume_save(const struct vox_volume *v, const char *spec, bool gzip,
		    struct vox_err *err);

#endif
