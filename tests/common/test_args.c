/* Tests for firmware/common/args.c */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <string.h>

#include "common/args.h"

static void test_arg_uint_takes_whole_numbers_in_range_only(void **state)
{
	static const char *const bad[] = { "", "-1", "+3", "3x", "x", " 3", "256", "1e2",
					   "99999999999999999999" };
	struct vox_err err = { 0 };
	uint32_t v = 7;
	(void)state;

	assert_int_equal(vox_arg_uint("threshold", "0", 0, 255, &v, &err), 0);
	assert_int_equal(v, 0);
	assert_int_equal(vox_arg_uint("threshold", "255", 0, 255, &v, &err), 0);
	assert_int_equal(v, 255);
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		v = 7;
		assert_int_equal(vox_arg_uint("threshold", bad[i], 0, 255, &v, &err), -EINVAL);
		assert_int_equal(v, 7);
		assert_non_null(strstr(err.msg, "--threshold"));
		assert_non_null(strstr(err.msg, "0..255"));
	}
	assert_int_equal(vox_arg_uint("slabs", "0", 1, 10, &v, &err), -EINVAL);
}

static void test_arg_triple_and_voi_name_the_option(void **state)
{
	struct vox_err err = { 0 };
	struct vox_voi voi;
	double r[3];
	(void)state;

	assert_int_equal(vox_arg_triple("rot", "10,-20.5,3e1", r, &err), 0);
	assert_true(r[0] == 10 && r[1] == -20.5 && r[2] == 30);
	assert_int_equal(vox_arg_triple("rot", "1,2", r, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "--rot '1,2'"));
	assert_int_equal(vox_arg_triple("rot", "1,2,inf", r, &err), -EINVAL);
	assert_int_equal(vox_arg_voi("voi", "1:5,2:6,0:3", &voi, &err), 0);
	assert_int_equal(voi.x0, 1);
	assert_int_equal(voi.y1, 6);
	assert_int_equal(voi.z1, 3);
	assert_int_equal(vox_arg_voi("voi", "1:5,2:6", &voi, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "--voi"));
	assert_int_equal(vox_arg_voi("voi", "1:5,2:6,0:4097", &voi, &err), -EINVAL);
	assert_int_equal(vox_arg_voi("voi", "1:5,-2:6,0:3", &voi, &err), -EINVAL);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_arg_uint_takes_whole_numbers_in_range_only),
		cmocka_unit_test(test_arg_triple_and_voi_name_the_option),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
