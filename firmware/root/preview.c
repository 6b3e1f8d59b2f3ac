/*
 * preview.c - images as text (preview.h).
 *
 * The scale is one factor for both axes, s = max(w / cols, h / (2 rows)),
 * at least 1: a cell covers s x 2s pixels (ANSI: two s x s halves).  Each
 * part is the mean of its pixels' LUT colours, so thin bright structures
 * dim rather than vanish when the image is reduced.
 */
#include "preview.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"

static const uint8_t cube[6] = { 0, 95, 135, 175, 215, 255 };

static unsigned dist2(int r, int g, int b, int r2, int g2, int b2)
{
	return (unsigned)((r - r2) * (r - r2) + (g - g2) * (g - g2) + (b - b2) * (b - b2));
}

static int cube_level(int v)
{
	int best = 0;

	for (int i = 1; i < 6; i++)
		if (abs(v - cube[i]) < abs(v - cube[best]))
			best = i;
	return best;
}

uint8_t vox_preview_colour(uint8_t r, uint8_t g, uint8_t b)
{
	int cr = cube_level(r), cg = cube_level(g), cb = cube_level(b);
	int grey = (r + g + b) / 3, k = grey < 8 ? 0 : grey > 238 ? 23 : (grey - 8 + 5) / 10;
	int gv = 8 + 10 * k;

	if (dist2(r, g, b, gv, gv, gv) < dist2(r, g, b, cube[cr], cube[cg], cube[cb]))
		return (uint8_t)(232 + k);
	return (uint8_t)(16 + 36 * cr + 6 * cg + cb);
}

struct rgb {
	unsigned r, g, b;
};

/* The mean LUT colour of pixels [x0, x1) x [y0, y1) (clipped to the image; black if empty). */
static struct rgb mean_rgb(const uint8_t *pix, uint32_t w, uint32_t h, const struct vox_lut *lut,
			   uint32_t x0, uint32_t x1, uint32_t y0, uint32_t y1)
{
	struct rgb m = { 0, 0, 0 };
	unsigned long r = 0, g = 0, b = 0, n = 0;

	x1 = x1 < w ? x1 : w;
	y1 = y1 < h ? y1 : h;
	for (uint32_t y = y0; y < y1; y++)
		for (uint32_t x = x0; x < x1; x++) {
			uint8_t v = pix[(size_t)y * w + x];
			r += lut->r[v];
			g += lut->g[v];
			b += lut->b[v];
			n++;
		}
	if (n)
		m = (struct rgb){ (unsigned)(r / n), (unsigned)(g / n), (unsigned)(b / n) };
	return m;
}

static uint8_t colour_of(struct rgb c)
{
	return vox_preview_colour((uint8_t)c.r, (uint8_t)c.g, (uint8_t)c.b);
}

static char ramp_of(struct rgb c)
{
	static const char ramp[] = " .:-=+*#%@";
	/* Rec. 601 luma, 0..255 */
	unsigned y = (299 * c.r + 587 * c.g + 114 * c.b) / 1000;

	return ramp[y * 10 / 256];
}

char *vox_preview(const uint8_t *pix, uint32_t w, uint32_t h, const struct vox_lut *lut,
		  unsigned cols, unsigned rows, enum vox_preview_kind kind, size_t *len)
{
	uint32_t s, ncols, nrows;
	size_t cap, n = 0;
	char *out;

	if (!pix || !w || !h || !cols || !rows) {
		errno = EINVAL;
		return NULL;
	}
	s = (w + cols - 1) / cols;
	if ((h + 2u * rows - 1) / (2u * rows) > s)
		s = (h + 2u * rows - 1) / (2u * rows);
	s = s ? s : 1;
	ncols = (w + s - 1) / s;
	nrows = (h + 2 * s - 1) / (2 * s);
	/* per cell at most "\e[38;5;NNN;48;5;NNNm" + 3 bytes of U+2580; per line "\e[0m\r\n" */
	cap = (size_t)nrows * ((size_t)ncols * 24 + 8) + 1;
	out = vox_malloc(cap);
	if (!out)
		return NULL;
	for (uint32_t row = 0; row < nrows; row++) {
		uint32_t y = row * 2 * s;

		for (uint32_t col = 0; col < ncols; col++) {
			uint32_t x = col * s;

			if (kind == VOX_PREVIEW_ASCII) {
				out[n++] = ramp_of(mean_rgb(pix, w, h, lut, x, x + s, y, y + 2 * s));
				continue;
			}
			n += (size_t)snprintf(out + n, cap - n, "\x1b[38;5;%u;48;5;%um\xe2\x96\x80",
					      colour_of(mean_rgb(pix, w, h, lut, x, x + s, y, y + s)),
					      colour_of(mean_rgb(pix, w, h, lut, x, x + s, y + s,
								 y + 2 * s)));
		}
		n += (size_t)snprintf(out + n, cap - n, "%s\r\n",
				      kind == VOX_PREVIEW_ASCII ? "" : "\x1b[0m");
	}
	*len = n;
	return out;
}
