/*
 * outfile.h - an output file that appears whole or not at all, and never
 * loses anything that was there.
 *
 * What PATH names decides how it is written:
 *   a regular file, or nothing  data goes to a temporary file next to it
 *                       (NAME.tmp.XXXXXX, NAME cut short when the whole would
 *                       pass NAME_MAX); vox_outfile_commit() fsyncs, closes
 *                       and renames it over PATH, so a failed or interrupted
 *                       save leaves any previous file intact.  A new file
 *                       gets 0666 less the umask; a replaced one keeps its
 *                       permission bits.
 *   a symlink           followed (up to 40 links, dangling ones too) to its
 *                       target, which is written as above: the link stays.
 *   "-"                 standard output, written directly.
 *   a device, FIFO or socket   opened and written directly (a rename would
 *                       replace the node with a regular file).
 *   a directory         refused (-EISDIR).
 * A name longer than NAME_MAX or PATH_MAX fails with -ENAMETOOLONG, saying
 * which.
 *
 * Every temporary is listed until it is committed or removed, so that
 * vox_outfile_unlink_all() (async-signal-safe: front.c calls it when
 * SIGINT, SIGTERM or SIGHUP ends a program) leaves no *.tmp.* behind.  Up to
 * VOX_OUTFILE_LIVE_MAX may be open at once (more: -EMFILE).
 *
 * Used by every writer (volumes, PNG images, LUTs, raw images, histograms).
 * Threading: open, commit and abort from one thread at a time (the list).
 */
#ifndef VOX_OUTFILE_H
#define VOX_OUTFILE_H

#include <stdbool.h>
#include <stddef.h>

#include "error.h"

#define VOX_OUTFILE_LIVE_MAX 16

struct vox_outfile {
	const char *path;   /* as given, borrowed from the caller (messages) */
	char *target;       /* what is replaced: PATH with its symlinks followed, owned */
	char *tmp;          /* temporary name, owned; NULL when written directly */
	int fd;             /* open output, -1 once closed */
	bool direct;        /* a device, FIFO, socket or "-": written in place */
};

/* Open the output for @path as above.  Returns 0 or a negative errno with a message. */
int vox_outfile_open(struct vox_outfile *f, const char *path, struct vox_err *err);

/* Write all of @buf (short writes and EINTR handled).  Returns 0 or a negative errno. */
int vox_outfile_write(struct vox_outfile *f, const void *buf, size_t len, struct vox_err *err);

/*
 * Make the file durable and give it its name (direct outputs: close them).
 * On failure the temporary is removed.  Either way @f is finished (no abort
 * needed).  Returns 0 or a negative errno with a message.
 */
int vox_outfile_commit(struct vox_outfile *f, struct vox_err *err);

/* Give up: close and remove the temporary.  Safe after a failed open or commit. */
void vox_outfile_abort(struct vox_outfile *f);

/*
 * Refuse an output that is the input: -EINVAL with a message if @out and
 * @in name the same file (after symlinks, by device and inode).  An @in or
 * @out that does not exist (or NULL) is not the other.  Returns 0 or -EINVAL.
 */
int vox_outfile_check_not_input(const char *out, const char *in, struct vox_err *err);

/* Remove every listed temporary.  Async-signal-safe: for signal handlers. */
void vox_outfile_unlink_all(void);

#endif
