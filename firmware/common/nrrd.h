/*
 * nrrd.h - NRRD volume files (https://teem.sourceforge.net/nrrd/format.html),
 * the self-describing default format.
 *
 * Read: dimension 3; types uchar, signed char, short, ushort, int, uint,
 * float, double (every spelling the format allows); encoding raw or gzip
 * ("gz"); endian little or big (required for types wider than a byte); the
 * data attached after the blank line or detached ("data file: NAME", a
 * .nhdr header: NAME beside the header unless absolute); "byte skip" N or
 * -1 for raw data; "line skip: 0".  Voxel size from "spacings" or the
 * lengths of "space directions", its unit from "units"/"space units"; with
 * "space" and "space directions" the direction each of our axes points to
 * is stated in the grid's orient.  Header lines are at most 1024 bytes, the
 * header at most 64 KiB.  Kinds, labels, comments and key:=value pairs are
 * accepted and ignored.
 *
 * Written: NRRD0004, type uchar, "spacings" and "units" from the volume,
 * the data raw or gzip-encoded, attached.
 *
 * Threading: reentrant.
 */
#ifndef VOX_NRRD_H
#define VOX_NRRD_H

#include <stdbool.h>

#include "error.h"
#include "grid.h"
#include "volume.h"

/*
 * Read @path into the empty grid *@g (vox_grid_init; caller releases it with
 * vox_grid_release).  On failure @g holds no samples, and a negative errno
 * is returned with a message naming the file:
 *   -ENOENT/-EACCES/-EISDIR/... the header or data file cannot be opened or read
 *   -EINVAL   impossible dimensions, not an NRRD file, an unsupported NRRD
 *             version (above 5), type, dimension, encoding, data file list or
 *             line skip, a field given twice, a missing required field (type,
 *             dimension, sizes, encoding; endian for wide types), bad spacings
 *   -EOVERFLOW more samples than VOX_VOXELS_MAX or bytes than VOX_GRID_BYTES_MAX
 *   -EPROTO   malformed or truncated header, data of the wrong size, bad
 *             gzip data (see rawvol.h)
 *   -ENOMEM
 * Sizes are checked against the file before allocating.
 */
int vox_nrrd_read(const char *path, struct vox_grid *g, struct vox_err *err);

/*
 * Write .dst of @v to @path as NRRD0004 with its spacing and unit, the data
 * raw or @gzip-encoded, through a sink (sink.h: a file appears whole or not
 * at all; "-" is standard output).  Returns 0 or a negative errno (-EINVAL
 * for a volume with bad dimensions, -ENOMEM, or that of the failing system
 * call) with a message naming the file.
 */
int vox_nrrd_save(const struct vox_volume *v, const char *path, bool gzip, struct vox_err *err);

/*
 * The samples of @g as they are (any type, this machine's byte order,
 * written little-endian), with @spacing and @unit: vox_nrrd_save for the
 * original values a window made the voxels from.  The scaling of @g is not
 * written (NRRD has none): the caller gives values (dataset.h).
 */
int vox_nrrd_save_grid(const struct vox_grid *g, const double spacing[3], const char *unit,
		       const char *path, bool gzip, struct vox_err *err);

#endif
