/* Tests for firmware/common/compare.c and the voxcompare program: metrics known exactly by hand. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "common/compare.h"
#include "common/png.h"
#include "support/fixture.h"
#include "support/program.h"

/*
 * 4x2 pictures: the reference covers pixels 0..4, the picture 0..3 and 6.
 * Union 0..4 and 6 (6 pixels); differences 0, 2, 1, 5, 200 (a hole: 200
 * against 0) and 30 (extra: 0 against 30).
 */
static const uint8_t ref_pix[8] = { 10, 20, 30, 40, 200, 0, 0, 0 };
static const uint8_t img_pix[8] = { 10, 22, 29, 45, 0, 0, 30, 0 };

static void test_compare_counts_union_holes_and_errors_exactly(void **state)
{
	struct vox_compare c;
	double mse = (0.0 + 4 + 1 + 25 + 40000 + 900) / 6;
	(void)state;

	assert_int_equal(vox_compare_images(ref_pix, NULL, img_pix, NULL, 4, 2, &c, NULL), 0);
	assert_int_equal(c.pixels, 6);
	assert_int_equal(c.both, 4);
	assert_int_equal(c.holes, 1);
	assert_int_equal(c.extra, 1);
	assert_int_equal(c.max_abs, 200);
	assert_true(fabs(c.mean_abs - 238.0 / 6) < 1e-12);
	assert_true(fabs(c.within1 - 2.0 / 6) < 1e-12);
	assert_true(fabs(c.psnr - 10 * log10(255.0 * 255.0 / mse)) < 1e-9);
	assert_int_equal(c.depth_pixels, 0);
}

static void test_compare_masks_count_covered_zero_pixels(void **state)
{
	/* a covered 0 (the far end of a shade) is a pixel the picture left empty only without masks */
	const uint8_t ref[4] = { 0, 5, 0, 0 }, img[4] = { 0, 5, 0, 0 };
	const uint8_t rmask[4] = { 1, 1, 0, 0 }, imask[4] = { 0, 1, 0, 0 };
	struct vox_compare c;
	(void)state;

	assert_int_equal(vox_compare_images(ref, rmask, img, imask, 2, 2, &c, NULL), 0);
	assert_int_equal(c.pixels, 2);
	assert_int_equal(c.holes, 1);
	assert_true(isinf(c.psnr));
	assert_int_equal(vox_compare_images(ref, NULL, img, NULL, 2, 2, &c, NULL), 0);
	assert_int_equal(c.pixels, 1);
	assert_int_equal(c.holes, 0);
}

static void test_compare_of_blank_pictures_is_perfect(void **state)
{
	const uint8_t z[4] = { 0 };
	struct vox_compare c;
	(void)state;

	assert_int_equal(vox_compare_images(z, NULL, z, NULL, 2, 2, &c, NULL), 0);
	assert_int_equal(c.pixels, 0);
	assert_true(isinf(c.psnr));
	assert_true(c.within1 == 1);
}

static void test_compare_rejects_empty_or_missing_pictures(void **state)
{
	struct vox_compare c;
	struct vox_err err = { 0 };
	(void)state;

	assert_int_equal(vox_compare_images(ref_pix, NULL, NULL, NULL, 4, 2, &c, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "compare"));
	assert_int_equal(vox_compare_images(ref_pix, NULL, img_pix, NULL, 0, 2, &c, NULL), -EINVAL);
	assert_int_equal(vox_compare_shade_depth(ref_pix, NULL, img_pix, NULL, 4, 2, 1, &c, NULL),
			 -EINVAL);
}

static void test_compare_depth_over_pixels_both_cover(void **state)
{
	const float rd[4] = { 1, 2, 3, 4 }, id_[4] = { 1.5f, 2, 9, 100 };
	const uint8_t rm[4] = { 1, 1, 1, 0 }, im[4] = { 1, 1, 1, 1 };
	struct vox_compare c = { 0 };
	(void)state;

	assert_int_equal(vox_compare_depth(rd, rm, id_, im, 2, 2, &c, NULL), 0);
	assert_int_equal(c.depth_pixels, 3);
	assert_true(fabs(c.depth_mean - 6.5 / 3) < 1e-6);
	assert_true(fabs(c.depth_max - 6) < 1e-6);
}

static void test_compare_shade_depth_recovers_voxels(void **state)
{
	/* id 256: one shade level per voxel of depth; 255 - 250 = 5 voxels, 100 - 97 = 3 */
	const uint8_t ref[3] = { 255, 100, 7 }, img[3] = { 250, 97, 0 };
	struct vox_compare c = { 0 };
	(void)state;

	assert_int_equal(vox_compare_shade_depth(ref, NULL, img, NULL, 3, 1, 256, &c, NULL), 0);
	assert_int_equal(c.depth_pixels, 2);
	assert_true(fabs(c.depth_mean - 4) < 1e-9);
	assert_true(fabs(c.depth_max - 5) < 1e-9);
}

static void test_voxcompare_prints_the_metrics_of_two_pngs(void **state)
{
	char ref[PATH_LEN], img[PATH_LEN], args[3 * PATH_LEN], cmd[4 * PATH_LEN], line[512];
	FILE *f;

	fx_path(state, "ref.png", ref);
	fx_path(state, "img.png", img);
	assert_int_equal(vox_png_write_grey(ref, ref_pix, 4, 2, NULL), 0);
	assert_int_equal(vox_png_write_grey(img, img_pix, 4, 2, NULL), 0);
	snprintf(args, sizeof(args), "%s %s", ref, img);
	program_command(cmd, sizeof(cmd), "voxcompare", args);
	f = popen(cmd, "r");
	assert_non_null(f);
	assert_non_null(fgets(line, sizeof(line), f));
	assert_int_equal(pclose(f), 0);
	assert_non_null(strstr(line, "pixels 6 holes 1 extra 1 psnr 9.79 mean_abs 39.667 max_abs 200 "
				     "within1 33.33%"));

	/* sizes that differ are an error naming both files */
	assert_int_equal(vox_png_write_grey(img, img_pix, 2, 4, NULL), 0);
	snprintf(args, sizeof(args), "%s %s 2>&1", ref, img);
	program_command(cmd, sizeof(cmd), "voxcompare", args);
	f = popen(cmd, "r");
	assert_non_null(f);
	assert_non_null(fgets(line, sizeof(line), f));
	assert_int_not_equal(pclose(f), 0);
	assert_non_null(strstr(line, "sizes differ"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_compare_counts_union_holes_and_errors_exactly),
		cmocka_unit_test(test_compare_masks_count_covered_zero_pixels),
		cmocka_unit_test(test_compare_of_blank_pictures_is_perfect),
		cmocka_unit_test(test_compare_rejects_empty_or_missing_pictures),
		cmocka_unit_test(test_compare_depth_over_pixels_both_cover),
		cmocka_unit_test(test_compare_shade_depth_recovers_voxels),
		cmocka_unit_test_setup_teardown(test_voxcompare_prints_the_metrics_of_two_pngs,
						fx_setup, fx_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
