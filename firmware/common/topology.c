/*
 * topology.c - wiring and slab assignment for the pipeline and the tree.
 *
 * Tree: heap numbering keeps the tree complete (every level full but the
 * last, which fills from the left), which is what bounds the depth by
 * floor(log2 N).  Slabs go by in-order position: a node's subtree is one
 * run of in-order positions, so it covers one contiguous slab range, and
 * the node's own slab sits between its left and right children's ranges.
 * That is what makes the merger exact: docs/geometry.md's rule combines two
 * partial images of adjacent slice ranges, and here own|left and own|right
 * are always adjacent, so a merger that starts from its own image can take
 * its children's images in whatever order they arrive.  The operators
 * (nearer wins, max, sum) are associative, so the bracketing does not
 * matter, only adjacency does.
 */
#include "topology.h"

#include <errno.h>
#include <stddef.h>
#include <string.h>

#include "slab.h"

static void topo_pipeline(struct vox_topo *t)
{
	for (int i = 0; i < t->count; i++) {
		struct vox_topo_node *nd = &t->node[i];

		nd->parent = i == 0 ? VOX_TOPO_CONTROLLER : i - 1;
		nd->nchild = i + 1 < t->count;
		nd->child[0] = i + 1 < t->count ? i + 1 : -1;
		nd->child[1] = -1;
		nd->depth = i;
		nd->slab = (uint32_t)i;
		nd->lo = (uint32_t)i;
		nd->hi = (uint32_t)t->count;
	}
	t->depth = t->count - 1;
}

static void topo_tree(struct vox_topo *t)
{
	uint32_t size[VOX_TOPO_NODES_MAX];
	int n = t->count;

	/* Children have larger ids than their parent: sizes bottom-up ... */
	for (int i = n - 1; i >= 0; i--) {
		size[i] = 1;
		for (int k = 0; k < 2; k++)
			if (2 * i + 1 + k < n)
				size[i] += size[2 * i + 1 + k];
	}
	/* ... then ranges top-down: left subtree, own slab, right subtree. */
	t->depth = 0;
	for (int i = 0; i < n; i++) {
		struct vox_topo_node *nd = &t->node[i];
		int left = 2 * i + 1, right = 2 * i + 2;

		if (i == 0) {
			nd->parent = VOX_TOPO_CONTROLLER;
			nd->depth = 0;
			nd->lo = 0;
		}
		nd->hi = nd->lo + size[i];
		nd->slab = nd->lo + (left < n ? size[left] : 0);
		nd->nchild = (left < n) + (right < n);
		nd->child[0] = left < n ? left : -1;
		nd->child[1] = right < n ? right : -1;
		for (int k = 0; k < nd->nchild; k++) {
			struct vox_topo_node *c = &t->node[nd->child[k]];

			c->parent = i;
			c->depth = nd->depth + 1;
			c->lo = k == 0 ? nd->lo : nd->slab + 1;
		}
		if (nd->depth > t->depth)
			t->depth = nd->depth;
	}
}

int vox_topo_build(struct vox_topo *t, int n, enum vox_topo_kind kind)
{
	if (n < 1 || n > VOX_TOPO_NODES_MAX)
		return -EINVAL;
	if (kind != VOX_TOPO_KIND_PIPELINE && kind != VOX_TOPO_KIND_TREE)
		return -EINVAL;
	memset(t, 0, sizeof(*t));
	t->kind = kind;
	t->count = n;
	if (kind == VOX_TOPO_KIND_PIPELINE)
		topo_pipeline(t);
	else
		topo_tree(t);
	for (int i = 0; i < VOX_TOPO_NODES_MAX; i++)
		t->holder[i] = -1;
	for (int i = 0; i < n; i++)
		t->holder[t->node[i].slab] = i;
	return 0;
}

const char *vox_topo_kind_name(enum vox_topo_kind kind)
{
	switch (kind) {
	case VOX_TOPO_KIND_PIPELINE:
		return "pipeline";
	case VOX_TOPO_KIND_TREE:
		return "tree";
	}
	return NULL;
}

int vox_topo_kind_parse(const char *name, enum vox_topo_kind *kind)
{
	if (strcmp(name, "pipeline") == 0)
		*kind = VOX_TOPO_KIND_PIPELINE;
	else if (strcmp(name, "tree") == 0)
		*kind = VOX_TOPO_KIND_TREE;
	else
		return -EINVAL;
	return 0;
}

int vox_topo_slab_of(uint32_t dz, uint32_t n, uint32_t z, uint32_t *slab)
{
	if (n == 0 || n > dz)
		return -EINVAL;
	if (z >= dz)
		return -ERANGE;
	/*
	 * Slab s starts at floor(s*dz/n), so z lies in the largest s with
	 * s*dz < (z+1)*n, i.e. s = ceil((z+1)*n/dz) - 1.
	 */
	*slab = (uint32_t)(((uint64_t)(z + 1) * n - 1) / dz);
	return 0;
}

static int topo_valid(const struct vox_topo *t, int id, uint32_t dz)
{
	return id >= 0 && id < t->count && dz >= (uint32_t)t->count;
}

int vox_topo_slices(const struct vox_topo *t, int id, uint32_t dz, int subtree,
		    uint32_t *z0, uint32_t *z1)
{
	const struct vox_topo_node *nd;
	uint32_t n, unused;

	if (!topo_valid(t, id, dz))
		return -EINVAL;
	nd = &t->node[id];
	n = (uint32_t)t->count;
	if (!subtree)
		return vox_slab_bounds(dz, n, nd->slab, z0, z1);
	/* the subtree's slabs are contiguous: first slab's start to last slab's end */
	vox_slab_bounds(dz, n, nd->lo, z0, &unused);
	vox_slab_bounds(dz, n, nd->hi - 1, &unused, z1);
	return 0;
}

int vox_topo_route(const struct vox_topo *t, int id, uint32_t dz, uint32_t z, int *next)
{
	const struct vox_topo_node *nd;
	uint32_t s;
	int ret;

	if (!topo_valid(t, id, dz))
		return -EINVAL;
	ret = vox_topo_slab_of(dz, (uint32_t)t->count, z, &s);
	if (ret)
		return ret;
	nd = &t->node[id];
	if (s == nd->slab) {
		*next = id;
		return 0;
	}
	for (int k = 0; k < nd->nchild; k++) {
		const struct vox_topo_node *c = &t->node[nd->child[k]];

		if (s >= c->lo && s < c->hi) {
			*next = nd->child[k];
			return 0;
		}
	}
	return -ERANGE;
}

int vox_topo_order(const struct vox_topo *t, int id, int parts[3])
{
	const struct vox_topo_node *nd;
	int n = 0;

	if (id < 0 || id >= t->count)
		return -EINVAL;
	nd = &t->node[id];
	/* child[0] holds lower slabs than child[1]; own slab may sit before, between or after. */
	for (int k = 0; k < nd->nchild; k++) {
		if (t->node[nd->child[k]].lo > nd->slab && (n == k))
			parts[n++] = id;
		parts[n++] = nd->child[k];
	}
	if (n == nd->nchild)
		parts[n++] = id;
	return n;
}

bool vox_topo_contains(const struct vox_topo *t, int ancestor, int id)
{
	if (ancestor < 0 || ancestor >= t->count || id < 0 || id >= t->count)
		return false;
	/* a subtree holds every slab of its range and no other (see the file top) */
	return t->node[id].slab >= t->node[ancestor].lo && t->node[id].slab < t->node[ancestor].hi;
}

int vox_topo_next_hop(const struct vox_topo *t, int id, int dst)
{
	if (id < 0 || id >= t->count)
		return VOX_TOPO_CONTROLLER;
	if (dst == id)
		return id;
	for (int k = 0; k < t->node[id].nchild; k++)
		if (vox_topo_contains(t, t->node[id].child[k], dst))
			return t->node[id].child[k];
	return VOX_TOPO_CONTROLLER;
}

int vox_topo_height(const struct vox_topo *t, int id)
{
	int height = 0;

	if (id < 0 || id >= t->count)
		return -EINVAL;
	for (int i = 0; i < t->count; i++)
		if (vox_topo_contains(t, id, i) && t->node[i].depth - t->node[id].depth > height)
			height = t->node[i].depth - t->node[id].depth;
	return height;
}

int vox_topo_neighbours(const struct vox_topo *t, int id, int *below, int *above)
{
	uint32_t s;

	if (id < 0 || id >= t->count)
		return -EINVAL;
	s = t->node[id].slab;
	*below = s > 0 ? t->holder[s - 1] : VOX_TOPO_CONTROLLER;
	*above = s + 1 < (uint32_t)t->count ? t->holder[s + 1] : VOX_TOPO_CONTROLLER;
	return 0;
}

/* ---- a setup's table ---------------------------------------------------- */

/* Rows by node index in @row; each node's slab from its slice range. */
static int setup_slabs(struct vox_topo *t, const struct vox_topo_entry *e, uint32_t dz,
		       int *row, struct vox_err *err)
{
	uint32_t n = (uint32_t)t->count;

	for (int i = 0; i < t->count; i++)
		row[i] = -1;
	for (int r = 0; r < t->count; r++) {
		int i = vox_topo_index(e[r].node);

		if (i < 0 || i >= t->count)
			return vox_err_set(err, -EINVAL, "setup: node id %u is outside 1..%d",
					   e[r].node, t->count);
		if (row[i] >= 0)
			return vox_err_set(err, -EINVAL, "setup: node %u is listed twice", e[r].node);
		row[i] = r;
	}
	for (int i = 0; i < t->count; i++) {
		const struct vox_topo_entry *x = &e[row[i]];
		uint32_t s, z0, z1;

		if (x->z0 >= x->z1 || x->z1 > dz)
			return vox_err_set(err, -EINVAL, "setup: node %u: slab [%u,%u) is not inside [0,%u)",
					   x->node, x->z0, x->z1, dz);
		if (vox_topo_slab_of(dz, n, x->z0, &s))
			return vox_err_set(err, -EINVAL, "setup: %u nodes for %u slices", n, dz);
		vox_slab_bounds(dz, n, s, &z0, &z1);
		if (z0 != x->z0 || z1 != x->z1)
			return vox_err_set(err, -EINVAL,
					   "setup: node %u: slab [%u,%u) is not one of the %u slabs of %u slices",
					   x->node, x->z0, x->z1, n, dz);
		if (t->holder[s] >= 0)
			return vox_err_set(err, -EINVAL, "setup: nodes %u and %u both hold slices [%u,%u)",
					   vox_topo_wire_id(t->holder[s]), x->node, z0, z1);
		t->holder[s] = i;
		t->node[i].slab = s;
	}
	return 0;
}

/* Parents and children; @first receives the node below the root. */
static int setup_links(struct vox_topo *t, const struct vox_topo_entry *e, const int *row,
		       int *first, struct vox_err *err)
{
	*first = -1;
	for (int i = 0; i < t->count; i++) {
		uint16_t wire = e[row[i]].node, pwire = e[row[i]].parent;
		int p = vox_topo_index(pwire);
		struct vox_topo_node *pn = p >= 0 && p < t->count ? &t->node[p] : NULL;

		t->node[i].parent = p;
		if (p == VOX_TOPO_CONTROLLER) {
			if (*first >= 0)
				return vox_err_set(err, -EINVAL, "setup: nodes %u and %u both report to the root",
						   vox_topo_wire_id(*first), wire);
			*first = i;
		} else if (!pn) {
			return vox_err_set(err, -EINVAL, "setup: node %u: parent %u is not in the table",
					   wire, pwire);
		} else if (p == i) {
			return vox_err_set(err, -EINVAL, "setup: node %u is its own parent", wire);
		} else if (pn->nchild == VOX_TOPO_CHILDREN_MAX) {
			return vox_err_set(err, -EINVAL, "setup: node %u has more than %d children",
					   pwire, VOX_TOPO_CHILDREN_MAX);
		} else {
			pn->child[pn->nchild++] = i;
		}
	}
	if (*first < 0)
		return vox_err_set(err, -EINVAL, "setup: no node reports to the root");
	return 0;
}

/*
 * Depths top-down from @first (a node not reached is on a cycle), then
 * subtree ranges bottom-up, each checked to be a run of adjacent slabs.
 */
static int setup_ranges(struct vox_topo *t, int first, struct vox_err *err)
{
	int queue[VOX_TOPO_NODES_MAX], size[VOX_TOPO_NODES_MAX], qn = 1;

	queue[0] = first;
	t->node[first].depth = 0;
	for (int q = 0; q < qn; q++) {
		struct vox_topo_node *nd = &t->node[queue[q]];

		for (int k = 0; k < nd->nchild; k++) {
			t->node[nd->child[k]].depth = nd->depth + 1;
			queue[qn++] = nd->child[k];
		}
		if (nd->depth > t->depth)
			t->depth = nd->depth;
	}
	if (qn < t->count) {
		for (int i = 0; i < t->count; i++)
			if (i != first && t->node[i].depth == 0)
				return vox_err_set(err, -EINVAL,
						   "setup: node %u is on a cycle, not below the root",
						   vox_topo_wire_id(i));
	}
	for (int q = qn - 1; q >= 0; q--) {
		struct vox_topo_node *nd = &t->node[queue[q]];

		nd->lo = nd->slab;
		nd->hi = nd->slab + 1;
		size[queue[q]] = 1;
		for (int k = 0; k < nd->nchild; k++) {
			const struct vox_topo_node *c = &t->node[nd->child[k]];

			nd->lo = c->lo < nd->lo ? c->lo : nd->lo;
			nd->hi = c->hi > nd->hi ? c->hi : nd->hi;
			size[queue[q]] += size[nd->child[k]];
		}
		if (nd->hi - nd->lo != (uint32_t)size[queue[q]])
			return vox_err_set(err, -EINVAL,
					   "setup: node %u's subtree does not hold adjacent slabs",
					   vox_topo_wire_id(queue[q]));
		if (nd->nchild == 2 && t->node[nd->child[0]].lo > t->node[nd->child[1]].lo) {
			int c0 = nd->child[0];

			nd->child[0] = nd->child[1];
			nd->child[1] = c0;
		}
	}
	return 0;
}

int vox_topo_from_setup(struct vox_topo *t, enum vox_topo_kind kind,
			const struct vox_topo_entry *e, int count, uint32_t dz,
			struct vox_err *err)
{
	int row[VOX_TOPO_NODES_MAX], first, ret;

	if (kind != VOX_TOPO_KIND_PIPELINE && kind != VOX_TOPO_KIND_TREE)
		return vox_err_set(err, -EINVAL, "setup: unknown topology %d", (int)kind);
	if (count < 1 || count > VOX_TOPO_NODES_MAX)
		return vox_err_set(err, -EINVAL, "setup: %d nodes, need 1..%d", count,
				   VOX_TOPO_NODES_MAX);
	if (dz < (uint32_t)count)
		return vox_err_set(err, -EINVAL, "setup: %d nodes for %u slices", count, dz);
	memset(t, 0, sizeof(*t));
	t->kind = kind;
	t->count = count;
	for (int i = 0; i < VOX_TOPO_NODES_MAX; i++) {
		t->holder[i] = -1;
		t->node[i].child[0] = t->node[i].child[1] = -1;
	}
	ret = setup_slabs(t, e, dz, row, err);
	if (!ret)
		ret = setup_links(t, e, row, &first, err);
	if (!ret)
		ret = setup_ranges(t, first, err);
	return ret;
}
