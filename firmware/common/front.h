/*
 * front.h - the lines every program's main shows the user, written once:
 * "PROG: MESSAGE" on stderr for an error, "PROG: warning: ..." for a
 * warning, the usage text for --help and "PROG VERSION" for --version.
 *
 * For mains only: this is the one place outside them that prints, so
 * that the modules under it never do.
 */
#ifndef VOX_FRONT_H
#define VOX_FRONT_H

#include <stdbool.h>

#include "error.h"

/* Print @err's message as @prog's error.  Returns 1, the exit status. */
int vox_front_fail(const char *prog, const struct vox_err *err);

/* --help (@usage on stdout) or --version: true if one was printed (exit 0). */
bool vox_front_answered(const char *prog, bool help, bool version, const char *usage);

/*
 * After the run returned @rc: @err's message if @rc is not 0, then its
 * warning if there is one.  Returns the exit status, 0 or 1.
 */
int vox_front_exit(const char *prog, int rc, const struct vox_err *err);

#endif
