/*
 * lut.h - colour look-up tables: the four built-in ones and LUT files.
 *
 * A LUT maps an 8-bit pixel value i to the colour (r[i], g[i], b[i]), each
 * 0..255.  (The seed's frame grabber took 0..63 per entry; we keep 8 bits
 * throughout and leave any DAC scaling to the display backend.)
 *
 * The built-in tables, as the seed's init.lut (documented in full in
 * tools/genlut.c, which generates lut_default.h):
 *   0  grey
 *   1  inverse grey
 *   2  colour scale: black, blue, cyan, green, yellow, red, white
 *   3  16-band mixed colour scale (grey, red, green, blue, yellow, cyan,
 *      magenta and nine two-channel ramps over a third channel held at 1/3,
 *      2/3 or full), each band a ramp over 16 entries
 *
 * LUT file: exactly VOX_LUT_FILE_SIZE (768) bytes, 256 red then 256 green
 * then 256 blue, one byte each: the seed's 3x256-byte layout, which is also
 * ImageJ's raw .lut.
 *
 * All functions are reentrant; the built-in tables are read-only.
 */
#ifndef VOX_LUT_H
#define VOX_LUT_H

#include <stdbool.h>
#include <stdint.h>

#include "error.h"

#define VOX_LUT_BUILTIN_COUNT 4u
#define VOX_LUT_FILE_SIZE 768u

struct vox_lut {
	uint8_t r[256], g[256], b[256];
};

/* Built-in table @n (0..3), or NULL for any other @n.  Static storage: do not free. */
const struct vox_lut *vox_lut_builtin(unsigned n);

/*
 * Read the LUT file @path into *@out.  Returns 0, or a negative errno with a
 * message naming the file:
 *   -ENOENT/-EACCES/-EISDIR/... the file cannot be opened or read
 *   -EPROTO   the file is not exactly 768 bytes (the message gives its size)
 * On failure *@out is untouched.
 */
int vox_lut_load(const char *path, struct vox_lut *out, struct vox_err *err);

/*
 * Write @lut to the LUT file @path.  The bytes go to a temporary file in the
 * same directory (mode 0644), which is then renamed over @path, so a failed
 * save leaves no partial file and any previous file intact.  Returns 0 or a
 * negative errno (from open/write/fsync/rename) with a message naming the file.
 */
int vox_lut_save(const char *path, const struct vox_lut *lut, struct vox_err *err);

/* True if @lut is the identity grey table: r[i] == g[i] == b[i] == i for all i. */
bool vox_lut_is_grey(const struct vox_lut *lut);

#endif
