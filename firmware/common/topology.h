/*
 * topology.h - how N nodes are wired and which slab each one holds.
 *
 * Two kinds, the same images either way (docs/cluster.md):
 *   pipeline  node i's downstream is node i+1; node i holds slab i, so its
 *             subtree (itself and everything downstream) covers [i, N).
 *   tree      binary, node ids in breadth-first (heap) order: node i's
 *             children are 2i+1 and 2i+2 where they exist, its parent
 *             (i-1)/2.  Slabs are dealt out in in-order traversal (left
 *             subtree, node, right subtree), so every subtree covers a
 *             contiguous range of slab indices and a node's own slab lies
 *             between its children's ranges.
 *
 * Node 0's upstream is the root controller (VOX_TOPO_CONTROLLER).  The depth
 * of a node is its number of hops below node 0 (node 0: 0).  A tree of N
 * nodes has maximum depth floor(log2 N) = ceil(log2(N+1)) - 1, never more
 * than the seed's ceil(log2 N); a pipeline has N - 1.
 *
 * Slab index s covers the slices vox_slab_bounds(dz, N, s) (slab.h), so any
 * 1 <= N <= dz works.  Node ids and counts are ints (N <= VOX_TOPO_NODES_MAX);
 * slab indices and slices are uint32_t as in slab.h.
 *
 * Everything is plain data: no allocation, no globals, safe to share
 * read-only between threads once built.
 */
#ifndef VOX_TOPOLOGY_H
#define VOX_TOPOLOGY_H

#include <stdbool.h>
#include <stdint.h>

#include "error.h"

/* Largest number of nodes (equal to link/message.h's VOX_NODES_MAX). */
#define VOX_TOPO_NODES_MAX 256

/* Most children of one node (equal to node/node.h's VOX_NODE_CHILDREN_MAX). */
#define VOX_TOPO_CHILDREN_MAX 2

/* Parent of node 0: the root controller, not a node. */
#define VOX_TOPO_CONTROLLER (-1)

/* Wire id of the root controller (equal to link/frame.h's VOX_NODE_ROOT). */
#define VOX_TOPO_WIRE_ROOT 0

/*
 * Wire ids (frame src/dst, hello, setup tables) count the root as 0 and
 * topology node i as i + 1; these two are the only place that says so.
 * vox_topo_wire_id(VOX_TOPO_CONTROLLER) is VOX_TOPO_WIRE_ROOT and back.
 */
static inline uint16_t vox_topo_wire_id(int i)
{
	return (uint16_t)(i + 1);
}

static inline int vox_topo_index(uint16_t wire)
{
	return (int)wire - 1;
}

/* Values equal to link/message.h's enum vox_topology (the wire byte). */
enum vox_topo_kind {
	VOX_TOPO_KIND_PIPELINE = 0,
	VOX_TOPO_KIND_TREE = 1,
};

struct vox_topo_node {
	int parent;        /* upstream node id; VOX_TOPO_CONTROLLER for node 0 */
	int nchild;        /* downstream children, 0..2 (pipeline: 0..1) */
	int child[VOX_TOPO_CHILDREN_MAX];  /* their ids, child[0] holding the lower slabs; -1 past nchild */
	int depth;         /* hops below node 0 */
	uint32_t slab;     /* its own slab index */
	uint32_t lo, hi;   /* slab indices its whole subtree covers, [lo, hi) */
};

struct vox_topo {
	enum vox_topo_kind kind;
	int count;                                /* nodes, 1..VOX_TOPO_NODES_MAX */
	int depth;                                /* largest node depth */
	struct vox_topo_node node[VOX_TOPO_NODES_MAX];
	int holder[VOX_TOPO_NODES_MAX];           /* node id holding slab s */
};

/*
 * Fill @t for @n nodes of @kind.  Returns 0, or -EINVAL if n is outside
 * 1..VOX_TOPO_NODES_MAX or kind is unknown (then @t is untouched).
 */
int vox_topo_build(struct vox_topo *t, int n, enum vox_topo_kind kind);

/* One row of a setup's node table (link/message.h's struct vox_msg_node), wire ids. */
struct vox_topo_entry {
	uint16_t node;     /* vox_topo_wire_id(i) */
	uint16_t parent;   /* VOX_TOPO_WIRE_ROOT for the first node */
	uint32_t z0, z1;   /* its slab, half-open */
};

/*
 * Fill @t from the @count rows of a setup table for a volume of @dz
 * slices, checking it once: the ids are 1..count, each once; exactly one
 * node's parent is the root and every other parent is a node of the table;
 * no cycles; at most VOX_TOPO_CHILDREN_MAX children each; the slabs, in
 * slice order, are those vox_slab_bounds(dz, count, s) deals out; every
 * subtree covers a contiguous run of slabs.  Children are ordered by slab
 * (child[0] the lower), as vox_topo_build does; the node below the root
 * need not be node 0, and depths count from it.  Returns 0, or -EINVAL
 * with @err naming the first fault (then @t is unspecified).
 */
int vox_topo_from_setup(struct vox_topo *t, enum vox_topo_kind kind,
			const struct vox_topo_entry *e, int count, uint32_t dz,
			struct vox_err *err);

/* True if node @id is @ancestor or below it (false for ids outside the topology). */
bool vox_topo_contains(const struct vox_topo *t, int ancestor, int id);

/*
 * The next hop from node @id towards node @dst: @id itself, the child
 * whose subtree holds @dst, or VOX_TOPO_CONTROLLER (upstream: @dst is not
 * below @id, or is no node).
 */
int vox_topo_next_hop(const struct vox_topo *t, int id, int dst);

/* Hops from node @id down to the deepest node of its subtree (0 for a leaf, -EINVAL for no node). */
int vox_topo_height(const struct vox_topo *t, int id);

/*
 * The halo neighbours of node @id: the holders of the slabs just below and
 * just above its own, VOX_TOPO_CONTROLLER where the volume ends.  Returns
 * 0 or -EINVAL if id is not a node.
 */
int vox_topo_neighbours(const struct vox_topo *t, int id, int *below, int *above);

/* "pipeline" or "tree"; NULL for an unknown kind.  Static storage. */
const char *vox_topo_kind_name(enum vox_topo_kind kind);

/* Parse "pipeline" or "tree" into *@kind.  Returns 0 or -EINVAL. */
int vox_topo_kind_parse(const char *name, enum vox_topo_kind *kind);

/*
 * The slab index of slice @z when @dz slices are shared by @n slabs: the s
 * with vox_slab_bounds(dz, n, s) containing z.  Returns 0, -EINVAL (n == 0
 * or n > dz) or -ERANGE (z >= dz).
 */
int vox_topo_slab_of(uint32_t dz, uint32_t n, uint32_t z, uint32_t *slab);

/*
 * Slices of node @id's own slab (@subtree 0) or of its whole subtree
 * (@subtree 1), half-open, for a volume of @dz slices.  Returns 0, or
 * -EINVAL if id is not a node or dz < t->count.
 */
int vox_topo_slices(const struct vox_topo *t, int id, uint32_t dz, int subtree,
		    uint32_t *z0, uint32_t *z1);

/*
 * The distributor's decision for global slice @z arriving at node @id:
 * *@next = @id (keep it), or the id of the child whose subtree holds it
 * (forward it there).  Returns 0, -EINVAL (id not a node, dz < t->count) or
 * -ERANGE (z is not in @id's subtree: it should never have come here).
 */
int vox_topo_route(const struct vox_topo *t, int id, uint32_t dz, uint32_t z, int *next);

/*
 * The merger's order at node @id: its own id and its children's, sorted by
 * slab range (lowest slices first), in @parts[0..return-1].  Consecutive
 * entries cover adjacent slice ranges.  Returns 1..3, or -EINVAL if id is
 * not a node.
 */
int vox_topo_order(const struct vox_topo *t, int id, int parts[3]);

#endif
