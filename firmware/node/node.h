/*
 * node.h - one node instance: the seed's subcube processor on one core.
 *
 * An instance runs three loops, each a thread with its state in struct
 * vox_node (no globals, so a whole cluster can run in one process):
 *
 *   distributor   (distributor.c) reads the upstream link; forwards every command to the
 *                 children, keeps the slices of its own slab and routes the
 *                 others towards the child whose subtree holds them; hands
 *                 local work to the subprocessor and tells the merger what
 *                 reply to build, in command order
 *   subprocessor  (subprocessor.c) owns the slab (source and destination sets): loads and
 *                 sends slices, renders, histograms, filters (sending its
 *                 edge slices to the neighbouring slabs' nodes and taking
 *                 theirs, docs/filters.md), grey-scale transforms
 *   merger        (merger.c) composites its own partial result with the children's, by
 *                 the compositing contract (docs/geometry.md), band by band
 *                 as the children's bands arrive, and sends each merged band
 *                 upstream at once; passes messages and slice data up
 *                 untouched, and halo slices towards the node they are
 *                 addressed to (down a child's link, or up); reports a
 *                 lost child
 *
 * plus one reader thread per child link, feeding the merger's mailbox (so a
 * slow consumer pushes back on the child's link instead of buffering).
 * node.c starts and joins them and holds what they share: sending,
 * routing by the setup's topology (common/topology.h), the readers.
 *
 * The node's slab and the cluster's shape come from the root's setup
 * message (docs/protocol.md); its links come from whoever builds the
 * cluster (firmware/root/launch.c, voxnode).
 */
#ifndef VOX_NODE_H
#define VOX_NODE_H

#include <stdint.h>

#include "common/error.h"
#include "link/link.h"

#define VOX_NODE_CHILDREN_MAX 2
#define VOX_NODE_BANDS_QUEUED 4      /* most items of one child a merger holds (its bands) */
/*
 * Rows of a band: as many as hold this many bytes of whole planes (mask
 * and value or counts); every node cuts the same bands.  A merge.spans
 * carries only the covered pixels' samples, without the mask, so a band
 * of an 8-bit mode fits one 64 KiB frame even when fully covered, and the
 * per-band costs (wake-ups, system calls) are paid a few times a frame.
 */
#define VOX_NODE_BAND_BYTES   131072

struct vox_node_cfg {
	uint16_t id;                                /* wire id, 1..VOX_NODES_MAX */
	struct vox_link *up;                        /* towards the root (owned from start) */
	struct vox_link *down[VOX_NODE_CHILDREN_MAX];  /* children, NULL if none (owned) */
	int child_timeout_ms;                       /* a child silent this long is lost; 0: 10 s */
	int pin_cpu;                                /* >= 0: pin the instance's threads to this CPU */
	uint64_t mem_limit;                         /* bytes a setup, render or filter may need
						       (common/budget.h); 0: no limit */
	struct vox_busy *busy;                      /* the board's busy LED, lit while this node
						       renders or filters (node/busy.h);
						       borrowed; NULL: none */
	/*
	 * The mesh (docs/cluster.md): NULL, or @mesh_n links, mesh[j] to
	 * topology node j (wire id j + 1; mesh[id - 1], our own, NULL).  The
	 * array is copied, the links owned from start (even on failure).  A
	 * render of a setup with mesh_n nodes then composites by direct send
	 * (node/compose.h) and node 1 sends the whole image up; everything
	 * else (and a render after a re-plan to fewer nodes) keeps the
	 * topology's wiring.
	 */
	struct vox_link *const *mesh;
	unsigned mesh_n;
};

/* Counters; safe to read while the node runs (vox_node_stats). */
struct vox_node_stats {
	unsigned bands_buffered_max;   /* most child bands queued at once, any child */
	uint64_t bands_sent;
	uint64_t band_bytes_sent;      /* payload bytes of the image bands sent up */
	uint64_t halo_bytes_sent;      /* slice data of the halo slices sent to neighbours */
	uint64_t mesh_bytes_sent;      /* payload bytes of the mesh exchanges (pieces and parts) */
	uint64_t mesh_renders;         /* renders composited on the mesh */
	uint64_t cpu_ns_compute;       /* subprocessor thread CPU time */
	uint64_t cpu_ns_merge;         /* merger and child readers CPU time */
	uint64_t cpu_ns_link;          /* distributor thread CPU time (commands, slices) */
	struct vox_link_stats up;      /* the link to its parent: frames, errors caught, the
					  serial ARQ's and the UART's counters (link.h); filled
					  by vox_node_join only (zero while the node runs) */
};

struct vox_node;
struct vox_busy;

/*
 * Start an instance: its threads say hello on every link (upstream first)
 * and then serve commands.  Takes ownership of the links even on failure.
 * Returns NULL with errno and a message in @err.
 */
struct vox_node *vox_node_start(const struct vox_node_cfg *cfg, struct vox_err *err);

/*
 * The counters so far, CPU times included (read from the threads' CPU
 * clocks, so this may be called while the node runs).
 */
void vox_node_stats(struct vox_node *n, struct vox_node_stats *st);

/*
 * Wait until the instance has stopped (after quit, or when its upstream
 * link is gone), then free it and its links.  Returns 0 after an orderly
 * quit, else a negative errno.  @st, if non-NULL, receives its counters.
 */
int vox_node_join(struct vox_node *n, struct vox_node_stats *st);

#endif
