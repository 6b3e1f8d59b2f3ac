/*
 * session.h - a cluster to work with, its controller connected, set up for
 * a volume and loaded with it.  The front ends' one way to reach a cluster.
 * Two kinds of spec (docs/cluster.md):
 *   "BxC[,tcp|uart|pair][,pipeline|tree][,mesh]"  the shorthand: a local cluster,
 *         started in this process when its links are pairs (launch.h), else
 *         as one voxnode process per board on this machine (spawn.h);
 *   "file:PATH"  a cluster file naming boards that already run (`voxnode
 *         --serve` on real boards, or one-shot voxnode): the root connects to
 *         board 0's upstream hop (tcp HOST:PORT, or the uart PEER device) and
 *         starts nothing; stopping quits the nodes in order and leaves the
 *         serving boards ready for the next root.
 *
 * Liveness and recovery (docs/reliability.md): every link carries
 * heartbeats (link/heartbeat.h), so a board that dies, stops or is cut
 * off is lost within the silence bound and named with its board and
 * address.  A render that loses a node on a cluster the root started
 * (BxC) returns -ENOLINK: the frame is incomplete (the error names the
 * missing slices), and the session has already gone on over one board
 * fewer, loaded from the root's copy of the volume, so the next frame is
 * complete.  After a jittered back-off (1 s, doubling to 30 s) a later
 * call tries the full shape again: the lost board is started anew and
 * gets its slabs back.  On a cluster file (boards that run elsewhere) a
 * loss fails the command and every later one answers, naming the loss.
 *
 * Threading: one thread at a time per session.
 */

#ifndef VOX_SESSION_H
#define VOX_SESSION_H

#include <sys/types.h>

#include "common/error.h"
#include "common/volume.h"
#include "root/controller.h"

struct vox_session;

/*
 * Start the cluster @spec and load @vol into it (its dst set; the nodes
 * copy it to src).  @node_timeout_ms: the nodes' child timeout (0: 5 s),
 * which bounds how long a lost node takes to be reported; @progress (may
 * be NULL) hears the load slice by slice.  Returns NULL
 * with a message; nothing is left running then.
 */
struct vox_session *vox_session_start(const char *spec, const struct vox_volume *vol,
				      int node_timeout_ms, const struct vox_progress *progress,
				      struct vox_err *err);

struct vox_session_opts {
	int node_timeout_ms;    /* as vox_session_start's (0: 5 s) */
	int silence_ms;         /* every link's liveness bound (link.h; 0: its default, 3 s) */
};

/*
 * vox_session_start with options.  The session keeps its own copy of
 * @vol's processed set (the root's copy, reloaded after a loss).
 */
struct vox_session *vox_session_start_opts(const char *spec, const struct vox_volume *vol,
					   const struct vox_session_opts *o,
					   const struct vox_progress *progress,
					   struct vox_err *err);

/*
 * Render on the cluster by @how (vox_ctl_render_method; NULL: forward),
 * recovering from a lost node as above: 0, -ENOLINK (this frame
 * incomplete, @out holds the rows that came; the session goes on), or the
 * error that ended the cluster.
 */
int vox_session_render(struct vox_session *s, const struct vox_render_params *p,
		       const struct vox_render_method *how, struct vox_image *out,
		       struct vox_err *err);

/*
 * Before any other command: try the full shape again if a loss's back-off
 * has passed.  0 with a cluster to command (vox_session_ctl), or
 * -ENOTCONN while no board runs.
 */
int vox_session_ready(struct vox_session *s, struct vox_err *err);

/* How many boards run now (a cluster file: its boards), and the losses survived so far. */
int vox_session_boards(const struct vox_session *s);
unsigned vox_session_losses(const struct vox_session *s);

/*
 * When the last loss was heard (vox_now_ms's clock: the moment the render
 * that lost a node learnt of it, before the session went on), 0 before any.
 */
int64_t vox_session_lost_at_ms(const struct vox_session *s);

/* Process id of board @board's voxnode (a BxC,tcp|uart cluster), else -1. */
pid_t vox_session_pid(const struct vox_session *s, int board);

/* The controller, for vox_ctl_render and the other commands (NULL while no board runs). */
struct vox_ctl *vox_session_ctl(struct vox_session *s);

/*
 * Quit the cluster, wait for every node (and reap every board process),
 * free @s.  Returns 0 if everything quit in order, else a negative errno
 * with @err saying what did not ("board 1 (pid 123): killed by signal 9").
 * NULL is a no-op.
 */
int vox_session_stop(struct vox_session *s, struct vox_err *err);

#endif
