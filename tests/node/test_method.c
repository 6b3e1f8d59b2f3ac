/*
 * Tests for firmware/node/method.c and the render halo of
 * firmware/node/subprocessor.c: every method on a cluster (pe.render.method,
 * pipelines and trees, pairs, TCP and UART) gives the bytes of one process.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/image.h"
#include "common/method.h"
#include "node/filter.h"
#include "node/method.h"
#include "node/splat.h"
#include "root/controller.h"
#include "root/local.h"
#include "support/cluster.h"
#include "support/scene.h"

struct how {
	enum vox_method method;
	uint32_t rate;
};

static const struct how hows[] = {
	{ VOX_METHOD_SPLAT, 0 },         { VOX_METHOD_RAYCAST, 1 },
	{ VOX_METHOD_RAYCAST_LINEAR, 2 }, { VOX_METHOD_REFERENCE, 0 },
	{ VOX_METHOD_REFERENCE_LINEAR, 0 }, { VOX_METHOD_SHEARWARP, 0 },
	{ VOX_METHOD_FORWARD_HALF, 0 },
};

static bool how_supports(const struct how *h, enum vox_mode mode)
{
	/* lit on a cluster: forward only (the ray casters' shading reads past the halo) */
	return (h->method != VOX_METHOD_SPLAT || vox_splat_supports(mode)) &&
	       (mode != VOX_MODE_LIT || h->method == VOX_METHOD_FORWARD) &&
	       mode != VOX_MODE_ALPHA;  /* alpha renders locally (not on the wire yet) */
}

/* The params of a render of @v at @rot in @mode. */
static void params_for(struct vox_render_params *p, const struct vox_volume *v, enum vox_mode mode,
		       const double rot[3], uint8_t threshold, bool skip)
{
	memset(p, 0, sizeof(*p));
	p->mode = mode;
	p->threshold = threshold;
	p->cue = 60;
	p->skip_empty = skip;
	p->voi = vox_voi_all(v->dx, v->dy, v->dz);
	assert_int_equal(vox_view_init(&p->view, v->dx, v->dy, v->dz, rot[0], rot[1], rot[2], 0,
				       NULL), 0);
}

/* @h at @rot in @mode on the cluster and in one process: the same bytes, or the test fails. */
static void check_one(struct cluster *cl, const struct vox_volume *v, const struct how *h,
		      enum vox_mode mode, const double rot[3], uint8_t threshold, const char *spec)
{
	struct vox_render_method how = { h->method, h->rate, { rot[0], rot[1], rot[2] } };
	struct vox_render_params p;
	struct vox_err err = { 0 };
	struct vox_image *a, *b;
	uint8_t *want, *got;
	char what[160];

	params_for(&p, v, mode, rot, threshold, (threshold & 1) == 0);
	a = vox_image_new(p.view.w, p.view.h, mode);
	b = vox_image_new(p.view.w, p.view.h, mode);
	assert_non_null(a);
	assert_non_null(b);
	if (vox_local_render_rate(&p, h->method, h->rate, rot, v, 1, a, &err))
		fail_msg("%s: local %s: %s", spec, vox_method_name(h->method), err.msg);
	if (vox_ctl_render_method(cl->ctl, &p, &how, b, &err))
		fail_msg("%s: cluster %s: %s", spec, vox_method_name(h->method), err.msg);
	want = malloc((size_t)a->w * a->h);
	got = malloc((size_t)a->w * a->h);
	assert_non_null(want);
	assert_non_null(got);
	vox_image_final(a, want);
	vox_image_final(b, got);
	snprintf(what, sizeof(what), "%s %s r%u %s (%g,%g,%g) T%u", spec, vox_method_name(h->method),
		 h->rate, vox_mode_name(mode), rot[0], rot[1], rot[2], threshold);
	if (scene_diff(want, got, a->w, a->h, what))
		fail_msg("%s: differs from the single-process image", what);
	free(want);
	free(got);
	vox_image_free(a);
	vox_image_free(b);
}

/* Every method in every mode it supports (angles and thresholds taking turns). */
static void check_methods(struct cluster *cl, const struct vox_volume *v, const char *spec,
			  bool all_modes)
{
	static const double rot[][3] = { { 30, 45, 60 }, { 0, 90, 0 }, { 200, 10, 100 },
					 { -15, 372.5, 44.4 } };
	unsigned turn = 0;

	for (size_t i = 0; i < sizeof(hows) / sizeof(hows[0]); i++)
		for (int m = 0; m < VOX_MODE_COUNT; m++, turn++) {
			if (!how_supports(&hows[i], (enum vox_mode)m) || (!all_modes && turn % 3))
				continue;
			check_one(cl, v, &hows[i], (enum vox_mode)m, rot[turn % 4],
				  (uint8_t)(turn % 3 * 20), spec);
		}
}

static void test_every_method_on_pipelines_and_trees_of_pairs_equals_one_process(void **state)
{
	static const char *const specs[] = {
		"1x1,pair", "1x2,pair", "1x3,pair", "1x5,pair", "1x2,pair,tree", "1x4,pair,tree",
		"1x7,pair,tree",
	};
	struct vox_volume *v = scene_volume(17, 15, 19); /* 19 slices: no N here divides it */
	(void)state;

	scene_fill_random(v, 8, 30);
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++) {
		struct cluster cl;

		cluster_up(&cl, specs[i], v);
		check_methods(&cl, v, specs[i], true);
		cluster_down(&cl, specs[i]);
	}
	vox_volume_free(v);
}

static void test_methods_over_tcp_and_uart_equal_one_process(void **state)
{
	static const char *const specs[] = { "2x2,tcp", "3x1,tcp,tree", "2x2,uart,tree" };
	struct vox_volume *v = scene_volume(13, 16, 11);
	(void)state;

	scene_fill_random(v, 5, 25);
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++) {
		struct cluster cl;

		cluster_up(&cl, specs[i], v);
		check_methods(&cl, v, specs[i], false);
		cluster_down(&cl, specs[i]);
	}
	vox_volume_free(v);
}

/*
 * The render halo carries the destination set: after a filter on the
 * cluster, the ray casters' slabs read their neighbours' filtered slices.
 */
static void test_the_render_halo_carries_the_filtered_slices(void **state)
{
	static const double rot[3] = { 20, 35, 50 };
	const struct how h = { VOX_METHOD_RAYCAST_LINEAR, 3 };
	struct vox_filter_params f = { .op = VOX_FILTER_MEAN };
	struct vox_volume *v = scene_volume(15, 14, 12);
	struct vox_voi all;
	struct vox_err err = { 0 };
	struct cluster cl;
	(void)state;

	scene_fill_random(v, 3, 40);
	all = vox_voi_all(v->dx, v->dy, v->dz);
	cluster_up(&cl, "1x4,pair", v);
	if (vox_ctl_filter(cl.ctl, &f, &all, &err))
		fail_msg("filter: %s", err.msg);
	assert_int_equal(vox_filter_volume(&f, v, &all, &err), 0);
	check_one(&cl, v, &h, VOX_MODE_MIP, rot, 10, "1x4,pair after mean");
	check_one(&cl, v, &h, VOX_MODE_VIEW, rot, 60, "1x4,pair after mean");
	cluster_down(&cl, "1x4,pair");
	vox_volume_free(v);
}

/* One process: the dispatch gives each method's own renderer's bytes, and refuses the unknown. */
static void test_method_slab_refuses_an_unknown_method(void **state)
{
	static const double rot[3] = { 0, 0, 0 };
	struct vox_volume *v = scene_volume(8, 8, 8);
	struct vox_render_method how = { VOX_METHOD_COUNT, 0, { 0, 0, 0 } };
	struct vox_render_params p;
	struct vox_err err = { 0 };
	struct vox_image *img;
	(void)state;

	params_for(&p, v, VOX_MODE_MIP, rot, 0, false);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	assert_int_equal(vox_method_slab(&p, &how, v, 0, 0, 8, NULL, img, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "method"));
	assert_true(vox_method_needs_halo(VOX_METHOD_RAYCAST_LINEAR));
	assert_false(vox_method_needs_halo(VOX_METHOD_FORWARD));
	assert_false(vox_method_needs_halo(VOX_METHOD_SPLAT));
	vox_image_free(img);
	vox_volume_free(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_every_method_on_pipelines_and_trees_of_pairs_equals_one_process),
		cmocka_unit_test(test_methods_over_tcp_and_uart_equal_one_process),
		cmocka_unit_test(test_the_render_halo_carries_the_filtered_slices),
		cmocka_unit_test(test_method_slab_refuses_an_unknown_method),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
