/*
 * launch.h - a whole cluster inside this process: every board of a
 * cluster description run as its vox_board (node/board.h) on a thread of
 * this process, with one more link left for the root controller.
 *
 * The boards make their own links, as voxnode's do; the launcher only
 * provides what a description leaves to it (link/hop.h): the descriptors
 * of pair hops (socketpairs) and of uart hops written "-" (pty pairs
 * configured raw), and the kernel-chosen ports of tcp hops written port 0
 * (127.0.0.1 in the shorthand), which each board reports before it accepts
 * and the next board's copy of the description carries.  Boards start from
 * the last to the first, so that each finds its children listening.
 *
 * Used by voxrender --cluster (pair), bench_cluster and the tests.
 * Threading: one thread at a time per launch.
 */
#ifndef VOX_LAUNCH_H
#define VOX_LAUNCH_H

#include "common/cluster.h"
#include "common/error.h"
#include "common/topology.h"
#include "link/link.h"
#include "node/node.h"

struct vox_launch;

/*
 * Start every board of @c.  *@root receives the controller's end of the
 * link to the first node (caller owns it: pass it to vox_ctl_new).
 * @node_timeout_ms: the nodes' child timeout.  Returns NULL with a message
 * (every board started so far stopped and freed).
 */
struct vox_launch *vox_launch_start(const struct vox_cluster *c, int node_timeout_ms,
				    struct vox_link **root, struct vox_err *err);

/* The topology the cluster runs (for vox_ctl_setup). */
const struct vox_topo *vox_launch_topo(const struct vox_launch *l);

/* The description it runs, with the ports its boards chose (borrowed, lives as @l). */
const struct vox_cluster *vox_launch_cluster(const struct vox_launch *l);

/* Each node's counters so far (c->nodes entries), while the cluster runs. */
void vox_launch_stats(struct vox_launch *l, struct vox_node_stats *st);

/*
 * Wait for every node to stop (send quit first, or free the root link),
 * free them.  Returns 0 if every node quit in order, else the first error.
 * @st, if non-NULL, receives each node's counters (c->nodes entries).
 */
int vox_launch_join(struct vox_launch *l, struct vox_node_stats *st);

#endif
