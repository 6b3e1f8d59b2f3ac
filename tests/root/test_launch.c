/*
 * Tests for firmware/root/launch.c, controller.c and firmware/node/node.c
 * together: whole clusters in this process (every board's vox_board on a
 * thread).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "common/cluster.h"
#include "common/image.h"
#include "node/histogram.h"
#include "root/controller.h"
#include "root/launch.h"
#include "root/local.h"
#include "support/cluster.h"
#include "support/scene.h"


static void check_cluster(const char *spec, const struct vox_volume *v, bool all_modes)
{
	struct cluster cl;

	cluster_up(&cl, spec, v);
	cluster_check_views(&cl, v, spec, all_modes);
	cluster_down(&cl, spec);
}

static void test_pipeline_and_tree_of_pairs_equal_the_single_process_image(void **state)
{
	static const char *const specs[] = {
		"1x1,pair", "1x2,pair", "1x3,pair", "1x4,pair", "1x8,pair", "1x16,pair",
		"1x2,pair,tree", "1x3,pair,tree", "1x4,pair,tree", "1x8,pair,tree", "1x16,pair,tree",
	};
	struct vox_volume *v = scene_volume(23, 19, 21); /* 21 slices: not divisible by 2, 4, 8, 16 */
	(void)state;

	scene_fill_random(v, 8, 30);
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++)
		check_cluster(specs[i], v, true);
	vox_volume_free(v);
}

static void test_boards_over_tcp_and_uart_equal_the_single_process_image(void **state)
{
	static const char *const specs[] = {
		"2x2,tcp", "3x1,tcp,tree", "4x2,tcp,tree", "4x4,tcp", "4x4,tcp,tree", "2x2,uart",
		"3x1,uart", "2x4,uart,tree", "8x2,uart", "2x3,pair,tree",
	};
	struct vox_volume *v = scene_volume(17, 19, 19) /* 19 slices: no N here divides it */;
	(void)state;

	scene_fill_random(v, 9, 25);
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++)
		check_cluster(specs[i], v, false);
	vox_volume_free(v);
}

static void test_cluster_histogram_and_slices_match_the_volume(void **state)
{
	static const char *const specs[] = { "1x5,pair", "1x6,pair,tree", "2x2,tcp,tree" };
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

		cluster_up(&cl, specs[i], v);
		assert_int_equal(vox_histogram_count(&want, v->dst, v->dx, v->dy, v->dz, 0, v->dz,
						     &voi, 30, NULL), 0);
		if (vox_ctl_histogram(cl.ctl, &voi, 30, bins, &err))
			fail_msg("%s: histogram: %s", specs[i], err.msg);
		assert_memory_equal(bins, want.bin, sizeof(bins));
		for (uint32_t z = 0; z < v->dz; z++) {
			if (vox_ctl_send_slice(cl.ctl, z, slice, &err))
				fail_msg("%s: send slice %u: %s", specs[i], z, err.msg);
			assert_memory_equal(slice, vox_volume_dst_at(v, 0, 0, z), sizeof(slice));
		}
		assert_int_equal(vox_ctl_result_as_orig(cl.ctl, &err), 0);
		assert_int_equal(vox_ctl_reload_orig(cl.ctl, &err), 0);
		cluster_down(&cl, specs[i]);
	}
	vox_volume_free(v);
}

/*
 * A 1000-pixel image travels in many bands (VOX_NODE_BAND_BYTES of 2 bytes
 * a pixel): every merger of a 12-deep pipeline must stream them, holding
 * at most VOX_NODE_BANDS_QUEUED bands of a child at any time.
 */
static void test_mergers_stream_bands_and_buffer_a_bounded_number(void **state)
{
	struct vox_volume *v = scene_volume(40, 30, 24);
	struct vox_node_stats st[12];
	struct vox_render_params p = { .mode = VOX_MODE_VIEW, .skip_empty = true };
	struct vox_err err = { 0 };
	struct vox_image *img;
	struct cluster cl;
	(void)state;

	scene_fill_random(v, 12, 30);
	cluster_up(&cl, "1x12,pair", v);
	p.voi = vox_voi_all(v->dx, v->dy, v->dz);
	assert_int_equal(vox_view_init(&p.view, v->dx, v->dy, v->dz, 10, 20, 30, 1000, NULL), 0);
	img = vox_image_new(1000, 1000, p.mode);
	for (int r = 0; r < 3; r++)
		if (vox_ctl_render(cl.ctl, &p, img, &err))
			fail_msg("render: %s", err.msg);
	assert_int_equal(vox_ctl_quit(cl.ctl, &err), 0);
	vox_ctl_free(cl.ctl);
	assert_int_equal(vox_launch_join(cl.launch, st), 0);
	uint32_t rows = VOX_NODE_BAND_BYTES / (1000 * 2), bands = (1000 + rows - 1) / rows;
	assert_true(bands > 8);
	for (int i = 0; i < 12; i++) {
		assert_int_equal(st[i].bands_sent, 3 * bands);
		assert_true(st[i].bands_buffered_max <= VOX_NODE_BANDS_QUEUED);
		if (i < 11) /* every merger with a child really had bands waiting */
			assert_true(st[i].bands_buffered_max >= 1);
	}
	vox_image_free(img);
	vox_volume_free(v);
}

/*
 * A cluster whose nodes have 64 MiB each (`memory 64`): the root refuses a
 * render above it before sending anything (its link sent no object), and
 * the cluster goes on.
 */
static void test_the_root_refuses_a_render_above_the_node_budget_before_sending(void **state)
{
	static const char text[] = "memory 64\nboard 0 cores 2 link pair\n";
	struct vox_volume *v = scene_volume(16, 12, 8);
	struct vox_render_params p = { .mode = VOX_MODE_MEAN, .skip_empty = true };
	struct vox_link_stats before, after;
	struct vox_err err = { 0 };
	struct vox_cluster *c = vox_cluster_parse(text, sizeof(text) - 1, "m.conf", &err);
	struct vox_image *img;
	struct cluster cl;
	struct vox_link *root;
	(void)state;

	assert_non_null(c);
	cl.launch = vox_launch_start(c, 2000 * cluster_time_scale(), &root, &err);
	vox_cluster_free(c);
	if (!cl.launch)
		fail_msg("launch: %s", err.msg);
	cl.ctl = vox_ctl_new(root, 2000 * cluster_time_scale(), &err);
	assert_non_null(cl.ctl);
	assert_int_equal(vox_ctl_setup(cl.ctl, v->dx, v->dy, v->dz, vox_launch_topo(cl.launch),
				       &err), 0);
	assert_int_equal(vox_ctl_load(cl.ctl, v, NULL, &err), 0);
	p.voi = vox_voi_all(v->dx, v->dy, v->dz);
	assert_int_equal(vox_view_init(&p.view, v->dx, v->dy, v->dz, 0, 0, 0, VOX_IMAGE_MAX, NULL),
			 0);
	img = vox_image_new(4, 4, p.mode);   /* not the 2.3 GB one: the budget is checked first */
	vox_ctl_link_stats(cl.ctl, &before);
	assert_int_equal(vox_ctl_render(cl.ctl, &p, img, &err), -ENOMEM);
	assert_non_null(strstr(err.msg, "render: a 16384x16384 mean image needs"));
	assert_non_null(strstr(err.msg, "above the node memory limit of 64 MiB"));
	vox_ctl_link_stats(cl.ctl, &after);
	assert_int_equal(after.objects_out, before.objects_out);
	vox_image_free(img);
	/* the cluster is as it was: a render that fits comes back whole */
	struct scene s = { .mode = VOX_MODE_MIP, .rot = { 10, 20, 30 } };
	cluster_check_render(&cl, v, &s, "memory 64");
	cluster_down(&cl, "memory 64");
	vox_volume_free(v);
}

static unsigned count_dir(const char *path)
{
	DIR *d = opendir(path);
	unsigned n = 0;

	assert_non_null(d);
	while (readdir(d))
		n++;
	closedir(d);
	return n;
}

static void test_a_cluster_that_comes_and_goes_leaves_no_threads_or_descriptors(void **state)
{
	struct vox_volume *v = scene_volume(8, 8, 8);
	unsigned fds = count_dir("/proc/self/fd"), tasks = count_dir("/proc/self/task");
	(void)state;

	scene_fill_random(v, 11, 30);
	for (int round = 0; round < 2; round++) {
		struct cluster cl;
		cluster_up(&cl, "2x2,tcp,tree", v);
		cluster_down(&cl, "2x2,tcp,tree");
		cluster_up(&cl, "1x3,uart", v);
		cluster_down(&cl, "1x3,uart");
	}
	/* an exited thread may linger a moment in /proc (notably under qemu-user) */
	for (int i = 0; i < 100 * cluster_time_scale() && (count_dir("/proc/self/fd") != fds ||
						  count_dir("/proc/self/task") != tasks); i++)
		usleep(10000);
	assert_int_equal(count_dir("/proc/self/fd"), fds);
	assert_int_equal(count_dir("/proc/self/task"), tasks);
	vox_volume_free(v);
}

/*
 * Board 1 starts and listens; board 0's uart cannot be opened.  The launch
 * fails naming it, and board 1, released from its accept, stops: nothing
 * is left running or open.
 */
static void test_a_board_that_cannot_start_is_named_and_nothing_is_left_running(void **state)
{
	static const char text[] = "board 0 cores 1 link uart /nonexistent/ttyA 115200 from "
				   "/nonexistent/ttyB\n"
				   "board 1 cores 2 link tcp 127.0.0.1:0\n";
	unsigned fds = count_dir("/proc/self/fd"), tasks = count_dir("/proc/self/task");
	struct vox_err err = { 0 };
	struct vox_cluster *c = vox_cluster_parse(text, sizeof(text) - 1, "bad.conf", &err);
	struct vox_link *root = NULL;
	(void)state;

	if (!c)
		fail_msg("%s", err.msg);
	assert_null(vox_launch_start(c, 2000 * cluster_time_scale(), &root, &err));
	assert_null(root);
	assert_non_null(strstr(err.msg, "board 0: node 1: /nonexistent/ttyA"));
	vox_cluster_free(c);
	for (int i = 0; i < 100 * cluster_time_scale() && (count_dir("/proc/self/fd") != fds ||
						  count_dir("/proc/self/task") != tasks); i++)
		usleep(10000);
	assert_int_equal(count_dir("/proc/self/fd"), fds);
	assert_int_equal(count_dir("/proc/self/task"), tasks);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_pipeline_and_tree_of_pairs_equal_the_single_process_image),
		cmocka_unit_test(test_boards_over_tcp_and_uart_equal_the_single_process_image),
		cmocka_unit_test(test_cluster_histogram_and_slices_match_the_volume),
		cmocka_unit_test(test_the_root_refuses_a_render_above_the_node_budget_before_sending),
		cmocka_unit_test(test_mergers_stream_bands_and_buffer_a_bounded_number),
		cmocka_unit_test(test_a_cluster_that_comes_and_goes_leaves_no_threads_or_descriptors),
		cmocka_unit_test(test_a_board_that_cannot_start_is_named_and_nothing_is_left_running),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
