/*
 * nrrd.h - NRRD volume files with attached data (the self-describing
 * default format; dataset.h picks it for any spec without a "raw:" or
 * "phantom:" prefix).
 *
 * Read: type uchar (or "unsigned char", "uint8", "uint8_t"), dimension 3,
 * encoding raw or gzip ("gz"); endian, kinds, space fields and comments are
 * accepted and ignored.  Header lines are at most 1024 bytes, the header at
 * most 64 KiB.  Written: NRRD0004, the header plain, the data raw or
 * gzip-encoded.
 *
 * Threading: reentrant.
 */
#ifndef VOX_NRRD_H
#define VOX_NRRD_H

#include <stdbool.h>

#include "error.h"
#include "volume.h"

/*
 * Load @path into a new volume (src = dst, row summary built); *@out
 * receives it (caller frees with vox_volume_free).  On failure *@out is
 * untouched, nothing stays allocated, and a negative errno is returned with
 * a message naming the file:
 *   -ENOENT/-EACCES/-EISDIR/... the file cannot be opened or read
 *   -EINVAL   impossible dimensions, not an NRRD file, an unsupported NRRD
 *             version (above 5), type, dimension, encoding, detached data or
 *             non-zero byte/line skip, a field given twice, a missing
 *             required field (type, dimension, sizes, encoding)
 *   -EOVERFLOW dimension product above VOX_VOXELS_MAX
 *   -EPROTO   malformed or truncated header, data of the wrong size, bad
 *             gzip data (see rawvol.h)
 *   -ENOMEM
 * Sizes are checked against the file before allocating.  A warning (spacings
 * or space directions other than unit length, ignored since voxels are
 * treated as cubic) is left in @err->warn.
 */
int vox_nrrd_load(const char *path, struct vox_volume **out, struct vox_err *err);

/*
 * Write .dst of @v to @path as NRRD0004, the data raw or @gzip-encoded,
 * through an outfile (outfile.h: the file appears whole or not at all).
 * Returns 0 or a negative errno (-EINVAL for a volume with bad dimensions,
 * -ENOMEM, or that of the failing system call) with a message naming the file.
 */
int vox_nrrd_save(const struct vox_volume *v, const char *path, bool gzip, struct vox_err *err);

#endif
