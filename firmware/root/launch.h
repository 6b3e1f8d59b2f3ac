/*
 * launch.h - a whole cluster inside this process: every node instance of
 * a cluster description, on threads, joined by real links (in-board pairs,
 * TCP on 127.0.0.1 with kernel-chosen ports, or UART over openpty pairs
 * configured raw), with one more link left for the root controller.
 *
 * The same node code runs here as on the boards; only who makes the links
 * differs.  Used by voxrender --cluster and by the tests.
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
 * Start every node of @c.  *@root receives the controller's end of the
 * link to the first node (caller owns it: pass it to vox_ctl_new).
 * @node_timeout_ms: the nodes' child timeout.  Returns NULL with a message.
 */
struct vox_launch *vox_launch_start(const struct vox_cluster *c, int node_timeout_ms,
				    struct vox_link **root, struct vox_err *err);

/* The topology the cluster runs (for vox_ctl_setup). */
const struct vox_topo *vox_launch_topo(const struct vox_launch *l);

/* Each node's counters so far (c->nodes entries), while the cluster runs. */
void vox_launch_stats(struct vox_launch *l, struct vox_node_stats *st);

/*
 * Wait for every node to stop (send quit first, or free the root link),
 * free them.  Returns 0 if every node quit in order, else the first error.
 * @st, if non-NULL, receives each node's counters (c->nodes entries).
 */
int vox_launch_join(struct vox_launch *l, struct vox_node_stats *st);

#endif
