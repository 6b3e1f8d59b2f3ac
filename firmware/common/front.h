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

#include <signal.h>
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

/*
 * SIGINT, SIGTERM and SIGHUP from now on end the program as their default
 * action does, after removing every output's temporary (outfile.h): a
 * Ctrl-C, a kill or a closed terminal leave no *.tmp.* behind.  Every main
 * that writes files calls it first.
 */
void vox_front_clean_on_signals(void);

/*
 * SIGINT, SIGTERM and SIGHUP from now on set the flag returned (and do
 * nothing else), for a main that ends its work in order: a cluster's quit,
 * a serving board's last session.  A second one while the flag is set ends
 * the program as vox_front_clean_on_signals does.  The flag is the
 * process's one.
 */
const volatile sig_atomic_t *vox_front_stop_on_signals(void);

#endif
