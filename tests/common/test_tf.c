/*
 * test_tf.c - firmware/common/tf.c: ramps and table files turned into
 * transfer functions, bad ones refused naming the line and field, and the
 * per-sample opacities of a ray.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "common/tf.h"
#include "support/fixture.h"

static void test_ramp_rises_from_lo_to_hi_and_holds(void **state)
{
	struct vox_tf tf;
	(void)state;

	assert_int_equal(vox_tf_parse("ramp:40:140", &tf, NULL), 0);
	assert_false(tf.colour);
	assert_int_equal(tf.a[0], 0);
	assert_int_equal(tf.a[40], 0);
	assert_int_equal(tf.a[90], 128);    /* half way: 127.5 rounds up */
	assert_int_equal(tf.a[140], 255);
	assert_int_equal(tf.a[255], 255);
	for (unsigned v = 0; v < 256; v++) {
		assert_int_equal(tf.r[v], v);
		assert_int_equal(tf.g[v], v);
		assert_int_equal(tf.b[v], v);
		if (v)
			assert_true(tf.a[v] >= tf.a[v - 1]);
	}
	assert_int_equal(vox_tf_parse("ramp:0:255:0.2", &tf, NULL), 0);
	assert_int_equal(tf.a[255], 51);
	assert_false(tf.colour);
	assert_int_equal(vox_tf_parse("ramp:10:20:0.5:ff8000", &tf, NULL), 0);
	assert_true(tf.colour);
	assert_int_equal(tf.a[20], 128);
	assert_int_equal(tf.r[255], 255);
	assert_int_equal(tf.g[255], 128);
	assert_int_equal(tf.b[255], 0);
	assert_int_equal(tf.g[100], 50);    /* 128 * 100 / 255 = 50.2 */
	assert_int_equal(vox_tf_parse("ramp:10:20:FF8000", &tf, NULL), 0);
	assert_true(tf.colour);
	assert_int_equal(tf.a[20], 255);
	/* a grey tint is a grey function */
	assert_int_equal(vox_tf_parse("ramp:10:20:808080", &tf, NULL), 0);
	assert_false(tf.colour);
}

static void test_bad_ramps_are_refused_by_name(void **state)
{
	static const char *const bad[] = {
		"ramp:", "ramp:10", "ramp:20:10", "ramp:10:10", "ramp:10:300", "ramp:x:20",
		"ramp:10:20:", "ramp:10:20:1.5", "ramp:10:20:-0.1", "ramp:10:20:0.5:ff80",
		"ramp:10:20:0.5:ff8000:1", "ramp:10:20:ff8000:0.5", "ramp:10:20:0.5:0.5",
		"ramp:10:20:gg0000",
	};
	struct vox_tf tf, before;
	(void)state;

	memset(&tf, 0x5a, sizeof(tf));
	before = tf;
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		struct vox_err err = { 0 };

		if (vox_tf_parse(bad[i], &tf, &err) != -EINVAL)
			fail_msg("'%s' accepted", bad[i]);
		assert_non_null(strstr(err.msg, bad[i]));
		assert_memory_equal(&tf, &before, sizeof(tf));
	}
}

static void test_tables_interpolate_between_points_and_hold_outside(void **state)
{
	struct vox_tf tf;
	(void)state;

	assert_int_equal(vox_tf_parse_text("t", "# bone\n\n50 0 0\n150 200 100  # half\n"
					   "250 255 255\n", &tf, NULL), 0);
	assert_false(tf.colour);
	assert_int_equal(tf.a[0], 0);
	assert_int_equal(tf.a[50], 0);
	assert_int_equal(tf.r[100], 100);
	assert_int_equal(tf.a[100], 50);
	assert_int_equal(tf.r[125], 150);
	assert_int_equal(tf.a[150], 100);
	assert_int_equal(tf.a[200], 178);   /* 100 + 155 / 2 = 177.5 */
	assert_int_equal(tf.r[255], 255);
	assert_int_equal(tf.a[255], 255);

	assert_int_equal(vox_tf_parse_text("t", "0 0 0 0 0\r\n100 255 0 0 100\r\n200 0 0 255 200",
					   &tf, NULL), 0);
	assert_true(tf.colour);
	assert_int_equal(tf.r[50], 128);
	assert_int_equal(tf.b[50], 0);
	assert_int_equal(tf.r[150], 128);
	assert_int_equal(tf.b[150], 128);
	assert_int_equal(tf.a[150], 150);
	assert_int_equal(tf.b[222], 255);
	/* one point: that colour and opacity for every value */
	assert_int_equal(vox_tf_parse_text("t", "7 9 11\n", &tf, NULL), 0);
	assert_int_equal(tf.r[0], 9);
	assert_int_equal(tf.a[255], 11);
}

static void test_bad_tables_are_refused_naming_line_and_field(void **state)
{
	static const struct {
		const char *text, *want;
	} bad[] = {
		{ "", "t: no control points" },
		{ "# nothing\n\n", "t: no control points" },
		{ "10 20\n", "t:1: field 3:" },
		{ "10 20 30 40\n", "t:1: field 5:" },
		{ "10 20 30 40 50 60\n", "t:1: field 6:" },
		{ "10 20 30\n5 1 1\n", "t:2: field 1: value 5 not above" },
		{ "10 20 30\n10 1 1\n", "t:2: field 1: value 10 not above" },
		{ "10 20 30\n20 1 2 3 4\n", "t:2: field 4: 5 fields after lines of 3" },
		{ "10 20 30\n\n20 1 256\n", "t:3: field 3: expected a whole number" },
		{ "10 20 x\n", "t:1: field 3: expected a whole number" },
		{ "10 20 3.5\n", "t:1: field 3: expected a whole number" },
		{ "10 -2 3\n", "t:1: field 2: expected a whole number" },
		{ "10 20 99999999999999999999\n", "t:1: field 3: expected a whole number" },
	};
	struct vox_tf tf, before;
	(void)state;

	memset(&tf, 0x33, sizeof(tf));
	before = tf;
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		struct vox_err err = { 0 };

		if (vox_tf_parse_text("t", bad[i].text, &tf, &err) != -EINVAL)
			fail_msg("'%s' accepted", bad[i].text);
		if (!strstr(err.msg, bad[i].want))
			fail_msg("'%s': message '%s', want '%s'", bad[i].text, err.msg, bad[i].want);
		assert_memory_equal(&tf, &before, sizeof(tf));
	}
}

static void test_table_files_are_read_and_bad_ones_named(void **state)
{
	char path[PATH_LEN], bin[PATH_LEN], big[PATH_LEN];
	static char huge[VOX_TF_FILE_MAX + 2];
	struct vox_err err = { 0 };
	struct vox_tf tf;
	const char text[] = "0 0 0\n255 255 255\n";

	fx_path(state, "grey.tf", path);
	fx_write_file(path, text, strlen(text));
	assert_int_equal(vox_tf_parse(path, &tf, &err), 0);
	assert_int_equal(tf.a[77], 77);
	assert_false(tf.colour);

	fx_path(state, "bin.tf", bin);
	fx_write_file(bin, "0 0\0 0\n", 7);
	assert_int_equal(vox_tf_parse(bin, &tf, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "bin.tf"));

	fx_path(state, "big.tf", big);
	memset(huge, '\n', sizeof(huge));
	fx_write_file(big, huge, sizeof(huge));
	assert_int_equal(vox_tf_parse(big, &tf, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "at most"));

	fx_path(state, "missing.tf", path);
	assert_int_equal(vox_tf_parse(path, &tf, &err), -ENOENT);
	assert_non_null(strstr(err.msg, "missing.tf"));
}

static void test_samples_of_a_voxel_are_as_opaque_as_its_entry(void **state)
{
	struct vox_tf tf;
	struct vox_tf_samples s;
	(void)state;

	assert_int_equal(vox_tf_parse("ramp:0:255:0.9:ff8000", &tf, NULL), 0);
	for (uint32_t rate = 1; rate <= 64; rate *= 2) {
		vox_tf_samples(&tf, rate, &s);
		for (unsigned v = 0; v < 256; v += 15) {
			double a = tf.a[v] / 255.0, t = pow(1 - s.a[v], rate);

			assert_true(fabs((1 - t) - a) < 1e-5);
			assert_true(fabs(s.c[0][v] - tf.r[v] / 255.0 * s.a[v]) < 1e-6);
			assert_true(fabs(s.c[1][v] - tf.g[v] / 255.0 * s.a[v]) < 1e-6);
			assert_true(s.c[2][v] == 0);
		}
	}
	tf.a[200] = 255;
	vox_tf_samples(&tf, 8, &s);
	assert_true(s.a[200] == 1.0f);
	assert_true(vox_tf_clear(&tf, 0, 0));
	assert_false(vox_tf_clear(&tf, 0, 1));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_ramp_rises_from_lo_to_hi_and_holds),
		cmocka_unit_test(test_bad_ramps_are_refused_by_name),
		cmocka_unit_test(test_tables_interpolate_between_points_and_hold_outside),
		cmocka_unit_test(test_bad_tables_are_refused_naming_line_and_field),
		cmocka_unit_test_setup_teardown(test_table_files_are_read_and_bad_ones_named,
						fx_setup, fx_teardown),
		cmocka_unit_test(test_samples_of_a_voxel_are_as_opaque_as_its_entry),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
