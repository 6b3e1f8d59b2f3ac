/*
 * dicom.h - a DICOM series as one volume (dicom:DIR, dicom:GLOB, a folder,
 * or one file of the series, in dataset.h).
 *
 * The files: DIR's files that carry the DICOM magic ("DICM" at offset 128),
 * a glob(3) pattern's matches (each must be DICOM), or, given one file, the
 * DICOM files beside it with its SeriesInstanceUID.  A folder must hold one
 * series (several: -EINVAL naming how many; name one of its files instead).
 *
 * Each file is one grey slice (one frame, one sample, 8 or 16 bits
 * allocated, signed or unsigned, bits stored masked and sign-extended).  The
 * slices are ordered by ImagePositionPatient projected on the slice normal
 * (the cross product of ImageOrientationPatient's row and column
 * directions), never by file name; the spacing is PixelSpacing in x and y
 * (x between columns, y between rows) and the distance between successive
 * positions in z (SliceThickness is not spacing, so it is not used).  All
 * slices must agree on size, type, orientation and pixel spacing, and their
 * gaps must be equal (within 1 %: a missing slice is an error).
 * RescaleSlope/Intercept become the grid's slope and intercept; a series
 * whose slices are scaled differently becomes float32 values.  The
 * orientation is stated in the patient's directions (L, P, S positive).
 *
 * Reading needs a DICOM library (dicom_file.h); a build without one fails
 * every read with -ENOTSUP and a message saying so.
 *
 * Threading: reentrant.
 */
#ifndef VOX_DICOM_H
#define VOX_DICOM_H

#include <stdbool.h>
#include <stddef.h>

#include "error.h"
#include "grid.h"

/* Most files in one series (the limit of a volume's depth). */
#define VOX_DICOM_FILES_MAX 4096

/* True if @path is a regular file with "DICM" at offset 128. */
bool vox_dicom_is_file(const char *path);

/*
 * Read the series @where names into the empty grid *@g (release with
 * vox_grid_release).  On failure @g holds no samples and a negative errno
 * comes with a message naming the series or the file:
 *   -EISDIR   a folder without DICOM files
 *   -ENOENT   no DICOM file found (a pattern that matches none)
 *   -EINVAL   not DICOM, unreadable, several series, a slice of another
 *             size, type, orientation or pixel spacing than the first,
 *             no position to order by, two slices at one place, unequal
 *             gaps, colour or multi-frame images, bits other than 8/16,
 *             missing pixel data, sizes beyond the volume limits
 *   -ENOTSUP  this build has no DICOM library
 *   -ENOMEM
 */
int vox_dicom_read(const char *where, struct vox_grid *g, struct vox_err *err);

/*
 * One DICOM file held in memory (@len bytes at @buf) as a one-slice grid,
 * with the checks of vox_dicom_read: what the fuzz target drives.
 */
int vox_dicom_read_mem(const void *buf, size_t len, struct vox_grid *g, struct vox_err *err);

#endif
