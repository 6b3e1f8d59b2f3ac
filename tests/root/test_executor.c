/*
 * Tests for firmware/root/executor.c: the same chain of operations through
 * the local backend and through a cluster session gives the same bytes.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>

#include "node/histogram.h"
#include "root/executor.h"
#include "support/scene.h"

static const struct vox_kernel asym = {
	{ 1, 0, 2, -1, 3, 0, 0, 0, 1,   2, -1, 0, 0, 5, 1, 0, 0, -2,   0, 1, 0, 3, 0, 0, -1, 0, 4 },
	7,
};

/* median, result-as-orig, conv, result-as-orig, equalise; then a render and the histogram. */
static void run_chain(struct vox_exec *x, struct vox_volume *v, uint8_t *pix, uint64_t bins[256])
{
	struct vox_filter_params med = { .op = VOX_FILTER_MEDIAN };
	struct vox_filter_params conv = { .op = VOX_FILTER_CONV, .kernel = asym };
	struct vox_voi voi = { 1, 11, 0, 9, 2, 12 };
	struct vox_render_params p = { .mode = VOX_MODE_VIEW, .threshold = 20, .skip_empty = true };
	const double rot[3] = { 30, 20, 10 };
	struct vox_histogram h = { { 0 } };
	struct vox_err err = { 0 };
	struct vox_image *img;
	uint8_t table[256];

	if (vox_exec_filter(x, &med, &voi, &err) || vox_exec_result_as_orig(x, &err) ||
	    vox_exec_filter(x, &conv, &voi, &err) || vox_exec_result_as_orig(x, &err) ||
	    vox_exec_histogram(x, &voi, 10, h.bin, &err))
		fail_msg("%s: %s", vox_exec_name(x), err.msg);
	vox_histogram_equalise(&h, 10, table);
	if (vox_exec_grey(x, &voi, table, &err) || vox_exec_histogram(x, &voi, 0, bins, &err))
		fail_msg("%s: %s", vox_exec_name(x), err.msg);
	p.voi = vox_voi_all(v->dx, v->dy, v->dz);
	assert_int_equal(vox_view_init(&p.view, v->dx, v->dy, v->dz, rot[0], rot[1], rot[2], 0,
				       NULL), 0);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	assert_non_null(img);
	if (vox_exec_render(x, &p, rot, img, &err))
		fail_msg("%s: render: %s", vox_exec_name(x), err.msg);
	vox_image_final(img, pix);
	vox_image_free(img);
	if (vox_exec_fetch(x, v, NULL, &err))
		fail_msg("%s: fetch: %s", vox_exec_name(x), err.msg);
}

static void test_executor_chain_is_the_same_here_and_on_a_cluster(void **state)
{
	static const char *const specs[] = { "1x3,pair", "1x4,pair,tree" };
	struct vox_volume *v = scene_volume(12, 10, 13);
	struct vox_volume *here = scene_volume(12, 10, 13);
	size_t n = (size_t)12 * 10 * 13;
	uint64_t want_bins[256], bins[256];
	uint8_t *want_pix, *pix;
	struct vox_err err = { 0 };
	struct vox_exec *x;
	(void)state;

	scene_fill_random(v, 31, 50);
	memcpy(here->src, v->src, n);
	memcpy(here->dst, v->dst, n);
	vox_volume_dst_changed(here);
	want_pix = calloc(1, 1 << 16);
	pix = calloc(1, 1 << 16);
	x = vox_exec_local(here, VOX_METHOD_FORWARD, 1, &err);
	assert_non_null(x);
	assert_string_equal(vox_exec_name(x), "local");
	run_chain(x, here, want_pix, want_bins);
	assert_int_equal(vox_exec_close(x, &err), 0);
	for (size_t s = 0; s < sizeof(specs) / sizeof(specs[0]); s++) {
		struct vox_volume *got = scene_volume(12, 10, 13);

		x = vox_exec_cluster(specs[s], v, 0, NULL, &err);
		if (!x)
			fail_msg("%s: %s", specs[s], err.msg);
		assert_string_equal(vox_exec_name(x), "cluster");
		run_chain(x, got, pix, bins);
		if (vox_exec_close(x, &err))
			fail_msg("%s: close: %s", specs[s], err.msg);
		if (memcmp(got->dst, here->dst, n))
			fail_msg("%s: the volume differs from the local chain's", specs[s]);
		assert_memory_equal(bins, want_bins, sizeof(bins));
		assert_memory_equal(pix, want_pix, 1 << 16);
		vox_volume_free(got);
	}
	free(want_pix);
	free(pix);
	vox_volume_free(here);
	vox_volume_free(v);
}

static void test_executor_refuses_what_its_backend_cannot_do(void **state)
{
	struct vox_volume *v = scene_volume(6, 5, 4);
	struct vox_volume *other = scene_volume(6, 5, 5);
	struct vox_err err = { 0 };
	uint8_t slice[30];
	struct vox_exec *x;
	(void)state;

	assert_null(vox_exec_local(v, VOX_METHOD_FORWARD, 5, &err));
	assert_non_null(strstr(err.msg, "slabs 5"));
	assert_null(vox_exec_local(v, VOX_METHOD_COUNT, 1, &err));
	assert_null(vox_exec_cluster("0x1,pair", v, 0, NULL, &err));
	x = vox_exec_local(v, VOX_METHOD_REFERENCE, 2, &err);
	assert_non_null(x);
	assert_int_equal(vox_exec_send_slice(x, 4, slice, &err), -EINVAL);
	assert_int_equal(vox_exec_send_slice(x, 3, slice, &err), 0);
	assert_memory_equal(slice, vox_volume_dst_at(v, 0, 0, 3), sizeof(slice));
	assert_int_equal(vox_exec_fetch(x, other, NULL, &err), -EINVAL);
	assert_int_equal(vox_exec_reload_orig(x, &err), 0);
	assert_int_equal(vox_exec_close(x, &err), 0);
	assert_int_equal(vox_exec_close(NULL, &err), 0);
	vox_volume_free(other);
	vox_volume_free(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_executor_chain_is_the_same_here_and_on_a_cluster),
		cmocka_unit_test(test_executor_refuses_what_its_backend_cannot_do),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
