/*
 * sink.h - where a writer's bytes go: a file that appears whole or not at
 * all (outfile.h), or standard output for the name "-".
 *
 * Standard output cannot be taken back: a failed write there leaves what was
 * already written, and the caller's error says so.
 *
 * Threading: reentrant; a sink belongs to one thread.
 */
#ifndef VOX_SINK_H
#define VOX_SINK_H

#include <stdbool.h>
#include <stddef.h>

#include "error.h"
#include "outfile.h"

struct vox_sink {
	const char *path;        /* as given ("-" for standard output), for messages */
	bool to_stdout;
	struct vox_outfile f;    /* the file, unless to_stdout */
};

/* True if @path names standard output ("-"). */
bool vox_sink_is_stdout(const char *path);

/* Start writing @path ("-": standard output).  Returns 0 or a negative errno with a message. */
int vox_sink_open(struct vox_sink *s, const char *path, struct vox_err *err);

/* Write all of @buf.  Returns 0 or a negative errno with a message naming the path. */
int vox_sink_write(struct vox_sink *s, const void *buf, size_t len, struct vox_err *err);

/* Finish: the file gets its name (outfile.h); standard output is left open. */
int vox_sink_commit(struct vox_sink *s, struct vox_err *err);

/* Give up: the file's temporary is removed; on standard output nothing can be undone. */
void vox_sink_abort(struct vox_sink *s);

#endif
