/*
 * hop.h - a hop of the cluster file (struct vox_cluster_hop,
 * common/cluster.h, docs/cluster.md) made into links: the one place that
 * knows how a tcp, uart or pair hop is reached from either of its ends.
 * node/board.c makes a board's hops with it, root/launch.c and
 * root/spawn.c the descriptors of the hops they provide and the root's end.
 *
 * A hop has a downstream end (the node's, on the board whose upstream hop
 * it is) and an upstream end (its parent's, or the root's):
 *   tcp   core k of the board listens on HOST:PORT+k (vox_hop_listen, then
 *         vox_tcp_accept); the upstream end connects (vox_hop_up).
 *   uart  the downstream end opens DEVICE, the upstream end PEER, both raw
 *         at BAUD.  A device "" (written "-": the launcher's) is a
 *         descriptor handed in instead, one end of a pty pair
 *         (vox_hop_fds).
 *   pair  a socketpair, both ends in one process; its two descriptors come
 *         from vox_hop_fds.
 *
 * A descriptor @fd handed in is owned from the call on (closed when the
 * hop does not use it).  Link options (@o) are the end's own (its node
 * id, timeouts).  Error
 * messages name the hop, not the node: callers add which node it is.
 * Constructors return NULL and set errno; with @err they also say why.
 */
#ifndef VOX_HOP_H
#define VOX_HOP_H

#include <stdbool.h>
#include <stdint.h>

#include "common/cluster.h"
#include "common/error.h"
#include "link.h"

/* True if the launcher makes this hop's descriptors: pair, or uart with device "". */
bool vox_hop_is_launchers(const struct vox_cluster_hop *hop);

/*
 * The two descriptors of a launcher's hop: fd[0] the upstream end, fd[1]
 * the downstream end, both close-on-exec (the caller owns and closes
 * them).  pair: a stream socketpair; uart: a pty pair (master upstream),
 * both configured raw at the hop's rate without flow control.  Returns 0,
 * -EINVAL (not a launcher's hop) or -errno, with both set to -1.
 */
int vox_hop_fds(const struct vox_cluster_hop *hop, int fd[2], struct vox_err *err);

/*
 * Listen for the tcp hop's cores @core[0..n) (ascending): on HOST:PORT+k,
 * or, PORT 0, on a kernel-chosen port for core[0] and the others at their
 * offsets from it (another base is tried when one of those is taken), so
 * that PORT+k still holds.  @first: the topology id of the board's core 0,
 * for messages.  Fills @lfd[j] (caller closes) and @port[j].  Returns 0,
 * -EINVAL (a port out of range), -EADDRINUSE or -errno, nothing left open.
 */
int vox_hop_listen(const struct vox_cluster_hop *hop, int first, const int *core, int n,
		   int *lfd, uint16_t *port, struct vox_err *err);

/*
 * The downstream end of a uart or pair hop: the uart DEVICE opened, or
 * @fd (device "" and pair; -1: none given, EINVAL) made a link that owns
 * it.  tcp: EINVAL (listen and accept instead).
 */
struct vox_link *vox_hop_down(const struct vox_cluster_hop *hop, int fd,
			      const struct vox_link_opts *o, struct vox_err *err);

/*
 * The upstream end of the hop to the board's core @core: tcp, a connection
 * to HOST:PORT+core, retried with a jittered back-off (a board that is
 * still starting) for about @timeout_ms (<= 0: 10 s); uart, the PEER
 * device opened, or @fd; pair, @fd.  @fd as for vox_hop_down.  With a key
 * in @o (tcp and uart; a pair is one process) the link is authenticated
 * as the upstream end (auth.h) before it is returned, within
 * @o->timeout_ms; a failure is the error.  The downstream end
 * authenticates itself (node/board.c), after it reported its ports.
 */
struct vox_link *vox_hop_up(const struct vox_cluster_hop *hop, int core, int fd,
			    const struct vox_link_opts *o, int timeout_ms, struct vox_err *err);

#endif
