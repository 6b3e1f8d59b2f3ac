/*
 * Tests for the filters on the cluster (firmware/node/node.c's halo
 * exchange, controller.c's vox_ctl_filter and vox_ctl_grey): whole
 * clusters in this process, each result compared with vox_filter_volume
 * on one process, byte for byte.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/cluster.h"
#include "node/filter.h"
#include "node/histogram.h"
#include "root/controller.h"
#include "root/launch.h"
#include "support/cluster.h"
#include "support/scene.h"

/* Halo bytes the whole cluster has sent so far. */
static uint64_t cluster_halo_bytes(struct cluster *cl)
{
	struct vox_node_stats st[VOX_NODES_MAX];
	uint64_t sum = 0;

	vox_launch_stats(cl->launch, st);
	for (int i = 0; i < cl->nodes; i++)
		sum += st[i].halo_bytes_sent;
	return sum;
}

/* Every slice of the cluster's destination set equals @want's. */
static void check_slices(struct cluster *cl, const struct vox_volume *want, const char *what)
{
	size_t sz = (size_t)want->dx * want->dy;
	uint8_t *slice = malloc(sz);
	struct vox_err err = { 0 };

	assert_non_null(slice);
	for (uint32_t z = 0; z < want->dz; z++) {
		if (vox_ctl_send_slice(cl->ctl, z, slice, &err))
			fail_msg("%s: send slice %u: %s", what, z, err.msg);
		if (memcmp(slice, vox_volume_dst_at(want, 0, 0, z), sz))
			fail_msg("%s: slice %u differs from the single-process result", what, z);
	}
	free(slice);
}

/* A copy of @v with both sets equal to its dst set. */
static struct vox_volume *volume_copy(const struct vox_volume *v)
{
	struct vox_volume *c = scene_volume(v->dx, v->dy, v->dz);
	size_t n = (size_t)v->dx * v->dy * v->dz;

	memcpy(c->src, v->dst, n);
	memcpy(c->dst, v->dst, n);
	vox_volume_dst_changed(c);
	return c;
}

/* An asymmetric kernel: no mirror or rotation maps it to itself. */
static const struct vox_kernel asym = {
	{ 1, 0, 2, -1, 3, 0, 0, 0, 1,   2, -1, 0, 0, 5, 1, 0, 0, -2,   0, 1, 0, 3, 0, 0, -1, 0, 4 },
	7,
};

struct op {
	unsigned op;    /* filter.h's code: mean 0 .. conv 7 */
	bool add;
};

static const struct op ops[] = {
	{ 0, false }, { 1, false }, { 2, false }, { 3, false }, { 4, false }, { 5, false },
	{ 6, false }, { 4, true },  { 5, true },  { 6, true },  { 7, false },
};

/* The filter parameters for @o. */
static struct vox_filter_params op_params(const struct op *o)
{
	return (struct vox_filter_params){ (enum vox_filter_op)o->op, o->add, asym };
}

/* Every op on @spec equals the single process; each pass sends 2 (N-1) slices of halo. */
static void check_filters(const char *spec, const struct vox_volume *v, const struct vox_voi *voi)
{
	struct cluster cl;
	struct vox_err err = { 0 };
	char what[128];

	cluster_up(&cl, spec, v);
	for (size_t i = 0; i < sizeof(ops) / sizeof(ops[0]); i++) {
		struct vox_volume *want = volume_copy(v);
		struct vox_filter_params p = op_params(&ops[i]);
		uint64_t before;

		snprintf(what, sizeof(what), "%s: op %u%s", spec, ops[i].op, ops[i].add ? "+add" : "");
		assert_int_equal(vox_filter_volume(&p, want, voi, NULL), 0);
		if (vox_ctl_reload_orig(cl.ctl, &err))
			fail_msg("%s: reload: %s", what, err.msg);
		before = cluster_halo_bytes(&cl);
		if (vox_ctl_filter(cl.ctl, &p, voi, &err))
			fail_msg("%s: filter: %s", what, err.msg);
		assert_int_equal(cluster_halo_bytes(&cl) - before,
				 2u * (uint64_t)(cl.nodes - 1) * v->dx * v->dy);
		check_slices(&cl, want, what);
		vox_volume_free(want);
	}
	cluster_down(&cl, spec);
}

static void test_every_filter_on_pipelines_and_trees_of_1_to_16_equals_one_process(void **state)
{
	struct vox_volume *v = scene_volume(13, 11, 19); /* 19 slices: no N in 2..16 divides it */
	struct vox_voi all = vox_voi_all(13, 11, 19);
	char spec[32];
	(void)state;

	scene_fill_random(v, 21, 60);
	for (int n = 1; n <= 16; n++) {
		snprintf(spec, sizeof(spec), "1x%d,pair", n);
		check_filters(spec, v, &all);
		snprintf(spec, sizeof(spec), "1x%d,pair,tree", n);
		check_filters(spec, v, &all);
	}
	vox_volume_free(v);
}

static void test_slabs_of_one_slice_and_a_voi_equal_one_process(void **state)
{
	struct vox_volume *v = scene_volume(9, 8, 8);
	struct vox_voi voi = { 1, 8, 2, 7, 1, 6 };
	(void)state;

	scene_fill_random(v, 22, 70);
	check_filters("1x8,pair", v, &voi);   /* every slab one slice */
	check_filters("1x8,pair,tree", v, &voi);
	check_filters("1x5,pair,tree", v, &voi);
	vox_volume_free(v);
}

static void test_filters_over_tcp_and_uart_equal_one_process(void **state)
{
	struct vox_volume *v = scene_volume(10, 9, 11);
	struct vox_voi all = vox_voi_all(10, 9, 11);
	(void)state;

	scene_fill_random(v, 23, 50);
	check_filters("2x2,tcp,tree", v, &all);
	check_filters("3x1,uart", v, &all);
	vox_volume_free(v);
}

/* Chained: result.as.orig between ops, then an equalisation through the cluster histogram. */
static void test_a_chain_and_a_grey_transform_equal_one_process(void **state)
{
	static const char *const specs[] = { "1x6,pair", "1x7,pair,tree" };
	struct vox_volume *v = scene_volume(12, 10, 13);
	struct vox_voi voi = { 0, 12, 1, 9, 2, 12 };
	(void)state;

	scene_fill_random(v, 24, 50);
	for (size_t s = 0; s < sizeof(specs) / sizeof(specs[0]); s++) {
		struct vox_volume *want = volume_copy(v);
		struct vox_histogram h = { { 0 } };
		struct vox_err err = { 0 };
		struct cluster cl;
		uint64_t bins[256];
		uint8_t table[256];

		cluster_up(&cl, specs[s], v);
		for (size_t i = 0; i < 3; i++) {
			struct vox_filter_params p = op_params(&ops[i == 0 ? 1 : i == 1 ? 5 : 10]);

			if (i > 0) {
				vox_volume_result_as_orig(want);
				assert_int_equal(vox_ctl_result_as_orig(cl.ctl, &err), 0);
			}
			assert_int_equal(vox_filter_volume(&p, want, &voi, NULL), 0);
			if (vox_ctl_filter(cl.ctl, &p, &voi, &err))
				fail_msg("%s: filter: %s", specs[s], err.msg);
		}
		check_slices(&cl, want, specs[s]);

		vox_volume_result_as_orig(want);
		assert_int_equal(vox_ctl_result_as_orig(cl.ctl, &err), 0);
		assert_int_equal(vox_histogram_count(&h, want->src, want->dx, want->dy, want->dz, 0,
						     want->dz, &voi, 10, NULL), 0);
		if (vox_ctl_histogram(cl.ctl, &voi, 10, bins, &err))
			fail_msg("%s: histogram: %s", specs[s], err.msg);
		assert_memory_equal(bins, h.bin, sizeof(bins));
		vox_histogram_equalise(&h, 10, table);
		assert_int_equal(vox_histogram_transform(want, &voi, table, NULL), 0);
		if (vox_ctl_grey(cl.ctl, &voi, table, &err))
			fail_msg("%s: grey: %s", specs[s], err.msg);
		check_slices(&cl, want, specs[s]);
		cluster_down(&cl, specs[s]);
		vox_volume_free(want);
	}
	vox_volume_free(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_every_filter_on_pipelines_and_trees_of_1_to_16_equals_one_process),
		cmocka_unit_test(test_slabs_of_one_slice_and_a_voi_equal_one_process),
		cmocka_unit_test(test_filters_over_tcp_and_uart_equal_one_process),
		cmocka_unit_test(test_a_chain_and_a_grey_transform_equal_one_process),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
