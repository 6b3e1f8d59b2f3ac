/*
 * slices.h - a volume as a folder of numbered slice images (slices:DIR or
 * slices:GLOB in dataset.h).
 *
 * DIR: every file in it whose name ends in .png, .pgm, .tif or .tiff (any
 * case); GLOB: the files a glob(3) pattern matches.  Ordered by natural
 * number order (slice2 before slice10: digit runs compare as numbers).
 * Each slice is an 8-bit grey PNG (png.h), a binary PGM (pgm.h) or a
 * one-page grey TIFF (tiff.h); all of one size and sample type.  The voxel
 * size in x and y comes from the first slice's TIFF tags, if any.
 *
 * Threading: reentrant.
 */
#ifndef VOX_SLICES_H
#define VOX_SLICES_H

#include "error.h"
#include "grid.h"

/*
 * Read the slices @where names into the empty grid *@g (release with
 * vox_grid_release).  On failure @g holds no samples and a negative errno
 * comes with a message naming the folder, pattern or slice:
 *   -ENOENT   no slice found (or a folder that does not exist)
 *   -EINVAL   slices of different sizes or types, more than VOX_DIM_MAX
 *             slices, a TIFF slice of several pages, a PNG of another kind
 *   or those of the slice readers; -ENOMEM.
 */
int vox_slices_read(const char *where, struct vox_grid *g, struct vox_err *err);

/* strcmp in natural number order: digit runs compare by value. */
int vox_slices_natcmp(const char *a, const char *b);

#endif
