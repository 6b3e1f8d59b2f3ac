/*
 * session.h - a cluster to work with, its controller connected, set up for
 * a volume and loaded with it.  The front ends' one way to reach a cluster.
 * Two kinds of spec (docs/cluster.md):
 *   "BxC[,tcp|uart|pair][,pipeline|tree]"  the shorthand: a local cluster,
 *         started in this process when its links are pairs (launch.h), else
 *         as one voxnode process per board on this machine (spawn.h);
 *   "file:PATH"  a cluster file naming boards that already run (`voxnode
 *         --serve` on real boards, or one-shot voxnode): the root connects to
 *         board 0's upstream hop (tcp HOST:PORT, or the uart PEER device) and
 *         starts nothing; stopping quits the nodes in order and leaves the
 *         serving boards ready for the next root.
 *
 * Threading: one thread at a time per session.
 */
#ifndef VOX_SESSION_H
#define VOX_SESSION_H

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

/* The controller, for vox_ctl_render and the other commands. */
struct vox_ctl *vox_session_ctl(struct vox_session *s);

/*
 * Quit the cluster, wait for every node (and reap every board process),
 * free @s.  Returns 0 if everything quit in order, else a negative errno
 * with @err saying what did not ("board 1 (pid 123): killed by signal 9").
 * NULL is a no-op.
 */
int vox_session_stop(struct vox_session *s, struct vox_err *err);

#endif
