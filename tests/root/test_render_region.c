/*
 * test_render_region.c - voxrender --seed/--range/--connect/--distance: the
 * measurements printed are those of common/region.c and measure.c on the
 * loaded volume, and only the region is rendered.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/dataset.h"
#include "common/measure.h"
#include "common/region.h"
#include "root/render_cli.h"
#include "support/args.h"
#include "support/fixture.h"

#define LINE_LEN 4096

/* Run "voxrender LINE", its standard output into @text. */
static int voxrender(const char *line, char *text, size_t len, struct vox_err *err)
{
	struct vox_render_cli cli;
	char *argv[48];
	int argc = args_split("voxrender", line, argv, 48);
	FILE *out = tmpfile();
	int ret;
	size_t n;

	assert_non_null(out);
	ret = vox_render_cli_parse(argc, argv, &cli, err);
	if (ret == 0)
		ret = vox_render_cli_run(&cli, out, err);
	rewind(out);
	n = fread(text, 1, len - 1, out);
	text[n] = '\0';
	fclose(out);
	return ret;
}

static void test_voxrender_seed_prints_the_regions_measurements(void **state)
{
	char png[LINE_LEN], line[2 * LINE_LEN], text[LINE_LEN], want[512];
	struct vox_volume *v = NULL;
	struct vox_err err = { 0 };
	struct vox_region_params p;
	struct vox_measure m;
	uint64_t count;
	uint8_t *l;

	fx_path(state, "region.png", png);
	snprintf(line, sizeof(line), "phantom:head --seed 64,64,64 --range 60:200 --connect 26 "
		 "--distance 0,0,0:3,4,12 -o %s", png);
	if (voxrender(line, text, sizeof(text), &err))
		fail_msg("voxrender %s: %s", line, err.msg);
	/* the same, computed here */
	assert_int_equal(vox_dataset_load("phantom:head", &v, NULL), 0);
	l = malloc((size_t)v->dx * v->dy * v->dz);
	p = (struct vox_region_params){ { 64, 64, 64 }, 60, 200, 26,
					vox_voi_all(v->dx, v->dy, v->dz) };
	assert_int_equal(vox_region_grow(v, &p, l, &count, NULL), 0);
	assert_true(count > 1000);
	assert_int_equal(vox_measure_label(l, v->dx, v->dy, v->dz, v->spacing, &m, NULL), 0);
	assert_true(vox_measure_format(&m, v->unit, want, sizeof(want)) > 0);
	print_message("%s", text);
	assert_non_null(strstr(text, want));
	assert_non_null(strstr(text, "distance: 13 "));
	free(l);
	vox_volume_free(v);
}

static void test_voxrender_region_options_refuse_bad_values(void **state)
{
	static const char *const bad[][2] = {
		{ "phantom:head -o x.png --seed 1,2", "--seed" },
		{ "phantom:head -o x.png --seed 1.5,2,3", "whole voxel" },
		{ "phantom:head -o x.png --seed 1,2,3 --range 9:3", "LO above HI" },
		{ "phantom:head -o x.png --seed 1,2,3 --connect 8", "6 or 26" },
		{ "phantom:head -o x.png --distance 1,2,3", "X,Y,Z:X,Y,Z" },
	};
	struct vox_render_cli cli;
	(void)state;

	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		struct vox_err err = { 0 };
		char *argv[48];
		int argc = args_split("voxrender", bad[i][0], argv, 48);

		assert_int_equal(vox_render_cli_parse(argc, argv, &cli, &err), -EINVAL);
		if (!strstr(err.msg, bad[i][1]))
			fail_msg("%s: '%s' does not say '%s'", bad[i][0], err.msg, bad[i][1]);
	}
}

static void test_voxrender_seed_outside_the_volume_fails_by_name(void **state)
{
	char png[LINE_LEN], line[2 * LINE_LEN], text[LINE_LEN];
	struct vox_err err = { 0 };

	fx_path(state, "x.png", png);
	snprintf(line, sizeof(line), "phantom:head --seed 500,1,1 -o %s", png);
	assert_int_equal(voxrender(line, text, sizeof(text), &err), -EINVAL);
	assert_non_null(strstr(err.msg, "seed"));
}

/* --upper U: the picture of the volume whose voxels above U are 0, and mip never shows above U. */
static void test_voxrender_upper_bound_makes_voxels_above_it_transparent(void **state)
{
	char a[LINE_LEN], line[2 * LINE_LEN], text[LINE_LEN];
	struct vox_err err = { 0 };
	size_t n;
	uint8_t *pix;
	unsigned above = 0, drawn = 0;

	fx_path(state, "upper.raw", a);
	snprintf(line, sizeof(line), "phantom:head --mode mip --threshold 40 --upper 120 --raw -o %s",
		 a);
	if (voxrender(line, text, sizeof(text), &err))
		fail_msg("voxrender %s: %s", line, err.msg);
	pix = fx_read_file(a, &n);
	for (size_t i = 0; i < n; i++) {
		above += pix[i] > 120;
		drawn += pix[i] > 40;
	}
	assert_int_equal(above, 0);
	assert_true(drawn > 1000);
	free(pix);
	snprintf(line, sizeof(line), "phantom:head --threshold 40 --upper 40 -o %s", a);
	assert_int_equal(voxrender(line, text, sizeof(text), &err), -EINVAL);
	assert_non_null(strstr(err.msg, "--upper"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_voxrender_seed_prints_the_regions_measurements,
						fx_setup, fx_teardown),
		cmocka_unit_test(test_voxrender_region_options_refuse_bad_values),
		cmocka_unit_test_setup_teardown(test_voxrender_seed_outside_the_volume_fails_by_name,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(
			test_voxrender_upper_bound_makes_voxels_above_it_transparent, fx_setup,
			fx_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
