/*
 * layout.c - the fixed screen layout's items (docs/display.md draws it).
 */
#include "tfg/layout.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "common/alloc.h"
#include "common/geometry.h"
#include "tfg/draw.h"

#define CELL VOX_DRAW_CELL
#define PARAMS_COLS (VOX_TFG_PANEL_W / CELL)

/* The layout needs the screen to reach (@x1, @y1) (exclusive). */
static int need_screen(const struct vox_display *d, const char *what, uint32_t x1, uint32_t y1,
		       struct vox_err *err)
{
	uint32_t sw = vox_display_width(d), sh = vox_display_height(d);

	if (sw < x1 || sh < y1)
		return vox_err_set(err, -ERANGE,
				   "%s: the %ux%u screen is smaller than the layout needs (%ux%u; laid out for %ux%u)",
				   what, sw, sh, x1, y1, VOX_TFG_SCREEN_W, VOX_TFG_SCREEN_H);
	return 0;
}

void vox_tfg_params_axes(struct vox_tfg_params *p)
{
	double r[3][3];

	vox_rotation(p->angle_cdeg[0] / 100.0, p->angle_cdeg[1] / 100.0, p->angle_cdeg[2] / 100.0, r);
	for (int a = 0; a < 3; a++) {
		p->axis[a][0] = (int16_t)lround(r[0][a] * VOX_TFG_AXIS_ONE);
		p->axis[a][1] = (int16_t)lround(r[1][a] * VOX_TFG_AXIS_ONE);
		p->axis[a][2] = (int16_t)lround(-r[2][a] * VOX_TFG_AXIS_ONE);
	}
}

/* One parameter line (row @row of the params area); @s cut to the panel's width. */
static int params_line(struct vox_display *d, unsigned row, const char *s, struct vox_err *err)
{
	size_t n = strlen(s);

	return vox_draw_string(d, (int32_t)VOX_TFG_PANEL_X, (int32_t)(VOX_TFG_PARAMS_Y + row * CELL),
			       1, VOX_TFG_BG, VOX_TFG_FG, s, n > PARAMS_COLS ? PARAMS_COLS : n, err);
}

static void fmt_cdeg(char *buf, size_t n, int32_t cdeg)
{
	int64_t v = cdeg;
	const char *sign = v < 0 ? "-" : "";

	if (v < 0)
		v = -v;
	snprintf(buf, n, "%s%lld.%02lld", sign, (long long)(v / 100), (long long)(v % 100));
}

static int params_check(const struct vox_tfg_params *p, struct vox_err *err)
{
	if (p->mode >= VOX_MODE_COUNT)
		return vox_err_set(err, -EINVAL, "parameters: mode %u unknown (0..%u)", p->mode,
				   VOX_MODE_COUNT - 1);
	if (p->lut >= VOX_DISPLAY_LUTS)
		return vox_err_set(err, -EINVAL, "parameters: LUT %u does not exist (0..%u)", p->lut,
				   VOX_DISPLAY_LUTS - 1);
	if (!memchr(p->desc, '\0', sizeof(p->desc)))
		return vox_err_set(err, -EINVAL, "parameters: descriptor not NUL-terminated within %u bytes",
				   VOX_TFG_DESC_MAX);
	return 0;
}

int vox_tfg_draw_params(struct vox_display *d, const struct vox_tfg_params *p,
			struct vox_err *err)
{
	char line[PARAMS_COLS * 2 + 1], a[3][16];
	size_t dn = strnlen(p->desc, sizeof(p->desc));
	const size_t first = PARAMS_COLS - 5;   /* "desc " then the descriptor */
	int rc = params_check(p, err);

	if (!rc)
		rc = need_screen(d, "parameters", VOX_TFG_PANEL_X + VOX_TFG_PANEL_W,
				 VOX_TFG_AXES_Y + VOX_TFG_AXES_SIZE, err);
	if (rc)
		return rc;
	vox_draw_fill(d, VOX_TFG_PANEL_X, VOX_TFG_PARAMS_Y, VOX_TFG_PANEL_W,
		      VOX_TFG_PARAMS_LINES * CELL, VOX_TFG_BG, NULL);
	for (int i = 0; i < 3; i++)
		fmt_cdeg(a[i], sizeof(a[i]), p->angle_cdeg[i]);
	snprintf(line, sizeof(line), "rot  %s %s %s", a[0], a[1], a[2]);
	rc = params_line(d, 0, line, err);
	snprintf(line, sizeof(line), "mode %s", vox_mode_name((enum vox_mode)p->mode));
	rc = rc ? rc : params_line(d, 1, line, err);
	snprintf(line, sizeof(line), "threshold %u", p->threshold);
	rc = rc ? rc : params_line(d, 2, line, err);
	snprintf(line, sizeof(line), "z-cut %u", p->zcut);
	rc = rc ? rc : params_line(d, 3, line, err);
	snprintf(line, sizeof(line), "lut %u", p->lut);
	rc = rc ? rc : params_line(d, 4, line, err);
	snprintf(line, sizeof(line), "desc %.*s", (int)(dn < first ? dn : first), p->desc);
	rc = rc ? rc : params_line(d, 5, line, err);
	for (unsigned r = 0; !rc && r < 2 && dn > first + r * PARAMS_COLS; r++)
		rc = params_line(d, 6 + r, p->desc + first + r * PARAMS_COLS, err);
	return rc ? rc : vox_tfg_draw_axes(d, p->axis, err);
}

int vox_tfg_draw_axes(struct vox_display *d, const int16_t axis[3][3], struct vox_err *err)
{
	const int32_t cx = VOX_TFG_AXES_X + VOX_TFG_AXES_SIZE / 2;
	const int32_t cy = VOX_TFG_AXES_Y + VOX_TFG_AXES_SIZE / 2;
	int rc = need_screen(d, "axis cross", VOX_TFG_AXES_X + VOX_TFG_AXES_SIZE,
			     VOX_TFG_AXES_Y + VOX_TFG_AXES_SIZE, err);

	if (rc)
		return rc;
	vox_draw_fill(d, VOX_TFG_AXES_X, VOX_TFG_AXES_Y, VOX_TFG_AXES_SIZE, VOX_TFG_AXES_SIZE,
		      VOX_TFG_BG, NULL);
	for (int a = 0; a < 3; a++) {
		int32_t ex = cx + (int32_t)lround((double)axis[a][0] * VOX_TFG_AXES_LEN / VOX_TFG_AXIS_ONE);
		int32_t ey = cy + (int32_t)lround((double)axis[a][1] * VOX_TFG_AXES_LEN / VOX_TFG_AXIS_ONE);

		vox_draw_line(d, cx, cy, ex, ey, VOX_TFG_FG, NULL);
	}
	/* Letters after all lines, so no line crosses a letter. */
	for (int a = 0; a < 3; a++) {
		double len = VOX_TFG_AXES_LEN + 12.0;
		int32_t lx = cx + (int32_t)lround((double)axis[a][0] * len / VOX_TFG_AXIS_ONE) - 8;
		int32_t ly = cy + (int32_t)lround((double)axis[a][1] * len / VOX_TFG_AXIS_ONE) - 8;
		char c = (char)((axis[a][2] > 0 ? 'X' : 'x') + a);

		rc = vox_draw_string(d, lx, ly, 1, VOX_TFG_BG, VOX_TFG_FG, &c, 1, err);
		if (rc)
			return rc;
	}
	return 0;
}

int vox_tfg_place(uint32_t w, uint32_t h, struct vox_rect *out, struct vox_err *err)
{
	if (w == 0 || h == 0)
		return vox_err_set(err, -EINVAL, "image %ux%u: empty", w, h);
	if (w > VOX_TFG_IMAGE_W || h > VOX_TFG_IMAGE_H)
		return vox_err_set(err, -ERANGE, "image %ux%u is larger than the %ux%u image area", w,
				   h, VOX_TFG_IMAGE_W, VOX_TFG_IMAGE_H);
	*out = (struct vox_rect){ VOX_TFG_IMAGE_X + (VOX_TFG_IMAGE_W - w) / 2,
				  VOX_TFG_IMAGE_Y + (VOX_TFG_IMAGE_H - h) / 2, w, h };
	return 0;
}

/* A band of a grey (@rgb false) or colour image at the image's place. */
static int load_band(struct vox_display *d, uint32_t w, uint32_t h, uint32_t row0, uint32_t nrows,
		     const uint8_t *data, bool rgb, struct vox_err *err)
{
	struct vox_rect r, last = vox_display_image_rect(d);
	uint8_t *mem = vox_display_mem(d);
	uint32_t sw = vox_display_width(d);
	int rc = vox_tfg_place(w, h, &r, err);

	if (!rc)
		rc = need_screen(d, "image", VOX_TFG_IMAGE_X + VOX_TFG_IMAGE_W,
				 VOX_TFG_IMAGE_Y + VOX_TFG_IMAGE_H, err);
	if (rc)
		return rc;
	if (nrows == 0)
		return vox_err_set(err, -EINVAL, "image %ux%u: a band of 0 rows at row %u", w, h, row0);
	if (row0 >= h || nrows > h - row0)
		return vox_err_set(err, -ERANGE, "image %ux%u: rows %u..%llu beyond its last row %u",
				   w, h, row0, (unsigned long long)row0 + nrows - 1, h - 1);
	if (row0 == 0 && (last.w != w || last.h != h))
		vox_draw_fill(d, VOX_TFG_IMAGE_X, VOX_TFG_IMAGE_Y, VOX_TFG_IMAGE_W, VOX_TFG_IMAGE_H,
			      VOX_TFG_BG, NULL);
	if (rgb) {
		rc = vox_display_put_rgb(d, r, row0, nrows, data, err);
		if (rc)
			return rc;
	} else {
		vox_display_drop_rgb(d);
		for (uint32_t i = 0; i < nrows; i++)
			memcpy(mem + (size_t)(r.y + row0 + i) * sw + r.x, data + (size_t)i * w, w);
		vox_display_damage(d, r.x, r.y + row0, w, nrows);
	}
	vox_display_set_image_rect(d, r);
	return 0;
}

int vox_tfg_load_image(struct vox_display *d, uint32_t w, uint32_t h, uint32_t row0,
		       uint32_t nrows, const uint8_t *data, struct vox_err *err)
{
	return load_band(d, w, h, row0, nrows, data, false, err);
}

int vox_tfg_load_image_rgb(struct vox_display *d, uint32_t w, uint32_t h, uint32_t row0,
			   uint32_t nrows, const uint8_t *rgb, struct vox_err *err)
{
	return load_band(d, w, h, row0, nrows, rgb, true, err);
}

int vox_tfg_load_slice(struct vox_display *d, uint32_t dx, uint32_t dy, const uint8_t *data,
		       struct vox_err *err)
{
	return vox_tfg_load_image(d, dx, dy, 0, dy, data, err);
}

int vox_tfg_read_image(const struct vox_display *d, uint8_t **pix, uint32_t *w, uint32_t *h,
		       struct vox_err *err)
{
	struct vox_rect r = vox_display_image_rect(d);
	uint8_t *buf;
	int rc;

	if (r.w == 0 || r.h == 0)
		return vox_err_set(err, -ENODATA, "no image or slice has been placed yet");
	buf = vox_malloc((size_t)r.w * r.h);
	if (!buf)
		return vox_err_set(err, -ENOMEM, "image %ux%u: out of memory", r.w, r.h);
	rc = vox_display_read(d, r.x, r.y, r.w, r.h, buf, err);
	if (rc) {
		vox_free(buf);
		return rc;
	}
	*pix = buf;
	*w = r.w;
	*h = r.h;
	return 0;
}

int vox_tfg_draw_histogram(struct vox_display *d, const uint64_t bins[256], struct vox_err *err)
{
	uint64_t max = 0;
	int rc = need_screen(d, "histogram", VOX_TFG_HIST_X + VOX_TFG_HIST_W,
			     VOX_TFG_HIST_Y + VOX_TFG_HIST_H, err);

	if (rc)
		return rc;
	vox_draw_fill(d, VOX_TFG_HIST_X, VOX_TFG_HIST_Y, VOX_TFG_HIST_W, VOX_TFG_HIST_H, VOX_TFG_BG,
		      NULL);
	for (unsigned i = 0; i < 256; i++)
		max = bins[i] > max ? bins[i] : max;
	if (max == 0)
		return 0;
	/*
	 * bins[i] * 255 must fit 64 bits (no __int128 on 32-bit ARM): exact up to
	 * UINT64_MAX / 255 (7.2e16) per bin, far above any volume's 4096^3 = 2^36
	 * voxels; a larger sum (many frames added up) drops low bits of every
	 * bin and of max alike, which moves a bar by at most one pixel.
	 */
	unsigned shift = 0;

	while ((max >> shift) > UINT64_MAX / 255)
		shift++;
	for (unsigned i = 0; i < 256; i++) {
		uint32_t hgt = (uint32_t)((bins[i] >> shift) * 255 / (max >> shift));

		if (hgt)
			vox_draw_fill(d, (int32_t)(VOX_TFG_HIST_X + i),
				      (int32_t)(VOX_TFG_HIST_Y + VOX_TFG_HIST_H - hgt), 1, hgt,
				      VOX_TFG_FG, NULL);
	}
	return 0;
}

int vox_tfg_grey_bar(struct vox_display *d, int32_t x, int32_t y, uint32_t w, uint32_t h,
		     struct vox_err *err)
{
	uint8_t *mem = vox_display_mem(d);
	uint32_t sw = vox_display_width(d);
	int rc;

	if (w == 0 && h == 0) {
		rc = need_screen(d, "grey bar", VOX_TFG_BAR_X + VOX_TFG_BAR_W,
				 VOX_TFG_BAR_Y + VOX_TFG_BAR_H, err);
		if (rc)
			return rc;
		x = VOX_TFG_BAR_X;
		y = VOX_TFG_BAR_Y;
		w = VOX_TFG_BAR_W;
		h = VOX_TFG_BAR_H;
	}
	rc = vox_draw_fill(d, x, y, w, h, 0, err);   /* checks the rectangle */
	if (rc)
		return rc;
	for (uint32_t r = 0; r < h; r++)
		for (uint32_t i = 0; i < w; i++)
			mem[(size_t)((uint32_t)y + r) * sw + (uint32_t)x + i] =
				w == 1 ? 0 : (uint8_t)((uint64_t)i * 255 / (w - 1));
	return 0;
}

int vox_tfg_slice_border(struct vox_display *d, int32_t x, int32_t y, uint32_t w, uint32_t h,
			 uint8_t colour, struct vox_err *err)
{
	if (w == 0 && h == 0) {
		struct vox_rect r = vox_display_image_rect(d);

		if (r.w == 0 || r.h == 0)
			return vox_err_set(err, -ENODATA, "slice border: no image or slice placed yet");
		x = (int32_t)r.x - 1;
		y = (int32_t)r.y - 1;
		w = r.w + 2;
		h = r.h + 2;
	}
	return vox_draw_box(d, x, y, w, h, colour, err);
}

int vox_tfg_test_pattern(struct vox_display *d, struct vox_err *err)
{
	uint32_t sw = vox_display_width(d), sh = vox_display_height(d);
	uint32_t g0 = sh * 2 / 5, g1 = sh * 3 / 5, c1 = sh * 4 / 5;

	if (sw < 16 || sh < 5)
		return vox_err_set(err, -ERANGE, "test pattern: the %ux%u screen is below 16x5", sw, sh);
	vox_display_preset(d, VOX_TFG_BG);
	for (uint32_t x = 0; x < sw; x += 64)
		vox_draw_fill(d, (int32_t)x, 0, 1, sh, VOX_TFG_FG, NULL);
	for (uint32_t y = 0; y < sh; y += 64)
		vox_draw_fill(d, 0, (int32_t)y, sw, 1, VOX_TFG_FG, NULL);
	vox_draw_fill(d, (int32_t)sw - 1, 0, 1, sh, VOX_TFG_FG, NULL);
	vox_draw_fill(d, 0, (int32_t)sh - 1, sw, 1, VOX_TFG_FG, NULL);
	for (uint32_t k = 0; k < 16; k++) {
		uint32_t xa = sw * k / 16, xb = sw * (k + 1) / 16;

		vox_draw_fill(d, (int32_t)xa, (int32_t)g0, xb - xa, g1 - g0, (uint8_t)(k * 17), NULL);
	}
	for (uint32_t k = 0; k < 8; k++) {
		uint32_t xa = sw * k / 8, xb = sw * (k + 1) / 8;

		vox_draw_fill(d, (int32_t)xa, (int32_t)g1, xb - xa, c1 - g1, (uint8_t)(k * 36), NULL);
	}
	return 0;
}

int vox_tfg_draw_logo(struct vox_display *d, struct vox_err *err)
{
	/* A wire cube in 48 px: front square, back square shifted up-right, four edges. */
	static const struct vox_point front[4] = { { 808, 40 }, { 840, 40 }, { 840, 72 }, { 808, 72 } };
	static const struct vox_point back[4] = { { 824, 24 }, { 856, 24 }, { 856, 56 }, { 824, 56 } };
	static const char name[] = "voxproc";
	static const char sub[] = "voxel processor";
	int rc = need_screen(d, "logo", VOX_TFG_PANEL_X + VOX_TFG_PANEL_W,
			     VOX_TFG_LOGO_Y + VOX_TFG_LOGO_H, err);

	if (rc)
		return rc;
	vox_draw_fill(d, VOX_TFG_PANEL_X, VOX_TFG_LOGO_Y, VOX_TFG_PANEL_W, VOX_TFG_LOGO_H,
		      VOX_TFG_BG, NULL);
	vox_draw_polygon(d, back, 4, VOX_TFG_FG, NULL);
	vox_draw_polygon(d, front, 4, VOX_TFG_FG, NULL);
	for (int i = 0; i < 4; i++)
		vox_draw_line(d, front[i].x, front[i].y, back[i].x, back[i].y, VOX_TFG_FG, NULL);
	rc = vox_draw_string(d, 872, VOX_TFG_LOGO_Y, 2, VOX_TFG_BG, VOX_TFG_FG, name,
			     sizeof(name) - 1, err);
	if (!rc)
		rc = vox_draw_string(d, 872, VOX_TFG_LOGO_Y + 2 * CELL, 1, VOX_TFG_BG, VOX_TFG_FG, sub,
				     sizeof(sub) - 1, err);
	return rc;
}

int vox_tfg_draw_message(struct vox_display *d, const char *text, size_t len,
			 struct vox_err *err)
{
	const size_t cols = VOX_TFG_MSG_W / CELL;
	int rc = need_screen(d, "message line", VOX_TFG_MSG_X + VOX_TFG_MSG_W, VOX_TFG_MSG_Y + CELL,
			     err);

	if (rc)
		return rc;
	vox_draw_fill(d, VOX_TFG_MSG_X, VOX_TFG_MSG_Y, VOX_TFG_MSG_W, CELL, VOX_TFG_BG, NULL);
	return vox_draw_string(d, VOX_TFG_MSG_X, VOX_TFG_MSG_Y, 1, VOX_TFG_BG, VOX_TFG_FG, text,
			       len > cols ? cols : len, err);
}
