/*
 * serve.h - a board that serves one root session after another
 * (voxnode --serve), as a board of a real cluster does: its listeners stay
 * bound from start to end, each session is a fresh vox_board on them, and
 * a session ends with the cluster's quit or when its upstream goes away (a
 * root that disconnects or dies), after which the board is ready for the
 * next.  While a session runs, a second connection to a listener gets a
 * `message` refusal ("board N: serving another root") and is closed; the
 * root's hello reports it (link.h).  Boards whose upstream is a uart open
 * it again for each session (one cable: nothing to refuse).
 *
 * With a cluster key (cfg->key) a connection is authenticated where it is
 * accepted (board.c) and before it is refused (serve.c): a stranger, a
 * port scan or `voxlink send quit` get silence and change nothing.
 *
 * Threading: vox_serve runs in the caller's thread and starts one helper
 * thread per session (the refusals).
 */
#ifndef VOX_SERVE_H
#define VOX_SERVE_H

#include <signal.h>

#include "common/error.h"
#include "node/board.h"

/*
 * Serve board @cfg->board until *@stop is set (a signal handler's flag,
 * looked at at least every second).  @sessions, if not NULL, counts the
 * sessions served.  Returns 0 when stopped, or a negative errno with a
 * message when the board cannot serve at all (its ports cannot be bound,
 * its device cannot be opened).
 */
int vox_serve(struct vox_board_cfg *cfg, const volatile sig_atomic_t *stop, unsigned *sessions,
	      struct vox_err *err);

#endif
