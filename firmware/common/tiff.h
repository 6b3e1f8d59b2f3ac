/*
 * tiff.h - multi-page TIFF stacks through libtiff (as ImageJ/Fiji, tifffile
 * and most microscopes write them): one page per slice.
 *
 * Read: every page grey (one sample per pixel, min-is-black or -white),
 * 8, 16 or 32-bit unsigned or signed integers or 32/64-bit floats, in strips
 * or tiles, any compression libtiff decodes; all pages the same size and
 * kind.  Voxel size: x and y from XResolution/YResolution (pixels per unit:
 * ResolutionUnit inch or centimetre gives millimetres; none takes ImageJ's
 * unit=), z from ImageJ's ImageDescription "spacing="; an ImageJ hyperstack
 * of several channels or frames is refused.  Sizes are checked against the
 * strip and tile byte counts before allocating (raw data must be all there,
 * compressed data can expand at most 4096:1).
 *
 * Written: an 8-bit page per slice, uncompressed, with ImageJ's
 * ImageDescription (images=, slices=, unit=, spacing=) and resolution
 * tags, so Fiji opens the stack with the volume's voxel size.
 *
 * libtiff never prints: its messages go to @err.  Threading: reentrant.
 */
#ifndef VOX_TIFF_H
#define VOX_TIFF_H

#include <stdint.h>

#include "error.h"
#include "grid.h"
#include "lut.h"
#include "volume.h"

/*
 * Read the TIFF @path into the empty grid *@g (vox_grid_init; release with
 * vox_grid_release).  On failure @g holds no samples and a negative errno
 * comes with a message naming the file:
 *   -ENOENT/-EACCES/...  cannot open
 *   -EPROTO   not a TIFF, truncated or corrupt (libtiff's words), byte counts
 *             too small for the sizes claimed
 *   -EINVAL   pages of another kind (colour, palette, 1/4/12-bit, planar),
 *             pages of different sizes, a hyperstack, too many pages
 *   -EOVERFLOW more samples than the limits (grid.h)
 *   -ENOMEM
 */
int vox_tiff_read(const char *path, struct vox_grid *g, struct vox_err *err);

/*
 * Write .dst of @v to @path as an 8-bit multi-page TIFF with ImageJ's voxel
 * size ("-": standard output).  The file appears whole or not at all.
 * Returns 0 or a negative errno (-EINVAL bad dimensions, -ENOMEM, -EIO from
 * libtiff, or that of the failing system call) with a message naming it.
 */
int vox_tiff_save(const struct vox_volume *v, const char *path, struct vox_err *err);

/*
 * The samples of @g as they are (8/16/32-bit integers, signed or not, or
 * float: SampleFormat says which), one page a slice, with @spacing and @unit
 * as vox_tiff_save writes them: the original values a window made the
 * voxels from.  The scaling of @g is not written (the caller gives values).
 */
int vox_tiff_save_grid(const struct vox_grid *g, const double spacing[3], const char *unit,
		       const char *path, struct vox_err *err);

/*
 * A multi-page TIFF of rendered images (a voxrender --frames turntable as
 * one file), built in memory page by page and written whole.
 */
struct vox_tiff_pages;

/* An empty page list; NULL with errno ENOMEM.  Free with vox_tiff_pages_free. */
struct vox_tiff_pages *vox_tiff_pages_new(void);

/*
 * Append the @w x @h 8-bit image @pix shown through @lut: an 8-bit grey page
 * if @lut is NULL or the identity grey, else an RGB page.  Returns 0 or
 * -EINVAL (bad size), -ENOMEM, -EIO (libtiff) with a message.
 */
int vox_tiff_pages_add(struct vox_tiff_pages *t, const uint8_t *pix, uint32_t w, uint32_t h,
		       const struct vox_lut *lut, struct vox_err *err);

/*
 * Write the pages to @path (whole or not at all; "-": standard output).
 * Returns 0 or a negative errno with a message naming @path; -EINVAL if no
 * page was added.  @t is freed either way.
 */
int vox_tiff_pages_save(struct vox_tiff_pages *t, const char *path, struct vox_err *err);

/* Free @t without writing; NULL is a no-op. */
void vox_tiff_pages_free(struct vox_tiff_pages *t);

#endif
