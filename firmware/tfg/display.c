/*
 * display.c - video memory, the four tables, damage tracking; the backend
 * does the showing.
 *
 * Invariant: the backend's current table is always luts[active] (set_lut is
 * called whenever either changes), so present only has to push damage.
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
};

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
		rc = be->ops->update(be, d->mem, d->w, 0, 0, d->w, d->h, err);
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
				err);
	if (!rc)
		d->damage = (struct vox_rect){ 0, 0, 0, 0 };
	return rc;
}

int vox_display_flush(struct vox_display *d, struct vox_err *err)
{
	int rc = vox_display_present(d, err);

	if (rc)
		return rc;
	return d->be->ops->flush(d->be, d->mem, &d->luts[d->active], err);
}

void vox_display_preset(struct vox_display *d, uint8_t colour)
{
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
