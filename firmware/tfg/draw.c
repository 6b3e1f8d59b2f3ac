/*
 * draw.c - figures and text on the video memory.
 *
 * Clipping is per pixel: a figure is walked exactly as if the screen were
 * unbounded and only pixels on it are stored, so a clipped line or circle
 * keeps the very pixels of the whole one.  The coordinate bound
 * (VOX_DRAW_COORD_MAX) keeps that walk short.
 */
#include "tfg/draw.h"

#include "common/alloc.h"
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct canvas {
	struct vox_display *d;
	uint8_t *mem;
	int64_t w, h;
	int64_t x0, y0, x1, y1; /* bounding box of what was stored, x1 < x0 if nothing */
};

static struct canvas canvas_of(struct vox_display *d)
{
	return (struct canvas){ .d = d, .mem = vox_display_mem(d), .w = vox_display_width(d),
				.h = vox_display_height(d), .x0 = INT64_MAX, .y0 = INT64_MAX,
				.x1 = INT64_MIN, .y1 = INT64_MIN };
}

static void plot(struct canvas *c, int64_t x, int64_t y, uint8_t colour)
{
	if (x < 0 || y < 0 || x >= c->w || y >= c->h)
		return;
	c->mem[y * c->w + x] = colour;
	if (x < c->x0)
		c->x0 = x;
	if (x > c->x1)
		c->x1 = x;
	if (y < c->y0)
		c->y0 = y;
	if (y > c->y1)
		c->y1 = y;
}

/* Horizontal run [xa, xb] on row y, clipped. */
static void span(struct canvas *c, int64_t xa, int64_t xb, int64_t y, uint8_t colour)
{
	if (y < 0 || y >= c->h)
		return;
	if (xa < 0)
		xa = 0;
	if (xb >= c->w)
		xb = c->w - 1;
	if (xa > xb)
		return;
	memset(c->mem + y * c->w + xa, colour, (size_t)(xb - xa + 1));
	plot(c, xa, y, colour);
	plot(c, xb, y, colour);
}

static void canvas_done(struct canvas *c)
{
	if (c->x1 >= c->x0)
		vox_display_damage(c->d, (uint32_t)c->x0, (uint32_t)c->y0,
				   (uint32_t)(c->x1 - c->x0 + 1), (uint32_t)(c->y1 - c->y0 + 1));
}

static bool coord_ok(int32_t v)
{
	return v >= -VOX_DRAW_COORD_MAX && v <= VOX_DRAW_COORD_MAX;
}

static int check_coords(const char *what, int32_t x0, int32_t y0, int32_t x1, int32_t y1,
			struct vox_err *err)
{
	if (!coord_ok(x0) || !coord_ok(y0) || !coord_ok(x1) || !coord_ok(y1))
		return vox_err_set(err, -ERANGE, "%s (%d,%d)-(%d,%d): coordinates beyond +-%d", what,
				   x0, y0, x1, y1, VOX_DRAW_COORD_MAX);
	return 0;
}

/* Integer Bresenham for every octant: err tracks dx*|y-yline| - dy*|x-xline| doubled. */
static void bresenham(struct canvas *c, int64_t x0, int64_t y0, int64_t x1, int64_t y1,
		      uint8_t colour)
{
	int64_t dx = llabs(x1 - x0), dy = -llabs(y1 - y0);
	int64_t sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1, e = dx + dy;

	for (;;) {
		plot(c, x0, y0, colour);
		if (x0 == x1 && y0 == y1)
			break;
		int64_t e2 = 2 * e;

		if (e2 >= dy) {
			e += dy;
			x0 += sx;
		}
		if (e2 <= dx) {
			e += dx;
			y0 += sy;
		}
	}
}

int vox_draw_line(struct vox_display *d, int32_t x0, int32_t y0, int32_t x1, int32_t y1,
		  uint8_t colour, struct vox_err *err)
{
	struct canvas c = canvas_of(d);
	int rc = check_coords("line", x0, y0, x1, y1, err);

	if (rc)
		return rc;
	bresenham(&c, x0, y0, x1, y1, colour);
	canvas_done(&c);
	return 0;
}

static int check_rect(const struct vox_display *d, const char *what, int32_t x, int32_t y,
		      uint32_t w, uint32_t h, struct vox_err *err)
{
	uint32_t sw = vox_display_width(d), sh = vox_display_height(d);

	if (w == 0 || h == 0)
		return vox_err_set(err, -EINVAL, "%s %ux%u at (%d,%d): empty", what, w, h, x, y);
	if (x < 0 || y < 0 || (uint32_t)x >= sw || (uint32_t)y >= sh || w > sw - (uint32_t)x ||
	    h > sh - (uint32_t)y)
		return vox_err_set(err, -ERANGE, "%s %ux%u at (%d,%d) is not inside the %ux%u screen",
				   what, w, h, x, y, sw, sh);
	return 0;
}

int vox_draw_fill(struct vox_display *d, int32_t x, int32_t y, uint32_t w, uint32_t h,
		  uint8_t colour, struct vox_err *err)
{
	uint8_t *mem = vox_display_mem(d);
	uint32_t sw = vox_display_width(d);
	int rc = check_rect(d, "fill", x, y, w, h, err);

	if (rc)
		return rc;
	for (uint32_t r = 0; r < h; r++)
		memset(mem + (size_t)((uint32_t)y + r) * sw + (uint32_t)x, colour, w);
	vox_display_damage(d, (uint32_t)x, (uint32_t)y, w, h);
	return 0;
}

int vox_draw_box(struct vox_display *d, int32_t x, int32_t y, uint32_t w, uint32_t h,
		 uint8_t colour, struct vox_err *err)
{
	struct canvas c = canvas_of(d);
	int64_t x1 = (int64_t)x + w - 1, y1 = (int64_t)y + h - 1;
	int rc = check_rect(d, "box", x, y, w, h, err);

	if (rc)
		return rc;
	span(&c, x, x1, y, colour);
	span(&c, x, x1, y1, colour);
	for (int64_t r = y + 1; r < y1; r++) {
		plot(&c, x, r, colour);
		plot(&c, x1, r, colour);
	}
	canvas_done(&c);
	return 0;
}

/* Midpoint circle, one octant walked (x from r down, y from 0 up), mirrored eight ways. */
int vox_draw_circle(struct vox_display *d, int32_t cx, int32_t cy, uint32_t r, bool filled,
		    uint8_t colour, struct vox_err *err)
{
	struct canvas c = canvas_of(d);
	int64_t x = r, y = 0, e = 1 - (int64_t)r;

	if (!coord_ok(cx) || !coord_ok(cy) || r > VOX_DRAW_COORD_MAX)
		return vox_err_set(err, -ERANGE, "circle at (%d,%d) radius %u: beyond +-%d", cx, cy,
				   r, VOX_DRAW_COORD_MAX);
	while (x >= y) {
		if (filled) {
			span(&c, cx - x, cx + x, cy + y, colour);
			span(&c, cx - x, cx + x, cy - y, colour);
			span(&c, cx - y, cx + y, cy + x, colour);
			span(&c, cx - y, cx + y, cy - x, colour);
		} else {
			plot(&c, cx + x, cy + y, colour);
			plot(&c, cx - x, cy + y, colour);
			plot(&c, cx + x, cy - y, colour);
			plot(&c, cx - x, cy - y, colour);
			plot(&c, cx + y, cy + x, colour);
			plot(&c, cx - y, cy + x, colour);
			plot(&c, cx + y, cy - x, colour);
			plot(&c, cx - y, cy - x, colour);
		}
		y++;
		if (e < 0) {
			e += 2 * y + 1;
		} else {
			x--;
			e += 2 * (y - x) + 1;
		}
	}
	canvas_done(&c);
	return 0;
}

static int check_points(const char *what, const struct vox_point *pts, unsigned n, unsigned min,
			struct vox_err *err)
{
	if (n < min || n > VOX_DRAW_POINTS_MAX)
		return vox_err_set(err, -EINVAL, "%s of %u points (%u..%u)", what, n, min,
				   VOX_DRAW_POINTS_MAX);
	for (unsigned i = 0; i < n; i++)
		if (!coord_ok(pts[i].x) || !coord_ok(pts[i].y))
			return vox_err_set(err, -ERANGE, "%s point %u (%d,%d): beyond +-%d", what, i,
					   pts[i].x, pts[i].y, VOX_DRAW_COORD_MAX);
	return 0;
}

int vox_draw_polygon(struct vox_display *d, const struct vox_point *pts, unsigned n,
		     uint8_t colour, struct vox_err *err)
{
	struct canvas c = canvas_of(d);
	int rc = check_points("polygon", pts, n, 1, err);

	if (rc)
		return rc;
	for (unsigned i = 0; i < n; i++) {
		const struct vox_point *a = &pts[i], *b = &pts[(i + 1) % n];

		bresenham(&c, a->x, a->y, b->x, b->y, colour);
	}
	canvas_done(&c);
	return 0;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

/* Scan line @y: crossings of the edges with y + 0.5 (half-open in y), sorted. */
static unsigned crossings(const struct vox_point *pts, unsigned n, int64_t y, double *xs)
{
	double yc = (double)y + 0.5;
	unsigned k = 0;

	for (unsigned i = 0; i < n; i++) {
		const struct vox_point *a = &pts[i], *b = &pts[(i + 1) % n];

		if ((a->y <= yc) == (b->y <= yc))
			continue;
		xs[k++] = a->x + (yc - a->y) * (b->x - a->x) / (double)(b->y - a->y);
	}
	qsort(xs, k, sizeof(*xs), cmp_double);
	return k;
}

int vox_draw_fill_polygon(struct vox_display *d, const struct vox_point *pts, unsigned n,
			  uint8_t colour, struct vox_err *err)
{
	struct canvas c = canvas_of(d);
	double xs[VOX_DRAW_POINTS_MAX];
	int64_t ymin = INT64_MAX, ymax = INT64_MIN;
	int rc = check_points("filled polygon", pts, n, 3, err);

	if (rc)
		return rc;
	for (unsigned i = 0; i < n; i++) {
		ymin = pts[i].y < ymin ? pts[i].y : ymin;
		ymax = pts[i].y > ymax ? pts[i].y : ymax;
	}
	ymin = ymin < 0 ? 0 : ymin;
	ymax = ymax >= c.h ? c.h - 1 : ymax;
	for (int64_t y = ymin; y <= ymax; y++) {
		unsigned k = crossings(pts, n, y, xs);

		/* Pixel x is in [xa, xb) when its centre is: x from ceil(xa - .5) to ceil(xb - .5) - 1. */
		for (unsigned i = 0; i + 1 < k; i += 2) {
			int64_t a = (int64_t)ceil(xs[i] - 0.5);
			int64_t b = (int64_t)ceil(xs[i + 1] - 0.5) - 1;

			span(&c, a, b, y, colour);
		}
	}
	canvas_done(&c);
	return 0;
}

/* A run to look at: row y, columns [x0, x1], found from the row dy above or below. */
struct flood_span {
	int32_t x0, x1, y;
};

struct flood {
	struct flood_span *s;
	size_t n, cap;
};

static int flood_push(struct flood *f, int32_t x0, int32_t x1, int32_t y)
{
	if (f->n == f->cap) {
		size_t cap = f->cap ? f->cap * 2 : 256;
		struct flood_span *ns = vox_realloc(f->s, cap * sizeof(*ns));

		if (!ns)
			return -ENOMEM;
		f->s = ns;
		f->cap = cap;
	}
	f->s[f->n++] = (struct flood_span){ x0, x1, y };
	return 0;
}

/*
 * Scan-line flood fill: take a span, widen it to the whole run of old-colour
 * pixels through it, fill that run and push the rows above and below.  Each
 * pushed span lies on the screen; filled pixels no longer match, so every
 * pixel is filled once and the loop ends.
 */
int vox_draw_flood_fill(struct vox_display *d, int32_t x, int32_t y, uint8_t colour,
			struct vox_err *err)
{
	struct canvas c = canvas_of(d);
	struct flood f = { 0 };
	uint8_t old;
	int rc = 0;

	if (x < 0 || y < 0 || x >= c.w || y >= c.h)
		return vox_err_set(err, -ERANGE, "flood fill at (%d,%d): outside the %lldx%lld screen",
				   x, y, (long long)c.w, (long long)c.h);
	old = c.mem[(int64_t)y * c.w + x];
	if (old == colour)
		return 0;
	rc = flood_push(&f, x, x, y);
	while (!rc && f.n) {
		struct flood_span sp = f.s[--f.n];
		uint8_t *row = c.mem + (int64_t)sp.y * c.w;

		for (int64_t i = sp.x0; i <= sp.x1 && !rc; i++) {
			int64_t a = i, b = i;

			if (row[i] != old)
				continue;
			while (a > 0 && row[a - 1] == old)
				a--;
			while (b + 1 < c.w && row[b + 1] == old)
				b++;
			span(&c, a, b, sp.y, colour);
			if (sp.y > 0)
				rc = flood_push(&f, (int32_t)a, (int32_t)b, sp.y - 1);
			if (!rc && sp.y + 1 < c.h)
				rc = flood_push(&f, (int32_t)a, (int32_t)b, sp.y + 1);
			i = b;
		}
	}
	vox_free(f.s);
	canvas_done(&c);
	if (rc)
		return vox_err_set(err, rc, "flood fill at (%d,%d): out of memory", x, y);
	return 0;
}

static void draw_glyph(struct vox_display *d, const struct vox_font *f, unsigned glyph,
		       uint32_t x, uint32_t y, uint32_t cell, uint8_t bg, uint8_t fg)
{
	uint8_t *mem = vox_display_mem(d);
	uint32_t sw = vox_display_width(d), fw = vox_font_width(f), fh = vox_font_height(f);

	for (uint32_t cy = 0; cy < cell; cy++) {
		uint8_t *row = mem + (size_t)(y + cy) * sw + x;
		uint32_t gy = cy * fh / cell;

		for (uint32_t cx = 0; cx < cell; cx++)
			row[cx] = vox_font_bit(f, glyph, cx * fw / cell, gy) ? fg : bg;
	}
}

int vox_draw_string(struct vox_display *d, int32_t x, int32_t y, unsigned scale, uint8_t bg,
		    uint8_t fg, const char *text, size_t len, struct vox_err *err)
{
	const struct vox_font *f = vox_display_font(d);
	uint32_t sw = vox_display_width(d), sh = vox_display_height(d), cell;

	if (scale < 1 || scale > 8)
		return vox_err_set(err, -EINVAL, "string: scale %u (1..8)", scale);
	if (len == 0)
		return 0;
	cell = VOX_DRAW_CELL * scale;
	if (x < 0 || y < 0 || (uint64_t)x + (uint64_t)len * cell > sw || (uint64_t)y + cell > sh)
		return vox_err_set(err, -ERANGE,
				   "string of %zu characters at (%d,%d) ends at (%lld,%lld), past the %ux%u screen",
				   len, x, y, (long long)x + (long long)len * cell,
				   (long long)y + cell, sw, sh);
	for (size_t i = 0; i < len; i++)
		draw_glyph(d, f, vox_font_index(f, (unsigned char)text[i]), (uint32_t)x + (uint32_t)i * cell,
			   (uint32_t)y, cell, bg, fg);
	vox_display_damage(d, (uint32_t)x, (uint32_t)y, (uint32_t)(len * cell), cell);
	return 0;
}
