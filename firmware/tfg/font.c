/*
 * font.c - PSF1/PSF2 parsing and the built-in font.
 *
 * PSF1: 2-byte magic 36 04, mode (bit 0: 512 glyphs, bits 1/2: a Unicode
 * table follows), charsize = height; width is 8.  The table holds, per glyph,
 * little-endian 16-bit code points ending in 0xFFFF, with 0xFFFE starting
 * the glyph's multi-code-point sequences.  PSF2: a 32-byte little-endian
 * header (magic 72 b5 4a 86, version, headersize, flags, length, charsize,
 * height, width); flag bit 0 means a table of UTF-8 code points per glyph,
 * 0xFF ending a glyph and 0xFE starting its sequences.  Only single code
 * points below 256 matter here (text is Latin-1), so the table becomes one
 * 256-entry byte-to-glyph map; the first glyph naming a code point wins.
 */
#include "tfg/font.h"

#include <string.h>
#include <zlib.h>

#include "common/alloc.h"

#define PSF1_MAGIC0 0x36
#define PSF1_MAGIC1 0x04
#define PSF1_MODE512 0x01
#define PSF1_MODEHASTAB 0x06
#define PSF2_MAGIC 0x864ab572u
#define PSF2_HAS_UNICODE_TABLE 0x01u
#define NO_GLYPH 0xffffffffu

struct vox_font {
	uint32_t width, height, count, stride; /* stride: bytes per glyph row */
	const uint8_t *bits;                   /* count * height * stride bytes */
	const uint32_t *map;                   /* Latin-1 byte -> glyph: own_map or the built-in table */
	uint32_t own_map[256];
	bool builtin;
};

#include "tfg/font_builtin.h"

static const struct vox_font font_builtin = {
	.width = FONT_BUILTIN_WIDTH,
	.height = FONT_BUILTIN_HEIGHT,
	.count = FONT_BUILTIN_COUNT,
	.stride = (FONT_BUILTIN_WIDTH + 7) / 8,
	.bits = font_builtin_bits,
	.map = font_builtin_map,
	.builtin = true,
};

static uint32_t rd32(const uint8_t *p)
{
	return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static void font_map_set(struct vox_font *f, uint32_t cp, uint32_t glyph)
{
	if (cp < 256 && f->own_map[cp] == NO_GLYPH)
		f->own_map[cp] = glyph;
}

/* After the table: bytes nobody named show '?' (or glyph 0). */
static void font_map_finish(struct vox_font *f, bool had_table)
{
	uint32_t q;

	if (!had_table) {
		for (uint32_t c = 0; c < 256; c++)
			f->own_map[c] = c < f->count ? c : NO_GLYPH;
	}
	q = f->own_map['?'] != NO_GLYPH ? f->own_map['?'] : 0;
	for (uint32_t c = 0; c < 256; c++)
		if (f->own_map[c] == NO_GLYPH)
			f->own_map[c] = q;
	f->map = f->own_map;
}

/* PSF1 table: 16-bit units; each glyph's list ends with 0xFFFF. */
static int psf1_table(struct vox_font *f, const uint8_t *p, size_t n, const char *name,
		      struct vox_err *err)
{
	size_t i = 0;

	for (uint32_t g = 0; g < f->count; g++) {
		bool seq = false;

		for (;;) {
			uint32_t u;

			if (i + 2 > n)
				return vox_err_set(err, -EPROTO,
						   "%s: PSF1 Unicode table ends inside glyph %u", name, g);
			u = (uint32_t)p[i] | (uint32_t)p[i + 1] << 8;
			i += 2;
			if (u == 0xffff)
				break;
			if (u == 0xfffe)
				seq = true;
			else if (!seq)
				font_map_set(f, u, g);
		}
	}
	return 0;
}

/* One UTF-8 code point at p[*i]; 0xFFFFFFFF for a malformed one (skipped). */
static uint32_t utf8_next(const uint8_t *p, size_t n, size_t *i)
{
	uint8_t c = p[(*i)++];
	unsigned more = c >= 0xf0 ? 3 : c >= 0xe0 ? 2 : c >= 0xc0 ? 1 : 0;
	uint32_t cp = more == 3 ? c & 0x07u : more == 2 ? c & 0x0fu : more == 1 ? c & 0x1fu : c;

	if (c >= 0x80 && more == 0)
		return NO_GLYPH;
	for (; more; more--) {
		if (*i >= n || (p[*i] & 0xc0) != 0x80)
			return NO_GLYPH;
		cp = cp << 6 | (p[(*i)++] & 0x3fu);
	}
	return cp;
}

/* PSF2 table: UTF-8; 0xFF ends a glyph, 0xFE starts its sequences. */
static int psf2_table(struct vox_font *f, const uint8_t *p, size_t n, const char *name,
		      struct vox_err *err)
{
	size_t i = 0;

	for (uint32_t g = 0; g < f->count; g++) {
		bool seq = false;

		for (;;) {
			if (i >= n)
				return vox_err_set(err, -EPROTO,
						   "%s: PSF2 Unicode table ends inside glyph %u", name, g);
			if (p[i] == 0xff) {
				i++;
				break;
			}
			if (p[i] == 0xfe) {
				seq = true;
				i++;
				continue;
			}
			uint32_t cp = utf8_next(p, n, &i);

			if (!seq && cp != NO_GLYPH)
				font_map_set(f, cp, g);
		}
	}
	return 0;
}

/* Header fields of either version, checked; *@table set past the glyphs. */
struct psf_hdr {
	uint32_t width, height, count, charsize, offset;
	bool has_table, v2;
};

static int psf_header(const uint8_t *b, size_t n, const char *name, struct psf_hdr *h,
		      struct vox_err *err)
{
	if (n >= 2 && b[0] == PSF1_MAGIC0 && b[1] == PSF1_MAGIC1) {
		if (n < 4)
			return vox_err_set(err, -EPROTO, "%s: PSF1 header truncated (%zu bytes)", name, n);
		*h = (struct psf_hdr){ .width = 8, .height = b[3], .charsize = b[3],
				       .count = b[2] & PSF1_MODE512 ? 512 : 256, .offset = 4,
				       .has_table = (b[2] & PSF1_MODEHASTAB) != 0 };
	} else if (n >= 4 && rd32(b) == PSF2_MAGIC) {
		if (n < 32)
			return vox_err_set(err, -EPROTO, "%s: PSF2 header truncated (%zu bytes)", name, n);
		if (rd32(b + 4) != 0)
			return vox_err_set(err, -EPROTO, "%s: PSF2 version %u (only 0 is defined)",
					   name, rd32(b + 4));
		*h = (struct psf_hdr){ .offset = rd32(b + 8), .count = rd32(b + 16),
				       .charsize = rd32(b + 20), .height = rd32(b + 24),
				       .width = rd32(b + 28), .v2 = true,
				       .has_table = (rd32(b + 12) & PSF2_HAS_UNICODE_TABLE) != 0 };
		if (h->offset < 32 || h->offset > n)
			return vox_err_set(err, -EPROTO, "%s: PSF2 header size %u outside the file (%zu bytes)",
					   name, h->offset, n);
	} else {
		return vox_err_set(err, -EPROTO, "%s: not a PSF font (bad magic)", name);
	}
	if (h->count == 0 || h->count > VOX_FONT_GLYPHS_MAX)
		return vox_err_set(err, -EINVAL, "%s: glyph count %u outside 1..%u", name, h->count,
				   VOX_FONT_GLYPHS_MAX);
	if (h->width == 0 || h->width > VOX_FONT_DIM_MAX || h->height == 0 ||
	    h->height > VOX_FONT_DIM_MAX)
		return vox_err_set(err, -EINVAL, "%s: glyph size %ux%u outside 1..%u", name, h->width,
				   h->height, VOX_FONT_DIM_MAX);
	if (h->charsize != h->height * ((h->width + 7) / 8))
		return vox_err_set(err, -EPROTO, "%s: glyph size %u bytes, but %ux%u needs %u", name,
				   h->charsize, h->width, h->height, h->height * ((h->width + 7) / 8));
	if ((uint64_t)h->count * h->charsize > n - h->offset)
		return vox_err_set(err, -EPROTO, "%s: %u glyphs of %u bytes, but only %zu bytes follow the header",
				   name, h->count, h->charsize, n - h->offset);
	return 0;
}

struct vox_font *vox_font_parse(const uint8_t *buf, size_t n, const char *name,
				struct vox_err *err)
{
	struct psf_hdr h = { 0 };
	struct vox_font *f;
	uint8_t *bits;
	size_t glyph_bytes, tab;
	int rc;

	if (!name)
		name = "font";
	rc = psf_header(buf, n, name, &h, err);
	if (rc)
		goto err_set;
	glyph_bytes = (size_t)h.count * h.charsize;
	f = vox_calloc(1, sizeof(*f));
	bits = vox_malloc(glyph_bytes);
	if (!f || !bits) {
		rc = vox_err_set(err, -ENOMEM, "%s: out of memory for %u glyphs", name, h.count);
		goto err_free;
	}
	memcpy(bits, buf + h.offset, glyph_bytes);
	*f = (struct vox_font){ .width = h.width, .height = h.height, .count = h.count,
				.stride = (h.width + 7) / 8, .bits = bits };
	for (unsigned c = 0; c < 256; c++)
		f->own_map[c] = NO_GLYPH;
	tab = h.offset + glyph_bytes;
	if (h.has_table) {
		rc = h.v2 ? psf2_table(f, buf + tab, n - tab, name, err)
			  : psf1_table(f, buf + tab, n - tab, name, err);
		if (rc)
			goto err_free;
	}
	font_map_finish(f, h.has_table);
	return f;

err_free:
	vox_free(bits);
	vox_free(f);
err_set:
	errno = -rc;
	return NULL;
}

/* The whole (decompressed) file into a new buffer; gzread passes plain files through. */
static int font_read_file(const char *path, uint8_t **out, size_t *n, struct vox_err *err)
{
	size_t cap = 8192, len = 0;
	uint8_t *buf = NULL, *nb;
	gzFile gz;
	int rc = 0;

	gz = gzopen(path, "rb");
	if (!gz)
		return vox_err_set(err, errno ? -errno : -ENOMEM, "%s: %s", path,
				   strerror(errno ? errno : ENOMEM));
	for (;;) {
		int got;

		if (len == cap || !buf) {
			if (buf)
				cap *= 2;
			nb = vox_realloc(buf, cap);
			if (!nb) {
				rc = vox_err_set(err, -ENOMEM, "%s: out of memory", path);
				goto err_free;
			}
			buf = nb;
		}
		got = gzread(gz, buf + len, (unsigned)(cap - len));
		if (got < 0) {
			int zerr;

			rc = vox_err_set(err, -EPROTO, "%s: %s", path, gzerror(gz, &zerr));
			goto err_free;
		}
		if (got == 0)
			break;
		len += (size_t)got;
		if (len > VOX_FONT_FILE_MAX) {
			rc = vox_err_set(err, -EFBIG, "%s: more than %u bytes: not a console font", path,
					 VOX_FONT_FILE_MAX);
			goto err_free;
		}
	}
	gzclose(gz);
	*out = buf;
	*n = len;
	return 0;

err_free:
	vox_free(buf);
	gzclose(gz);
	return rc;
}

struct vox_font *vox_font_load(const char *path, struct vox_err *err)
{
	struct vox_font *f;
	uint8_t *buf = NULL;
	size_t n = 0;
	int rc;

	rc = font_read_file(path, &buf, &n, err);
	if (rc) {
		errno = -rc;
		return NULL;
	}
	f = vox_font_parse(buf, n, path, err);
	rc = errno;
	vox_free(buf);
	errno = rc;
	return f;
}

const struct vox_font *vox_font_builtin(void)
{
	return &font_builtin;
}

void vox_font_free(const struct vox_font *f)
{
	if (!f || f->builtin)
		return;
	vox_free((void *)f->bits);
	vox_free((void *)f);
}

unsigned vox_font_width(const struct vox_font *f) { return f->width; }
unsigned vox_font_height(const struct vox_font *f) { return f->height; }
unsigned vox_font_count(const struct vox_font *f) { return f->count; }

unsigned vox_font_index(const struct vox_font *f, unsigned char c)
{
	return f->map[c];
}

const uint8_t *vox_font_glyph(const struct vox_font *f, unsigned glyph)
{
	if (glyph >= f->count)
		return NULL;
	return f->bits + (size_t)glyph * f->height * f->stride;
}

bool vox_font_bit(const struct vox_font *f, unsigned glyph, unsigned x, unsigned y)
{
	const uint8_t *g = vox_font_glyph(f, glyph);

	if (!g || x >= f->width || y >= f->height)
		return false;
	return (g[y * f->stride + x / 8] >> (7 - x % 8)) & 1;
}
