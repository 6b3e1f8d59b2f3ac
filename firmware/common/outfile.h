/*
 * outfile.h - an output file that appears whole or not at all.
 *
 * Data goes to a temporary file next to the target (PATH.tmp.XXXXXX, mode
 * 0644); vox_outfile_commit() fsyncs, closes and renames it over PATH, so a
 * failed or interrupted save leaves any previous file intact.  Used by every
 * writer (volumes, PNG images, LUTs, raw images).
 */
#ifndef VOX_OUTFILE_H
#define VOX_OUTFILE_H

#include <stddef.h>

#include "error.h"

struct vox_outfile {
	const char *path;   /* target, borrowed from the caller */
	char *tmp;          /* temporary name, owned */
	int fd;             /* open temporary file, -1 once closed */
};

/* Create the temporary file for @path.  Returns 0 or a negative errno with a message. */
int vox_outfile_open(struct vox_outfile *f, const char *path, struct vox_err *err);

/* Write all of @buf (short writes and EINTR handled).  Returns 0 or a negative errno. */
int vox_outfile_write(struct vox_outfile *f, const void *buf, size_t len, struct vox_err *err);

/*
 * Make the file durable and give it its name.  On failure the temporary is
 * removed.  Either way @f is finished (no abort needed).  Returns 0 or a
 * negative errno with a message.
 */
int vox_outfile_commit(struct vox_outfile *f, struct vox_err *err);

/* Give up: close and remove the temporary.  Safe after a failed open or commit. */
void vox_outfile_abort(struct vox_outfile *f);

#endif
