/* Tests for firmware/node/reference.c: the exact reference renderer. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/image.h"
#include "common/phantom.h"
#include "node/reference.h"
#include "node/render.h"
#include "support/scene.h"

#define NEAREST 0
#define LINEAR 1

static struct vox_volume *marker(void)
{
	struct vox_volume *v = NULL;
	struct vox_err err = { 0 };

	if (vox_phantom_new("marker", &(struct vox_phantom_opts){ 0 }, &v, &err))
		fail_msg("marker: %s", err.msg);
	return v;
}

/* Forward and reference (nearest) pictures of @s must be the same bytes. */
static void assert_reference_equals_forward(const struct vox_volume *v, const struct scene *s,
					    uint32_t nslabs, const char *what)
{
	uint32_t w, h, rw, rh;
	uint8_t *fwd = scene_render(v, s, 1, &w, &h);
	uint8_t *ref = scene_render_ref(v, s, NEAREST, nslabs, &rw, &rh);

	assert_int_equal(w, rw);
	assert_int_equal(h, rh);
	if (scene_diff(fwd, ref, w, h, vox_mode_name(s->mode)))
		fail_msg("%s: %s at (%g,%g,%g) T=%u zcut=%u: reference differs from forward",
			 what, vox_mode_name(s->mode), s->rot[0], s->rot[1], s->rot[2],
			 s->threshold, s->zcut);
	free(fwd);
	free(ref);
}

/* Quarter turns about each axis and mixtures: every axis seen from both sides. */
static const double quarter_turns[][3] = {
	{ 0, 0, 0 }, { 90, 0, 0 }, { 180, 0, 0 }, { 270, 0, 0 }, { 0, 90, 0 }, { 0, 180, 0 },
	{ 0, 270, 0 }, { 0, 0, 90 }, { 0, 0, 270 }, { 90, 90, 0 }, { 90, 0, 90 },
	{ 270, 90, 180 }, { -90, 180, 90 }, { 360, -270, 450 },
};
#define N_QUARTER (sizeof(quarter_turns) / sizeof(quarter_turns[0]))

static void test_reference_nearest_equals_forward_at_axis_aligned_angles(void **state)
{
	struct vox_volume *vols[3] = { marker(), scene_volume(13, 10, 9), scene_volume(8, 5, 16) };
	(void)state;

	scene_fill_random(vols[1], 3, 30);
	scene_fill_random(vols[2], 4, 15);
	for (int i = 0; i < 3; i++)
		for (size_t a = 0; a < N_QUARTER; a++)
			for (int m = 0; m < VOX_MODE_COUNT; m++) {
				if (m == VOX_MODE_ALPHA)
					continue;       /* the reference has no alpha mode */
				struct scene s = { .mode = (enum vox_mode)m,
						   .rot = { quarter_turns[a][0], quarter_turns[a][1],
							    quarter_turns[a][2] } };

				assert_reference_equals_forward(vols[i], &s, 1, "plain");
				if (i == 0)
					continue;
				s.threshold = 120;
				assert_reference_equals_forward(vols[i], &s, 2, "threshold");
				s.threshold = 30;
				s.zcut = vols[i]->dz / 2 + 3 + (uint32_t)a % 5;
				s.have_voi = true;
				s.voi = (struct vox_voi){ 2, vols[i]->dx - 1, 1, vols[i]->dy - 3, 3,
							  vols[i]->dz - 2 };
				assert_reference_equals_forward(vols[i], &s, 3, "zcut+voi");
				s.zcut = 0;
				s.have_voi = false;
				s.size = 2 * (uint32_t)a + 3; /* crops and pads, odd and even */
				assert_reference_equals_forward(vols[i], &s, 1, "size");
			}
	for (int i = 0; i < 3; i++)
		vox_volume_free(vols[i]);
}

static void check_ref_slabs_equal_unsplit(const struct vox_volume *v, const double rot[3],
					  uint8_t threshold, int sampling)
{
	static const uint32_t ns[] = { 2, 3, 7 };

	for (int m = 0; m < VOX_MODE_COUNT; m++) {
		if (m == VOX_MODE_ALPHA)
			continue;       /* the reference has no alpha mode */
		struct scene s = { .mode = (enum vox_mode)m, .rot = { rot[0], rot[1], rot[2] },
				   .threshold = threshold };
		uint32_t w, h, w2, h2;
		uint8_t *whole = scene_render_ref(v, &s, sampling, 1, &w, &h);

		for (size_t k = 0; k < sizeof(ns) / sizeof(ns[0]); k++) {
			uint8_t *split = scene_render_ref(v, &s, sampling, ns[k], &w2, &h2);
			if (scene_diff(whole, split, w, h, vox_mode_name(s.mode)))
				fail_msg("%s %s at (%g,%g,%g): %u slabs differ from unsplit",
					 sampling ? "linear" : "nearest", vox_mode_name(s.mode),
					 rot[0], rot[1], rot[2], ns[k]);
			free(split);
		}
		free(whole);
	}
}

static void test_reference_in_n_slabs_equals_the_unsplit_render(void **state)
{
	const double rot[][3] = { { 30, 45, 60 }, { 100, 200, 300 }, { 0, 90, 0 }, { 7, 0, 0 },
				  { 0, 0, 33 } };
	struct vox_volume *v = scene_volume(19, 15, 14);
	(void)state;

	scene_fill_random(v, 11, 30);
	for (size_t a = 0; a < sizeof(rot) / sizeof(rot[0]); a++)
		for (int sampling = NEAREST; sampling <= LINEAR; sampling++)
			check_ref_slabs_equal_unsplit(v, rot[a], (uint8_t)(a * 40), sampling);
	vox_volume_free(v);
}

/* A block of one value: trilinear samples inside it are that value too (edge replication). */
static void test_linear_sampling_of_a_uniform_block_equals_nearest(void **state)
{
	struct vox_volume *v = scene_volume(12, 10, 9);
	const double rot[][3] = { { 0, 0, 0 }, { 30, 45, 60 }, { 200, 10, 80 } };
	(void)state;

	memset(v->dst, 77, (size_t)12 * 10 * 9);
	vox_volume_dst_changed(v);
	for (size_t a = 0; a < sizeof(rot) / sizeof(rot[0]); a++)
		for (int m = 0; m < VOX_MODE_COUNT; m++) {
			if (m == VOX_MODE_ALPHA)
				continue;       /* the reference has no alpha mode */
			struct scene s = { .mode = (enum vox_mode)m,
					   .rot = { rot[a][0], rot[a][1], rot[a][2] },
					   .have_voi = true, .voi = { 1, 11, 0, 10, 2, 8 } };
			uint32_t w, h;
			uint8_t *n = scene_render_ref(v, &s, NEAREST, 1, &w, &h);
			uint8_t *l = scene_render_ref(v, &s, LINEAR, 1, &w, &h);
			if (scene_diff(n, l, w, h, vox_mode_name(s.mode)))
				fail_msg("%s at angle %zu: linear differs from nearest on a uniform block",
					 vox_mode_name(s.mode), a);
			free(n);
			free(l);
		}
	vox_volume_free(v);
}

/*
 * Hand-computed rays on a 4x4x4 volume: c = (2,2,2), ID = 10 (half 5);
 * voxels (1,1,0) = 10 and (1,1,2) = 50.
 */
static void test_reference_ray_meets_voxels_through_the_exact_rotation(void **state)
{
	struct vox_volume *v = scene_volume(4, 4, 4);
	uint32_t w, h;
	uint8_t *img;
	(void)state;

	scene_set(v, 1, 1, 0, 10);
	scene_set(v, 1, 1, 2, 50);
	vox_volume_dst_changed(v);
	/* at (0,0,0) view, the nearer voxel (slice 0) shows; integrate counts both */
	img = scene_render_ref(v, &(struct scene){ .mode = VOX_MODE_VIEW }, NEAREST, 1, &w, &h);
	assert_int_equal(scene_px(img, w, 4, 4), 10);
	free(img);
	img = scene_render_ref(v, &(struct scene){ .mode = VOX_MODE_INTEGRATE }, NEAREST, 1, &w, &h);
	assert_int_equal(scene_px(img, w, 4, 4), 2);
	free(img);
	/*
	 * (0,180,0): v = (-px, py, -pz): both voxels on column 5 - (-1) = 6,
	 * row 4; slice 2 is now nearer (depth 5) than slice 0 (depth 7).
	 */
	img = scene_render_ref(v, &(struct scene){ .mode = VOX_MODE_VIEW, .rot = { 0, 180, 0 } },
			       NEAREST, 1, &w, &h);
	assert_int_equal(scene_px(img, w, 6, 4), 50);
	free(img);
	img = scene_render_ref(v, &(struct scene){ .mode = VOX_MODE_SHADE, .rot = { 0, 180, 0 } },
			       NEAREST, 1, &w, &h);
	assert_int_equal(scene_px(img, w, 6, 4), vox_shade_value(5, 10));
	free(img);
	/*
	 * Turned 30 degrees about x, the ray of pixel (4,4) is v = (-1, -1, t),
	 * p = R^T v = (-1, -0.87 + 0.5 t, 0.5 + 0.87 t): it is in the cell of
	 * p = (-1,-1,0), voxel (1,1,2), for t in [-1.15, 0), and never near
	 * voxel (1,1,0) at p = (-1,-1,-2).
	 */
	img = scene_render_ref(v, &(struct scene){ .mode = VOX_MODE_MIP, .rot = { 30, 0, 0 } },
			       NEAREST, 1, &w, &h);
	assert_int_equal(scene_px(img, w, 4, 4), 50);
	free(img);
	vox_volume_free(v);
}

/*
 * Oblique angles: the two renderers are both right and still differ.  The
 * forward one puts each voxel centre on one pixel; the reference sees the
 * union of voxel cells, whose shadow is up to ~0.4 pixel wider at every
 * silhouette, and its rays cross cells the forward renderer files under a
 * neighbouring pixel.  On these phantoms (hard edges, 0 next to 200+) a
 * rim pixel one covers and the other does not costs a whole grey range, so
 * the PSNR over the covered pixels is dominated by the rims.
 *
 * Floors are per scene and mode: the value measured when they were set,
 * less 1 dB (kept in the comment as "measured").  Both renderers are
 * deterministic; the only platform dependence is libm's last bit in sin
 * and cos, which can move a handful of samples across a cell face.  1 dB
 * is 26 % more squared error, far above that, and well below what a real
 * fault costs: a one-pixel shift loses 6-9 dB, a 2 degree error 2-5 dB on
 * pollen and ic (the head is nearly a sphere and barely notices angles).
 * The front view compares depth maps (shade mode), since its grey values
 * jump between structures at every edge.
 */
struct agreement {
	const char *phantom;
	uint32_t fxy, fz;          /* reduction, scene_phantom_reduced */
	uint8_t threshold;
	double rot[3];
	int sampling;
	double floor[VOX_MODE_COUNT];  /* dB, PSNR over covered pixels */
	double depth_mean;         /* front view: largest mean |depth difference|, pixels */
	double depth_within1;      /* ... smallest share of pixels within one pixel of depth */
};

/*
 * measured (dB)              view  shade integ layer mip   minip mean  cue   lit
 * head 43^3 (30,45,60) near  17.19 23.86 45.82 38.19 18.00 17.95 18.35 22.12 16.07
 * pollen 43x43x32 (15,30,0)  15.85 21.79 47.00 39.26 16.80 16.34 17.16 20.97 14.57
 * ic 43x43x32 (100,200,300)  18.58 20.82 46.60 38.57 18.64 18.69 18.75 23.32 15.77
 * head 43^3 (30,0,0) linear  16.31 22.87 43.67 37.94 21.85 10.01 17.55 20.90 14.67
 * depth maps (mean |d|, share within 1): head 0.623 0.949, pollen 0.612
 * 0.949, ic 0.984 0.906, head linear 1.030 0.846; the limits are the
 * measured mean plus ~0.15 pixel and the share less ~0.02.  Trilinear
 * minip is low by nature: it finds the interpolation ramp into every
 * structure (docs/geometry.md), so it is only held to what it was.
 */
static const struct agreement agreements[] = {
	{ "head", 3, 3, 40, { 30, 45, 60 }, NEAREST,
	  { [VOX_MODE_VIEW] = 16.0, [VOX_MODE_SHADE] = 22.5, [VOX_MODE_INTEGRATE] = 44.5,
	    [VOX_MODE_LAYER] = 37.0, [VOX_MODE_MIP] = 17.0, [VOX_MODE_MINIP] = 16.5,
	    [VOX_MODE_MEAN] = 17.0, [VOX_MODE_CUE] = 21.0, [VOX_MODE_LIT] = 15.0 }, 0.75, 0.93 },
	{ "pollen", 6, 1, 20, { 15, 30, 0 }, NEAREST,
	  { [VOX_MODE_VIEW] = 14.5, [VOX_MODE_SHADE] = 20.5, [VOX_MODE_INTEGRATE] = 46.0,
	    [VOX_MODE_LAYER] = 38.0, [VOX_MODE_MIP] = 15.5, [VOX_MODE_MINIP] = 15.0,
	    [VOX_MODE_MEAN] = 16.0, [VOX_MODE_CUE] = 19.5, [VOX_MODE_LIT] = 13.5 }, 0.75, 0.93 },
	{ "ic", 6, 1, 20, { 100, 200, 300 }, NEAREST,
	  { [VOX_MODE_VIEW] = 17.5, [VOX_MODE_SHADE] = 19.5, [VOX_MODE_INTEGRATE] = 45.5,
	    [VOX_MODE_LAYER] = 37.5, [VOX_MODE_MIP] = 17.5, [VOX_MODE_MINIP] = 17.5,
	    [VOX_MODE_MEAN] = 17.5, [VOX_MODE_CUE] = 22.0, [VOX_MODE_LIT] = 14.5 }, 1.15, 0.89 },
	{ "head", 3, 3, 40, { 30, 0, 0 }, LINEAR,
	  { [VOX_MODE_VIEW] = 15.0, [VOX_MODE_SHADE] = 21.5, [VOX_MODE_INTEGRATE] = 42.5,
	    [VOX_MODE_LAYER] = 36.5, [VOX_MODE_MIP] = 20.5, [VOX_MODE_MINIP] = 9.0,
	    [VOX_MODE_MEAN] = 16.5, [VOX_MODE_CUE] = 19.5, [VOX_MODE_LIT] = 13.5 }, 1.2, 0.83 },
};

static void test_forward_agrees_with_the_reference_at_oblique_angles(void **state)
{
	(void)state;
	for (size_t k = 0; k < sizeof(agreements) / sizeof(agreements[0]); k++) {
		const struct agreement *g = &agreements[k];
		struct vox_volume *v = scene_phantom_reduced(g->phantom, g->fxy, g->fxy, g->fz);
		const char *how = g->sampling ? "linear" : "nearest";

		for (int m = 0; m < VOX_MODE_COUNT; m++) {
			if (m == VOX_MODE_ALPHA)
				continue;       /* the reference has no alpha mode */
			struct scene s = { .mode = (enum vox_mode)m,
					   .rot = { g->rot[0], g->rot[1], g->rot[2] },
					   .threshold = g->threshold };
			uint32_t w, h;
			size_t n;
			uint8_t *fwd = scene_render(v, &s, 1, &w, &h);
			uint8_t *ref = scene_render_ref(v, &s, g->sampling, 1, &w, &h);
			double psnr = scene_psnr(ref, fwd, w, h, &n);

			print_message("%s %ux%ux%u (%g,%g,%g) %s %s: PSNR %.2f dB over %zu pixels (floor %.1f)\n",
				      g->phantom, v->dx, v->dy, v->dz, g->rot[0], g->rot[1], g->rot[2],
				      how, vox_mode_name(s.mode), psnr, n, g->floor[m]);
			if (g->floor[m] <= 0 || psnr < g->floor[m])
				fail_msg("%s (%g,%g,%g) %s %s: PSNR %.2f dB, floor %.1f", g->phantom,
					 g->rot[0], g->rot[1], g->rot[2], how, vox_mode_name(s.mode),
					 psnr, g->floor[m]);
			if (s.mode == VOX_MODE_SHADE) {
				struct scene_depth_cmp d;

				scene_depth_compare(ref, fwd, w, h, w, &d);
				print_message("  depth map: %zu pixels both, %zu reference only, %zu forward only; "
					      "mean |diff| %.3f, max %u, within 1: %.4f\n",
					      d.both, d.only_a, d.only_b, d.mean_abs, d.max_abs,
					      (double)d.within1 / (double)d.both);
				if (d.mean_abs > g->depth_mean ||
				    (double)d.within1 < g->depth_within1 * (double)d.both)
					fail_msg("%s %s: depth maps differ by %.3f on average, %.4f within 1",
						 g->phantom, how, d.mean_abs,
						 (double)d.within1 / (double)d.both);
			}
			free(fwd);
			free(ref);
		}
		vox_volume_free(v);
	}
}

/* A node holding its slab plus the documented halo renders what the whole volume does. */
static void test_reference_slab_with_its_halo_renders_as_the_whole_volume(void **state)
{
	struct vox_volume *whole = scene_volume(19, 15, 23);
	const double rot[3] = { 33, 66, 99 };
	(void)state;

	scene_fill_random(whole, 5, 25);
	for (int sampling = NEAREST; sampling <= LINEAR; sampling++) {
		uint32_t halo = sampling == LINEAR ? 2 : 1, zbase = 9 - halo;
		struct vox_volume *part = scene_volume(19, 15, 7 + 2 * halo);
		struct vox_render_params p = { .cue = 100 };

		memcpy(part->dst, vox_volume_dst_at(whole, 0, 0, zbase), (size_t)19 * 15 * part->dz);
		vox_volume_dst_changed(part);
		p.voi = vox_voi_all(19, 15, 23);
		assert_int_equal(vox_view_init(&p.view, 19, 15, 23, rot[0], rot[1], rot[2], 0, NULL), 0);
		for (int m = 0; m < VOX_MODE_COUNT; m++) {
			struct vox_image *a, *b;

			if (m == VOX_MODE_ALPHA)
				continue;       /* the reference has no alpha mode */
			if (m == VOX_MODE_LIT)
				continue;       /* a wider halo: tests/node/test_shading.c */
			p.mode = (enum vox_mode)m;
			a = vox_image_new(p.view.w, p.view.h, p.mode);
			b = vox_image_new(p.view.w, p.view.h, p.mode);
			assert_int_equal(vox_reference_slab(&p, rot, (enum vox_sampling)sampling, whole, 0,
							    9, 16, a, NULL), 0);
			assert_int_equal(vox_reference_slab(&p, rot, (enum vox_sampling)sampling, part,
							    zbase, 9, 16, b, NULL), 0);
			assert_int_equal(b->z0, 9);
			assert_int_equal(b->z1, 16);
			assert_memory_equal(a->mask, b->mask, (size_t)a->w * a->h);
			if (a->val)
				assert_memory_equal(a->val, b->val, (size_t)a->w * a->h);
			if (a->count)
				assert_memory_equal(a->count, b->count, (size_t)a->w * a->h * 4);
			vox_image_free(a);
			vox_image_free(b);
		}
		vox_volume_free(part);
	}
	vox_volume_free(whole);
}

static void test_reference_rejects_mismatched_requests(void **state)
{
	struct vox_volume *v = scene_volume(8, 8, 8);
	struct vox_render_params p = { .mode = VOX_MODE_VIEW };
	struct vox_err err = { 0 };
	const double rot[3] = { 10, 20, 30 }, other_rot[3] = { 10, 20, 31 };
	struct vox_image *img, *mip;
	(void)state;

	p.voi = vox_voi_all(8, 8, 8);
	assert_int_equal(vox_view_init(&p.view, 8, 8, 8, 10, 20, 30, 0, NULL), 0);
	img = vox_image_new(p.view.w, p.view.h, VOX_MODE_VIEW);
	mip = vox_image_new(p.view.w, p.view.h, VOX_MODE_MIP);
	assert_int_equal(vox_reference_slab(&p, rot, VOX_SAMPLING_NEAREST, v, 0, 0, 8, img, &err), 0);
	assert_int_equal(vox_reference_slab(&p, other_rot, VOX_SAMPLING_NEAREST, v, 0, 0, 8, img,
					    &err), -EINVAL);
	assert_non_null(strstr(err.msg, "angles"));
	assert_int_equal(vox_reference_slab(&p, rot, VOX_SAMPLING_NEAREST, v, 0, 0, 9, img, &err),
			 -EINVAL);
	assert_int_equal(vox_reference_slab(&p, rot, VOX_SAMPLING_NEAREST, v, 2, 0, 8, img, &err),
			 -EINVAL);
	assert_int_equal(vox_reference_slab(&p, rot, VOX_SAMPLING_NEAREST, v, 0, 0, 8, mip, &err),
			 -EINVAL);
	assert_int_equal(vox_reference_slab(&p, rot, (enum vox_sampling)7, v, 0, 0, 8, img, &err),
			 -EINVAL);
	p.voi.y1 = 9;
	assert_int_equal(vox_reference_slab(&p, rot, VOX_SAMPLING_NEAREST, v, 0, 0, 8, img, &err),
			 -EINVAL);
	assert_non_null(strstr(err.msg, "y range"));
	vox_image_free(img);
	vox_image_free(mip);
	vox_volume_free(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_reference_nearest_equals_forward_at_axis_aligned_angles),
		cmocka_unit_test(test_reference_in_n_slabs_equals_the_unsplit_render),
		cmocka_unit_test(test_linear_sampling_of_a_uniform_block_equals_nearest),
		cmocka_unit_test(test_reference_ray_meets_voxels_through_the_exact_rotation),
		cmocka_unit_test(test_forward_agrees_with_the_reference_at_oblique_angles),
		cmocka_unit_test(test_reference_slab_with_its_halo_renders_as_the_whole_volume),
		cmocka_unit_test(test_reference_rejects_mismatched_requests),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
