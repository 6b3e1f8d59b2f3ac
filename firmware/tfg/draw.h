/*
 * draw.h - drawing on the display's video memory: lines, boxes, circles,
 * polygons, filled areas and text.  Every function draws colour indices
 * into the memory (display.h) and marks what it changed as damaged; nothing
 * is shown until the display presents.
 *
 * Coordinates are pixels, (0, 0) top left, x to the right, y down.
 *
 * Two rules for what lies outside the screen:
 *   - geometric figures (lines, circles, polygons) are clipped: their pixels
 *     outside the screen are dropped, the rest are exactly the pixels of the
 *     whole figure.  Their coordinates must lie within +-VOX_DRAW_COORD_MAX
 *     (-ERANGE otherwise, so no figure costs more than ~64 k steps).
 *   - rectangles and text (boxes, fills, strings) must lie wholly on the
 *     screen: -ERANGE with a message giving the rectangle and the screen.
 * A zero size (a box 0 wide, a polygon of 0 points) is -EINVAL.  On an
 * error nothing is drawn.
 *
 * Text: each byte is one VOX_DRAW_CELL x VOX_DRAW_CELL cell (the seed's
 * 16x16) showing the display's font (font.h) scaled to the cell by nearest
 * pixel: cell pixel (cx, cy) is glyph bit (cx * fw / cell, cy * fh / cell).
 * With the 8x16 console fonts that doubles every glyph column exactly.
 * Foreground bits get @fg, the rest of the cell @bg.
 */
#ifndef VOX_TFG_DRAW_H
#define VOX_TFG_DRAW_H

#include <stddef.h>
#include <stdint.h>

#include "common/error.h"
#include "tfg/display.h"

#define VOX_DRAW_COORD_MAX 32767
#define VOX_DRAW_CELL 16u
#define VOX_DRAW_POINTS_MAX 256u

struct vox_point {
	int32_t x, y;
};

/*
 * Bresenham line from (@x0, @y0) to (@x1, @y1), both ends included; clipped.
 * One pixel per step along the major axis, the one nearest the true line;
 * where the line passes exactly half-way between two, the one nearer the
 * end point (so a line and its reverse may differ in such ties).
 */
int vox_draw_line(struct vox_display *d, int32_t x0, int32_t y0, int32_t x1, int32_t y1,
		  uint8_t colour, struct vox_err *err);

/* A one-pixel outline of the @w x @h rectangle at (@x, @y) (its outermost pixels). */
int vox_draw_box(struct vox_display *d, int32_t x, int32_t y, uint32_t w, uint32_t h,
		 uint8_t colour, struct vox_err *err);

/* Fill the @w x @h rectangle at (@x, @y). */
int vox_draw_fill(struct vox_display *d, int32_t x, int32_t y, uint32_t w, uint32_t h,
		  uint8_t colour, struct vox_err *err);

/*
 * Midpoint circle of radius @r (0..VOX_DRAW_COORD_MAX; 0 is the centre
 * pixel) around (@cx, @cy); clipped.  @filled: every pixel whose row span
 * lies between the outline's pixels too.
 */
int vox_draw_circle(struct vox_display *d, int32_t cx, int32_t cy, uint32_t r, bool filled,
		    uint8_t colour, struct vox_err *err);

/* Closed outline through @n (1..VOX_DRAW_POINTS_MAX) points: Bresenham lines, last to first. */
int vox_draw_polygon(struct vox_display *d, const struct vox_point *pts, unsigned n,
		     uint8_t colour, struct vox_err *err);

/*
 * Fill the polygon through @n (3..VOX_DRAW_POINTS_MAX) points, even-odd
 * rule, sampling pixel centres: pixel (x, y) is filled if (x + 0.5, y + 0.5)
 * is inside (edges on the left and top included, right and bottom not), so
 * polygons sharing an edge never both fill a pixel; clipped.
 */
int vox_draw_fill_polygon(struct vox_display *d, const struct vox_point *pts, unsigned n,
			  uint8_t colour, struct vox_err *err);

/*
 * Flood fill: give every pixel 4-connected to (@x, @y) that has the seed
 * pixel's colour the index @colour (nothing changes if they are equal).
 * The seed must be on the screen (-ERANGE).  -ENOMEM if its span stack
 * cannot grow: then the region may be partly filled (and damaged).
 */
int vox_draw_flood_fill(struct vox_display *d, int32_t x, int32_t y, uint8_t colour,
			struct vox_err *err);

/*
 * tfg.load.string: @len bytes of @text (not NUL-terminated; 0 draws nothing)
 * in cells of VOX_DRAW_CELL * @scale (1..8) pixels from (@x, @y).  The whole
 * string must fit on the screen (-ERANGE names the string's end and the edge).
 */
int vox_draw_string(struct vox_display *d, int32_t x, int32_t y, unsigned scale, uint8_t bg,
		    uint8_t fg, const char *text, size_t len, struct vox_err *err);

#endif
