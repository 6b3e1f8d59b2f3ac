/*
 * nifti.h - NIfTI-1 single files (.nii), plain or gzip-compressed (.nii.gz),
 * the format of MRI and fMRI tools (https://nifti.nimh.nih.gov/nifti-1).
 *
 * Read: either byte order; datatypes uint8, int8, int16, uint16, int32,
 * uint32, float32, float64; dimensions 3 or more (of a 4-D file the first
 * volume, with a warning); the voxel size from pixdim[1..3] in
 * xyzt_units (m, mm, um); scl_slope/scl_inter scale the values (a slope of
 * 0 means none).  Orientation: the sform (if its code is set, else the
 * qform) gives the direction each of our axes (the file's i, j, k, kept as
 * stored) points to in the scanner's RAS+ space, stated in the grid's
 * orient ("x->L y->P z->S (sform)").  A .hdr/.img pair ("ni1") is refused.
 *
 * Written: uint8 voxels, pixdim and units from the volume, an sform of the
 * voxel size (code 2, aligned), vox_offset 352; .nii.gz as gzip.
 *
 * Threading: reentrant.
 */
#ifndef VOX_NIFTI_H
#define VOX_NIFTI_H

#include <stdbool.h>

#include "error.h"
#include "grid.h"
#include "volume.h"

/* Size of the NIfTI-1 header, and where a single file's data may start. */
#define VOX_NIFTI_HDR 348
#define VOX_NIFTI_OFFSET_MIN 352

/*
 * Read the NIfTI-1 file @path into the empty grid *@g (release with
 * vox_grid_release).  On failure @g holds no samples and a negative errno
 * comes with a message naming the file:
 *   -ENOENT/-EACCES/...  cannot open
 *   -EPROTO   not NIfTI-1, truncated header or data, corrupt gzip data,
 *             vox_offset before the end of the header or not whole
 *   -EINVAL   a datatype, a dimension count or a .hdr/.img pair we do not read
 *   -EOVERFLOW more samples than the limits (grid.h)
 *   -ENOMEM
 * Sizes are checked against the file (and, gzip'd, its largest expansion)
 * before allocating.  A 4-D file leaves a warning in @err->warn.
 */
int vox_nifti_read(const char *path, struct vox_grid *g, struct vox_err *err);

/*
 * Write .dst of @v to @path as NIfTI-1, gzip-compressed if @gzip ("-":
 * standard output).  The file appears whole or not at all.  Returns 0 or a
 * negative errno with a message naming the file.
 */
int vox_nifti_save(const struct vox_volume *v, const char *path, bool gzip, struct vox_err *err);

/*
 * The samples of @g as they are (any type), its slope and intercept as
 * scl_slope/scl_inter, with @spacing and @unit: vox_nifti_save for the
 * original values a window made the voxels from.
 */
int vox_nifti_save_grid(const struct vox_grid *g, const double spacing[3], const char *unit,
			const char *path, bool gzip, struct vox_err *err);

#endif
