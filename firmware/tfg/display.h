/*
 * display.h - the display node's video memory: 8-bit indices shown through
 * the active one of four colour tables by a backend (backend.h).
 *
 * The memory is width x height bytes, row-major, no padding (pixel (x, y)
 * at [y * width + x]); its size is the backend's screen (png: WxH, default
 * 1280x800; fbdev: the device's visible resolution).  Drawing (draw.h,
 * layout.h) writes the memory and marks the rectangle it changed as damaged;
 * vox_display_present shows the damage, vox_display_flush also makes it
 * permanent (the png backend writes its file).  LUT changes are shown at
 * once: selecting or loading the active table re-maps the whole screen
 * without any image being sent again.
 *
 * The four tables start as the built-in ones (vox_lut_builtin 0..3), table 0
 * active.  The display also holds the font its text uses (font.h; the
 * built-in one until vox_display_set_font) and the rectangle of the last
 * image or slice placed on it (layout.h), for reading it back.
 *
 * Errors: actions return 0 or a negative errno with a message in @err:
 *   -EINVAL  a LUT number above 3, a zero size
 *   -ERANGE  a rectangle outside the screen
 *   others   from the backend (a failed PNG write)
 * A display is used by one thread at a time.
 */
#ifndef VOX_TFG_DISPLAY_H
#define VOX_TFG_DISPLAY_H

#include <stdbool.h>
#include <stdint.h>

#include "common/error.h"
#include "common/lut.h"
#include "tfg/backend.h"
#include "tfg/font.h"

#define VOX_DISPLAY_LUTS 4u

struct vox_display;

/* A rectangle of the screen; w == 0 or h == 0 is empty. */
struct vox_rect {
	uint32_t x, y, w, h;
};

/*
 * A display on @be, which it owns from now on (closed here on failure too).
 * The memory starts at 0 and is shown once through table 0.  NULL with
 * errno set (ENOMEM, or the backend's error) and a message.  @be NULL (as a
 * failed backend constructor returns, so calls can nest:
 * vox_display_new(vox_fb_attach(...), err)) returns NULL and leaves errno
 * and @err as that constructor set them.
 */
struct vox_display *vox_display_new(struct vox_backend *be, struct vox_err *err);

/* vox_display_new on vox_backend_open(@spec). */
struct vox_display *vox_display_open(const char *spec, struct vox_err *err);

/*
 * Flush (present + backend flush: the png backend writes its file) and free
 * @d with its backend and font.  Returns 0 or the flush's negative errno;
 * @d is freed either way.  NULL: returns 0.
 */
int vox_display_close(struct vox_display *d, struct vox_err *err);

uint32_t vox_display_width(const struct vox_display *d);
uint32_t vox_display_height(const struct vox_display *d);
const char *vox_display_backend_name(const struct vox_display *d);

/* The video memory (width * height bytes, owned by @d) for drawing code; mark what you change. */
uint8_t *vox_display_mem(struct vox_display *d);
const uint8_t *vox_display_cmem(const struct vox_display *d);

/* Add the rectangle (@x, @y, @w, @h), clipped to the screen, to the damage. */
void vox_display_damage(struct vox_display *d, uint32_t x, uint32_t y, uint32_t w, uint32_t h);

/* The damage not yet presented (w == 0 if none). */
struct vox_rect vox_display_damaged(const struct vox_display *d);

/* Show the damage through the active table and clear it. */
int vox_display_present(struct vox_display *d, struct vox_err *err);

/* Present, then the backend's flush (png: the file is written now). */
int vox_display_flush(struct vox_display *d, struct vox_err *err);

/*
 * The direct-colour layer: colour results (alpha mode with a colour
 * transfer function) are shown in their own RGB, not through a table.
 * vox_display_put_rgb writes rows @row0..@row0+@nrows-1 of the @r.w x @r.h
 * image placed at @r (@rgb: nrows * r.w * 3 bytes); a new rectangle starts
 * a new layer (black until its rows come).  The memory under it gets each
 * pixel's luma (Rec. 601), so a read-back or a table shows the grey
 * picture.  Drawing inside the rectangle changes the memory, which the layer
 * covers while it is shown.  -EINVAL for an empty image or band, -ERANGE
 * outside the screen, -ENOMEM.  A grey image or slice, a preset or
 * vox_display_drop_rgb end the layer (its rectangle is shown through the
 * table again).
 */
int vox_display_put_rgb(struct vox_display *d, struct vox_rect r, uint32_t row0, uint32_t nrows,
			const uint8_t *rgb, struct vox_err *err);
void vox_display_drop_rgb(struct vox_display *d);

/* The direct-colour layer's rectangle (w == 0: none). */
struct vox_rect vox_display_rgb_rect(const struct vox_display *d);

/* tfg.mem.preset: fill the whole memory with @colour (damages the screen; ends the colour layer). */
void vox_display_preset(struct vox_display *d, uint8_t colour);

/*
 * tfg.select.lut: make table @n (0..3) active and re-map the whole screen
 * through it at once (any pending damage is shown too).  -EINVAL for @n > 3.
 */
int vox_display_select_lut(struct vox_display *d, unsigned n, struct vox_err *err);

/*
 * tfg.load.lut: replace table @n (0..3) with @lut (8-bit entries; the
 * backend scales them to its depth).  If @n is the active table the screen
 * is re-mapped at once.  -EINVAL for @n > 3.
 */
int vox_display_load_lut(struct vox_display *d, unsigned n, const struct vox_lut *lut,
			 struct vox_err *err);

unsigned vox_display_active_lut(const struct vox_display *d);

/* Table @n (owned by @d, valid until it is loaded again), NULL for @n > 3. */
const struct vox_lut *vox_display_lut(const struct vox_display *d, unsigned n);

/*
 * Copy the rectangle (@x, @y, @w, @h) of the memory to @out (w * h bytes,
 * row-major).  -EINVAL for a zero size, -ERANGE if it is not inside the
 * screen (the message gives the rectangle and the screen size).
 */
int vox_display_read(const struct vox_display *d, uint32_t x, uint32_t y, uint32_t w, uint32_t h,
		     uint8_t *out, struct vox_err *err);

/* The font text is drawn with (never NULL). */
const struct vox_font *vox_display_font(const struct vox_display *d);

/* Use @font (owned by @d from now on) for text; NULL goes back to the built-in font. */
void vox_display_set_font(struct vox_display *d, struct vox_font *font);

/* The rectangle of the last image or slice placed (layout.h); w == 0 if none yet. */
struct vox_rect vox_display_image_rect(const struct vox_display *d);
void vox_display_set_image_rect(struct vox_display *d, struct vox_rect r);

#endif
