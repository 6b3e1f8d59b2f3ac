/*
 * preview.h - the current image on a text console, for users who have only
 * a serial line: ANSI 256-colour half blocks through the active LUT (two
 * pixels a cell, the upper as foreground of U+2580, the lower as
 * background), or plain ASCII for dumb terminals (one character a cell
 * from a 10-step ramp of the LUT colour's luminance).  Scaled down to fit
 * @cols x @rows cells keeping the aspect ratio (a cell taken as twice as
 * tall as wide), by box averaging of the LUT colours; never scaled up.
 *
 * Reentrant.
 */
#ifndef VOX_PREVIEW_H
#define VOX_PREVIEW_H

#include <stddef.h>
#include <stdint.h>

#include "common/lut.h"

enum vox_preview_kind { VOX_PREVIEW_ANSI256, VOX_PREVIEW_ASCII };

/* The xterm 256-colour index nearest to (@r, @g, @b): the 6x6x6 cube or the grey ramp. */
uint8_t vox_preview_colour(uint8_t r, uint8_t g, uint8_t b);

/*
 * The bytes that draw @pix (@w x @h, through @lut) as lines of at most
 * @cols cells, at most @rows lines, each line ended by "\r\n" (ANSI lines
 * reset the attributes first).  Returns a buffer the caller frees with
 * vox_free, its length in *@len; NULL with errno (EINVAL: an empty image
 * or a console under 1x1, ENOMEM).
 */
char *vox_preview(const uint8_t *pix, uint32_t w, uint32_t h, const struct vox_lut *lut,
		  unsigned cols, unsigned rows, enum vox_preview_kind kind, size_t *len);

#endif
