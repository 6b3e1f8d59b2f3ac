/*
 * tiff.c - TIFF stacks in and out through libtiff (tiff.h).
 *
 * libtiff reports through handlers: per file ones (TIFFOpenOptions, libtiff
 * 4.5) catch its words into the caller's error, and its process-wide
 * handlers are set to none once, so that nothing it says reaches stderr.
 * Writing goes to a memory buffer through TIFFClientOpen (libtiff must seek
 * back to patch directory offsets, which a pipe cannot do), then through a
 * sink (sink.h) as a whole.
 */
#include "tiff.h"

#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <tiffio.h>

#include "alloc.h"
#include "sink.h"

#define TIF_MAX_RATIO 4096u          /* a compressed strip expands at most this much */
#define TIF_MAX_ALLOC (256u << 20)   /* libtiff's largest single allocation */

struct tif_ctx {
	const char *path;
	char msg[160];
};

static int tif_error(TIFF *tif, void *ud, const char *module, const char *fmt, va_list ap)
{
	struct tif_ctx *c = ud;

	(void)tif;
	(void)module;
	if (!c->msg[0])
		vsnprintf(c->msg, sizeof(c->msg), fmt, ap);
	return 1;
}

static int tif_quiet(TIFF *tif, void *ud, const char *module, const char *fmt, va_list ap)
{
	(void)tif, (void)ud, (void)module, (void)fmt, (void)ap;
	return 1;
}

static TIFF *tif_open(const char *name, const char *mode, struct tif_ctx *c, thandle_t client,
		      TIFFReadWriteProc rd, TIFFReadWriteProc wr, TIFFSeekProc sk,
		      TIFFCloseProc cl, TIFFSizeProc sz, TIFFMapFileProc mp, TIFFUnmapFileProc um)
{
	TIFFOpenOptions *o = TIFFOpenOptionsAlloc();
	TIFF *tif;

	/* libtiff's process-wide handlers would print what the per-file ones miss */
	TIFFSetErrorHandler(NULL);
	TIFFSetWarningHandler(NULL);
	if (!o)
		return NULL;
	TIFFOpenOptionsSetMaxSingleMemAlloc(o, TIF_MAX_ALLOC);
	TIFFOpenOptionsSetErrorHandlerExtR(o, tif_error, c);
	TIFFOpenOptionsSetWarningHandlerExtR(o, tif_quiet, c);
	tif = client ? TIFFClientOpenExt(name, mode, client, rd, wr, sk, cl, sz, mp, um, o)
		     : TIFFOpenExt(name, mode, o);
	TIFFOpenOptionsFree(o);
	return tif;
}

/* ---- reading ----------------------------------------------------------- */

struct tif_page {
	uint32_t w, h;
	uint16_t bps, spp, fmt, photo, planar;
	enum vox_sample type;
};

static int tif_sample_type(const struct tif_page *p, enum vox_sample *t)
{
	static const struct { uint16_t fmt, bps; enum vox_sample t; } kinds[] = {
		{ SAMPLEFORMAT_UINT, 8, VOX_SAMPLE_U8 }, { SAMPLEFORMAT_INT, 8, VOX_SAMPLE_I8 },
		{ SAMPLEFORMAT_UINT, 16, VOX_SAMPLE_U16 }, { SAMPLEFORMAT_INT, 16, VOX_SAMPLE_I16 },
		{ SAMPLEFORMAT_UINT, 32, VOX_SAMPLE_U32 }, { SAMPLEFORMAT_INT, 32, VOX_SAMPLE_I32 },
		{ SAMPLEFORMAT_IEEEFP, 32, VOX_SAMPLE_F32 }, { SAMPLEFORMAT_IEEEFP, 64, VOX_SAMPLE_F64 },
	};

	for (size_t i = 0; i < sizeof(kinds) / sizeof(kinds[0]); i++)
		if (kinds[i].fmt == p->fmt && kinds[i].bps == p->bps) {
			*t = kinds[i].t;
			return 0;
		}
	return -EINVAL;
}

/* The current page's kind, checked against what we read. */
static int tif_page_kind(TIFF *tif, unsigned k, struct tif_page *p, const char *path,
			 struct vox_err *err)
{
	memset(p, 0, sizeof(*p));
	if (!TIFFGetField(tif, TIFFTAG_IMAGEWIDTH, &p->w) ||
	    !TIFFGetField(tif, TIFFTAG_IMAGELENGTH, &p->h))
		return vox_err_set(err, -EPROTO, "%s: TIFF page %u has no size", path, k + 1);
	TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &p->bps);
	TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &p->spp);
	TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &p->fmt);
	TIFFGetFieldDefaulted(tif, TIFFTAG_PLANARCONFIG, &p->planar);
	if (!TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &p->photo))
		p->photo = PHOTOMETRIC_MINISBLACK;
	if (p->spp != 1 || (p->photo != PHOTOMETRIC_MINISBLACK &&
			    p->photo != PHOTOMETRIC_MINISWHITE))
		return vox_err_set(err, -EINVAL, "%s: TIFF page %u is not grey (%u samples per "
				   "pixel, photometric %u); only grey stacks are read", path, k + 1,
				   p->spp, p->photo);
	if (tif_sample_type(p, &p->type))
		return vox_err_set(err, -EINVAL, "%s: TIFF page %u has %u-bit samples of format %u "
				   "(8/16/32-bit integers, 32/64-bit floats are read)", path, k + 1,
				   p->bps, p->fmt);
	return 0;
}

/* Bytes the current page's strips or tiles hold (capped by the file size). */
static uint64_t tif_page_bytes(TIFF *tif, uint64_t file_size)
{
	uint32_t n = TIFFIsTiled(tif) ? TIFFNumberOfTiles(tif) : TIFFNumberOfStrips(tif);
	uint64_t *counts = NULL, sum = 0;

	if (!TIFFGetField(tif, TIFFIsTiled(tif) ? TIFFTAG_TILEBYTECOUNTS : TIFFTAG_STRIPBYTECOUNTS,
			  &counts) || !counts)
		return 0;
	for (uint32_t i = 0; i < n; i++)
		sum += counts[i] < file_size ? counts[i] : file_size;
	return sum;
}

/* Walk every page: count them, check they agree, and that their bytes can hold them. */
static int tif_scan(TIFF *tif, struct tif_page *first, uint32_t *pages, uint64_t file_size,
		    const char *path, struct vox_err *err)
{
	uint32_t k = 0;
	int rc;

	do {
		struct tif_page p;
		uint16_t comp;
		uint64_t need, have;

		if (k >= VOX_DIM_MAX)
			return vox_err_set(err, -EINVAL, "%s: TIFF has more than %u pages", path,
					   VOX_DIM_MAX);
		rc = tif_page_kind(tif, k, k ? &p : first, path, err);
		if (rc)
			return rc;
		if (k && (p.w != first->w || p.h != first->h || p.type != first->type))
			return vox_err_set(err, -EINVAL, "%s: TIFF page %u is %ux%u %s, page 1 %ux%u %s",
					   path, k + 1, p.w, p.h, vox_sample_name(p.type), first->w,
					   first->h, vox_sample_name(first->type));
		rc = vox_grid_check(first->w, first->h, 1, first->type, path, err);
		if (rc)
			return rc;
		TIFFGetFieldDefaulted(tif, TIFFTAG_COMPRESSION, &comp);
		need = (uint64_t)first->w * first->h * (first->bps / 8);
		have = tif_page_bytes(tif, file_size);
		if (comp == COMPRESSION_NONE ? have < need : have * TIF_MAX_RATIO < need)
			return vox_err_set(err, -EPROTO, "%s: TIFF page %u holds %" PRIu64 " bytes, "
					   "too few for %ux%u %s samples (truncated?)", path, k + 1,
					   have, first->w, first->h, vox_sample_name(first->type));
		k++;
	} while (TIFFReadDirectory(tif));
	*pages = k;
	return 0;
}

/* Copy a decoded block of @bw x @bh samples at (@x0, @y0) into the page @dst. */
static void tif_put(uint8_t *dst, const uint8_t *blk, uint32_t bw, uint32_t bh, uint32_t x0,
		    uint32_t y0, const struct tif_page *p, size_t ss)
{
	uint32_t cw = x0 + bw > p->w ? p->w - x0 : bw, ch = y0 + bh > p->h ? p->h - y0 : bh;

	for (uint32_t y = 0; y < ch; y++)
		memcpy(dst + ((size_t)(y0 + y) * p->w + x0) * ss, blk + (size_t)y * bw * ss, cw * ss);
}

/* The current page's samples into @dst (w * h samples). */
static int tif_read_page(TIFF *tif, const struct tif_page *p, uint8_t *dst, uint8_t *buf,
			 size_t bufsize, const char *path, unsigned k, struct tif_ctx *c,
			 struct vox_err *err)
{
	size_t ss = vox_sample_size(p->type);
	uint32_t tw = p->w, th = 1;

	if (TIFFIsTiled(tif)) {
		TIFFGetField(tif, TIFFTAG_TILEWIDTH, &tw);
		TIFFGetField(tif, TIFFTAG_TILELENGTH, &th);
	} else {
		TIFFGetFieldDefaulted(tif, TIFFTAG_ROWSPERSTRIP, &th);
		th = th > p->h ? p->h : th;
	}
	if ((uint64_t)tw * th * ss > bufsize || tw == 0 || th == 0)
		return vox_err_set(err, -EPROTO, "%s: TIFF page %u: bad strip or tile size", path,
				   k + 1);
	for (uint32_t y = 0; y < p->h; y += th)
		for (uint32_t x = 0; x < p->w; x += tw) {
			bool tiled = TIFFIsTiled(tif);
			uint32_t rows = y + th > p->h ? p->h - y : th;
			/* a strip's last rows may be missing at the image's end, a tile is whole */
			tmsize_t need = (tmsize_t)((uint64_t)tw * (tiled ? th : rows) * ss);
			tmsize_t r = tiled
				? TIFFReadEncodedTile(tif, TIFFComputeTile(tif, x, y, 0, 0), buf,
						      (tmsize_t)bufsize)
				: TIFFReadEncodedStrip(tif, TIFFComputeStrip(tif, y, 0), buf,
						       (tmsize_t)bufsize);

			if (r < 0)
				return vox_err_set(err, -EPROTO, "%s: TIFF page %u: %s", path, k + 1,
						   c->msg[0] ? c->msg : "cannot decode");
			if (r < need)
				return vox_err_set(err, -EPROTO, "%s: TIFF page %u: a strip or tile of "
						   "%lld bytes, expected %lld (truncated?)", path, k + 1,
						   (long long)r, (long long)need);
			tif_put(dst, buf, tw, th, x, y, p, ss);
		}
	return 0;
}

/* min-is-white pages: invert (the largest sample value is white). */
static void tif_invert(struct vox_grid *g, size_t from, size_t n)
{
	for (size_t i = from; i < from + n; i++) {
		if (g->type == VOX_SAMPLE_U8)
			((uint8_t *)g->data)[i] = (uint8_t)(255 - ((uint8_t *)g->data)[i]);
		else if (g->type == VOX_SAMPLE_U16)
			((uint16_t *)g->data)[i] = (uint16_t)(65535 - ((uint16_t *)g->data)[i]);
	}
}

/* ImageJ's "key=value" line in @desc, or NULL. */
static const char *tif_ij_value(const char *desc, const char *key, char *buf, size_t len)
{
	size_t k = strlen(key);

	for (const char *p = desc; p && *p; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : NULL)
		if (strncmp(p, key, k) == 0 && p[k] == '=') {
			snprintf(buf, len, "%.*s", (int)strcspn(p + k + 1, "\r\n"), p + k + 1);
			return buf;
		}
	return NULL;
}

/* Voxel size and unit from the first page's tags and ImageJ's description. */
static int tif_geometry(TIFF *tif, struct vox_grid *g, const char *path, struct vox_err *err)
{
	const char *desc = NULL, *s;
	float xr = 0, yr = 0;
	uint16_t ru = RESUNIT_NONE;
	char v[64];
	double f = 1;

	TIFFSetDirectory(tif, 0);
	if (TIFFGetField(tif, TIFFTAG_IMAGEDESCRIPTION, &desc) && desc &&
	    strncmp(desc, "ImageJ=", 7) == 0) {
		if ((s = tif_ij_value(desc, "channels", v, sizeof(v))) && atoi(s) > 1)
			return vox_err_set(err, -EINVAL, "%s: an ImageJ hyperstack of %s channels; "
					   "split the channels first", path, s);
		if ((s = tif_ij_value(desc, "frames", v, sizeof(v))) && atoi(s) > 1)
			return vox_err_set(err, -EINVAL, "%s: an ImageJ hyperstack of %s frames; "
					   "save one frame", path, s);
		if ((s = tif_ij_value(desc, "unit", v, sizeof(v))))
			snprintf(g->unit, sizeof(g->unit), "%s", strncmp(s, "\\u00B5", 6) == 0 ||
				 strcmp(s, "micron") == 0 ? "um" : s);
		if ((s = tif_ij_value(desc, "spacing", v, sizeof(v))) && strtod(s, NULL) > 0) {
			g->spacing[2] = strtod(s, NULL);
			g->have_spacing[2] = true;
		}
	}
	TIFFGetFieldDefaulted(tif, TIFFTAG_RESOLUTIONUNIT, &ru);
	if (ru == RESUNIT_INCH || ru == RESUNIT_CENTIMETER) {
		f = ru == RESUNIT_INCH ? 25.4 : 10.0;
		snprintf(g->unit, sizeof(g->unit), "mm");
	}
	if (TIFFGetField(tif, TIFFTAG_XRESOLUTION, &xr) && xr > 0 && isfinite(xr)) {
		g->spacing[0] = f / xr;
		g->have_spacing[0] = true;
	}
	if (TIFFGetField(tif, TIFFTAG_YRESOLUTION, &yr) && yr > 0 && isfinite(yr)) {
		g->spacing[1] = f / yr;
		g->have_spacing[1] = true;
	}
	snprintf(g->format, sizeof(g->format), "TIFF");
	return 0;
}

/* Every page into @g, allocated here. */
static int tif_read_pages(TIFF *tif, const struct tif_page *p, uint32_t pages, struct vox_grid *g,
			  const char *path, struct tif_ctx *c, struct vox_err *err)
{
	size_t plane = (size_t)p->w * p->h, ss = vox_sample_size(p->type);
	tmsize_t bs = TIFFIsTiled(tif) ? TIFFTileSize(tif) : TIFFStripSize(tif);
	uint8_t *buf;
	int rc = vox_grid_alloc(g, p->w, p->h, pages, p->type, path, err);

	if (rc)
		return rc;
	buf = bs > 0 && (uint64_t)bs <= TIF_MAX_ALLOC ? vox_malloc((size_t)bs) : NULL;
	if (!buf) {
		vox_grid_release(g);
		return vox_err_set(err, bs > 0 ? -ENOMEM : -EPROTO, "%s: TIFF strip or tile buffer "
				   "of %lld bytes", path, (long long)bs);
	}
	/* the pages in order, one directory after the other (no seek from the first each time) */
	for (uint32_t k = 0; k < pages && rc == 0; k++) {
		uint16_t photo = PHOTOMETRIC_MINISBLACK;

		if (k ? !TIFFReadDirectory(tif) : !TIFFSetDirectory(tif, 0)) {
			rc = vox_err_set(err, -EPROTO, "%s: TIFF page %u: %s", path, k + 1,
					 c->msg[0] ? c->msg : "cannot read");
			break;
		}
		if (TIFFIsTiled(tif) ? TIFFTileSize(tif) > bs : TIFFStripSize(tif) > bs)
			rc = vox_err_set(err, -EPROTO, "%s: TIFF page %u: strips or tiles larger "
					 "than page 1's", path, k + 1);
		if (rc == 0)
			rc = tif_read_page(tif, p, (uint8_t *)g->data + k * plane * ss, buf,
					   (size_t)bs, path, k, c, err);
		TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photo);
		if (rc == 0 && photo == PHOTOMETRIC_MINISWHITE)
			tif_invert(g, k * plane, plane);
	}
	vox_free(buf);
	if (rc)
		vox_grid_release(g);
	return rc;
}

int vox_tiff_read(const char *path, struct vox_grid *g, struct vox_err *err)
{
	struct tif_ctx c = { .path = path };
	struct tif_page first;
	struct stat st;
	uint32_t pages = 0;
	TIFF *tif;
	int rc;

	if (stat(path, &st) < 0) {
		int e = errno;

		return vox_err_set(err, -e, "%s: cannot open: %s", path, strerror(e));
	}
	tif = tif_open(path, "rm", &c, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL);
	if (!tif)
		return vox_err_set(err, -EPROTO, "%s: not a readable TIFF: %s", path,
				   c.msg[0] ? c.msg : "libtiff refused it");
	rc = tif_scan(tif, &first, &pages, (uint64_t)st.st_size, path, err);
	if (rc == 0 && c.msg[0])
		rc = vox_err_set(err, -EPROTO, "%s: TIFF: %s", path, c.msg);
	if (rc == 0)
		rc = vox_grid_check(first.w, first.h, pages, first.type, path, err);
	if (rc == 0)
		rc = tif_geometry(tif, g, path, err);
	if (rc == 0)
		rc = tif_read_pages(tif, &first, pages, g, path, &c, err);
	TIFFClose(tif);
	return rc;
}

/* ---- writing ----------------------------------------------------------- */

/* A growing memory file for libtiff. */
struct tif_mem {
	uint8_t *buf;
	size_t len, cap, pos;
	bool nomem;
};

static tmsize_t mem_read(thandle_t h, void *p, tmsize_t n)
{
	struct tif_mem *m = (struct tif_mem *)h;
	size_t k = m->pos < m->len ? m->len - m->pos : 0;

	k = (size_t)n < k ? (size_t)n : k;
	memcpy(p, m->buf + m->pos, k);
	m->pos += k;
	return (tmsize_t)k;
}

static tmsize_t mem_write(thandle_t h, void *p, tmsize_t n)
{
	struct tif_mem *m = (struct tif_mem *)h;
	size_t end = m->pos + (size_t)n;

	if (end > m->cap) {
		size_t cap = m->cap ? m->cap : 65536;
		uint8_t *b;

		while (cap < end)
			cap *= 2;
		b = vox_realloc(m->buf, cap);
		if (!b) {
			m->nomem = true;
			return -1;
		}
		m->buf = b;
		m->cap = cap;
	}
	if (m->pos > m->len)
		memset(m->buf + m->len, 0, m->pos - m->len);
	memcpy(m->buf + m->pos, p, (size_t)n);
	m->pos = end;
	m->len = end > m->len ? end : m->len;
	return n;
}

static toff_t mem_seek(thandle_t h, toff_t off, int whence)
{
	struct tif_mem *m = (struct tif_mem *)h;
	uint64_t base = whence == SEEK_CUR ? m->pos : whence == SEEK_END ? m->len : 0;

	m->pos = (size_t)(base + off);
	return m->pos;
}

static int mem_close(thandle_t h)
{
	(void)h;
	return 0;
}

static toff_t mem_size(thandle_t h)
{
	return ((struct tif_mem *)h)->len;
}

static int mem_map(thandle_t h, void **base, toff_t *size)
{
	(void)h, (void)base, (void)size;
	return 0;
}

static void mem_unmap(thandle_t h, void *base, toff_t size)
{
	(void)h, (void)base, (void)size;
}

/* ImageJ's description of a stack of @dz slices: what Fiji reads the calibration from. */
static void tif_ij_desc(uint32_t dz, const double spacing[3], const char *unit, char *buf,
			size_t len)
{
	int n = snprintf(buf, len, "ImageJ=1.11a\nimages=%u\nslices=%u\n", dz, dz);

	if (unit[0] && !strpbrk(unit, "\n="))
		n += snprintf(buf + n, len - (size_t)n, "unit=%s\n",
			      strcmp(unit, "um") == 0 ? "micron" : unit);
	snprintf(buf + n, len - (size_t)n, "spacing=%.9g\nloop=false\n", spacing[2]);
}

static int tif_write_pages(TIFF *tif, const struct vox_grid *g, const double spacing[3],
			   const char *unit)
{
	size_t plane = (size_t)g->dim[0] * g->dim[1] * vox_sample_size(g->type);
	uint16_t fmt = g->type == VOX_SAMPLE_F32 || g->type == VOX_SAMPLE_F64 ? SAMPLEFORMAT_IEEEFP :
		       g->type == VOX_SAMPLE_I8 || g->type == VOX_SAMPLE_I16 ||
		       g->type == VOX_SAMPLE_I32 ? SAMPLEFORMAT_INT : SAMPLEFORMAT_UINT;
	char desc[256];

	tif_ij_desc(g->dim[2], spacing, unit, desc, sizeof(desc));
	for (uint32_t z = 0; z < g->dim[2]; z++) {
		TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, g->dim[0]);
		TIFFSetField(tif, TIFFTAG_IMAGELENGTH, g->dim[1]);
		TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, (uint16_t)(8 * vox_sample_size(g->type)));
		if (fmt != SAMPLEFORMAT_UINT)   /* the default: 8-bit stacks stay as they were */
			TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, fmt);
		TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, 1);
		TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
		TIFFSetField(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
		TIFFSetField(tif, TIFFTAG_COMPRESSION, COMPRESSION_NONE);
		TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, g->dim[1]);
		TIFFSetField(tif, TIFFTAG_SUBFILETYPE, g->dim[2] > 1 ? FILETYPE_PAGE : 0);
		TIFFSetField(tif, TIFFTAG_XRESOLUTION, (float)(1.0 / spacing[0]));
		TIFFSetField(tif, TIFFTAG_YRESOLUTION, (float)(1.0 / spacing[1]));
		TIFFSetField(tif, TIFFTAG_RESOLUTIONUNIT, RESUNIT_NONE);
		if (z == 0)
			TIFFSetField(tif, TIFFTAG_IMAGEDESCRIPTION, desc);
		if (TIFFWriteEncodedStrip(tif, 0, (uint8_t *)g->data + z * plane,
					  (tmsize_t)plane) < 0 ||
		    !TIFFWriteDirectory(tif))
			return -EIO;
	}
	return 0;
}

/* The whole memory file to @path through a sink. */
static int tif_emit(const struct tif_mem *m, const char *path, struct vox_err *err)
{
	struct vox_sink s;
	int rc = vox_sink_open(&s, path, err);

	if (rc == 0)
		rc = vox_sink_write(&s, m->buf, m->len, err);
	if (rc == 0)
		rc = vox_sink_commit(&s, err);
	else
		vox_sink_abort(&s);
	return rc;
}

static TIFF *tif_mem_open(struct tif_mem *m, const char *path, struct tif_ctx *c)
{
	c->path = path;
	return tif_open(path, "w", c, (thandle_t)m, mem_read, mem_write, mem_seek, mem_close,
			mem_size, mem_map, mem_unmap);
}

int vox_tiff_save_grid(const struct vox_grid *g, const double spacing[3], const char *unit,
		       const char *path, struct vox_err *err)
{
	struct tif_ctx c = { .path = path };
	struct tif_mem m = { 0 };
	TIFF *tif;
	int rc;

	if (!vox_volume_count(g->dim[0], g->dim[1], g->dim[2]))
		return vox_err_set(err, -EINVAL, "%s: volume has bad dimensions %ux%ux%u",
				   path, g->dim[0], g->dim[1], g->dim[2]);
	tif = tif_mem_open(&m, path, &c);
	if (!tif)
		return vox_err_set(err, -ENOMEM, "%s: cannot start a TIFF: %s", path,
				   c.msg[0] ? c.msg : "out of memory");
	rc = tif_write_pages(tif, g, spacing, unit);
	TIFFClose(tif);
	if (rc || m.nomem)
		rc = vox_err_set(err, m.nomem ? -ENOMEM : -EIO, "%s: TIFF: %s", path,
				 m.nomem ? "out of memory" : c.msg[0] ? c.msg : "write failed");
	else
		rc = tif_emit(&m, path, err);
	vox_free(m.buf);
	return rc;
}

int vox_tiff_save(const struct vox_volume *v, const char *path, struct vox_err *err)
{
	struct vox_grid g;

	vox_grid_of_volume(&g, v);
	return vox_tiff_save_grid(&g, v->spacing, v->unit, path, err);
}

/* ---- page lists (turntables) ------------------------------------------- */

struct vox_tiff_pages {
	struct tif_mem m;
	struct tif_ctx c;
	TIFF *tif;
	unsigned n;
};

struct vox_tiff_pages *vox_tiff_pages_new(void)
{
	struct vox_tiff_pages *t = vox_calloc(1, sizeof(*t));

	if (!t)
		return NULL;
	t->tif = tif_mem_open(&t->m, "turntable", &t->c);
	if (!t->tif) {
		vox_free(t->m.buf);
		vox_free(t);
		errno = ENOMEM;
		return NULL;
	}
	return t;
}

int vox_tiff_pages_add(struct vox_tiff_pages *t, const uint8_t *pix, uint32_t w, uint32_t h,
		       const struct vox_lut *lut, struct vox_err *err)
{
	bool rgb = lut && !vox_lut_is_grey(lut);
	size_t n = (size_t)w * h, k = rgb ? 3 : 1;
	uint8_t *row = NULL;
	int rc = 0;

	if (!w || !h || w > VOX_DIM_MAX * 4 || h > VOX_DIM_MAX * 4)
		return vox_err_set(err, -EINVAL, "TIFF page: bad size %ux%u", w, h);
	if (rgb) {
		row = vox_malloc(n * 3);
		if (!row)
			return vox_err_set(err, -ENOMEM, "TIFF page: out of memory");
		for (size_t i = 0; i < n; i++) {
			row[3 * i] = lut->r[pix[i]];
			row[3 * i + 1] = lut->g[pix[i]];
			row[3 * i + 2] = lut->b[pix[i]];
		}
	}
	TIFFSetField(t->tif, TIFFTAG_IMAGEWIDTH, w);
	TIFFSetField(t->tif, TIFFTAG_IMAGELENGTH, h);
	TIFFSetField(t->tif, TIFFTAG_BITSPERSAMPLE, 8);
	TIFFSetField(t->tif, TIFFTAG_SAMPLESPERPIXEL, (uint16_t)k);
	TIFFSetField(t->tif, TIFFTAG_PHOTOMETRIC, rgb ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK);
	TIFFSetField(t->tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
	TIFFSetField(t->tif, TIFFTAG_COMPRESSION, COMPRESSION_ADOBE_DEFLATE);
	TIFFSetField(t->tif, TIFFTAG_ROWSPERSTRIP, h);
	TIFFSetField(t->tif, TIFFTAG_SUBFILETYPE, FILETYPE_PAGE);
	if (TIFFWriteEncodedStrip(t->tif, 0, rgb ? row : (uint8_t *)pix, (tmsize_t)(n * k)) < 0 ||
	    !TIFFWriteDirectory(t->tif) || t->m.nomem)
		rc = vox_err_set(err, t->m.nomem ? -ENOMEM : -EIO, "TIFF page %u: %s", t->n + 1,
				 t->m.nomem ? "out of memory" : t->c.msg[0] ? t->c.msg : "write failed");
	else
		t->n++;
	vox_free(row);
	return rc;
}

int vox_tiff_pages_save(struct vox_tiff_pages *t, const char *path, struct vox_err *err)
{
	int rc;

	TIFFClose(t->tif);
	t->tif = NULL;
	if (!t->n)
		rc = vox_err_set(err, -EINVAL, "%s: no TIFF page to write", path);
	else if (t->m.nomem)
		rc = vox_err_set(err, -ENOMEM, "%s: TIFF: out of memory", path);
	else
		rc = tif_emit(&t->m, path, err);
	vox_tiff_pages_free(t);
	return rc;
}

void vox_tiff_pages_free(struct vox_tiff_pages *t)
{
	if (!t)
		return;
	if (t->tif)
		TIFFClose(t->tif);
	vox_free(t->m.buf);
	vox_free(t);
}
