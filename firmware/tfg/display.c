/*
 * display.c - video memory, the four tables, damage tracking; the backend
 * does the showing.
 *
 * Invariant: the backend's current table is always luts[active] (set_lut is
 * called whenever either changes), so present only has to push damage.
 * The direct-colour layer goes with every update and flush (the backend
 * shows its pixels over the table's).
 */
#include "tfg/display.h"

#include <string.h>

#include "common/alloc.h"

struct vox_display {
	struct vox_backend *be;
	uint32_t w, h;
	uint8_t *mem;
	struct vox_lut luts[VOX_DISPLAY_LUTS];
	unsigned active;
	struct vox_rect damage;
	struct vox_font *font;   /* owned; NULL = the built-in font */
	struct vox_rect image;
	struct vox_direct dc;    /* w == 0: no direct-colour layer */
	uint8_t *dc_rgb;         /* its pixels, owned */
};

static const struct vox_direct *display_dc(const struct vox_display *d)
{
	return d->dc.w ? &d->dc : NULL;
}

struct vox_display *vox_display_new(struct vox_backend *be, struct vox_err *err)
{
	struct vox_display *d;
	int rc;

	if (!be)
		return NULL;     /* the failed constructor set errno and @err */
	d = vox_calloc(1, sizeof(*d));
	if (!d)
		goto err_nomem;
	d->be = be;
	d->w = be->width;
	d->h = be->height;
	d->mem = vox_calloc((size_t)d->w * d->h, 1);
	if (!d->mem)
		goto err_nomem;
	for (unsigned n = 0; n < VOX_DISPLAY_LUTS; n++)
		d->luts[n] = *vox_lut_builtin(n);
	rc = be->ops->set_lut(be, &d->luts[0], err);
	if (!rc)
		rc = be->ops->update(be, d->mem, d->w, 0, 0, d->w, d->h, NULL, err);
	if (rc) {
		errno = -rc;
		goto err_free;
	}
	return d;

err_nomem:
	vox_err_set(err, -ENOMEM, "display: out of memory for a %ux%u screen", be->width,
		    be->height);
	errno = ENOMEM;
err_free:
	if (d)
		vox_free(d->mem);
	vox_free(d);
	vox_backend_close(be);
	return NULL;
}

struct vox_display *vox_display_open(const char *spec, struct vox_err *err)
{
	struct vox_backend *be = vox_backend_open(spec, err);

	return be ? vox_display_new(be, err) : NULL;
}

int vox_display_close(struct vox_display *d, struct vox_err *err)
{
	int rc;

	if (!d)
		return 0;
	rc = vox_display_flush(d, err);
	vox_backend_close(d->be);
	vox_font_free(d->font);
	vox_free(d->dc_rgb);
	vox_free(d->mem);
	vox_free(d);
	return rc;
}

uint32_t vox_display_width(const struct vox_display *d) { return d->w; }
uint32_t vox_display_height(const struct vox_display *d) { return d->h; }
const char *vox_display_backend_name(const struct vox_display *d) { return d->be->ops->name; }
uint8_t *vox_display_mem(struct vox_display *d) { return d->mem; }
const uint8_t *vox_display_cmem(const struct vox_display *d) { return d->mem; }
struct vox_rect vox_display_damaged(const struct vox_display *d) { return d->damage; }
unsigned vox_display_active_lut(const struct vox_display *d) { return d->active; }

void vox_display_damage(struct vox_display *d, uint32_t x, uint32_t y, uint32_t w, uint32_t h)
{
	struct vox_rect *r = &d->damage;
	uint32_t x1, y1;

	if (x >= d->w || y >= d->h || w == 0 || h == 0)
		return;
	x1 = w > d->w - x ? d->w : x + w;
	y1 = h > d->h - y ? d->h : y + h;
	if (r->w == 0 || r->h == 0) {
		*r = (struct vox_rect){ x, y, x1 - x, y1 - y };
		return;
	}
	if (x1 < r->x + r->w)
		x1 = r->x + r->w;
	if (y1 < r->y + r->h)
		y1 = r->y + r->h;
	r->x = x < r->x ? x : r->x;
	r->y = y < r->y ? y : r->y;
	r->w = x1 - r->x;
	r->h = y1 - r->y;
}

int vox_display_present(struct vox_display *d, struct vox_err *err)
{
	struct vox_rect r = d->damage;
	int rc;

	if (r.w == 0 || r.h == 0)
		return 0;
	rc = d->be->ops->update(d->be, d->mem + (size_t)r.y * d->w + r.x, d->w, r.x, r.y, r.w, r.h,
				display_dc(d), err);
	if (!rc)
		d->damage = (struct vox_rect){ 0, 0, 0, 0 };
	return rc;
}

int vox_display_flush(struct vox_display *d, struct vox_err *err)
{
	int rc = vox_display_present(d, err);

	if (rc)
		return rc;
	return d->be->ops->flush(d->be, d->mem, &d->luts[d->active], display_dc(d), err);
}

int vox_display_put_rgb(struct vox_display *d, struct vox_rect r, uint32_t row0, uint32_t nrows,
			const uint8_t *rgb, struct vox_err *err)
{
	if (r.w == 0 || r.h == 0 || nrows == 0)
		return vox_err_set(err, -EINVAL, "colour image: empty %ux%u, or a band of %u rows",
				   r.w, r.h, nrows);
	if (r.x >= d->w || r.y >= d->h || r.w > d->w - r.x || r.h > d->h - r.y ||
	    row0 >= r.h || nrows > r.h - row0)
		return vox_err_set(err, -ERANGE, "colour image %ux%u at (%u,%u), rows %u+%u: not "
				   "inside the %ux%u screen", r.w, r.h, r.x, r.y, row0, nrows, d->w,
				   d->h);
	if (d->dc.x != r.x || d->dc.y != r.y || d->dc.w != r.w || d->dc.h != r.h) {
		uint8_t *buf = vox_calloc((size_t)r.w * r.h, 3);

		if (!buf)
			return vox_err_set(err, -ENOMEM, "colour image: out of memory for %ux%u RGB",
					   r.w, r.h);
		vox_display_drop_rgb(d);
		d->dc_rgb = buf;
		d->dc = (struct vox_direct){ r.x, r.y, r.w, r.h, buf };
	}
	memcpy(d->dc_rgb + (size_t)row0 * r.w * 3, rgb, (size_t)nrows * r.w * 3);
	for (uint32_t i = 0; i < nrows; i++) {
		const uint8_t *s = rgb + (size_t)i * r.w * 3;
		uint8_t *m = d->mem + (size_t)(r.y + row0 + i) * d->w + r.x;

		for (uint32_t x = 0; x < r.w; x++, s += 3)     /* Rec. 601 luma, rounded */
			m[x] = (uint8_t)((77u * s[0] + 150u * s[1] + 29u * s[2] + 128u) >> 8);
	}
	vox_display_damage(d, r.x, r.y + row0, r.w, nrows);
	return 0;
}

void vox_display_drop_rgb(struct vox_display *d)
{
	if (!d->dc.w)
		return;
	vox_display_damage(d, d->dc.x, d->dc.y, d->dc.w, d->dc.h);
	vox_free(d->dc_rgb);
	d->dc_rgb = NULL;
	d->dc = (struct vox_direct){ 0, 0, 0, 0, NULL };
}

struct vox_rect vox_display_rgb_rect(const struct vox_display *d)
{
	return (struct vox_rect){ d->dc.x, d->dc.y, d->dc.w, d->dc.h };
}

void vox_display_preset(struct vox_display *d, uint8_t colour)
{
	vox_display_drop_rgb(d);
	memset(d->mem, colour, (size_t)d->w * d->h);
	vox_display_damage(d, 0, 0, d->w, d->h);
}

/* Table change: hand the backend the active table and re-map everything. */
static int display_remap(struct vox_display *d, struct vox_err *err)
{
	int rc = d->be->ops->set_lut(d->be, &d->luts[d->active], err);

	if (rc)
		return rc;
	d->damage = (struct vox_rect){ 0, 0, d->w, d->h };
	return vox_display_present(d, err);
}

static int display_check_lut(unsigned n, const char *what, struct vox_err *err)
{
	if (n >= VOX_DISPLAY_LUTS)
		return vox_err_set(err, -EINVAL, "%s: LUT %u does not exist (0..%u)", what, n,
				   VOX_DISPLAY_LUTS - 1);
	return 0;
}

int vox_display_select_lut(struct vox_display *d, unsigned n, struct vox_err *err)
{
	int rc = display_check_lut(n, "select lut", err);

	if (rc)
		return rc;
	d->active = n;
	return display_remap(d, err);
}

int vox_display_load_lut(struct vox_display *d, unsigned n, const struct vox_lut *lut,
			 struct vox_err *err)
{
	int rc = display_check_lut(n, "load lut", err);

	if (rc)
		return rc;
	d->luts[n] = *lut;
	return n == d->active ? display_remap(d, err) : 0;
}

const struct vox_lut *vox_display_lut(const struct vox_display *d, unsigned n)
{
	return n < VOX_DISPLAY_LUTS ? &d->luts[n] : NULL;
}

int vox_display_read(const struct vox_display *d, uint32_t x, uint32_t y, uint32_t w, uint32_t h,
		     uint8_t *out, struct vox_err *err)
{
	if (w == 0 || h == 0)
		return vox_err_set(err, -EINVAL, "read: empty rectangle %ux%u", w, h);
	if (x >= d->w || y >= d->h || w > d->w - x || h > d->h - y)
		return vox_err_set(err, -ERANGE, "read: rectangle %ux%u at (%u,%u) is outside the %ux%u screen",
				   w, h, x, y, d->w, d->h);
	for (uint32_t r = 0; r < h; r++)
		memcpy(out + (size_t)r * w, d->mem + (size_t)(y + r) * d->w + x, w);
	return 0;
}

const struct vox_font *vox_display_font(const struct vox_display *d)
{
	return d->font ? d->font : vox_font_builtin();
}

void vox_display_set_font(struct vox_display *d, struct vox_font *font)
{
	vox_font_free(d->font);
	d->font = font;
}

struct vox_rect vox_display_image_rect(const struct vox_display *d) { return d->image; }
void vox_display_set_image_rect(struct vox_display *d, struct vox_rect r) { d->image = r; }
