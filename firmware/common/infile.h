/*
 * infile.h - a small input file read whole: kernel and table files, LUTs,
 * cluster descriptions.  The reading side of outfile.h.
 *
 * Volumes are not small files: they stream through rawvol.h.
 */
#ifndef VOX_INFILE_H
#define VOX_INFILE_H

#include <stddef.h>

#include "error.h"

/*
 * Read all of @path, at most @max bytes, into a new buffer: *@data holds
 * *@len bytes and a NUL after them (so text parsers may stop at it); the
 * caller frees it with vox_free().  A regular file larger than @max is
 * refused from its size, before anything is allocated; a pipe or device
 * once @max + 1 bytes have come.
 *
 * Returns 0, or a negative errno with *@data untouched (*@len too, but for -EFBIG) and a message that
 * names @path:
 *   -ENOENT, -EACCES, ...  cannot open ("PATH: cannot open: ...")
 *   -EISDIR   a directory
 *   -EFBIG    more than @max bytes; *@len is then the file's size if it is
 *             a regular file, else 0 (callers may word their own message)
 *   -EAGAIN   the file grew while it was read
 *   -ENOMEM
 *   or the errno of a failed fstat() or read()
 */
int vox_infile_read(const char *path, size_t max, char **data, size_t *len,
		    struct vox_err *err);

#endif
