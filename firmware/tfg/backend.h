/*
 * backend.h - where the display's video memory is shown: one ops table,
 * two backends (Linux fbdev, PNG file) and the spec that picks one.
 *
 *   fbdev:PATH          a Linux framebuffer device (/dev/fb0), mmap'ed
 *   png:FILE[,WxH]      a PNG file written on request and at close;
 *                       WxH (1..VOX_BACKEND_DIM_MAX each) defaults to 1280x800
 *
 * The display (display.h) owns its backend and calls it from one thread; a
 * backend keeps no pointer to the display's memory between calls.
 *
 * Contract of each operation (all return 0 or a negative errno with a
 * message in @err):
 *   set_lut  make @lut (8-bit entries) the table the next update shows
 *            through, scaled to the device's depth (fbdev: each channel to
 *            its bit length, v * (2^len - 1) / 255 rounded)
 *   update   show the rectangle (x, y, w, h) of the 8-bit memory @mem
 *            (row stride @stride bytes) through the current table; the
 *            rectangle lies inside the backend's width x height.  Where it
 *            meets the direct-colour layer @dc (NULL: none), those pixels
 *            show @dc's RGB instead (fbdev: each channel scaled as the
 *            table's are)
 *   flush    make what was shown permanent: png writes the whole @mem
 *            (width x height) through @lut, and @dc's rectangle in its RGB,
 *            to its file; fbdev does nothing
 *   close    release everything (the PNG is not written here: the display
 *            flushes before it closes)
 */
#ifndef VOX_TFG_BACKEND_H
#define VOX_TFG_BACKEND_H

#include <stdint.h>

#include "common/error.h"
#include "common/lut.h"

#define VOX_BACKEND_DEFAULT_W 1280u  /* QEMU virtio-gpu's framebuffer */
#define VOX_BACKEND_DEFAULT_H 800u
#define VOX_BACKEND_DIM_MAX   8192u
#define VOX_BACKEND_PATH_MAX  4096u

struct vox_backend;
struct fb_var_screeninfo;

/*
 * The display's direct-colour layer (display.h): a rectangle of the screen
 * shown in its own RGB (w * h * 3 bytes, row-major), not through a table.
 */
struct vox_direct {
	uint32_t x, y, w, h;
	const uint8_t *rgb;
};
struct fb_fix_screeninfo;

struct vox_backend_ops {
	const char *name;      /* "fbdev", "png" */
	int (*set_lut)(struct vox_backend *be, const struct vox_lut *lut, struct vox_err *err);
	int (*update)(struct vox_backend *be, const uint8_t *mem, uint32_t stride, uint32_t x,
		      uint32_t y, uint32_t w, uint32_t h, const struct vox_direct *dc,
		      struct vox_err *err);
	int (*flush)(struct vox_backend *be, const uint8_t *mem, const struct vox_lut *lut,
		     const struct vox_direct *dc, struct vox_err *err);
	void (*close)(struct vox_backend *be);
};

/* Every backend starts with this; its private state follows. */
struct vox_backend {
	const struct vox_backend_ops *ops;
	uint32_t width, height;  /* the screen, in pixels */
};

enum vox_backend_kind { VOX_BACKEND_FBDEV, VOX_BACKEND_PNG };

struct vox_backend_spec {
	enum vox_backend_kind kind;
	char path[VOX_BACKEND_PATH_MAX];
	uint32_t w, h;           /* png only */
};

/*
 * Parse @spec ("fbdev:PATH" | "png:FILE[,WxH]").  Returns 0 or -EINVAL with
 * a message naming the spec: an unknown kind, an empty or too long path, a
 * size that is not WxH with both in 1..VOX_BACKEND_DIM_MAX.  A png FILE may
 * hold commas; only a final ",WxH" is taken as the size.
 */
int vox_backend_spec_parse(const char *spec, struct vox_backend_spec *out, struct vox_err *err);

/* Open the backend @spec names.  NULL with errno set and a message (see the openers). */
struct vox_backend *vox_backend_open(const char *spec, struct vox_err *err);

/* Close @be (NULL: no-op). */
void vox_backend_close(struct vox_backend *be);

/*
 * Open the framebuffer device @path and map it.  NULL with errno set and a
 * message naming the path when:
 *   ENOENT/EACCES/...  it cannot be opened
 *   ENOTTY  it is not a framebuffer: a regular file, a directory, a char
 *           device that is not fb (major 29) or refuses FBIOGET_*SCREENINFO
 *   EINVAL  a geometry we cannot drive (see vox_fb_attach)
 *   ENOMEM
 * Opening never writes to the path; nothing replaces a device node.
 */
struct vox_backend *vox_fb_open(const char *path, struct vox_err *err);

/*
 * The fbdev backend drawing on @mem (not owned, at least fix->smem_len
 * bytes) with the geometry @var / @fix, as a mapped device would: the test
 * seam, and what vox_fb_open uses after mmap.  The screen is var->xres x
 * var->yres, pixel (x, y) at byte (yoffset + y) * line_length +
 * (xoffset + x) * bits_per_pixel / 8, channels packed little-endian by
 * var's red/green/blue offset and length.  NULL with errno EINVAL and a
 * message when: bits_per_pixel is not 16, 24 or 32, a channel is longer
 * than 8 bits or outside the pixel, a size is 0 or above
 * VOX_BACKEND_DIM_MAX, line_length is shorter than a visible row, the
 * visible area does not fit in smem_len, or the type is not packed
 * pixels / visual not true or direct colour.
 */
struct vox_backend *vox_fb_attach(void *mem, const struct fb_var_screeninfo *var,
				  const struct fb_fix_screeninfo *fix, struct vox_err *err);

/*
 * The png backend: a @w x @h screen written to @path (RGB through the LUT,
 * greyscale when the LUT is the identity grey: vox_png_write_lut) at every
 * flush.  Nothing is written before the first flush.  NULL with errno
 * EINVAL (a size outside 1..VOX_BACKEND_DIM_MAX, an empty path) or ENOMEM.
 */
struct vox_backend *vox_png_backend_new(const char *path, uint32_t w, uint32_t h,
					struct vox_err *err);

#endif
