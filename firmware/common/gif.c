/*
 * gif.c - animated GIFs of rendered frames (gif.h).
 *
 * giflib writes through an output function into a growing buffer of ours;
 * the screen (size, palette) is written with the first frame, when the size
 * is known.
 */
#include "gif.h"

#include <gif_lib.h>
#include <stdbool.h>
#include <string.h>

#include "alloc.h"
#include "sink.h"

struct vox_gif {
	struct vox_lut lut;
	unsigned delay;
	GifFileType *gf;
	uint32_t w, h;
	unsigned frames;
	uint8_t *buf;
	size_t len, cap;
	bool nomem;
};

static int gif_out(GifFileType *gf, const GifByteType *p, int n)
{
	struct vox_gif *g = gf->UserData;

	if (n < 0)
		return 0;
	if (g->len + (size_t)n > g->cap) {
		size_t cap = g->cap ? g->cap : 65536;
		uint8_t *b;

		while (cap < g->len + (size_t)n)
			cap *= 2;
		b = vox_realloc(g->buf, cap);
		if (!b) {
			g->nomem = true;
			return 0;
		}
		g->buf = b;
		g->cap = cap;
	}
	memcpy(g->buf + g->len, p, (size_t)n);
	g->len += (size_t)n;
	return n;
}

struct vox_gif *vox_gif_new(const struct vox_lut *lut, unsigned delay_cs)
{
	struct vox_gif *g = vox_calloc(1, sizeof(*g));

	if (!g)
		return NULL;
	g->lut = lut ? *lut : *vox_lut_builtin(0);
	g->delay = delay_cs;
	return g;
}

/* The screen: size, the LUT as global palette, and the loop forever. */
static int gif_start(struct vox_gif *g, uint32_t w, uint32_t h, struct vox_err *err)
{
	static const GifByteType loop[3] = { 1, 0, 0 };
	ColorMapObject *map;
	int e = 0, ok;

	g->gf = EGifOpen(g, gif_out, &e);
	if (!g->gf)
		return vox_err_set(err, -ENOMEM, "GIF: %s", GifErrorString(e));
	map = GifMakeMapObject(256, NULL);
	if (!map)
		return vox_err_set(err, -ENOMEM, "GIF: out of memory");
	for (int i = 0; i < 256; i++) {
		map->Colors[i].Red = g->lut.r[i];
		map->Colors[i].Green = g->lut.g[i];
		map->Colors[i].Blue = g->lut.b[i];
	}
	EGifSetGifVersion(g->gf, true);
	ok = EGifPutScreenDesc(g->gf, (int)w, (int)h, 8, 0, map) == GIF_OK &&
	     EGifPutExtensionLeader(g->gf, APPLICATION_EXT_FUNC_CODE) == GIF_OK &&
	     EGifPutExtensionBlock(g->gf, 11, "NETSCAPE2.0") == GIF_OK &&
	     EGifPutExtensionBlock(g->gf, 3, loop) == GIF_OK &&
	     EGifPutExtensionTrailer(g->gf) == GIF_OK;
	GifFreeMapObject(map);
	if (!ok || g->nomem)
		return vox_err_set(err, g->nomem ? -ENOMEM : -EIO, "GIF: %s",
				   g->nomem ? "out of memory" : GifErrorString(g->gf->Error));
	g->w = w;
	g->h = h;
	return 0;
}

int vox_gif_add(struct vox_gif *g, const uint8_t *pix, uint32_t w, uint32_t h,
		struct vox_err *err)
{
	GraphicsControlBlock gcb = { .DisposalMode = DISPOSE_DO_NOT, .DelayTime = (int)g->delay,
				     .TransparentColor = NO_TRANSPARENT_COLOR };
	GifByteType ext[4];
	int rc;

	if (!w || !h || w > 65535 || h > 65535 || (g->frames && (w != g->w || h != g->h)))
		return vox_err_set(err, -EINVAL, "GIF frame %u: size %ux%u (the first is %ux%u)",
				   g->frames + 1, w, h, g->w, g->h);
	if (!g->gf) {
		rc = gif_start(g, w, h, err);
		if (rc)
			return rc;
	}
	EGifGCBToExtension(&gcb, ext);
	if (EGifPutExtension(g->gf, GRAPHICS_EXT_FUNC_CODE, 4, ext) != GIF_OK ||
	    EGifPutImageDesc(g->gf, 0, 0, (int)w, (int)h, false, NULL) != GIF_OK ||
	    EGifPutLine(g->gf, (GifPixelType *)pix, (int)(w * h)) != GIF_OK || g->nomem)
		return vox_err_set(err, g->nomem ? -ENOMEM : -EIO, "GIF frame %u: %s",
				   g->frames + 1, g->nomem ? "out of memory"
							   : GifErrorString(g->gf->Error));
	g->frames++;
	return 0;
}

int vox_gif_save(struct vox_gif *g, const char *path, struct vox_err *err)
{
	struct vox_sink s;
	int e = 0, rc = 0;

	if (!g->frames)
		rc = vox_err_set(err, -EINVAL, "%s: no GIF frame to write", path);
	else if (EGifCloseFile(g->gf, &e) != GIF_OK || g->nomem)
		rc = vox_err_set(err, g->nomem ? -ENOMEM : -EIO, "%s: GIF: %s", path,
				 g->nomem ? "out of memory" : GifErrorString(e));
	g->gf = NULL;
	if (rc == 0)
		rc = vox_sink_open(&s, path, err);
	if (rc == 0) {
		rc = vox_sink_write(&s, g->buf, g->len, err);
		if (rc == 0)
			rc = vox_sink_commit(&s, err);
		else
			vox_sink_abort(&s);
	}
	vox_gif_free(g);
	return rc;
}

void vox_gif_free(struct vox_gif *g)
{
	int e;

	if (!g)
		return;
	if (g->gf)
		EGifCloseFile(g->gf, &e);
	vox_free(g->buf);
	vox_free(g);
}
