/*
 * test_window.c - values to 8-bit voxels (window.c): the automatic
 * percentile window on 16-bit, 12-bit-in-16, signed, scaled and float
 * samples, a given window, and the parser.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "common/alloc.h"
#include "common/grid.h"
#include "common/window.h"

/* A 1000-sample grid of @t holding value (i - 100) * @step + @base at sample i. */
static void make_grid(struct vox_grid *g, enum vox_sample t, double base, double step)
{
	struct vox_err err = { 0 };

	vox_grid_init(g);
	assert_int_equal(vox_grid_alloc(g, 10, 10, 10, t, "g", &err), 0);
	for (size_t i = 0; i < 1000; i++) {
		double v = base + ((double)i - 100) * step;
		union { uint16_t u16; int16_t i16; float f32; uint8_t u8; } u;

		switch (t) {
		case VOX_SAMPLE_U16: u.u16 = (uint16_t)v; break;
		case VOX_SAMPLE_I16: u.i16 = (int16_t)v; break;
		case VOX_SAMPLE_F32: u.f32 = (float)v; break;
		default: u.u8 = (uint8_t)v; break;
		}
		memcpy((uint8_t *)g->data + i * vox_sample_size(t), &u, vox_sample_size(t));
	}
}

static void test_window_auto_takes_the_half_percent_tails_off(void **state)
{
	struct vox_window w;
	struct vox_err err = { 0 };
	struct vox_grid g;
	uint8_t out[1000];

	(void)state;
	/* 12 bits in 16: values 100..4096 in steps of 4, rank 0..999 */
	make_grid(&g, VOX_SAMPLE_U16, 500, 4);
	assert_false(vox_window_identity(&g));
	assert_int_equal(vox_window_auto(&g, &w, &err), 0);
	assert_true(w.automatic);
	/* rank floor(0.005 * 999) = 4 and ceil(0.995 * 999) = 995 */
	assert_float_equal(w.lo, 500 + (4 - 100) * 4, 1e-9);
	assert_float_equal(w.hi, 500 + (995 - 100) * 4, 1e-9);
	vox_window_apply(&g, &w, out);
	assert_int_equal(out[0], 0);
	assert_int_equal(out[4], 0);
	assert_int_equal(out[995], 255);
	assert_int_equal(out[999], 255);
	assert_int_equal(out[500], (int)lround((500.0 - 4) / (995 - 4) * 255));
	vox_grid_release(&g);

	/* signed, with a NIfTI slope and intercept: the window is in scaled values */
	make_grid(&g, VOX_SAMPLE_I16, -100, 3);
	g.slope = 0.5;
	g.inter = 7;
	assert_int_equal(vox_window_auto(&g, &w, &err), 0);
	assert_float_equal(w.lo, 0.5 * (-100 + (4 - 100) * 3) + 7, 1e-9);
	assert_float_equal(w.hi, 0.5 * (-100 + (995 - 100) * 3) + 7, 1e-9);
	/* a negative slope turns the order round */
	g.slope = -1;
	g.inter = 0;
	assert_int_equal(vox_window_auto(&g, &w, &err), 0);
	assert_true(w.lo < w.hi);
	vox_window_apply(&g, &w, out);
	assert_int_equal(out[0], 255);
	assert_int_equal(out[999], 0);
	vox_grid_release(&g);
}

static void test_window_auto_on_float_samples_skips_nan_and_is_fine_grained(void **state)
{
	struct vox_window w;
	struct vox_err err = { 0 };
	struct vox_grid g;
	float nan = NAN;
	uint8_t out[1000];

	(void)state;
	make_grid(&g, VOX_SAMPLE_F32, 0, 0.001);
	memcpy((float *)g.data + 500, &nan, sizeof(nan));
	assert_int_equal(vox_window_auto(&g, &w, &err), 0);
	/* 999 finite values; the bins are 1/65536 of the range wide */
	assert_float_equal(w.lo, (4 - 100) * 0.001, 0.001 / 50);
	assert_float_equal(w.hi, (995 - 100) * 0.001, 0.001 / 10);
	vox_window_apply(&g, &w, out);
	assert_int_equal(out[500], 0);
	vox_grid_release(&g);
	/* one value everywhere: a window one wide above it */
	make_grid(&g, VOX_SAMPLE_F32, 5, 0);
	assert_int_equal(vox_window_auto(&g, &w, &err), 0);
	assert_float_equal(w.lo, 5, 1e-9);
	assert_float_equal(w.hi, 6, 1e-9);
	vox_grid_release(&g);
	/* no finite value at all */
	make_grid(&g, VOX_SAMPLE_F32, NAN, 0);
	assert_int_equal(vox_window_auto(&g, &w, &err), -EINVAL);
	vox_grid_release(&g);
	/* out of memory for the count */
	make_grid(&g, VOX_SAMPLE_F32, 1, 1);
	vox_alloc_fail_after(1);
	assert_int_equal(vox_window_auto(&g, &w, &err), -ENOMEM);
	vox_alloc_fail_after(0);
	vox_grid_release(&g);
}

static void test_window_given_and_identity(void **state)
{
	struct vox_window w;
	struct vox_err err = { 0 };
	struct vox_grid g;
	uint8_t out[1000];

	(void)state;
	make_grid(&g, VOX_SAMPLE_U8, 100, 0.1);
	assert_true(vox_window_identity(&g));
	g.slope = 2;
	assert_false(vox_window_identity(&g));
	g.slope = 1;
	assert_int_equal(vox_window_parse("window", "90:110", &w, &err), 0);
	assert_false(w.automatic);
	vox_window_apply(&g, &w, out);
	assert_int_equal(out[0], 0);       /* 90 */
	assert_int_equal(out[100], 128);   /* 100: (10 / 20) * 255 = 127.5, rounded up */
	assert_int_equal(out[200], 255);   /* 110 */
	vox_grid_release(&g);
	assert_int_equal(vox_window_parse("window", "-1.5e3:2e3", &w, &err), 0);
	assert_float_equal(w.lo, -1500, 0);
	assert_int_equal(vox_window_parse("window", "5:5", &w, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "below"));
	assert_int_equal(vox_window_parse("window", "5", &w, &err), -EINVAL);
	assert_int_equal(vox_window_parse("window", "a:b", &w, &err), -EINVAL);
	assert_int_equal(vox_window_parse("window", "1:2x", &w, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "--window '1:2x'"));
	assert_int_equal(vox_window_parse("window", "1:inf", &w, &err), -EINVAL);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_window_auto_takes_the_half_percent_tails_off),
		cmocka_unit_test(test_window_auto_on_float_samples_skips_nan_and_is_fine_grained),
		cmocka_unit_test(test_window_given_and_identity),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
