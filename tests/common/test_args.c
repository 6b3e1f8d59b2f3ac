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

static void test_arg_double_and_c_notation_name_the_option(void **state)
{
	struct vox_err err = { 0 };
	uint32_t u = 0;
	double g = 0;
	(void)state;

	assert_int_equal(vox_arg_double("gamma", "0.7", 0.01, 100, &g, &err), 0);
	assert_true(g == 0.7);
	assert_int_equal(vox_arg_double("gamma", "1e-3", 0.01, 100, &g, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "--gamma '1e-3': expected a number 0.01..100"));
	assert_int_equal(vox_arg_double("gamma", "2x", 0.01, 100, &g, &err), -EINVAL);
	assert_int_equal(vox_arg_double("gamma", "nan", 0.01, 100, &g, &err), -EINVAL);
	assert_int_equal(vox_arg_double("gamma", "", 0.01, 100, &g, &err), -EINVAL);
	assert_true(g == 0.7);
	assert_int_equal(vox_arg_uint_hex("dst", "0xfffe", 0, 65535, &u, &err), 0);
	assert_int_equal(u, 0xfffe);
	assert_int_equal(vox_arg_uint_hex("dst", "12", 0, 65535, &u, &err), 0);
	assert_int_equal(u, 12);
	assert_int_equal(vox_arg_uint_hex("dst", "0x10000", 0, 65535, &u, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "--dst"));
	assert_int_equal(vox_arg_uint_hex("dst", "-1", 0, 65535, &u, &err), -EINVAL);
}

static void test_arg_scan_uint_stops_at_its_delimiter_only(void **state)
{
	const char *s = "64x48x9:file", *p = s;
	unsigned long v[3];
	(void)state;

	assert_true(vox_arg_scan_uint(&p, 'x', 4096, &v[0]));
	assert_true(vox_arg_scan_uint(&p, 'x', 4096, &v[1]));
	assert_true(vox_arg_scan_uint(&p, ':', 4096, &v[2]));
	assert_true(v[0] == 64 && v[1] == 48 && v[2] == 9);
	assert_string_equal(p, "file");
	p = "12";
	assert_true(vox_arg_scan_uint(&p, '\0', 100, &v[0]));
	assert_int_equal(*p, '\0');
	p = s;
	assert_false(vox_arg_scan_uint(&p, ':', 4096, &v[0]));   /* 'x' comes first */
	assert_ptr_equal(p, s);
	p = "5000x";
	assert_false(vox_arg_scan_uint(&p, 'x', 4096, &v[0]));
	p = "-3x";
	assert_false(vox_arg_scan_uint(&p, 'x', 4096, &v[0]));
}

static void test_arg_common_options_are_one_handler(void **state)
{
	static const int codes[] = { VOX_ARG_CLUSTER, VOX_ARG_CLUSTER_FILE, VOX_ARG_NODES, VOX_ARG_VERSION,
				     VOX_ARG_HELP, 'h' };
	static const struct option table[] = { VOX_ARG_COMMON_OPTIONS, { NULL, 0, NULL, 0 } };
	struct vox_arg_common a = { 0 };
	struct vox_err err = { 0 };
	(void)state;

	for (size_t i = 0; i < sizeof(codes) / sizeof(codes[0]); i++)
		assert_true(vox_arg_is_common(codes[i]));
	assert_false(vox_arg_is_common('o'));
	assert_false(vox_arg_is_common(256));
	assert_string_equal(table[0].name, "cluster");
	assert_string_equal(table[1].name, "cluster-file");
	assert_string_equal(table[4].name, "help");
	assert_int_equal(vox_arg_common(VOX_ARG_CLUSTER_FILE, "boards.conf", &a, &err), 0);
	assert_string_equal(a.cluster, "file:boards.conf");
	assert_int_equal(vox_arg_common(VOX_ARG_CLUSTER, "2x2,tcp,tree", &a, &err), 0);
	assert_string_equal(a.cluster, "2x2,tcp,tree");
	assert_int_equal(vox_arg_common(VOX_ARG_NODES, "3", &a, &err), 0);
	assert_string_equal(a.cluster, "1x3,pair,pipeline");
	assert_ptr_equal(a.cluster, a.spec);
	assert_int_equal(vox_arg_common(VOX_ARG_NODES, "0", &a, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "--nodes '0'"));
	assert_int_equal(vox_arg_common(VOX_ARG_NODES, "257", &a, &err), -EINVAL);
	assert_string_equal(a.cluster, "1x3,pair,pipeline");
	assert_false(a.help || a.version);
	assert_int_equal(vox_arg_common('h', NULL, &a, &err), 0);
	assert_int_equal(vox_arg_common(VOX_ARG_VERSION, NULL, &a, &err), 0);
	assert_true(a.help && a.version);
	assert_int_equal(vox_arg_common('o', "x", &a, &err), -EINVAL);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_arg_uint_takes_whole_numbers_in_range_only),
		cmocka_unit_test(test_arg_triple_and_voi_name_the_option),
		cmocka_unit_test(test_arg_double_and_c_notation_name_the_option),
		cmocka_unit_test(test_arg_scan_uint_stops_at_its_delimiter_only),
		cmocka_unit_test(test_arg_common_options_are_one_handler),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
