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
