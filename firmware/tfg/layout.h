/*
 * layout.h - the display's fixed screen layout (drawn in docs/display.md)
 * and what goes in it: the rendered image or loaded slice, the parameter
 * lines, the axis cross, the histogram plot, the grey reference bar, the
 * logo, the message line and the test pattern.
 *
 * The layout is laid out for a VOX_TFG_SCREEN_W x VOX_TFG_SCREEN_H screen
 * (QEMU virtio-gpu's 1280x800); on a larger screen it sits at the top left.
 * Anything that needs a layout area on a screen too small for it is refused
 * with -ERANGE naming the screen and the layout's size.  The test pattern
 * and the explicitly placed figures (boxes, bars with a given rectangle) work
 * on any screen.
 *
 * Colours: layout items draw text and figures in VOX_TFG_FG on VOX_TFG_BG
 * (indices, shown through the active table).
 *
 * Errors follow draw.h: -EINVAL for a bad value (zero size, mode or LUT out
 * of range, descriptor not NUL-terminated), -ERANGE for something that does
 * not fit, -ENODATA when nothing was placed to read back, -ENOMEM.
 */
#ifndef VOX_TFG_LAYOUT_H
#define VOX_TFG_LAYOUT_H

#include <stddef.h>
#include <stdint.h>

#include "common/error.h"
#include "tfg/display.h"

#define VOX_TFG_SCREEN_W 1280u
#define VOX_TFG_SCREEN_H 800u

/* The image area: rendered images and the slices shown while loading. */
#define VOX_TFG_IMAGE_X 16u
#define VOX_TFG_IMAGE_Y 16u
#define VOX_TFG_IMAGE_W 768u
#define VOX_TFG_IMAGE_H 768u

/* The right-hand panel: logo, parameter lines, axis cross, histogram, grey bar. */
#define VOX_TFG_PANEL_X 800u
#define VOX_TFG_PANEL_W 480u   /* 30 text cells */
#define VOX_TFG_LOGO_Y 16u
#define VOX_TFG_LOGO_H 64u
#define VOX_TFG_PARAMS_Y 96u
#define VOX_TFG_PARAMS_LINES 8u   /* 16 px each: y 96..223 */
#define VOX_TFG_AXES_X 800u
#define VOX_TFG_AXES_Y 240u
#define VOX_TFG_AXES_SIZE 160u    /* square; the cross is centred in it */
#define VOX_TFG_AXES_LEN 56u      /* a unit axis in the screen plane is this many pixels */
#define VOX_TFG_HIST_X 800u
#define VOX_TFG_HIST_Y 416u
#define VOX_TFG_HIST_W 256u       /* one column per bin */
#define VOX_TFG_HIST_H 256u       /* the largest bin is 255 px tall, standing on the bottom row */
#define VOX_TFG_BAR_X 800u
#define VOX_TFG_BAR_Y 688u
#define VOX_TFG_BAR_W 256u        /* column i shows index i */
#define VOX_TFG_BAR_H 32u

/* The message line: the bottom text row, the whole width (80 cells). */
#define VOX_TFG_MSG_X 0u
#define VOX_TFG_MSG_Y 784u
#define VOX_TFG_MSG_W 1280u

#define VOX_TFG_FG 255u
#define VOX_TFG_BG 0u

#define VOX_TFG_DESC_MAX 64u

/* The parameters the root shows (drawn by vox_tfg_draw_params; a v2 protocol message). */
struct vox_tfg_params {
	int32_t angle_cdeg[3];   /* rotation about x, y, z in hundredths of a degree */
	uint8_t mode;            /* enum vox_mode (common/geometry.h) */
	uint8_t threshold;
	uint8_t lut;             /* LUT in use, 0..3 */
	uint32_t zcut;
	int16_t axis[3][3];      /* object axis a (x, y, z) in view space, unit = 16384:
				    [a][0] screen right, [a][1] screen down, [a][2] towards the viewer */
	char desc[65];           /* descriptor (dataset name), NUL-terminated, <= 64 bytes */
};

#define VOX_TFG_AXIS_ONE 16384

/*
 * Fill @p->axis from @p->angle_cdeg with the renderer's rotation
 * (vox_rotation, common/geometry.h): object axis a is column a of R, whose
 * rows are view x (right), view y (down) and view z (away from the viewer),
 * so [a][2] = -R[2][a].  Rounded to the nearest 1/16384.
 */
void vox_tfg_params_axes(struct vox_tfg_params *p);

/*
 * Draw the parameter lines (angles in degrees with two decimals, mode name,
 * threshold, z-cut, LUT, descriptor wrapped over up to three lines) in
 * their area and the axis cross in its own (vox_tfg_draw_axes), clearing
 * both first.  -EINVAL for a mode >= VOX_MODE_COUNT, a LUT > 3, a
 * descriptor without a NUL in its 65 bytes.
 */
int vox_tfg_draw_params(struct vox_display *d, const struct vox_tfg_params *p,
			struct vox_err *err);

/*
 * The 3D axis cross: from the centre of the axes area a line per object
 * axis to (axis[a][0], axis[a][1]) * VOX_TFG_AXES_LEN / 16384, and at its tip
 * the axis letter, upper case ('X') if the axis points towards the viewer
 * (axis[a][2] > 0), lower case ('x') otherwise.
 */
int vox_tfg_draw_axes(struct vox_display *d, const int16_t axis[3][3], struct vox_err *err);

/*
 * Where a @w x @h image goes: centred in the image area, at
 * (IMAGE_X + (IMAGE_W - w) / 2, IMAGE_Y + (IMAGE_H - h) / 2).  -EINVAL for a
 * zero size, -ERANGE for an image larger than the area (the message names
 * both sizes).
 */
int vox_tfg_place(uint32_t w, uint32_t h, struct vox_rect *out, struct vox_err *err);

/*
 * tfg.load.image: rows @row0 .. @row0 + @nrows - 1 of a @w x @h image
 * (@data: nrows * w bytes) at the image's place.  A band with @row0 == 0 of
 * an image whose size differs from the last one placed clears the image
 * area to VOX_TFG_BG first.  -ERANGE for rows beyond the image's @h or an
 * image too big; -EINVAL for @nrows == 0.  Records the image's rectangle
 * (vox_display_image_rect).
 */
int vox_tfg_load_image(struct vox_display *d, uint32_t w, uint32_t h, uint32_t row0,
		       uint32_t nrows, const uint8_t *data, struct vox_err *err);

/*
 * tfg.load.image.rgb (v2): the same for a colour image (@rgb: nrows * w * 3
 * bytes), shown through the display's direct-colour layer (display.h), not
 * a table; a grey image or slice placed later ends the layer.
 */
int vox_tfg_load_image_rgb(struct vox_display *d, uint32_t w, uint32_t h, uint32_t row0,
			   uint32_t nrows, const uint8_t *rgb, struct vox_err *err);

/* tfg.load.slice: the @dx x @dy slice @data, placed like a whole image. */
int vox_tfg_load_slice(struct vox_display *d, uint32_t dx, uint32_t dy, const uint8_t *data,
		       struct vox_err *err);

/*
 * tfg.send.image / tfg.send.slice: the pixels now in the rectangle of the
 * last image or slice placed.  On success *@pix is a new buffer of *@w * *@h
 * bytes (caller frees with vox_free).  -ENODATA if nothing was placed yet.
 */
int vox_tfg_read_image(const struct vox_display *d, uint8_t **pix, uint32_t *w, uint32_t *h,
		       struct vox_err *err);

/*
 * tfg.load.histogram: the 256 @bins plotted in the histogram area (cleared
 * first), bin i as column HIST_X + i standing on the area's bottom row,
 * bins[i] * 255 / max(bins) pixels tall (rounded down), so the largest bin
 * is 255 px; all-zero bins plot nothing.
 */
int vox_tfg_draw_histogram(struct vox_display *d, const uint64_t bins[256], struct vox_err *err);

/*
 * tfg.grey.ref.bar: a horizontal ramp filling the @w x @h rectangle at
 * (@x, @y), column i showing index i * 255 / (w - 1) (w == 1: 0).  A
 * rectangle of 0 x 0 means the layout's grey bar (column i shows i).
 */
int vox_tfg_grey_bar(struct vox_display *d, int32_t x, int32_t y, uint32_t w, uint32_t h,
		     struct vox_err *err);

/*
 * tfg.slice.border: a one-pixel outline of the rectangle given; 0 x 0 means
 * the rectangle just outside the last image or slice placed (-ENODATA if
 * none).
 */
int vox_tfg_slice_border(struct vox_display *d, int32_t x, int32_t y, uint32_t w, uint32_t h,
			 uint8_t colour, struct vox_err *err);

/*
 * tfg.test.pattern: the whole screen: black, a grid of VOX_TFG_FG lines
 * every 64 px plus the last row and column, a band of 16 grey steps
 * (0, 17, ..., 255) across the width over the screen's rows 2/5..3/5 and a
 * band of 8 colour bars (indices 0, 36, 72, ..., 252) over rows 3/5..4/5.
 * Needs a screen of at least 16 x 5.
 */
int vox_tfg_test_pattern(struct vox_display *d, struct vox_err *err);

/* tfg.logo: the logo (a wire cube and "voxproc") in its area, cleared first. */
int vox_tfg_draw_logo(struct vox_display *d, struct vox_err *err);

/*
 * The message line: @len bytes of @text in VOX_TFG_FG on VOX_TFG_BG, the
 * line cleared first; text beyond the line's 80 cells is cut off (the line
 * is a status line, not an error).
 */
int vox_tfg_draw_message(struct vox_display *d, const char *text, size_t len,
			 struct vox_err *err);

#endif
