/*
 * Tests for region growing on the cluster (pe.region: firmware/node/
 * subprocessor.c's rounds and label halos, merger.c's merge.region,
 * controller.c's vox_ctl_region): whole clusters in this process, the
 * labels and the measurement sums compared with one process's
 * (vox_region_grow, vox_measure_slab), exactly.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/measure.h"
#include "common/region.h"
#include "root/controller.h"
#include "root/executor.h"
#include "support/cluster.h"
#include "support/scene.h"

static void ball(struct vox_volume *vol, double cx, double cy, double cz, double r, uint8_t v)
{
	for (uint32_t z = 0; z < vol->dz; z++)
		for (uint32_t y = 0; y < vol->dy; y++)
			for (uint32_t x = 0; x < vol->dx; x++)
				if ((x - cx) * (x - cx) + (y - cy) * (y - cy) + (z - cz) * (z - cz) <=
				    r * r)
					scene_set(vol, x, y, z, v);
}

static struct vox_region_params region(const struct vox_volume *v, uint32_t x, uint32_t y,
				       uint32_t z, uint8_t lo, uint8_t hi, unsigned conn)
{
	struct vox_region_params p = { { x, y, z }, lo, hi, conn,
				       vox_voi_all(v->dx, v->dy, v->dz) };

	return p;
}

/*
 * @p on the cluster and in one process: the same labels and sums, or the
 * test fails.  Returns the cluster's rounds; *@s gets the sums.
 */
static uint32_t check_region(struct cluster *cl, const struct vox_volume *v,
			     const struct vox_region_params *p, const char *what,
			     struct vox_measure_sums *s)
{
	const size_t n = (size_t)v->dx * v->dy * v->dz;
	uint8_t *want = malloc(n), *got = malloc(n);
	struct vox_measure_sums ws, gs;
	struct vox_err err = { 0 };
	uint32_t rounds = 0;
	uint64_t count;

	assert_non_null(want);
	assert_non_null(got);
	memset(got, 0xee, n);
	if (vox_region_grow(v, p, want, &count, &err))
		fail_msg("%s: local: %s", what, err.msg);
	vox_measure_sums_init(&ws);
	vox_measure_slab(want, v->dx, v->dy, v->dz, 0, v->dz, 0, &ws);
	if (vox_ctl_region(cl->ctl, p, got, &gs, &rounds, &err))
		fail_msg("%s: cluster: %s", what, err.msg);
	for (size_t i = 0; i < n; i++)
		if (want[i] != got[i])
			fail_msg("%s: label of voxel %zu (z %zu) is %u on the cluster, %u in one process",
				 what, i, i / ((size_t)v->dx * v->dy), got[i], want[i]);
	assert_int_equal(gs.voxels, count);
	if (memcmp(&ws, &gs, sizeof(ws)))
		fail_msg("%s: the cluster's measurement sums differ from one process's", what);
	*s = gs;
	free(want);
	free(got);
	return rounds;
}

/* A ball of radius 30: every pipeline and tree of 1..7 nodes measures what one process does. */
static void test_a_ball_on_pipelines_and_trees_of_1_to_7_nodes_equals_one_process(void **state)
{
	static const char *const specs[] = {
		"1x1,pair", "1x2,pair", "1x3,pair", "1x5,pair", "1x7,pair", "1x2,pair,tree",
		"1x4,pair,tree", "1x6,pair,tree", "1x7,pair,tree",
	};
	struct vox_volume *v = scene_volume(68, 66, 67);
	const double sp[3] = { 1, 1, 1 }, r = 30;
	struct vox_measure_sums s;
	struct vox_measure m;
	(void)state;

	memset(v->dst, 10, (size_t)68 * 66 * 67);
	ball(v, 33.5, 32.5, 33, r, 200);
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++) {
		struct vox_region_params p = region(v, 33, 32, 33, 100, 255, i % 2 ? 26 : 6);
		struct cluster cl;
		uint32_t rounds;

		cluster_up(&cl, specs[i], v);
		rounds = check_region(&cl, v, &p, specs[i], &s);
		/* a convex ball: one round per slab out from the seed's, the last one quiet */
		assert_true(rounds >= 2);
		assert_true(rounds <= (uint32_t)cl.nodes + 2);
		cluster_down(&cl, specs[i]);
		assert_int_equal(vox_measure_finish(&s, sp, &m, NULL), 0);
		assert_true(fabs(m.volume / (4.0 / 3 * M_PI * r * r * r) - 1) < 0.01);
		assert_true(fabs(m.area / (4 * M_PI * r * r) - 1) < 0.05);
	}
	vox_volume_free(v);
}

/* Two touching balls on a cluster whose slab border runs between them: bounds split them. */
static void test_two_touching_balls_split_by_bounds_on_a_cluster(void **state)
{
	struct vox_volume *v = scene_volume(40, 40, 64);
	struct vox_measure_sums a, b, ab;
	struct vox_region_params p;
	struct cluster cl;
	(void)state;

	memset(v->dst, 10, (size_t)40 * 40 * 64);
	ball(v, 20, 20, 18, 12, 100);
	ball(v, 20, 20, 43, 12, 200);   /* along z: they touch across slab borders */
	cluster_up(&cl, "1x4,pair,tree", v);
	p = region(v, 20, 20, 43, 150, 255, 6);
	check_region(&cl, v, &p, "the upper ball", &b);
	p = region(v, 20, 20, 18, 50, 150, 6);
	check_region(&cl, v, &p, "the lower ball", &a);
	assert_int_equal(a.voxels, b.voxels);
	assert_int_equal(b.lo[2], 31);
	assert_int_equal(a.hi[2], 30);
	p = region(v, 20, 20, 18, 50, 255, 6);
	check_region(&cl, v, &p, "both balls", &ab);
	assert_int_equal(ab.voxels, a.voxels + b.voxels);
	/* the seed outside the range: nothing, on every node */
	p = region(v, 0, 0, 0, 50, 255, 26);
	check_region(&cl, v, &p, "an empty region", &ab);
	assert_int_equal(ab.voxels, 0);
	cluster_down(&cl, "1x4,pair,tree");
	vox_volume_free(v);
}

/*
 * A winding path up and down through the slabs (legs along z joined at the
 * ends, in x): it crosses every slab border once per leg, so the front
 * needs a round per slab of every leg, far more than the nodes.  A
 * staircase in x and z joins the last leg only through edges: 26 takes
 * it, 6 does not.
 */
static void test_a_winding_path_across_the_borders_takes_many_rounds(void **state)
{
	static const char *const specs[] = { "1x4,pair", "1x3,pair,tree", "1x7,pair,tree" };
	struct vox_volume *v = scene_volume(24, 6, 28);
	struct vox_measure_sums s6, s26;
	(void)state;

	memset(v->dst, 0, (size_t)24 * 6 * 28);
	for (uint32_t leg = 0; leg < 5; leg++) {
		uint32_t x = 1 + 3 * leg;

		for (uint32_t z = 1; z < 27; z++)
			scene_set(v, x, 2, z, 90);
		/* joined at the top after even legs, at the bottom after odd ones */
		for (uint32_t k = 0; k <= 3 && leg < 4; k++)
			scene_set(v, x + k, 2, leg % 2 ? 1 : 26, 90);
	}
	/* from the last leg's top (x 13, z 26) a staircase in x and z: edges only */
	for (uint32_t k = 1; k < 10; k++)
		scene_set(v, 13 + k, 2, 28 - k, 90);
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++) {
		struct vox_region_params p = region(v, 1, 2, 1, 50, 100, 6);
		struct cluster cl;
		uint32_t r6, r26;
		char what[64];

		cluster_up(&cl, specs[i], v);
		snprintf(what, sizeof(what), "%s, 6-connected", specs[i]);
		r6 = check_region(&cl, v, &p, what, &s6);
		p.connectivity = 26;
		snprintf(what, sizeof(what), "%s, 26-connected", specs[i]);
		r26 = check_region(&cl, v, &p, what, &s26);
		print_message("%s: %u rounds 6-connected, %u 26-connected\n", specs[i], r6, r26);
		assert_int_equal(s6.voxels, 5 * 26 + 4 * 2);
		assert_int_equal(s26.voxels, s6.voxels + 9);
		/* five legs through every slab, one border at a time */
		assert_true(r6 > 4 * (uint32_t)(cl.nodes - 1));
		assert_true(r26 >= r6);
		cluster_down(&cl, specs[i]);
	}
	vox_volume_free(v);
}

/* Over TCP boards, through the executor: the labels and sums of the local executor. */
static void test_the_executor_grows_the_same_region_here_and_on_tcp_boards(void **state)
{
	struct vox_volume *v = scene_volume(20, 18, 23);
	const size_t n = (size_t)20 * 18 * 23;
	struct vox_measure_sums a, b;
	struct vox_region_params p;
	struct vox_err err = { 0 };
	uint8_t *la = malloc(n), *lb = malloc(n);
	struct vox_exec *x;
	uint32_t ra, rb;
	(void)state;

	scene_fill_random(v, 7, 60);
	p = region(v, 0, 0, 0, 1, 255, 26);
	for (uint32_t i = 0; i < 3; i++)
		scene_set(v, 0, 0, i, 77);      /* a seed that belongs */
	x = vox_exec_local(v, VOX_METHOD_FORWARD, 1, &err);
	assert_non_null(x);
	assert_int_equal(vox_exec_region(x, &p, la, &a, &ra, &err), 0);
	assert_int_equal(ra, 1);
	vox_exec_close(x, NULL);
	x = vox_exec_cluster("2x2,tcp,tree", v, 0, NULL, &err);
	if (!x)
		fail_msg("cluster: %s", err.msg);
	if (vox_exec_region(x, &p, lb, &b, &rb, &err))
		fail_msg("cluster region: %s", err.msg);
	/* a bad seed is refused before anything is sent */
	p.seed[2] = 23;
	assert_int_equal(vox_exec_region(x, &p, lb, &b, &rb, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "seed"));
	assert_int_equal(vox_exec_close(x, &err), 0);
	assert_memory_equal(la, lb, n);
	assert_memory_equal(&a, &b, sizeof(a));
	assert_true(rb >= 2);
	assert_true(a.voxels > 100);
	free(la);
	free(lb);
	vox_volume_free(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_a_ball_on_pipelines_and_trees_of_1_to_7_nodes_equals_one_process),
		cmocka_unit_test(test_two_touching_balls_split_by_bounds_on_a_cluster),
		cmocka_unit_test(test_a_winding_path_across_the_borders_takes_many_rounds),
		cmocka_unit_test(test_the_executor_grows_the_same_region_here_and_on_tcp_boards),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
