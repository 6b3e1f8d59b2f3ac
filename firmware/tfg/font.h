/*
 * font.h - bitmap fonts for the display's text: PSF console fonts (PSF1 and
 * PSF2, plain or gzip'd) and the built-in fallback font.
 *
 * A font has @count glyphs of width x height pixels; glyph row r is
 * (width + 7) / 8 bytes, the leftmost pixel in the top bit of the first byte
 * (the PSF layout).  Text is bytes read as Latin-1: byte c shows the glyph
 * that the font's Unicode table gives for code point c (a font without a
 * table: glyph c), and a byte the font cannot show uses the glyph of '?'
 * (or glyph 0).  Multi-code-point sequences in the table are ignored.
 *
 * The built-in font is Lat15-VGA16 (8x16, 256 glyphs) from Debian's
 * console-setup-linux, generated into font_builtin.h by tools/genfont.c.
 *
 * Fonts are immutable once made; every function is reentrant.
 */
#ifndef VOX_TFG_FONT_H
#define VOX_TFG_FONT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "common/error.h"

#define VOX_FONT_GLYPHS_MAX 65536u     /* glyphs a PSF2 file may declare */
#define VOX_FONT_DIM_MAX    64u        /* largest glyph width or height */
#define VOX_FONT_FILE_MAX   (4u << 20) /* bytes read from a (decompressed) font file */

struct vox_font;

/*
 * Parse the PSF1 or PSF2 font in @buf (@n bytes; copied).  Returns a new
 * font (caller frees with vox_font_free), or NULL with errno set and a
 * message naming @name (used in the message only, may be NULL):
 *   EPROTO  not a PSF font (bad magic), a truncated header, glyph data or
 *           Unicode table shorter than declared, a PSF2 charsize that is not
 *           height * ((width + 7) / 8), a PSF2 version other than 0
 *   EINVAL  a glyph count of 0 or above VOX_FONT_GLYPHS_MAX, a width or
 *           height of 0 or above VOX_FONT_DIM_MAX
 *   ENOMEM
 */
struct vox_font *vox_font_parse(const uint8_t *buf, size_t n, const char *name,
				struct vox_err *err);

/*
 * Read and parse the font file @path, gzip'd (.psf.gz, through zlib) or
 * plain.  NULL with errno as vox_font_parse, or ENOENT/EACCES/... when the
 * file cannot be opened, EPROTO on a corrupt gzip stream, EFBIG when it
 * holds more than VOX_FONT_FILE_MAX bytes.
 */
struct vox_font *vox_font_load(const char *path, struct vox_err *err);

/* The built-in font (static storage: never freed; vox_font_free ignores it). */
const struct vox_font *vox_font_builtin(void);

/* Free @f; NULL and the built-in font are no-ops. */
void vox_font_free(const struct vox_font *f);

unsigned vox_font_width(const struct vox_font *f);
unsigned vox_font_height(const struct vox_font *f);
unsigned vox_font_count(const struct vox_font *f);

/* Glyph index that byte @c shows (see the top of this file). */
unsigned vox_font_index(const struct vox_font *f, unsigned char c);

/* Pixel (@x, @y) of glyph @glyph: true = foreground; false outside the glyph or font. */
bool vox_font_bit(const struct vox_font *f, unsigned glyph, unsigned x, unsigned y);

/* The rows of glyph @glyph (height rows of (width + 7) / 8 bytes), NULL if out of range. */
const uint8_t *vox_font_glyph(const struct vox_font *f, unsigned glyph);

#endif
