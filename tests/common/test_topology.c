/* Tests for firmware/common/topology.c */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "common/image.h"
#include "common/slab.h"
#include "common/topology.h"
#include "node/render.h"
#include "support/scene.h"

static const enum vox_topo_kind kinds[] = { VOX_TOPO_KIND_PIPELINE, VOX_TOPO_KIND_TREE };

/* floor(log2 n) and ceil(log2 n), n >= 1 */
static int floor_log2(int n)
{
	int l = 0;

	while (n >>= 1)
		l++;
	return l;
}

static int ceil_log2(int n)
{
	int l = 0;

	while ((1 << l) < n)
		l++;
	return l;
}

static void build(struct vox_topo *t, int n, enum vox_topo_kind kind)
{
	assert_int_equal(vox_topo_build(t, n, kind), 0);
	assert_int_equal(t->count, n);
	assert_int_equal(t->kind, kind);
}

/* Mark in @held the slabs of @id's subtree, by walking it. */
static void collect(const struct vox_topo *t, int id, int *held, int *nodes)
{
	const struct vox_topo_node *nd = &t->node[id];

	held[nd->slab]++;
	(*nodes)++;
	for (int k = 0; k < nd->nchild; k++)
		collect(t, nd->child[k], held, nodes);
}

static void test_topo_every_slab_is_held_by_exactly_one_node(void **state)
{
	struct vox_topo t;

	(void)state;
	for (size_t k = 0; k < 2; k++)
		for (int n = 1; n <= 64; n++) {
			int held[VOX_TOPO_NODES_MAX] = { 0 };

			build(&t, n, kinds[k]);
			for (int i = 0; i < n; i++) {
				assert_true(t.node[i].slab < (uint32_t)n);
				held[t.node[i].slab]++;
			}
			for (int s = 0; s < n; s++) {
				assert_int_equal(held[s], 1);
				assert_int_equal(t.node[t.holder[s]].slab, s);
			}
		}
}

static void test_topo_subtree_range_is_the_union_of_its_nodes_slabs(void **state)
{
	struct vox_topo t;

	(void)state;
	for (size_t k = 0; k < 2; k++)
		for (int n = 1; n <= 64; n++) {
			build(&t, n, kinds[k]);
			for (int i = 0; i < n; i++) {
				const struct vox_topo_node *nd = &t.node[i];
				int held[VOX_TOPO_NODES_MAX] = { 0 }, nodes = 0;

				collect(&t, i, held, &nodes);
				assert_true(nd->lo <= nd->slab && nd->slab < nd->hi);
				assert_int_equal(nd->hi - nd->lo, nodes);
				for (int s = 0; s < n; s++)
					assert_int_equal(held[s], (uint32_t)s >= nd->lo && (uint32_t)s < nd->hi);
			}
			assert_int_equal(t.node[0].lo, 0);
			assert_int_equal(t.node[0].hi, n);
		}
}

static void test_topo_tree_depth_is_floor_log2_n_within_the_seeds_ceil_log2_n(void **state)
{
	struct vox_topo t;

	(void)state;
	for (int n = 1; n <= VOX_TOPO_NODES_MAX; n++) {
		int deepest = 0;

		build(&t, n, VOX_TOPO_KIND_TREE);
		for (int i = 0; i < n; i++) {
			/* heap order: level l holds ids 2^l - 1 .. 2^(l+1) - 2 */
			assert_int_equal(t.node[i].depth, floor_log2(i + 1));
			if (t.node[i].depth > deepest)
				deepest = t.node[i].depth;
		}
		assert_int_equal(t.depth, deepest);
		assert_int_equal(t.depth, floor_log2(n));
		assert_int_equal(t.depth, ceil_log2(n + 1) - 1);
		assert_true(t.depth <= ceil_log2(n));
	}
}

static void test_topo_parents_and_children_agree(void **state)
{
	struct vox_topo t;

	(void)state;
	for (size_t k = 0; k < 2; k++)
		for (int n = 1; n <= 64; n++) {
			int seen[VOX_TOPO_NODES_MAX] = { 0 };

			build(&t, n, kinds[k]);
			assert_int_equal(t.node[0].parent, VOX_TOPO_CONTROLLER);
			assert_int_equal(t.node[0].depth, 0);
			for (int i = 0; i < n; i++) {
				const struct vox_topo_node *nd = &t.node[i];

				assert_true(nd->nchild >= 0 && nd->nchild <= (kinds[k] == VOX_TOPO_KIND_TREE ? 2 : 1));
				for (int c = 0; c < 2; c++) {
					if (c >= nd->nchild) {
						assert_int_equal(nd->child[c], -1);
						continue;
					}
					const struct vox_topo_node *ch = &t.node[nd->child[c]];

					assert_true(nd->child[c] > i && nd->child[c] < n);
					assert_int_equal(ch->parent, i);
					assert_int_equal(ch->depth, nd->depth + 1);
					seen[nd->child[c]]++;
				}
				/* left subtree, own slab, right subtree, back to back */
				if (kinds[k] == VOX_TOPO_KIND_TREE) {
					uint32_t at = nd->lo;

					if (nd->nchild >= 1) {
						assert_int_equal(t.node[nd->child[0]].lo, at);
						at = t.node[nd->child[0]].hi;
					}
					assert_int_equal(nd->slab, at);
					if (nd->nchild == 2) {
						assert_int_equal(t.node[nd->child[1]].lo, at + 1);
						at = t.node[nd->child[1]].hi;
					} else {
						at++;
					}
					assert_int_equal(nd->hi, at);
				}
				if (i > 0)
					assert_int_equal(t.node[i].parent >= 0 && t.node[i].parent < i, 1);
			}
			for (int i = 1; i < n; i++)
				assert_int_equal(seen[i], 1);
			assert_int_equal(seen[0], 0);
		}
}

static void test_topo_pipeline_is_a_chain_holding_slab_i(void **state)
{
	struct vox_topo t;

	(void)state;
	for (int n = 1; n <= 64; n++) {
		build(&t, n, VOX_TOPO_KIND_PIPELINE);
		assert_int_equal(t.depth, n - 1);
		for (int i = 0; i < n; i++) {
			assert_int_equal(t.node[i].parent, i == 0 ? VOX_TOPO_CONTROLLER : i - 1);
			assert_int_equal(t.node[i].nchild, i + 1 < n);
			assert_int_equal(t.node[i].child[0], i + 1 < n ? i + 1 : -1);
			assert_int_equal(t.node[i].depth, i);
			assert_int_equal(t.node[i].slab, i);
			assert_int_equal(t.node[i].lo, i);
			assert_int_equal(t.node[i].hi, n);
		}
	}
}

static void test_topo_tree_of_five_matches_the_worked_example(void **state)
{
	/* docs/cluster.md */
	const int parent[5] = { VOX_TOPO_CONTROLLER, 0, 0, 1, 1 };
	const uint32_t slab[5] = { 3, 1, 4, 0, 2 }, lo[5] = { 0, 0, 4, 0, 2 }, hi[5] = { 5, 3, 5, 1, 3 };
	const uint32_t z[6] = { 0, 6, 12, 19, 25, 32 };
	struct vox_topo t;
	uint32_t z0, z1;
	int next, parts[3];

	(void)state;
	build(&t, 5, VOX_TOPO_KIND_TREE);
	assert_int_equal(t.depth, 2);
	for (int i = 0; i < 5; i++) {
		assert_int_equal(t.node[i].parent, parent[i]);
		assert_int_equal(t.node[i].slab, slab[i]);
		assert_int_equal(t.node[i].lo, lo[i]);
		assert_int_equal(t.node[i].hi, hi[i]);
		assert_int_equal(vox_topo_slices(&t, i, 32, 0, &z0, &z1), 0);
		assert_int_equal(z0, z[slab[i]]);
		assert_int_equal(z1, z[slab[i] + 1]);
		assert_int_equal(vox_topo_slices(&t, i, 32, 1, &z0, &z1), 0);
		assert_int_equal(z0, z[lo[i]]);
		assert_int_equal(z1, z[hi[i]]);
	}
	/* node 0 keeps 19..24, sends 0..18 to node 1 and 25..31 to node 2 */
	assert_int_equal(vox_topo_route(&t, 0, 32, 18, &next), 0);
	assert_int_equal(next, 1);
	assert_int_equal(vox_topo_route(&t, 0, 32, 19, &next), 0);
	assert_int_equal(next, 0);
	assert_int_equal(vox_topo_route(&t, 0, 32, 24, &next), 0);
	assert_int_equal(next, 0);
	assert_int_equal(vox_topo_route(&t, 0, 32, 25, &next), 0);
	assert_int_equal(next, 2);
	/* node 1 keeps 6..11, sends 0..5 to node 3 and 12..18 to node 4 */
	assert_int_equal(vox_topo_route(&t, 1, 32, 5, &next), 0);
	assert_int_equal(next, 3);
	assert_int_equal(vox_topo_route(&t, 1, 32, 12, &next), 0);
	assert_int_equal(next, 4);
	/* merge order: node 1, node 0, node 2 at the top; node 3, node 1, node 4 below */
	assert_int_equal(vox_topo_order(&t, 0, parts), 3);
	assert_int_equal(parts[0], 1);
	assert_int_equal(parts[1], 0);
	assert_int_equal(parts[2], 2);
	assert_int_equal(vox_topo_order(&t, 1, parts), 3);
	assert_int_equal(parts[0], 3);
	assert_int_equal(parts[1], 1);
	assert_int_equal(parts[2], 4);
	assert_int_equal(vox_topo_order(&t, 2, parts), 1);
	assert_int_equal(parts[0], 2);
}

static void test_topo_slab_of_inverts_slab_bounds(void **state)
{
	uint32_t s, z0, z1;

	(void)state;
	for (uint32_t dz = 1; dz <= 70; dz++)
		for (uint32_t n = 1; n <= dz; n++)
			for (uint32_t i = 0; i < n; i++) {
				assert_int_equal(vox_slab_bounds(dz, n, i, &z0, &z1), 0);
				for (uint32_t z = z0; z < z1; z++) {
					assert_int_equal(vox_topo_slab_of(dz, n, z, &s), 0);
					assert_int_equal(s, i);
				}
			}
	/* large volumes do not overflow */
	assert_int_equal(vox_topo_slab_of(4096, 256, 4095, &s), 0);
	assert_int_equal(s, 255);
	assert_int_equal(vox_topo_slab_of(UINT32_MAX, 256, UINT32_MAX - 1, &s), 0);
	assert_int_equal(s, 255);
	assert_int_equal(vox_topo_slab_of(8, 9, 0, &s), -EINVAL);
	assert_int_equal(vox_topo_slab_of(8, 0, 0, &s), -EINVAL);
	assert_int_equal(vox_topo_slab_of(8, 2, 8, &s), -ERANGE);
}

/* Routing slice z from node 0 down ends at the node whose slab holds it, through subtrees holding it. */
static void check_routing(const struct vox_topo *t, uint32_t dz)
{
	for (uint32_t z = 0; z < dz; z++) {
		int at = 0, next, hops = 0;
		uint32_t z0, z1;

		for (;;) {
			assert_int_equal(vox_topo_slices(t, at, dz, 1, &z0, &z1), 0);
			assert_true(z >= z0 && z < z1);
			assert_int_equal(vox_topo_route(t, at, dz, z, &next), 0);
			if (next == at)
				break;
			assert_int_equal(t->node[next].parent, at);
			at = next;
			assert_true(++hops <= t->depth);
		}
		assert_int_equal(vox_slab_bounds(dz, (uint32_t)t->count, t->node[at].slab, &z0, &z1), 0);
		assert_true(z >= z0 && z < z1);
		assert_int_equal(vox_topo_slices(t, at, dz, 0, &z0, &z1), 0);
		assert_true(z >= z0 && z < z1);
		/* every other node refuses it or passes it on, never keeps it */
		for (int i = 0; i < t->count; i++) {
			int ret = vox_topo_route(t, i, dz, z, &next);

			if (i != at)
				assert_true(ret == -ERANGE || (ret == 0 && next != i));
		}
	}
}

static void test_topo_route_agrees_with_slab_bounds(void **state)
{
	struct vox_topo t;

	(void)state;
	for (size_t k = 0; k < 2; k++)
		for (int n = 1; n <= 64; n++) {
			const uint32_t dzs[] = { (uint32_t)n, (uint32_t)n + 1, 2 * (uint32_t)n - 1,
						 3 * (uint32_t)n, 97 };

			build(&t, n, kinds[k]);
			for (size_t d = 0; d < sizeof(dzs) / sizeof(dzs[0]); d++)
				if (dzs[d] >= (uint32_t)n)
					check_routing(&t, dzs[d]);
		}
}

static void test_topo_order_lists_adjacent_slice_ranges_covering_the_subtree(void **state)
{
	struct vox_topo t;

	(void)state;
	for (size_t k = 0; k < 2; k++)
		for (int n = 1; n <= 64; n++) {
			build(&t, n, kinds[k]);
			for (int i = 0; i < n; i++) {
				int parts[3], np = vox_topo_order(&t, i, parts), self = 0;
				uint32_t lo, hi, z0, z1, at;

				assert_int_equal(np, t.node[i].nchild + 1);
				assert_int_equal(vox_topo_slices(&t, i, 100, 1, &lo, &hi), 0);
				at = lo;
				for (int j = 0; j < np; j++) {
					assert_int_equal(vox_topo_slices(&t, parts[j], 100, parts[j] != i,
									 &z0, &z1), 0);
					assert_int_equal(z0, at);
					at = z1;
					self += parts[j] == i;
				}
				assert_int_equal(at, hi);
				assert_int_equal(self, 1);
			}
		}
}

static void test_topo_rejects_bad_arguments(void **state)
{
	struct vox_topo t;
	uint32_t z0, z1;
	int next, parts[3];

	(void)state;
	assert_int_equal(vox_topo_build(&t, 0, VOX_TOPO_KIND_TREE), -EINVAL);
	assert_int_equal(vox_topo_build(&t, VOX_TOPO_NODES_MAX + 1, VOX_TOPO_KIND_PIPELINE), -EINVAL);
	assert_int_equal(vox_topo_build(&t, 4, (enum vox_topo_kind)7), -EINVAL);
	build(&t, VOX_TOPO_NODES_MAX, VOX_TOPO_KIND_TREE);
	build(&t, 5, VOX_TOPO_KIND_TREE);
	assert_int_equal(vox_topo_slices(&t, 5, 32, 0, &z0, &z1), -EINVAL);
	assert_int_equal(vox_topo_slices(&t, -1, 32, 0, &z0, &z1), -EINVAL);
	assert_int_equal(vox_topo_slices(&t, 0, 4, 0, &z0, &z1), -EINVAL);   /* dz < nodes */
	assert_int_equal(vox_topo_route(&t, 0, 4, 0, &next), -EINVAL);
	assert_int_equal(vox_topo_route(&t, 0, 32, 32, &next), -ERANGE);
	assert_int_equal(vox_topo_route(&t, 2, 32, 3, &next), -ERANGE);      /* not node 2's subtree */
	assert_int_equal(vox_topo_route(&t, 7, 32, 3, &next), -EINVAL);
	assert_int_equal(vox_topo_order(&t, 5, parts), -EINVAL);
}

static void test_topo_kind_names_round_trip(void **state)
{
	enum vox_topo_kind kind;

	(void)state;
	for (size_t k = 0; k < 2; k++) {
		assert_int_equal(vox_topo_kind_parse(vox_topo_kind_name(kinds[k]), &kind), 0);
		assert_int_equal(kind, kinds[k]);
	}
	assert_string_equal(vox_topo_kind_name(VOX_TOPO_KIND_TREE), "tree");
	assert_null(vox_topo_kind_name((enum vox_topo_kind)9));
	assert_int_equal(vox_topo_kind_parse("ring", &kind), -EINVAL);
	assert_int_equal(vox_topo_kind_parse("", &kind), -EINVAL);
}

/*
 * What a merger at @id sends upstream: its own slab's image, then its
 * children's in the order given (@reverse: the other one), each combined
 * as soon as it is there, as an ALT would take them.
 */
static struct vox_image *merge_subtree(const struct vox_topo *t, int id, bool reverse,
				       const struct vox_render_params *p, const struct vox_volume *v)
{
	const struct vox_topo_node *nd = &t->node[id];
	struct vox_err err = { 0 };
	struct vox_image *acc = vox_image_new(p->view.w, p->view.h, p->mode);
	uint32_t z0, z1;

	assert_non_null(acc);
	assert_int_equal(vox_topo_slices(t, id, v->dz, 0, &z0, &z1), 0);
	if (vox_render_slab(p, v, 0, z0, z1, acc, &err))
		fail_msg("render: %s", err.msg);
	for (int k = 0; k < nd->nchild; k++) {
		int c = nd->child[reverse ? nd->nchild - 1 - k : k];
		struct vox_image *part = merge_subtree(t, c, reverse, p, v);

		if (vox_image_combine(acc, part, &p->view, &err))
			fail_msg("combine at node %d: %s", id, err.msg);
		vox_image_free(part);
	}
	assert_int_equal(vox_topo_slices(t, id, v->dz, 1, &z0, &z1), 0);
	assert_int_equal(acc->z0, z0);
	assert_int_equal(acc->z1, z1);
	return acc;
}

static void test_topo_merging_up_either_topology_gives_the_unsplit_image(void **state)
{
	const enum vox_mode modes[] = { VOX_MODE_VIEW, VOX_MODE_SHADE, VOX_MODE_INTEGRATE,
					VOX_MODE_LAYER, VOX_MODE_MIP };
	const double rots[][3] = { { 0, 0, 0 }, { 0, 180, 0 }, { 30, 50, 20 }, { 0, 90, 0 } };
	struct vox_volume *v = scene_volume(20, 16, 11);
	struct vox_topo t;

	(void)state;
	scene_fill_random(v, 5, 20);
	for (size_t m = 0; m < sizeof(modes) / sizeof(modes[0]); m++)
		for (size_t r = 0; r < sizeof(rots) / sizeof(rots[0]); r++) {
			struct scene s = { .mode = modes[m], .threshold = 40 };
			struct vox_render_params p;
			uint32_t w, h;
			uint8_t *want, *got;

			memcpy(s.rot, rots[r], sizeof(s.rot));
			want = scene_render(v, &s, 1, &w, &h);
			memset(&p, 0, sizeof(p));
			p.mode = s.mode;
			p.threshold = s.threshold;
			p.skip_empty = true;
			p.voi = vox_voi_all(v->dx, v->dy, v->dz);
			assert_int_equal(vox_view_init(&p.view, v->dx, v->dy, v->dz, s.rot[0], s.rot[1],
						       s.rot[2], 0, NULL), 0);
			got = malloc((size_t)w * h);
			assert_non_null(got);
			for (size_t k = 0; k < 2; k++)
				for (int n = 1; n <= (int)v->dz; n++)
					for (int rev = 0; rev < 2; rev++) {
						struct vox_image *img;

						build(&t, n, kinds[k]);
						img = merge_subtree(&t, 0, rev, &p, v);
						vox_image_final(img, got);
						vox_image_free(img);
						assert_int_equal(scene_diff(want, got, w, h, "merged"), 0);
					}
			free(got);
			free(want);
		}
	vox_volume_free(v);
}

/* The setup table the controller sends for @t (root/controller.c). */
static void table_of(const struct vox_topo *t, uint32_t dz, struct vox_topo_entry *e)
{
	for (int i = 0; i < t->count; i++) {
		e[i].node = vox_topo_wire_id(i);
		e[i].parent = vox_topo_wire_id(t->node[i].parent);
		vox_slab_bounds(dz, (uint32_t)t->count, t->node[i].slab, &e[i].z0, &e[i].z1);
	}
}

static void test_topo_wire_ids_count_the_root_as_zero(void **state)
{
	(void)state;
	assert_int_equal(vox_topo_wire_id(VOX_TOPO_CONTROLLER), VOX_TOPO_WIRE_ROOT);
	assert_int_equal(vox_topo_index(VOX_TOPO_WIRE_ROOT), VOX_TOPO_CONTROLLER);
	for (int i = 0; i < VOX_TOPO_NODES_MAX; i++) {
		assert_int_equal(vox_topo_wire_id(i), i + 1);
		assert_int_equal(vox_topo_index(vox_topo_wire_id(i)), i);
	}
}

static void test_topo_from_setup_rebuilds_what_the_controller_sent(void **state)
{
	static struct vox_topo t, back;
	struct vox_topo_entry e[VOX_TOPO_NODES_MAX];
	struct vox_err err = { 0 };

	(void)state;
	for (size_t k = 0; k < 2; k++)
		for (int n = 1; n <= 40; n++) {
			build(&t, n, kinds[k]);
			table_of(&t, 97, e);
			/* the table's row order does not matter */
			for (int i = 0; i + 1 < n; i += 2) {
				struct vox_topo_entry x = e[i];
				e[i] = e[i + 1];
				e[i + 1] = x;
			}
			assert_int_equal(vox_topo_from_setup(&back, kinds[k], e, n, 97, &err), 0);
			assert_int_equal(back.count, n);
			assert_int_equal(back.depth, t.depth);
			for (int i = 0; i < n; i++) {
				assert_int_equal(back.node[i].parent, t.node[i].parent);
				assert_int_equal(back.node[i].nchild, t.node[i].nchild);
				assert_int_equal(back.node[i].child[0], t.node[i].child[0]);
				assert_int_equal(back.node[i].child[1], t.node[i].child[1]);
				assert_int_equal(back.node[i].depth, t.node[i].depth);
				assert_int_equal(back.node[i].slab, t.node[i].slab);
				assert_int_equal(back.node[i].lo, t.node[i].lo);
				assert_int_equal(back.node[i].hi, t.node[i].hi);
				assert_int_equal(back.holder[i], t.holder[i]);
			}
		}
}

/* Build a 5-node tree table, break it with @edit, expect -EINVAL and @words in the message. */
static void expect_rejected(void (*edit)(struct vox_topo_entry *e, int *count), const char *words)
{
	static struct vox_topo t;
	struct vox_topo_entry e[VOX_TOPO_NODES_MAX];
	struct vox_err err = { 0 };
	int count = 5;

	build(&t, count, VOX_TOPO_KIND_TREE);
	table_of(&t, 20, e);
	edit(e, &count);
	assert_int_equal(vox_topo_from_setup(&t, VOX_TOPO_KIND_TREE, e, count, 20, &err), -EINVAL);
	assert_int_equal(err.code, -EINVAL);
	if (!strstr(err.msg, words))
		fail_msg("\"%s\" does not say \"%s\"", err.msg, words);
}

static void dup_id(struct vox_topo_entry *e, int *n) { (void)n; e[3].node = e[1].node; }
static void id_out(struct vox_topo_entry *e, int *n) { (void)n; e[4].node = 9; }
static void no_parent(struct vox_topo_entry *e, int *n) { (void)n; e[4].parent = 7; }
static void two_roots(struct vox_topo_entry *e, int *n) { (void)n; e[2].parent = VOX_TOPO_WIRE_ROOT; }
static void no_root(struct vox_topo_entry *e, int *n) { (void)n; e[0].parent = 3; }
static void self_parent(struct vox_topo_entry *e, int *n) { (void)n; e[3].parent = e[3].node; }
static void cycle(struct vox_topo_entry *e, int *n)
{
	/* nodes 2 and 4 above each other, cut off from node 1 */
	(void)n;
	e[1].parent = 4;
	e[3].parent = 2;
}
static void three_children(struct vox_topo_entry *e, int *n) { (void)n; e[4].parent = 1; }
static void gap(struct vox_topo_entry *e, int *n) { (void)n; e[2].z1--; }
static void past_end(struct vox_topo_entry *e, int *n) { (void)n; e[2].z1 = 21; }
static void same_slab(struct vox_topo_entry *e, int *n)
{
	(void)n;
	e[2].z0 = e[1].z0;
	e[2].z1 = e[1].z1;
}
static void apart(struct vox_topo_entry *e, int *n)
{
	/* nodes 1 and 5 swap slabs: node 2's subtree {2,4,5} no longer holds a run */
	uint32_t z0 = e[0].z0, z1 = e[0].z1;
	(void)n;
	e[0].z0 = e[4].z0;
	e[0].z1 = e[4].z1;
	e[4].z0 = z0;
	e[4].z1 = z1;
}
static void none(struct vox_topo_entry *e, int *n) { (void)e; *n = 0; }

static void test_topo_from_setup_names_what_is_wrong(void **state)
{
	static struct vox_topo t;
	struct vox_topo_entry e[2] = { { 1, 0, 0, 4 }, { 2, 1, 4, 8 } };
	struct vox_err err = { 0 };

	(void)state;
	expect_rejected(dup_id, "node 2 is listed twice");
	expect_rejected(id_out, "node id 9 is outside 1..5");
	expect_rejected(no_parent, "node 5: parent 7 is not in the table");
	expect_rejected(two_roots, "nodes 1 and 3 both report to the root");
	expect_rejected(no_root, "no node reports to the root");
	expect_rejected(self_parent, "node 4 is its own parent");
	expect_rejected(cycle, "is on a cycle");
	expect_rejected(three_children, "node 1 has more than 2 children");
	expect_rejected(gap, "node 3: slab");
	expect_rejected(past_end, "is not inside [0,20)");
	expect_rejected(same_slab, "both hold slices");
	expect_rejected(apart, "subtree does not hold adjacent slabs");
	expect_rejected(none, "0 nodes");
	assert_int_equal(vox_topo_from_setup(&t, VOX_TOPO_KIND_PIPELINE, e, 2, 1, &err), -EINVAL);
	assert_int_equal(vox_topo_from_setup(&t, (enum vox_topo_kind)7, e, 2, 8, &err), -EINVAL);
	assert_int_equal(vox_topo_from_setup(&t, VOX_TOPO_KIND_PIPELINE, e, 2, 8, &err), 0);
}

static void test_topo_next_hop_contains_and_neighbours_follow_the_tree(void **state)
{
	static struct vox_topo t;
	int below, above;

	(void)state;
	/* tree of five: 0 -> {1, 2}, 1 -> {3, 4}; in-order slabs 3 1 4 0 2 */
	build(&t, 5, VOX_TOPO_KIND_TREE);
	assert_true(vox_topo_contains(&t, 0, 4));
	assert_true(vox_topo_contains(&t, 1, 3));
	assert_true(vox_topo_contains(&t, 1, 1));
	assert_false(vox_topo_contains(&t, 1, 2));
	assert_false(vox_topo_contains(&t, 2, 0));
	assert_false(vox_topo_contains(&t, 1, 5));
	assert_int_equal(vox_topo_next_hop(&t, 0, 0), 0);
	assert_int_equal(vox_topo_next_hop(&t, 0, 4), 1);
	assert_int_equal(vox_topo_next_hop(&t, 0, 2), 2);
	assert_int_equal(vox_topo_next_hop(&t, 1, 4), 4);
	assert_int_equal(vox_topo_next_hop(&t, 1, 2), VOX_TOPO_CONTROLLER);
	assert_int_equal(vox_topo_next_hop(&t, 3, 0), VOX_TOPO_CONTROLLER);
	assert_int_equal(vox_topo_next_hop(&t, 0, 300), VOX_TOPO_CONTROLLER);
	assert_int_equal(vox_topo_height(&t, 0), 2);
	assert_int_equal(vox_topo_height(&t, 1), 1);
	assert_int_equal(vox_topo_height(&t, 4), 0);
	assert_int_equal(vox_topo_height(&t, 5), -EINVAL);
	assert_int_equal(vox_topo_neighbours(&t, 0, &below, &above), 0);
	assert_int_equal(below, 4);
	assert_int_equal(above, 2);
	assert_int_equal(vox_topo_neighbours(&t, 3, &below, &above), 0);
	assert_int_equal(below, VOX_TOPO_CONTROLLER);
	assert_int_equal(above, 1);
	assert_int_equal(vox_topo_neighbours(&t, 2, &below, &above), 0);
	assert_int_equal(below, 0);
	assert_int_equal(above, VOX_TOPO_CONTROLLER);
	assert_int_equal(vox_topo_neighbours(&t, -1, &below, &above), -EINVAL);
	build(&t, 6, VOX_TOPO_KIND_PIPELINE);
	assert_int_equal(vox_topo_height(&t, 0), 5);
	assert_int_equal(vox_topo_height(&t, 4), 1);
	assert_int_equal(vox_topo_next_hop(&t, 1, 5), 2);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_topo_every_slab_is_held_by_exactly_one_node),
		cmocka_unit_test(test_topo_subtree_range_is_the_union_of_its_nodes_slabs),
		cmocka_unit_test(test_topo_tree_depth_is_floor_log2_n_within_the_seeds_ceil_log2_n),
		cmocka_unit_test(test_topo_parents_and_children_agree),
		cmocka_unit_test(test_topo_pipeline_is_a_chain_holding_slab_i),
		cmocka_unit_test(test_topo_tree_of_five_matches_the_worked_example),
		cmocka_unit_test(test_topo_slab_of_inverts_slab_bounds),
		cmocka_unit_test(test_topo_route_agrees_with_slab_bounds),
		cmocka_unit_test(test_topo_order_lists_adjacent_slice_ranges_covering_the_subtree),
		cmocka_unit_test(test_topo_rejects_bad_arguments),
		cmocka_unit_test(test_topo_kind_names_round_trip),
		cmocka_unit_test(test_topo_merging_up_either_topology_gives_the_unsplit_image),
		cmocka_unit_test(test_topo_wire_ids_count_the_root_as_zero),
		cmocka_unit_test(test_topo_from_setup_rebuilds_what_the_controller_sent),
		cmocka_unit_test(test_topo_from_setup_names_what_is_wrong),
		cmocka_unit_test(test_topo_next_hop_contains_and_neighbours_follow_the_tree),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
