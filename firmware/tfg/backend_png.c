/*
 * backend_png.c - the png display backend: the screen goes to a file only
 * when the display flushes (on request and at close), through the active
 * table, so updates and table changes cost nothing here.
 */
#include "tfg/backend.h"

#include <string.h>

#include "common/alloc.h"
#include "common/png.h"

struct png_backend {
	struct vox_backend base;
	char *path;
};

static int png_set_lut(struct vox_backend *be, const struct vox_lut *lut, struct vox_err *err)
{
	(void)be;
	(void)lut;
	(void)err;
	return 0;
}

static int png_update(struct vox_backend *be, const uint8_t *mem, uint32_t stride, uint32_t x,
		      uint32_t y, uint32_t w, uint32_t h, const struct vox_direct *dc,
		      struct vox_err *err)
{
	(void)dc;
	(void)be;
	(void)mem;
	(void)stride;
	(void)x;
	(void)y;
	(void)w;
	(void)h;
	(void)err;
	return 0;
}

/*
 * The screen through @lut, @dc's rectangle in its own RGB: always an RGB
 * PNG while a direct-colour layer is shown (a grey table alone writes grey).
 */
static int png_flush(struct vox_backend *be, const uint8_t *mem, const struct vox_lut *lut,
		     const struct vox_direct *dc, struct vox_err *err)
{
	struct png_backend *p = (struct png_backend *)be;
	uint32_t w = be->width, h = be->height;
	uint8_t *rgb;
	int rc;

	if (!dc || !dc->w || !dc->h)
		return vox_png_write_lut(p->path, mem, w, h, lut, err);
	rgb = vox_malloc((size_t)w * h * 3);
	if (!rgb)
		return vox_err_set(err, -ENOMEM, "png display '%s': out of memory for %ux%u RGB",
				   p->path, w, h);
	for (size_t i = 0; i < (size_t)w * h; i++) {
		rgb[3 * i] = lut->r[mem[i]];
		rgb[3 * i + 1] = lut->g[mem[i]];
		rgb[3 * i + 2] = lut->b[mem[i]];
	}
	for (uint32_t r = 0; r < dc->h && dc->y + r < h; r++) {
		uint32_t n = dc->w < w - dc->x ? dc->w : w - dc->x;

		memcpy(rgb + ((size_t)(dc->y + r) * w + dc->x) * 3, dc->rgb + (size_t)r * dc->w * 3,
		       (size_t)n * 3);
	}
	rc = vox_png_write_rgb(p->path, rgb, w, h, err);
	vox_free(rgb);
	return rc;
}

static void png_close(struct vox_backend *be)
{
	struct png_backend *p = (struct png_backend *)be;

	vox_free(p->path);
	vox_free(p);
}

static const struct vox_backend_ops png_ops = {
	.name = "png",
	.set_lut = png_set_lut,
	.update = png_update,
	.flush = png_flush,
	.close = png_close,
};

struct vox_backend *vox_png_backend_new(const char *path, uint32_t w, uint32_t h,
					struct vox_err *err)
{
	struct png_backend *p;

	if (!path || !*path || w == 0 || h == 0 || w > VOX_BACKEND_DIM_MAX ||
	    h > VOX_BACKEND_DIM_MAX) {
		vox_err_set(err, -EINVAL, "png display '%s' %ux%u: needs a file name and 1..%u each way",
			    path ? path : "", w, h, VOX_BACKEND_DIM_MAX);
		errno = EINVAL;
		return NULL;
	}
	p = vox_calloc(1, sizeof(*p));
	if (!p || !(p->path = vox_malloc(strlen(path) + 1))) {
		vox_free(p);
		vox_err_set(err, -ENOMEM, "png display '%s': out of memory", path);
		errno = ENOMEM;
		return NULL;
	}
	strcpy(p->path, path);
	p->base = (struct vox_backend){ .ops = &png_ops, .width = w, .height = h };
	return &p->base;
}
