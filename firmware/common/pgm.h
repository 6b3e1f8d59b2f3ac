/*
 * pgm.h - binary PGM images (netpbm "P5"): one slice of a slices: folder.
 *
 * Read: maxval 1..255 (8-bit samples) or 256..65535 (16-bit, big-endian in
 * the file), comments in the header; the raster must be exactly there.
 *
 * Threading: reentrant.
 */
#ifndef VOX_PGM_H
#define VOX_PGM_H

#include "error.h"
#include "grid.h"

/*
 * Read @path into the empty grid *@g as a W x H x 1 grid of uint8 or uint16
 * samples.  Returns 0, or a negative errno with a message naming the file:
 * -ENOENT/... cannot open; -EPROTO not a P5 PGM, a bad header, truncated or
 * trailing data; -EINVAL/-EOVERFLOW sizes out of range; -ENOMEM.  On failure
 * @g holds no samples.
 */
int vox_pgm_read(const char *path, struct vox_grid *g, struct vox_err *err);

#endif
