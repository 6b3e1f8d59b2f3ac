/*
 * png.h - write rendered images as PNG and read PNG images back (libpng 1.6).
 *
 * Pixels are row-major, no padding: pixel (x, y) of a @w x @h image is at
 * [y * w + x] (one channel) or [(y * w + x) * 3 + c] (RGB, c = 0 red,
 * 1 green, 2 blue).  Width and height are 1..VOX_PNG_DIM_MAX.
 *
 * Writers put the file under a temporary name in the same directory (mode
 * 0644) and rename it over @path, so a failed write leaves no partial file
 * and any previous file intact.  They return 0 or a negative errno:
 *   -EINVAL   a dimension is 0 or above VOX_PNG_DIM_MAX, or @pix is NULL
 *   -ENOMEM
 *   -ENOSPC/-EACCES/... from creating, writing or renaming the file
 *   -EPROTO   libpng refused (the message carries its words)
 *
 * libpng never prints: its errors and warnings go to @err (msg / warn).
 * All functions are reentrant (no state is shared between calls).
 */
#ifndef VOX_PNG_H
#define VOX_PNG_H

#include <stdint.h>

#include "error.h"
#include "lut.h"

/* Largest width or height accepted, either way; also bounds the buffer that a read allocates. */
#define VOX_PNG_DIM_MAX 16384u

/* Write the @w x @h 8-bit image @pix as an 8-bit greyscale PNG. */
int vox_png_write_grey(const char *path, const uint8_t *pix, uint32_t w, uint32_t h,
		       struct vox_err *err);

/* Write the @w x @h RGB image @pix (3 bytes a pixel, red first) as an 8-bit RGB PNG. */
int vox_png_write_rgb(const char *path, const uint8_t *pix, uint32_t w, uint32_t h,
		      struct vox_err *err);

/*
 * Write the @w x @h 8-bit image @pix shown through @lut: an 8-bit greyscale
 * PNG if the table is the identity grey (vox_lut_is_grey) or @lut is NULL,
 * else an 8-bit RGB PNG of (lut->r[v], lut->g[v], lut->b[v]) per pixel.
 */
int vox_png_write_lut(const char *path, const uint8_t *pix, uint32_t w, uint32_t h,
		      const struct vox_lut *lut, struct vox_err *err);

/*
 * The region in its colour (docs/geometry.md "The region in its colour"):
 * as vox_png_write_lut, but always RGB, and the pixels whose @mark (w*h
 * bytes) is non-zero show @colour shaded by their value instead of the
 * LUT's colour (vox_png_mark_rgb).  @lut NULL: grey.
 */
int vox_png_write_marked(const char *path, const uint8_t *pix, uint32_t w, uint32_t h,
			 const struct vox_lut *lut, const uint8_t *mark, const uint8_t colour[3],
			 struct vox_err *err);

/* A marked pixel of value @v: channel c = round(colour[c] * (128 + v/2) / 255). */
void vox_png_mark_rgb(uint8_t v, const uint8_t colour[3], uint8_t rgb[3]);

/*
 * Read the PNG @path.  Accepted: 8-bit greyscale (*@channels = 1) and 8-bit
 * RGB (*@channels = 3), interlaced or not; ancillary chunks are ignored.
 * On success returns 0 and sets *@pix to a new buffer of w * h * channels
 * bytes (caller frees with vox_free), *@w, *@h and *@channels.  On failure
 * the outputs are untouched and a negative errno is returned with a message
 * naming the file:
 *   -ENOENT/-EACCES/... the file cannot be opened or read
 *   -EPROTO   not a PNG, truncated, or corrupt (CRC, zlib, chunk errors)
 *   -EINVAL   a PNG of another kind (palette, alpha, 1/2/4/16-bit) or a
 *             dimension above VOX_PNG_DIM_MAX (rejected before allocating)
 *   -ENOMEM
 */
int vox_png_read(const char *path, uint8_t **pix, uint32_t *w, uint32_t *h,
		 unsigned *channels, struct vox_err *err);

#endif
