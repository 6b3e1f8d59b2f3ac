/*
 * Tests for the mesh (docs/cluster.md, "Direct-send compositing"): whole
 * clusters in this process (root/launch.c) whose renders composite by
 * direct send (node/compose.c through the merger, node/merger.c), over
 * the launcher's pairs and over the boards' own authenticated TCP mesh
 * (node/board.c), compared byte for byte with one process.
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
#include "common/image.h"
#include "node/histogram.h"
#include "root/controller.h"
#include "root/launch.h"
#include "root/local.h"
#include "support/cluster.h"
#include "support/scene.h"

/* Quit and join @cl; every node must have composited @renders renders on the mesh. */
static void mesh_down(struct cluster *cl, const char *spec, uint64_t renders)
{
	struct vox_node_stats *st = calloc((size_t)cl->nodes, sizeof(*st));
	struct vox_err err = { 0 };

	assert_non_null(st);
	if (vox_ctl_quit(cl->ctl, &err))
		fail_msg("%s: quit: %s", spec, err.msg);
	vox_ctl_free(cl->ctl);
	assert_int_equal(vox_launch_join(cl->launch, st), 0);
	for (int i = 0; i < cl->nodes; i++) {
		if (st[i].mesh_renders != renders)
			fail_msg("%s: node %d composited %llu renders on the mesh, not %llu", spec,
				 i + 1, (unsigned long long)st[i].mesh_renders,
				 (unsigned long long)renders);
		/* a member with a part sends pieces; with more than one node, always */
		if (cl->nodes > 1 && renders > 0)
			assert_true(st[i].mesh_bytes_sent > 0);
		/* only node 1 sends the image up */
		if (i > 0)
			assert_int_equal(st[i].bands_sent, 0);
	}
	free(st);
}



/* A node's message (why a render failed): shown with the failure. */
static void mesh_said(void *arg, uint16_t node, const char *sender, const char *text)
{
	(void)arg;
	(void)sender;
	print_message("node %u: %s\n", node, text);
}

static void check_cluster(const char *spec, const struct vox_volume *v, bool all_modes)
{
	struct cluster cl;

	cluster_up(&cl, spec, v);
	vox_ctl_on_message(cl.ctl, mesh_said, NULL);
	mesh_down(&cl, spec, cluster_check_views(&cl, v, spec, all_modes));
}

static void test_mesh_clusters_of_pairs_equal_the_single_process_image(void **state)
{
	static const char *const specs[] = {
		"1x1,pair,mesh", "1x2,pair,mesh", "1x3,pair,mesh", "1x4,pair,mesh", "1x5,pair,mesh",
		"1x6,pair,mesh", "1x7,pair,mesh", "1x16,pair,mesh", "1x5,pair,tree,mesh",
		"3x2,pair,tree,mesh",
	};
	struct vox_volume *v = scene_volume(23, 19, 21); /* 21 slices: not divisible by most N */
	(void)state;

	scene_fill_random(v, 8, 30);
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++)
		check_cluster(specs[i], v, true);
	vox_volume_free(v);
}

static void test_mesh_boards_over_tcp_equal_the_single_process_image(void **state)
{
	static const char *const specs[] = {
		"1x3,tcp,mesh", "2x1,tcp,mesh", "2x2,tcp,mesh", "3x1,tcp,tree,mesh", "2x3,tcp,mesh",
		"3x2,tcp,tree,mesh", "7x1,tcp,mesh", "4x4,tcp,tree,mesh",
	};
	struct vox_volume *v = scene_volume(17, 19, 19); /* 19 slices: no N here divides it */
	(void)state;

	scene_fill_random(v, 9, 25);
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++)
		check_cluster(specs[i], v, false);
	vox_volume_free(v);
}

/* The other render methods on the mesh: as the same slabs composited in one process. */
static void test_mesh_renders_every_method_as_its_slabs_in_one_process(void **state)
{
	static const char *const specs[] = { "1x4,pair,mesh", "2x2,tcp,tree,mesh" };
	struct vox_volume *v = scene_volume(20, 18, 16);
	(void)state;

	scene_fill_random(v, 11, 30);
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++) {
		struct cluster cl;
		uint64_t renders = 0;

		cluster_up(&cl, specs[i], v);
		for (int m = 0; m < VOX_METHOD_COUNT; m++) {
			struct vox_render_method how = { (enum vox_method)m, 0, { 20, 35, 10 } };
			struct vox_render_params p = { .mode = VOX_MODE_MIP, .skip_empty = true };
			struct vox_err err = { 0 };
			struct vox_image *got, *want;

			p.voi = vox_voi_all(v->dx, v->dy, v->dz);
			assert_int_equal(vox_view_init(&p.view, v->dx, v->dy, v->dz, how.rot[0],
						       how.rot[1], how.rot[2], 0, NULL), 0);
			got = vox_image_new(p.view.w, p.view.h, p.mode);
			want = vox_image_new(p.view.w, p.view.h, p.mode);
			if (vox_ctl_render_method(cl.ctl, &p, &how, got, &err))
				fail_msg("%s: %s: %s", specs[i], vox_method_name(how.method), err.msg);
			assert_int_equal(vox_local_render_method(&p, how.method, how.rot, v,
								 (uint32_t)cl.nodes, want, NULL), 0);
			uint8_t *a = malloc((size_t)p.view.w * p.view.h);
			uint8_t *b = malloc((size_t)p.view.w * p.view.h);
			vox_image_final(got, a);
			vox_image_final(want, b);
			if (memcmp(a, b, (size_t)p.view.w * p.view.h))
				fail_msg("%s: %s differs from its slabs in one process", specs[i],
					 vox_method_name(how.method));
			free(a);
			free(b);
			vox_image_free(got);
			vox_image_free(want);
			renders++;
		}
		mesh_down(&cl, specs[i], renders);
	}
	vox_volume_free(v);
}

/* Histograms, slices and their commands keep the topology's wiring on a mesh cluster. */
static void test_mesh_cluster_histogram_and_slices_travel_the_tree(void **state)
{
	static const char *const specs[] = { "1x5,pair,mesh", "2x2,tcp,tree,mesh" };
	struct vox_volume *v = scene_volume(16, 12, 11);
	(void)state;

	scene_fill_random(v, 10, 40);
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++) {
		struct cluster cl;
		struct vox_err err = { 0 };
		struct vox_voi voi = { 2, 15, 1, 12, 1, 10 };
		struct vox_histogram want = { { 0 } };
		uint64_t bins[256];
		uint8_t slice[16 * 12];
		struct scene s = { .mode = VOX_MODE_VIEW, .rot = { 10, 20, 30 } };

		cluster_up(&cl, specs[i], v);
		assert_int_equal(vox_histogram_count(&want, v->dst, v->dx, v->dy, v->dz, 0, v->dz,
						     &voi, 30, NULL), 0);
		if (vox_ctl_histogram(cl.ctl, &voi, 30, bins, &err))
			fail_msg("%s: histogram: %s", specs[i], err.msg);
		assert_memory_equal(bins, want.bin, sizeof(bins));
		cluster_check_render(&cl, v, &s, specs[i]);
		for (uint32_t z = 0; z < v->dz; z++) {
			if (vox_ctl_send_slice(cl.ctl, z, slice, &err))
				fail_msg("%s: send slice %u: %s", specs[i], z, err.msg);
			assert_memory_equal(slice, vox_volume_dst_at(v, 0, 0, z), sizeof(slice));
		}
		cluster_check_render(&cl, v, &s, specs[i]);
		mesh_down(&cl, specs[i], 2);
	}
	vox_volume_free(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_mesh_clusters_of_pairs_equal_the_single_process_image),
		cmocka_unit_test(test_mesh_boards_over_tcp_equal_the_single_process_image),
		cmocka_unit_test(test_mesh_renders_every_method_as_its_slabs_in_one_process),
		cmocka_unit_test(test_mesh_cluster_histogram_and_slices_travel_the_tree),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
