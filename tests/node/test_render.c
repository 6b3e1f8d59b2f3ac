/* Tests for firmware/node/render.c (and the compositing it feeds). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "common/image.h"
#include "common/phantom.h"
#include "node/render.h"
#include "support/scene.h"

struct mark {
	uint32_t col, row;
	uint8_t val;
};

/* Assert that exactly the pixels in @m are non-zero, with those values. */
static void assert_marks(const uint8_t *img, uint32_t w, uint32_t h, const struct mark *m,
			 size_t n, const char *what)
{
	size_t nonzero = 0;

	for (size_t i = 0; i < (size_t)w * h; i++)
		nonzero += img[i] != 0;
	for (size_t i = 0; i < n; i++)
		if (scene_px(img, w, m[i].col, m[i].row) != m[i].val)
			fail_msg("%s: pixel (%u,%u) = %u, want %u", what, m[i].col, m[i].row,
				 scene_px(img, w, m[i].col, m[i].row), m[i].val);
	if (nonzero != n)
		fail_msg("%s: %zu non-zero pixels, want %zu", what, nonzero, n);
}

static struct vox_volume *marker(void)
{
	struct vox_volume *v = NULL;
	struct vox_err err = { 0 };

	if (vox_phantom_new("marker", &(struct vox_phantom_opts){ 0 }, &v, &err))
		fail_msg("marker: %s", err.msg);
	assert_int_equal(v->dx, 16);
	assert_int_equal(v->dy, 12);
	assert_int_equal(v->dz, 8);
	return v;
}

/*
 * Expected pixels worked by hand from docs/geometry.md: the marker volume is
 * 16x12x8, centre c = (8,6,4), ID = 24 (half 12), so at (0,0,0) voxel
 * (x,y,z) lands on column x+4, row y+6, depth z+8.
 */
static void test_marker_lands_on_hand_computed_pixels_at_quarter_turns(void **state)
{
	struct vox_volume *v = marker();
	uint32_t w, h;
	uint8_t *img;
	(void)state;

	/* (0,0,0): col = x+4, row = y+6 */
	struct mark m0[] = { { 6, 9, 100 }, { 16, 9, 150 }, { 6, 15, 200 },
		{ 8, 12, 250 }, { 9, 12, 250 }, { 10, 12, 250 }, { 11, 12, 250 }, { 12, 12, 250 },
		{ 13, 12, 250 }, { 14, 12, 250 }, { 8, 13, 250 }, { 8, 14, 250 }, { 8, 15, 250 },
		{ 8, 16, 250 } };
	img = scene_render(v, &(struct scene){ .mode = VOX_MODE_VIEW }, 1, &w, &h);
	assert_int_equal(w, 24);
	assert_int_equal(h, 24);
	assert_marks(img, w, h, m0, sizeof(m0) / sizeof(m0[0]), "(0,0,0)");
	free(img);

	/* (90,0,0): v = (px, -pz, py): col = x+4, row = 16-z, depth = y+6 */
	struct mark mx[] = { { 6, 15, 100 }, { 16, 15, 150 }, { 6, 11, 200 },
		{ 8, 13, 250 }, { 9, 13, 250 }, { 10, 13, 250 }, { 11, 13, 250 }, { 12, 13, 250 },
		{ 13, 13, 250 }, { 14, 13, 250 } };
	img = scene_render(v, &(struct scene){ .mode = VOX_MODE_VIEW, .rot = { 90, 0, 0 } }, 1,
			   &w, &h);
	assert_marks(img, w, h, mx, sizeof(mx) / sizeof(mx[0]), "(90,0,0)");
	free(img);

	/* (0,90,0): v = (pz, py, -px): col = z+8, row = y+6, depth = 20-x; B hides A */
	struct mark my[] = { { 9, 9, 150 }, { 13, 15, 200 }, { 11, 12, 250 }, { 11, 13, 250 },
		{ 11, 14, 250 }, { 11, 15, 250 }, { 11, 16, 250 } };
	img = scene_render(v, &(struct scene){ .mode = VOX_MODE_VIEW, .rot = { 0, 90, 0 } }, 1,
			   &w, &h);
	assert_marks(img, w, h, my, sizeof(my) / sizeof(my[0]), "(0,90,0)");
	free(img);

	/* (0,0,90): v = (-py, px, pz): col = 18-y, row = x+4 */
	struct mark mz[] = { { 15, 6, 100 }, { 15, 16, 150 }, { 9, 6, 200 },
		{ 12, 8, 250 }, { 12, 9, 250 }, { 12, 10, 250 }, { 12, 11, 250 }, { 12, 12, 250 },
		{ 12, 13, 250 }, { 12, 14, 250 }, { 11, 8, 250 }, { 10, 8, 250 }, { 9, 8, 250 },
		{ 8, 8, 250 } };
	img = scene_render(v, &(struct scene){ .mode = VOX_MODE_VIEW, .rot = { 0, 0, 90 } }, 1,
			   &w, &h);
	assert_marks(img, w, h, mz, sizeof(mz) / sizeof(mz[0]), "(0,0,90)");
	free(img);

	/* (180,0,0): v = (px, -py, -pz): col = x+4, row = 18-y */
	struct mark m180[] = { { 6, 15, 100 }, { 16, 15, 150 }, { 6, 9, 200 },
		{ 8, 12, 250 }, { 9, 12, 250 }, { 10, 12, 250 }, { 11, 12, 250 }, { 12, 12, 250 },
		{ 13, 12, 250 }, { 14, 12, 250 }, { 8, 11, 250 }, { 8, 10, 250 }, { 8, 9, 250 },
		{ 8, 8, 250 } };
	img = scene_render(v, &(struct scene){ .mode = VOX_MODE_VIEW, .rot = { 180, 0, 0 } }, 1,
			   &w, &h);
	assert_marks(img, w, h, m180, sizeof(m180) / sizeof(m180[0]), "(180,0,0)");
	free(img);

	/* depth shading at (0,90,0): B at depth 20-12 = 8: 255 - 8*255/23 = 167 */
	img = scene_render(v, &(struct scene){ .mode = VOX_MODE_SHADE, .rot = { 0, 90, 0 } }, 1,
			   &w, &h);
	assert_int_equal(scene_px(img, w, 9, 9), 167);
	/* the bar's nearest voxel at x = 10: depth 10: 255 - 110 = 145 */
	assert_int_equal(scene_px(img, w, 11, 12), 145);
	free(img);

	/* layer at (0,0,0): slice numbers */
	img = scene_render(v, &(struct scene){ .mode = VOX_MODE_LAYER }, 1, &w, &h);
	assert_int_equal(scene_px(img, w, 6, 9), 1);
	assert_int_equal(scene_px(img, w, 6, 15), 5);
	assert_int_equal(scene_px(img, w, 8, 12), 3);
	free(img);
	vox_volume_free(v);
}

/*
 * A 4x4x4 volume: c = (2,2,2), ID = 10 (half 5), so at (0,0,0) voxel
 * (x,y,z) lands on column x+3, row y+3 at depth z+3.
 *   (1,1,0) = 10 and (1,1,2) = 50 share pixel (4,4); (3,0,3) = 200 -> (6,3).
 */
static struct vox_volume *tiny(void)
{
	struct vox_volume *v = scene_volume(4, 4, 4);

	scene_set(v, 1, 1, 0, 10);
	scene_set(v, 1, 1, 2, 50);
	scene_set(v, 3, 0, 3, 200);
	vox_volume_dst_changed(v);
	return v;
}

static uint8_t tiny_px(const struct vox_volume *v, struct scene s, uint32_t nslabs,
		       uint32_t col, uint32_t row)
{
	uint32_t w, h;
	uint8_t *img = scene_render(v, &s, nslabs, &w, &h), px;

	assert_int_equal(w, 10);
	px = scene_px(img, w, col, row);
	free(img);
	return px;
}

static void test_threshold_skips_voxels_at_or_below_it(void **state)
{
	struct vox_volume *v = tiny();
	(void)state;

	assert_int_equal(tiny_px(v, (struct scene){ .threshold = 0 }, 1, 4, 4), 10);
	assert_int_equal(tiny_px(v, (struct scene){ .threshold = 9 }, 1, 4, 4), 10);
	assert_int_equal(tiny_px(v, (struct scene){ .threshold = 10 }, 1, 4, 4), 50);
	assert_int_equal(tiny_px(v, (struct scene){ .threshold = 50 }, 1, 4, 4), 0);
	assert_int_equal(tiny_px(v, (struct scene){ .threshold = 50 }, 1, 6, 3), 200);
	assert_int_equal(tiny_px(v, (struct scene){ .threshold = 200 }, 1, 6, 3), 0);
	assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_INTEGRATE }, 1, 4, 4), 2);
	assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_INTEGRATE, .threshold = 20 },
				 1, 4, 4), 1);
	assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_MIP }, 1, 4, 4), 50);
	assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_MIP, .threshold = 50 },
				 1, 4, 4), 0);
	vox_volume_free(v);
}

static void test_zcut_skips_voxels_nearer_than_the_cut(void **state)
{
	struct vox_volume *v = tiny();
	(void)state;

	/* depths: (1,1,0) 3, (1,1,2) 5, (3,0,3) 6 */
	assert_int_equal(tiny_px(v, (struct scene){ .zcut = 3 }, 1, 4, 4), 10);
	assert_int_equal(tiny_px(v, (struct scene){ .zcut = 4 }, 1, 4, 4), 50);
	assert_int_equal(tiny_px(v, (struct scene){ .zcut = 5 }, 1, 4, 4), 50);
	assert_int_equal(tiny_px(v, (struct scene){ .zcut = 6 }, 1, 4, 4), 0);
	assert_int_equal(tiny_px(v, (struct scene){ .zcut = 6 }, 1, 6, 3), 200);
	assert_int_equal(tiny_px(v, (struct scene){ .zcut = 7 }, 1, 6, 3), 0);
	/* the cut is in view space: turned 180 about y, column = 7 - x, depth = 7 - z */
	assert_int_equal(tiny_px(v, (struct scene){ .rot = { 0, 180, 0 } }, 1, 6, 4), 50);
	assert_int_equal(tiny_px(v, (struct scene){ .rot = { 0, 180, 0 }, .zcut = 6 }, 1, 6, 4), 10);
	assert_int_equal(tiny_px(v, (struct scene){ .rot = { 0, 180, 0 }, .zcut = 8 }, 1, 6, 4), 0);
	vox_volume_free(v);
}

static void test_voi_limits_the_rendered_voxels(void **state)
{
	struct vox_volume *v = tiny();
	(void)state;

	struct scene s = { .have_voi = true, .voi = { 0, 4, 0, 4, 1, 4 } };
	assert_int_equal(tiny_px(v, s, 1, 4, 4), 50);
	s.voi = (struct vox_voi){ 2, 4, 0, 4, 0, 4 };
	assert_int_equal(tiny_px(v, s, 1, 4, 4), 0);
	assert_int_equal(tiny_px(v, s, 1, 6, 3), 200);
	s.voi = (struct vox_voi){ 0, 4, 1, 4, 0, 4 };
	assert_int_equal(tiny_px(v, s, 1, 6, 3), 0);
	assert_int_equal(tiny_px(v, s, 1, 4, 4), 10);
	s.voi = (struct vox_voi){ 0, 3, 0, 4, 0, 4 };  /* x1 = 3 excludes x = 3 (half-open) */
	assert_int_equal(tiny_px(v, s, 1, 6, 3), 0);
	vox_volume_free(v);
}

static void test_shade_and_layer_values_and_coverage_of_zero(void **state)
{
	struct vox_volume *v = tiny();
	(void)state;

	/* shade: depth 3 -> 255 - 3*255/9 = 170; depth 6 -> 85 */
	assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_SHADE }, 1, 4, 4), 170);
	assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_SHADE }, 1, 6, 3), 85);
	/* layer: slice 0 shows as 0 yet covers the pixel, so slice 2 must not show through */
	for (uint32_t n = 1; n <= 4; n++) {
		assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_LAYER }, n, 4, 4), 0);
		assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_LAYER }, n, 6, 3), 3);
		assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_LAYER, .threshold = 10 },
					 n, 4, 4), 2);
	}
	vox_volume_free(v);
}

static void test_minip_mean_and_cue_values_by_hand(void **state)
{
	struct vox_volume *v = tiny();
	(void)state;

	/* pixel (4,4): 10 at depth 3 and 50 at depth 5; pixel (6,3): 200 at depth 6 */
	for (uint32_t n = 1; n <= 4; n++) {
		assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_MINIP }, n, 4, 4), 10);
		assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_MINIP, .threshold = 10 },
					 n, 4, 4), 50);
		assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_MINIP }, n, 6, 3), 200);
		assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_MEAN }, n, 4, 4), 30);
		assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_MEAN, .threshold = 10 },
					 n, 4, 4), 50);
		assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_MEAN }, n, 6, 3), 200);
		/*
		 * cue 100 %: weight(d) = floor(65536 (900 - 100 d) / 900): d 3 -> 43690,
		 * 10 * 43690 >> 16 = 6; d 6 -> 21845, 200 * 21845 >> 16 = 66.
		 * cue 50 %: d 3 -> 54613: 8; d 6 -> 43690: 133.
		 */
		assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_CUE, .cue = 100 }, n, 4, 4),
				 6);
		assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_CUE, .cue = 100 }, n, 6, 3),
				 66);
		assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_CUE, .cue = 50 }, n, 4, 4),
				 8);
		assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_CUE, .cue = 50 }, n, 6, 3),
				 133);
		/* the z-cut hides the 10 in front: the 50 behind shows, cued at depth 5 */
		assert_int_equal(tiny_px(v, (struct scene){ .mode = VOX_MODE_CUE, .cue = 100, .zcut = 4 },
					 n, 4, 4), 50 * vox_cue_weight(5, 10, 100) >> 16);
	}
	vox_volume_free(v);
}

static void test_depth_cue_weights_span_the_id_cube(void **state)
{
	(void)state;
	assert_int_equal(vox_cue_weight(0, 224, 100), 65536);
	assert_int_equal(vox_cue_weight(223, 224, 100), 0);
	assert_int_equal(vox_cue_weight(223, 224, 40), 65536 * 60 / 100);
	assert_int_equal(vox_cue_weight(100, 224, 0), 65536);
	assert_int_equal(vox_cue_value(255, 65536), 255);
	assert_int_equal(vox_cue_value(255, 0), 0);
	assert_int_equal(vox_cue_value(200, vox_cue_weight(111, 224, 100)), 100); /* 0.5022 */
}

static void test_layer_values_scale_when_deeper_than_256(void **state)
{
	(void)state;
	assert_int_equal(vox_layer_value(255, 256), 255);
	assert_int_equal(vox_layer_value(0, 300), 0);
	assert_int_equal(vox_layer_value(299, 300), 255);
	assert_int_equal(vox_layer_value(150, 300), 127); /* 150*255/299 = 127.9 */
}

static void test_clipping_keeps_the_centre_of_a_smaller_image(void **state)
{
	struct vox_volume *v = scene_volume(4, 4, 4);
	uint32_t w, h;
	uint8_t *img;
	(void)state;

	for (uint32_t z = 0; z < 4; z++)
		for (uint32_t y = 0; y < 4; y++)
			for (uint32_t x = 0; x < 4; x++)
				scene_set(v, x, y, z, (uint8_t)(1 + x + 4 * y + 16 * z));
	vox_volume_dst_changed(v);
	/* size 2: half 1, column = x - 1, row = y - 1; slice 0 is in front */
	img = scene_render(v, &(struct scene){ .size = 2 }, 1, &w, &h);
	assert_int_equal(w, 2);
	assert_int_equal(h, 2);
	assert_int_equal(scene_px(img, w, 0, 0), 6);
	assert_int_equal(scene_px(img, w, 1, 0), 7);
	assert_int_equal(scene_px(img, w, 0, 1), 10);
	assert_int_equal(scene_px(img, w, 1, 1), 11);
	free(img);
	/* size 3: half 1 too; (2,2) shows voxel (3,3,0) = 16 */
	img = scene_render(v, &(struct scene){ .size = 3, .mode = VOX_MODE_INTEGRATE }, 1, &w, &h);
	assert_int_equal(scene_px(img, w, 2, 2), 4);
	free(img);
	img = scene_render(v, &(struct scene){ .size = 3 }, 2, &w, &h);
	assert_int_equal(scene_px(img, w, 2, 2), 16);
	free(img);
	vox_volume_free(v);
}

/*
 * A size-S image is the full ID image shifted by id/2 - S/2 pixels and cut:
 * positions differ by a whole number of pixels, so at any angle and in
 * any mode the pixels must agree exactly.
 */
static void test_clipped_render_is_an_exact_crop_of_the_full_one(void **state)
{
	struct vox_volume *v = scene_volume(21, 18, 15);
	const uint32_t sizes[] = { 2, 7, 16, 25, 31, 60 };
	(void)state;

	scene_fill_random(v, 42, 40);
	srand(9);
	for (int a = 0; a < 6; a++) {
		double rot[3] = { rand() % 360, rand() % 360, rand() % 360 };
		for (int m = 0; m < VOX_MODE_COUNT; m++) {
			uint32_t fw, fh, w, h;
			struct scene s = { .mode = (enum vox_mode)m, .rot = { rot[0], rot[1], rot[2] } };
			uint8_t *full = scene_render(v, &s, 1, &fw, &fh);

			for (size_t k = 0; k < sizeof(sizes) / sizeof(sizes[0]); k++) {
				s.size = sizes[k];
				uint8_t *img = scene_render(v, &s, 3, &w, &h);
				int32_t off = (int32_t)(fw / 2) - (int32_t)(w / 2);
				for (uint32_t r = 0; r < h; r++)
					for (uint32_t c = 0; c < w; c++) {
						int32_t fc = (int32_t)c + off, fr = (int32_t)r + off;
						uint8_t want = fc >= 0 && fr >= 0 && fc < (int32_t)fw &&
								       fr < (int32_t)fh
								       ? scene_px(full, fw, (uint32_t)fc, (uint32_t)fr)
								       : 0;
						if (scene_px(img, w, c, r) != want)
							fail_msg("size %u mode %d pixel (%u,%u): %u != %u",
								 w, m, c, r, scene_px(img, w, c, r), want);
					}
				free(img);
			}
			free(full);
		}
	}
	vox_volume_free(v);
}

static void check_slabs_equal_unsplit(const struct vox_volume *v, const double rot[3],
				      uint8_t threshold)
{
	static const uint32_t ns[] = { 2, 3, 4, 8, 16 };

	for (int m = 0; m < VOX_MODE_COUNT; m++) {
		if (m == VOX_MODE_ALPHA)
			continue;       /* slabs within a tolerance: tests/node/test_alpha.c */
		struct scene s = { .mode = (enum vox_mode)m, .rot = { rot[0], rot[1], rot[2] },
				   .threshold = threshold };
		uint32_t w, h, w2, h2;
		uint8_t *whole = scene_render(v, &s, 1, &w, &h);

		for (size_t k = 0; k < sizeof(ns) / sizeof(ns[0]); k++) {
			if (ns[k] > v->dz)
				continue;
			uint8_t *split = scene_render(v, &s, ns[k], &w2, &h2);
			if (scene_diff(whole, split, w, h, vox_mode_name(s.mode)))
				fail_msg("%s at (%g,%g,%g) T=%u: %u slabs differ from unsplit",
					 vox_mode_name(s.mode), rot[0], rot[1], rot[2], threshold, ns[k]);
			free(split);
		}
		free(whole);
	}
}

static void test_every_mode_in_n_slabs_equals_the_unsplit_render(void **state)
{
	const double fixed[][3] = { { 0, 0, 0 }, { 0, 90, 0 }, { 90, 0, 0 }, { 30, 45, 60 },
				    { 180, 0, 0 }, { 0, 0, 90 } };
	struct vox_volume *vols[2] = { scene_volume(23, 17, 19), scene_volume(16, 20, 48) };
	(void)state;

	scene_fill_random(vols[0], 1, 30);
	scene_fill_random(vols[1], 2, 12);
	srand(1234);
	for (int i = 0; i < 2; i++) {
		for (size_t a = 0; a < sizeof(fixed) / sizeof(fixed[0]); a++) {
			check_slabs_equal_unsplit(vols[i], fixed[a], 0);
			check_slabs_equal_unsplit(vols[i], fixed[a], 120);
		}
		for (int a = 0; a < 8; a++) {
			double rot[3] = { rand() % 36000 / 100.0, rand() % 36000 / 100.0,
					  rand() % 36000 / 100.0 };
			check_slabs_equal_unsplit(vols[i], rot, (uint8_t)(rand() % 200));
		}
		vox_volume_free(vols[i]);
	}
}

static void test_head_phantom_in_slabs_equals_unsplit_at_oblique_angles(void **state)
{
	struct vox_volume *v = NULL;
	struct vox_err err = { 0 };
	const double rot[][3] = { { 30, 45, 60 }, { 100, 200, 300 } };
	(void)state;

	if (vox_phantom_new("head", &(struct vox_phantom_opts){ 0 }, &v, &err))
		fail_msg("%s", err.msg);
	for (size_t a = 0; a < 2; a++)
		check_slabs_equal_unsplit(v, rot[a], 0);
	vox_volume_free(v);
}

/* Rows built so zero runs start and end at every offset mod 8, row ends included. */
static struct vox_volume *alignment_volume(void)
{
	struct vox_volume *v = scene_volume(37, 9, 6);

	for (uint32_t z = 0; z < v->dz; z++)
		for (uint32_t y = 0; y < v->dy; y++) {
			uint32_t r = z * v->dy + y;
			scene_set(v, r % v->dx, y, z, (uint8_t)(1 + r * 5 % 255));
			scene_set(v, (r * 7 + 3) % v->dx, y, z, (uint8_t)(128 + r % 128));
			if (r % 3 == 0)
				scene_set(v, v->dx - 1, y, z, 255);
			if (r % 4 == 1)
				for (uint32_t x = r % 8; x < r % 8 + (r % 11); x++)
					scene_set(v, x, y, z, (uint8_t)(x * 20 + 1));
		}
	vox_volume_dst_changed(v);
	return v;
}

static void test_empty_skip_changes_no_pixel_at_any_alignment(void **state)
{
	struct vox_volume *vols[2] = { alignment_volume(), scene_volume(29, 13, 11) };
	const uint8_t thresholds[] = { 0, 1, 50, 127, 128, 129, 200, 254, 255 };
	const double rot[][3] = { { 0, 0, 0 }, { 0, 180, 0 }, { 0, 90, 0 }, { 25, 70, 110 },
				  { 200, 10, 300 } };
	(void)state;

	scene_fill_random(vols[1], 77, 8);
	for (int i = 0; i < 2; i++) {
		const struct vox_volume *v = vols[i];
		for (size_t a = 0; a < sizeof(rot) / sizeof(rot[0]); a++)
			for (size_t t = 0; t < sizeof(thresholds); t++)
				for (uint32_t x0 = 0; x0 < 9; x0 += 1 + (t % 2)) {
					uint32_t x1 = v->dx - (x0 * 3) % 9;
					struct scene s = { .mode = (enum vox_mode)((a + t + x0) % VOX_MODE_COUNT),
							   .rot = { rot[a][0], rot[a][1], rot[a][2] },
							   .threshold = thresholds[t], .have_voi = true,
							   .voi = { x0, x1, x0 % 3, v->dy, 0, v->dz } };
					uint32_t w, h;
					uint8_t *fast = scene_render(v, &s, 1, &w, &h);
					s.no_skip = true;
					uint8_t *slow = scene_render(v, &s, 1, &w, &h);
					if (scene_diff(fast, slow, w, h, "skip"))
						fail_msg("empty skip changed pixels: vol %d rot %zu T=%u voi x [%u,%u)",
							 i, a, thresholds[t], x0, x1);
					free(fast);
					free(slow);
				}
		vox_volume_free(vols[i]);
	}
}

/*
 * The runs of voxels above the threshold (render.c's render_runs) on rows
 * longer than two 64-voxel chunks: runs that end at, start at and cross
 * the chunk and 16-voxel group edges, rows whose length is no multiple of
 * 16, and a last row that ends at the volume's last byte (no whole group
 * may be read past it), in every mode and both walk directions.
 */
static void test_runs_across_chunk_edges_change_no_pixel(void **state)
{
	static const uint32_t edges[][2] = { { 0, 1 }, { 15, 17 }, { 31, 64 }, { 63, 65 },
					     { 64, 128 }, { 100, 127 }, { 128, 129 }, { 140, 150 } };
	struct vox_volume *v = scene_volume(150, 6, 5);
	const double rot[][3] = { { 0, 0, 0 }, { 0, 180, 0 }, { 30, 200, 10 }, { 180, 0, 45 } };
	(void)state;

	memset(v->dst, 0, (size_t)150 * 6 * 5);
	for (uint32_t r = 0; r < 6 * 5; r++) {
		uint8_t *row = v->dst + (size_t)r * 150;

		for (size_t e = 0; e < sizeof(edges) / sizeof(edges[0]); e++)
			if ((r + e) % 3)
				for (uint32_t x = edges[e][0]; x < edges[e][1]; x++)
					row[x] = (uint8_t)(100 + (x * 7 + r * 13) % 156);
	}
	memset(v->dst + (size_t)150 * 6 * 5 - 20, 255, 20);   /* up to the last byte */
	memcpy(v->src, v->dst, (size_t)150 * 6 * 5);
	vox_volume_dst_changed(v);
	for (size_t a = 0; a < sizeof(rot) / sizeof(rot[0]); a++)
		for (int m = 0; m < VOX_MODE_COUNT; m++)
			for (unsigned t = 0; t < 3; t++) {
				struct scene s = { .mode = (enum vox_mode)m,
						   .rot = { rot[a][0], rot[a][1], rot[a][2] },
						   .threshold = (uint8_t)(t == 0 ? 0 : t == 1 ? 150 : 254) };
				uint32_t w, h;
				uint8_t *fast = scene_render(v, &s, 1, &w, &h), *slow;

				s.no_skip = true;
				slow = scene_render(v, &s, 1, &w, &h);
				if (scene_diff(fast, slow, w, h, "runs"))
					fail_msg("runs changed pixels: %s rot %zu T=%u",
						 vox_mode_name((enum vox_mode)m), a, s.threshold);
				free(fast);
				free(slow);
			}
	vox_volume_free(v);
}

static void test_node_slab_renders_the_same_as_the_whole_volume(void **state)
{
	struct vox_volume *whole = scene_volume(19, 15, 23), *part = scene_volume(19, 15, 7);
	struct vox_render_params p = { .mode = VOX_MODE_VIEW, .skip_empty = true };
	struct vox_image *a, *b;
	(void)state;

	scene_fill_random(whole, 5, 25);
	memcpy(part->dst, vox_volume_dst_at(whole, 0, 0, 9), (size_t)19 * 15 * 7);
	vox_volume_dst_changed(part);
	p.voi = vox_voi_all(19, 15, 23);
	for (int m = 0; m < VOX_MODE_COUNT; m++) {
		if (m == VOX_MODE_LIT)
			continue;       /* needs a halo: tests/node/test_shading.c */
		p.mode = (enum vox_mode)m;
		assert_int_equal(vox_view_init(&p.view, 19, 15, 23, 33, 66, 99, 0, NULL), 0);
		a = vox_image_new(p.view.w, p.view.h, p.mode);
		b = vox_image_new(p.view.w, p.view.h, p.mode);
		assert_int_equal(vox_render_slab(&p, whole, 0, 9, 16, a, NULL), 0);
		assert_int_equal(vox_render_slab(&p, part, 9, 9, 16, b, NULL), 0);
		assert_int_equal(b->z0, 9);
		assert_int_equal(b->z1, 16);
		assert_memory_equal(a->mask, b->mask, (size_t)a->w * a->h);
		if (a->rgba)
			assert_memory_equal(a->rgba, b->rgba, (size_t)a->w * a->h * 4 * sizeof(float));
		else if (a->val)
			assert_memory_equal(a->val, b->val, (size_t)a->w * a->h);
		else
			assert_memory_equal(a->count, b->count, (size_t)a->w * a->h * 4);
		if (a->sum)
			assert_memory_equal(a->sum, b->sum, (size_t)a->w * a->h * 4);
		vox_image_free(a);
		vox_image_free(b);
	}
	vox_volume_free(whole);
	vox_volume_free(part);
}

/* forward-half: one slab, n slabs, skip on and off give the same bytes; every mode but lit. */
static void test_forward_half_in_n_slabs_equals_the_unsplit_render(void **state)
{
	const double rot[][3] = { { 0, 0, 0 }, { 0, 90, 0 }, { 30, 45, 60 }, { 200, 10, 300 } };
	struct vox_volume *vols[2] = { scene_volume(23, 17, 19), alignment_volume() };
	(void)state;

	scene_fill_random(vols[0], 5, 30);
	for (int i = 0; i < 2; i++)
		for (size_t a = 0; a < sizeof(rot) / sizeof(rot[0]); a++)
			for (int m = 0; m < VOX_MODE_COUNT; m++) {
				struct scene s = { .mode = (enum vox_mode)m,
						   .rot = { rot[a][0], rot[a][1], rot[a][2] },
						   .threshold = (uint8_t)(a * 40),
						   .method = VOX_METHOD_FORWARD_HALF };
				uint32_t w, h;
				uint8_t *one, *many, *slow;

				if (m == VOX_MODE_LIT || m == VOX_MODE_ALPHA)
					continue;       /* refused: test_forward_half_refuses_... */
				one = scene_render(vols[i], &s, 1, &w, &h);
				many = scene_render(vols[i], &s, 1 + (uint32_t)(a + m) % 5, &w, &h);
				s.no_skip = true;
				slow = scene_render(vols[i], &s, 3, &w, &h);
				if (scene_diff(one, many, w, h, "slabs") || scene_diff(one, slow, w, h, "skip"))
					fail_msg("forward-half: vol %d rot %zu mode %s", i, a,
						 vox_mode_name((enum vox_mode)m));
				free(one);
				free(many);
				free(slow);
			}
	vox_volume_free(vols[0]);
	vox_volume_free(vols[1]);
}

/*
 * forward-half reads the voxels of even x, y, z only, and draws 2x2
 * blocks: changing every other voxel changes no pixel, changing one even
 * voxel does.
 */
static void test_forward_half_reads_even_voxels_into_2x2_blocks(void **state)
{
	struct vox_volume *v = scene_volume(20, 14, 12);
	struct scene s = { .mode = VOX_MODE_MIP, .rot = { 20, 35, 5 },
			   .method = VOX_METHOD_FORWARD_HALF };
	uint32_t w, h;
	uint8_t *a, *b, *c;
	(void)state;

	scene_fill_random(v, 9, 20);
	a = scene_render(v, &s, 2, &w, &h);
	for (uint32_t row = 0; row < h; row++)
		for (uint32_t col = 0; col < w; col++)
			assert_int_equal(scene_px(a, w, col, row), scene_px(a, w, col & ~1u, row & ~1u));
	for (uint32_t z = 0; z < v->dz; z++)
		for (uint32_t y = 0; y < v->dy; y++)
			for (uint32_t x = 0; x < v->dx; x++)
				if ((x | y | z) & 1)
					scene_set(v, x, y, z, (uint8_t)(x * 7 + y * 3 + z));
	vox_volume_dst_changed(v);
	b = scene_render(v, &s, 2, &w, &h);
	assert_int_equal(scene_diff(a, b, w, h, "odd voxels"), 0);
	scene_set(v, 10, 6, 4, 255);
	vox_volume_dst_changed(v);
	c = scene_render(v, &s, 2, &w, &h);
	assert_true(scene_diff(a, c, w, h, "an even voxel") > 0);
	free(a);
	free(b);
	free(c);
	vox_volume_free(v);
}

/* A lone voxel at even (x, y, z) fills the 2x2 block holding its forward pixel. */
static void test_forward_half_puts_a_voxel_on_the_block_of_its_forward_pixel(void **state)
{
	const double rot[][3] = { { 0, 0, 0 }, { 90, 0, 0 }, { 10, 20, 30 }, { 0, 0, 45 } };
	struct vox_volume *v = scene_volume(16, 12, 10);
	(void)state;

	for (size_t a = 0; a < sizeof(rot) / sizeof(rot[0]); a++)
		for (uint32_t k = 0; k < 3; k++) {
			uint32_t x = 2 + 4 * k, y = 4 + 2 * k, z = 2 * k + 2;
			struct scene s = { .mode = VOX_MODE_VIEW,
					   .rot = { rot[a][0], rot[a][1], rot[a][2] } };
			uint32_t w, h, col = 0, row = 0, n = 0;
			uint8_t *full, *half;

			memset(v->dst, 0, (size_t)v->dx * v->dy * v->dz);
			scene_set(v, x, y, z, 200);
			vox_volume_dst_changed(v);
			full = scene_render(v, &s, 1, &w, &h);
			for (uint32_t i = 0; i < w * h; i++)
				if (full[i]) {
					col = i % w;
					row = i / w;
					n++;
				}
			assert_int_equal(n, 1);
			s.method = VOX_METHOD_FORWARD_HALF;
			half = scene_render(v, &s, 1, &w, &h);
			n = 0;
			for (uint32_t i = 0; i < w * h; i++)
				if (half[i]) {
					assert_int_equal(half[i], 200);
					assert_int_equal(i % w / 2, col / 2);
					assert_int_equal(i / w / 2, row / 2);
					n++;
				}
			assert_true(n >= 1 && n <= 4);
			free(full);
			free(half);
		}
	vox_volume_free(v);
}

static void test_forward_half_refuses_lit_alpha_and_a_wrong_image(void **state)
{
	struct vox_volume *v = scene_volume(8, 8, 8);
	struct vox_render_params p = { .mode = VOX_MODE_LIT };
	struct vox_err err = { 0 };
	struct vox_image *img;
	(void)state;

	p.voi = vox_voi_all(8, 8, 8);
	assert_int_equal(vox_view_init(&p.view, 8, 8, 8, 0, 0, 0, 0, NULL), 0);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	assert_int_equal(vox_render_half_slab(&p, v, 0, 0, 8, img, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "lit"));
	vox_image_free(img);
	p.mode = VOX_MODE_ALPHA;
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	assert_int_equal(vox_render_half_slab(&p, v, 0, 0, 8, img, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "alpha"));
	vox_image_free(img);
	p.mode = VOX_MODE_MIP;
	img = vox_image_new(p.view.w / 2, p.view.h / 2, p.mode);
	assert_int_equal(vox_render_half_slab(&p, v, 0, 0, 8, img, &err), -EINVAL);
	vox_image_free(img);
	vox_volume_free(v);
}

static void test_render_rejects_mismatched_requests(void **state)
{
	struct vox_volume *v = scene_volume(8, 8, 8);
	struct vox_render_params p = { .mode = VOX_MODE_VIEW };
	struct vox_err err = { 0 };
	struct vox_image *img, *other;
	(void)state;

	p.voi = vox_voi_all(8, 8, 8);
	assert_int_equal(vox_view_init(&p.view, 8, 8, 8, 0, 0, 0, 0, NULL), 0);
	img = vox_image_new(p.view.w, p.view.h, VOX_MODE_VIEW);
	other = vox_image_new(p.view.w, p.view.h, VOX_MODE_MIP);
	assert_int_equal(vox_render_slab(&p, v, 0, 0, 9, img, &err), -EINVAL);
	assert_int_equal(vox_render_slab(&p, v, 2, 0, 8, img, &err), -EINVAL);
	assert_int_equal(vox_render_slab(&p, v, 0, 0, 8, other, &err), -EINVAL);
	p.voi.x1 = 9;
	assert_int_equal(vox_render_slab(&p, v, 0, 0, 8, img, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "x range"));
	p.voi.x1 = 8;
	assert_int_equal(vox_view_init(&p.view, 8, 9, 8, 0, 0, 0, 0, NULL), 0);
	assert_int_equal(vox_render_slab(&p, v, 0, 0, 8, img, &err), -EINVAL);
	vox_image_free(img);
	vox_image_free(other);
	vox_volume_free(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_marker_lands_on_hand_computed_pixels_at_quarter_turns),
		cmocka_unit_test(test_threshold_skips_voxels_at_or_below_it),
		cmocka_unit_test(test_zcut_skips_voxels_nearer_than_the_cut),
		cmocka_unit_test(test_voi_limits_the_rendered_voxels),
		cmocka_unit_test(test_shade_and_layer_values_and_coverage_of_zero),
		cmocka_unit_test(test_minip_mean_and_cue_values_by_hand),
		cmocka_unit_test(test_depth_cue_weights_span_the_id_cube),
		cmocka_unit_test(test_layer_values_scale_when_deeper_than_256),
		cmocka_unit_test(test_clipping_keeps_the_centre_of_a_smaller_image),
		cmocka_unit_test(test_clipped_render_is_an_exact_crop_of_the_full_one),
		cmocka_unit_test(test_every_mode_in_n_slabs_equals_the_unsplit_render),
		cmocka_unit_test(test_head_phantom_in_slabs_equals_unsplit_at_oblique_angles),
		cmocka_unit_test(test_empty_skip_changes_no_pixel_at_any_alignment),
		cmocka_unit_test(test_runs_across_chunk_edges_change_no_pixel),
		cmocka_unit_test(test_node_slab_renders_the_same_as_the_whole_volume),
		cmocka_unit_test(test_forward_half_in_n_slabs_equals_the_unsplit_render),
		cmocka_unit_test(test_forward_half_reads_even_voxels_into_2x2_blocks),
		cmocka_unit_test(test_forward_half_puts_a_voxel_on_the_block_of_its_forward_pixel),
		cmocka_unit_test(test_forward_half_refuses_lit_alpha_and_a_wrong_image),
		cmocka_unit_test(test_render_rejects_mismatched_requests),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
