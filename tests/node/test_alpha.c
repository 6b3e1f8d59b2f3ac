/*
 * test_alpha.c - the alpha mode (docs/geometry.md "Transparency"): front-
 * to-back over in the ray caster, back-to-front over in the forward
 * method, slabs composited with over (common/image.c), against the direct
 * formula; N slabs in pipeline and tree order equal one render within one
 * 8-bit level; early ray termination and the brick skip within their
 * stated bounds.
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

#include "common/image.h"
#include "common/slab.h"
#include "common/tf.h"
#include "node/method.h"
#include "root/local.h"
#include "support/scene.h"

struct how {
	enum vox_method method;
	uint32_t rate;
};

static const struct how hows[] = {
	{ VOX_METHOD_FORWARD, 0 }, { VOX_METHOD_RAYCAST, 1 }, { VOX_METHOD_RAYCAST, 2 },
	{ VOX_METHOD_RAYCAST, 8 }, { VOX_METHOD_RAYCAST_LINEAR, 2 },
};

static void params_for(struct vox_render_params *p, const struct vox_volume *v,
		       const struct vox_tf *tf, const double rot[3], uint8_t threshold)
{
	memset(p, 0, sizeof(*p));
	p->mode = VOX_MODE_ALPHA;
	p->tf = tf;
	p->threshold = threshold;
	p->skip_empty = true;
	p->voi = vox_voi_all(v->dx, v->dy, v->dz);
	assert_int_equal(vox_view_init(&p->view, v->dx, v->dy, v->dz, rot[0], rot[1], rot[2], 0,
				       NULL), 0);
}

static struct vox_image *render(const struct vox_render_params *p, const struct how *h,
				const double rot[3], const struct vox_volume *v, uint32_t nslabs)
{
	struct vox_image *img = vox_image_new(p->view.w, p->view.h, VOX_MODE_ALPHA);
	struct vox_err err = { 0 };

	assert_non_null(img);
	if (vox_local_render_rate(p, h->method, h->rate, rot, v, nslabs, img, &err))
		fail_msg("%s: %s", vox_method_name(h->method), err.msg);
	return img;
}

/*
 * Slices of one value each, v_z = 20 + 30 z, whose table entries have
 * known colour and opacity: seen along z at (0,0,0) every covered pixel
 * is sum_i c_i a_i prod_{j<i} (1 - a_j), slice 0 nearest, in every method
 * (S samples of a_s through a voxel are a opaque) and any slab split.
 */
static void test_uniform_slabs_composite_as_the_formula(void **state)
{
	static const uint8_t alpha[] = { 40, 200, 0, 90, 255, 128 };
	const uint32_t dz = sizeof(alpha);
	struct vox_volume *v = scene_volume(6, 5, dz);
	const double rot[3] = { 0, 0, 0 };
	double want[4] = { 0 }, t = 1;
	struct vox_tf tf;
	(void)state;

	memset(&tf, 0, sizeof(tf));
	tf.colour = true;
	for (uint32_t z = 0; z < dz; z++) {
		uint8_t val = (uint8_t)(20 + 30 * z);

		memset(v->dst + (size_t)z * 6 * 5, val, 6 * 5);
		tf.r[val] = (uint8_t)(250 - 40 * z);
		tf.g[val] = (uint8_t)(10 + 45 * z);
		tf.b[val] = (uint8_t)(z & 1 ? 255 : 60);
		tf.a[val] = alpha[z];
		/* slices in front of the fully opaque slice 4 show; those behind add nothing */
		for (int k = 0; k < 3; k++)
			want[k] += t * (k == 0 ? tf.r[val] : k == 1 ? tf.g[val] : tf.b[val]) / 255.0 *
				   alpha[z] / 255.0;
		want[3] += t * alpha[z] / 255.0;
		t *= 1 - alpha[z] / 255.0;
	}
	memcpy(v->src, v->dst, (size_t)6 * 5 * dz);
	vox_volume_dst_changed(v);
	for (size_t i = 0; i < sizeof(hows) / sizeof(hows[0]); i++) {
		if (hows[i].method == VOX_METHOD_RAYCAST_LINEAR)
			continue;   /* trilinear samples values between the slices' */
		for (uint32_t ns = 1; ns <= dz; ns++) {
			struct vox_render_params p;

			params_for(&p, v, &tf, rot, 0);
			p.no_early_stop = ns & 1;
			struct vox_image *img = render(&p, &hows[i], rot, v, ns);
			size_t covered = 0;

			for (size_t px = 0; px < (size_t)img->w * img->h; px++) {
				if (!img->mask[px])
					continue;
				covered++;
				for (int k = 0; k < 4; k++)
					if (fabs(img->rgba[4 * px + k] - want[k]) > 2e-6)
						fail_msg("%s rate %u, %u slabs: pixel %zu channel %d "
							 "%.7f, formula %.7f",
							 vox_method_name(hows[i].method), hows[i].rate,
							 ns, px, k, img->rgba[4 * px + k], want[k]);
			}
			assert_int_equal(covered, 6 * 5);
			vox_image_free(img);
		}
	}
	vox_volume_free(v);
}

/* Over of two known partial images, in both slab orders and depth directions. */
static void test_over_of_two_slabs_is_near_over_far(void **state)
{
	const float near[4] = { 0.2f, 0.1f, 0.05f, 0.4f }, far[4] = { 0.5f, 0.6f, 0.7f, 0.9f };
	(void)state;

	for (int flip = 0; flip < 2; flip++) {
		struct vox_view view;
		struct vox_image *a = vox_image_new(1, 1, VOX_MODE_ALPHA);
		struct vox_image *b = vox_image_new(1, 1, VOX_MODE_ALPHA);

		assert_int_equal(vox_view_init(&view, 4, 4, 4, 0, flip ? 180 : 0, 0, 0, NULL), 0);
		/* slice 0 nearest unless flipped: a holds [0,2), b [2,4) */
		vox_image_clear(a, 0, 2);
		vox_image_clear(b, 2, 4);
		memcpy(a->rgba, flip ? far : near, sizeof(near));
		memcpy(b->rgba, flip ? near : far, sizeof(near));
		a->mask[0] = b->mask[0] = 1;
		assert_int_equal(vox_image_combine(a, b, &view, NULL), 0);
		for (int k = 0; k < 4; k++)
			assert_true(fabsf(a->rgba[k] - (near[k] + 0.6f * far[k])) < 1e-6f);
		assert_int_equal(a->z0, 0);
		assert_int_equal(a->z1, 4);
		vox_image_free(a);
		vox_image_free(b);
	}
}

/* Slabs [lo, hi) of @ns composited as a balanced tree: halves first, then one over the other. */
static struct vox_image *render_tree(const struct vox_render_params *p, const struct how *h,
				     const double rot[3], const struct vox_volume *v, uint32_t ns,
				     uint32_t lo, uint32_t hi)
{
	struct vox_render_method how = { h->method, h->rate ? h->rate : VOX_METHOD_RATE_DEFAULT,
					 { rot[0], rot[1], rot[2] } };
	struct vox_err err = { 0 };
	struct vox_image *a, *b;
	uint32_t z0, z1, mid = lo + (hi - lo) / 2;

	if (hi - lo == 1) {
		a = vox_image_new(p->view.w, p->view.h, VOX_MODE_ALPHA);
		assert_non_null(a);
		vox_slab_bounds(v->dz, ns, lo, &z0, &z1);
		if (vox_method_slab(p, &how, v, 0, z0, z1, NULL, a, &err))
			fail_msg("slab %u: %s", lo, err.msg);
		return a;
	}
	/* the later half first: the pipeline's order is the other one */
	b = render_tree(p, h, rot, v, ns, mid, hi);
	a = render_tree(p, h, rot, v, ns, lo, mid);
	if (vox_image_combine(b, a, &p->view, &err))
		fail_msg("tree: %s", err.msg);
	vox_image_free(a);
	return b;
}

/* The largest difference of two RGB finals; *@ndiff the channels that differ. */
static int max_rgb_diff(const struct vox_image *a, const struct vox_image *b, size_t *ndiff)
{
	size_t n = (size_t)a->w * a->h * 3;
	uint8_t *x = malloc(n), *y = malloc(n);
	int worst = 0;

	assert_non_null(x);
	assert_non_null(y);
	vox_image_final_rgb(a, x);
	vox_image_final_rgb(b, y);
	*ndiff = 0;
	for (size_t i = 0; i < n; i++) {
		int d = abs((int)x[i] - (int)y[i]);

		worst = d > worst ? d : worst;
		*ndiff += d != 0;
	}
	free(x);
	free(y);
	return worst;
}

/*
 * What a cluster of N nodes composites (each node its slab, the merger
 * over in slab order, as a pipeline or a tree) against one render: every
 * channel within one 8-bit level.  Float over is associative up to
 * rounding (~1e-7 of full scale per step) and a slab's early stop leaves
 * out at most 1 - VOX_TF_OPAQUE (a quarter level), so a rounded level can
 * move by one where the exact value lies near a half.
 */
static void test_n_slabs_in_pipelines_and_trees_equal_one_render_within_one_level(void **state)
{
	struct vox_volume *v = scene_phantom_reduced("head", 3, 3, 3);
	static const double rots[][3] = { { 0, 0, 0 }, { 30, 45, 60 }, { 100, 200, 33 } };
	struct vox_tf tfs[2];
	size_t total = 0, differ = 0;
	(void)state;

	assert_int_equal(vox_tf_parse("ramp:30:200:0.3:ffb080", &tfs[0], NULL), 0);
	assert_int_equal(vox_tf_parse_text("t", "0 0 0 0 0\n60 255 0 0 20\n120 0 255 0 60\n"
					   "200 255 255 255 255\n", &tfs[1], NULL), 0);
	for (size_t i = 0; i < sizeof(hows) / sizeof(hows[0]); i++)
		for (size_t r = 0; r < sizeof(rots) / sizeof(rots[0]); r++) {
			struct vox_render_params p;
			const struct how *h = &hows[i];

			params_for(&p, v, &tfs[(i + r) % 2], rots[r], (uint8_t)(10 * r));
			struct vox_image *one = render(&p, h, rots[r], v, 1);

			for (uint32_t ns = 2; ns <= 7; ns++) {
				struct vox_image *pipe = render(&p, h, rots[r], v, ns);
				struct vox_image *tree = render_tree(&p, h, rots[r], v, ns, 0, ns);
				size_t dp, dt;
				int wp = max_rgb_diff(one, pipe, &dp), wt = max_rgb_diff(one, tree, &dt);

				if (wp > 1 || wt > 1)
					fail_msg("%s rate %u at (%g,%g,%g), %u slabs: pipeline %d, "
						 "tree %d levels off", vox_method_name(h->method),
						 h->rate, rots[r][0], rots[r][1], rots[r][2], ns, wp, wt);
				total += 2 * (size_t)one->w * one->h * 3;
				differ += dp + dt;
				vox_image_free(pipe);
				vox_image_free(tree);
			}
			vox_image_free(one);
		}
	printf("N slabs vs one: %zu of %zu channel values differ, by one level\n", differ, total);
	vox_volume_free(v);
}

/* Early ray termination: at most 1 - VOX_TF_OPAQUE of full brightness per channel. */
static void test_early_termination_changes_no_pixel_beyond_its_bound(void **state)
{
	struct vox_volume *v = scene_phantom_reduced("head", 2, 2, 2);
	const double rot[3] = { 20, 30, 0 };
	struct vox_tf tf;
	size_t opaque = 0, changed = 0;
	float worst = 0;
	(void)state;

	assert_int_equal(vox_tf_parse("ramp:20:120:0.8:80c0ff", &tf, NULL), 0);
	for (size_t i = 1; i < sizeof(hows) / sizeof(hows[0]); i++) {
		struct vox_render_params p;

		params_for(&p, v, &tf, rot, 0);
		struct vox_image *stop = render(&p, &hows[i], rot, v, 1);
		p.no_early_stop = true;
		struct vox_image *full = render(&p, &hows[i], rot, v, 1);
		size_t nd;

		for (size_t k = 0; k < (size_t)stop->w * stop->h * 4; k++) {
			float d = fabsf(stop->rgba[k] - full->rgba[k]);

			worst = d > worst ? d : worst;
			changed += d != 0;
			opaque += k % 4 == 3 && stop->rgba[k] >= VOX_TF_OPAQUE;
		}
		assert_true(max_rgb_diff(stop, full, &nd) <= 1);
		vox_image_free(stop);
		vox_image_free(full);
	}
	printf("early stop: %zu opaque rays, %zu values changed, worst %.6f (bound %.6f)\n",
	       opaque, changed, worst, 1 - VOX_TF_OPAQUE);
	assert_true(opaque > 1000);   /* the stop was taken */
	assert_true(changed > 0);
	assert_true(worst <= 1 - VOX_TF_OPAQUE + 1e-6f);
	vox_volume_free(v);
}

/* Bricks whose values all have opacity 0 are skipped: the pixels are those of no skipping. */
static void test_skipping_clear_bricks_changes_no_pixel(void **state)
{
	struct vox_volume *v = scene_phantom_reduced("head", 3, 3, 3);
	const double rot[3] = { 10, 70, 20 };
	struct vox_tf tf;
	(void)state;

	/* opacity 0 up to 90: most of the head's bricks hold nothing visible */
	assert_int_equal(vox_tf_parse("ramp:90:200:0.5", &tf, NULL), 0);
	for (size_t i = 0; i < sizeof(hows) / sizeof(hows[0]); i++) {
		struct vox_render_params p;

		params_for(&p, v, &tf, rot, 5);
		struct vox_image *fast = render(&p, &hows[i], rot, v, 3);
		p.skip_empty = false;
		struct vox_image *slow = render(&p, &hows[i], rot, v, 3);

		assert_memory_equal(fast->rgba, slow->rgba,
				    (size_t)fast->w * fast->h * 4 * sizeof(float));
		vox_image_free(fast);
		vox_image_free(slow);
	}
	vox_volume_free(v);
}

/* The methods without alpha say so; no transfer function means ramp:0:255. */
static void test_alpha_is_refused_where_it_is_not_built_and_defaults_without_a_tf(void **state)
{
	static const enum vox_method none[] = { VOX_METHOD_REFERENCE, VOX_METHOD_REFERENCE_LINEAR,
						VOX_METHOD_SPLAT, VOX_METHOD_SHEARWARP };
	struct vox_volume *v = scene_volume(8, 8, 8);
	const double rot[3] = { 0, 0, 0 };
	struct vox_render_params p;
	struct vox_tf def;
	(void)state;

	scene_fill_random(v, 3, 50);
	params_for(&p, v, NULL, rot, 0);
	for (size_t i = 0; i < sizeof(none) / sizeof(none[0]); i++) {
		struct vox_image *img = vox_image_new(p.view.w, p.view.h, VOX_MODE_ALPHA);
		struct vox_err err = { 0 };

		assert_int_not_equal(vox_local_render_rate(&p, none[i], 0, rot, v, 1, img, &err), 0);
		assert_non_null(strstr(err.msg, "alpha"));
		vox_image_free(img);
	}
	vox_tf_default(&def);
	for (size_t i = 0; i < sizeof(hows) / sizeof(hows[0]); i++) {
		params_for(&p, v, NULL, rot, 0);
		struct vox_image *a = render(&p, &hows[i], rot, v, 1);
		p.tf = &def;
		struct vox_image *b = render(&p, &hows[i], rot, v, 1);

		assert_memory_equal(a->rgba, b->rgba, (size_t)a->w * a->h * 4 * sizeof(float));
		vox_image_free(a);
		vox_image_free(b);
	}
	vox_volume_free(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_uniform_slabs_composite_as_the_formula),
		cmocka_unit_test(test_over_of_two_slabs_is_near_over_far),
		cmocka_unit_test(test_n_slabs_in_pipelines_and_trees_equal_one_render_within_one_level),
		cmocka_unit_test(test_early_termination_changes_no_pixel_beyond_its_bound),
		cmocka_unit_test(test_skipping_clear_bricks_changes_no_pixel),
		cmocka_unit_test(test_alpha_is_refused_where_it_is_not_built_and_defaults_without_a_tf),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
