/* Tests for firmware/common/geometry.c */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/geometry.h"
#include "common/slab.h"

static void assert_matrix(const double r[3][3], const double want[3][3], double tol)
{
	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			if (fabs(r[i][j] - want[i][j]) > tol)
				fail_msg("R[%d][%d] = %.12f, want %.12f", i, j, r[i][j], want[i][j]);
}

static void test_rotation_about_x_by_30_degrees_matches_hand_values(void **state)
{
	double r[3][3];
	const double s = 0.5, c = sqrt(3.0) / 2;
	const double want[3][3] = { { 1, 0, 0 }, { 0, c, -s }, { 0, s, c } };

	(void)state;
	vox_rotation(30, 0, 0, r);
	assert_matrix(r, want, 1e-12);
}

static void test_rotation_quarter_turns_are_exact(void **state)
{
	double r[3][3];
	const double rz90[3][3] = { { 0, -1, 0 }, { 1, 0, 0 }, { 0, 0, 1 } };
	const double ry90rx90[3][3] = { { 0, 1, 0 }, { 0, 0, -1 }, { -1, 0, 0 } };
	const double rx180[3][3] = { { 1, 0, 0 }, { 0, -1, 0 }, { 0, 0, -1 } };
	const double ym90[3][3] = { { 0, 0, -1 }, { 0, 1, 0 }, { 1, 0, 0 } };

	(void)state;
	vox_rotation(0, 0, 90, r);
	assert_matrix(r, rz90, 0);
	vox_rotation(90, 90, 0, r);   /* Ry(90) * Rx(90), worked by hand */
	assert_matrix(r, ry90rx90, 0);
	vox_rotation(180, 0, 0, r);
	assert_matrix(r, rx180, 0);
	vox_rotation(0, -90, 0, r);
	assert_matrix(r, ym90, 0);
	vox_rotation(0, 270, 720, r);
	assert_matrix(r, ym90, 0);
}

static void test_rotation_matches_the_seed_formula(void **state)
{
	const double X = 30, Y = 45, Z = 60, d = M_PI / 180;
	const double sX = sin(X * d), cX = cos(X * d), sY = sin(Y * d), cY = cos(Y * d);
	const double sZ = sin(Z * d), cZ = cos(Z * d);
	/* Seed section 2.1, with its misprint cY*sY*sZ corrected to cX*sY*sZ. */
	const double want[3][3] = {
		{ cY * cZ, sX * sY * cZ - cX * sZ, cX * sY * cZ + sX * sZ },
		{ cY * sZ, sX * sY * sZ + cX * cZ, cX * sY * sZ - sX * cZ },
		{ -sY, sX * cY, cX * cY },
	};
	double r[3][3];

	(void)state;
	vox_rotation(X, Y, Z, r);
	assert_matrix(r, want, 1e-12);
}

static void test_rotated_unit_vectors_are_orthonormal(void **state)
{
	(void)state;
	srand(7);
	for (int n = 0; n < 200; n++) {
		double r[3][3];
		vox_rotation(rand() % 720 - 360 + 0.25, rand() % 720 - 360 + 0.5, rand() % 360 + 0.125, r);
		for (int a = 0; a < 3; a++)
			for (int b = 0; b < 3; b++) {
				double dot = r[0][a] * r[0][b] + r[1][a] * r[1][b] + r[2][a] * r[2][b];
				assert_true(fabs(dot - (a == b)) < 1e-12);
			}
		/* right-handed: det = +1 */
		double det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) -
			     r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0]) +
			     r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
		assert_true(fabs(det - 1) < 1e-12);
	}
}

static void test_view_steps_are_rounded_16_16_of_the_matrix(void **state)
{
	struct vox_view v;
	double r[3][3];

	(void)state;
	srand(11);
	for (int n = 0; n < 200; n++) {
		double ax = rand() % 360 + 0.3, ay = rand() % 360, az = rand() % 360 + 0.7;
		assert_int_equal(vox_view_init(&v, 64, 48, 40, ax, ay, az, 0, NULL), 0);
		vox_rotation(ax, ay, az, r);
		for (int a = 0; a < 3; a++)
			for (int k = 0; k < 3; k++)
				assert_true(fabs(v.step[a][k] - r[k][a] * 65536.0) <= 0.5);
	}
	/* quarter turns: every step exactly 0 or +-1.0 */
	assert_int_equal(vox_view_init(&v, 8, 8, 8, 90, 0, 0, 0, NULL), 0);
	const int32_t want[3][3] = { { 65536, 0, 0 }, { 0, 0, 65536 }, { 0, -65536, 0 } };
	for (int a = 0; a < 3; a++)
		for (int k = 0; k < 3; k++)
			assert_int_equal(v.step[a][k], want[a][k]);
}

static void test_view_puts_the_centre_voxel_on_the_image_centre(void **state)
{
	struct vox_view v;

	(void)state;
	srand(3);
	for (int n = 0; n < 100; n++) {
		uint32_t dx = 1 + rand() % 300, dy = 1 + rand() % 300, dz = 1 + rand() % 300;
		assert_int_equal(vox_view_init(&v, dx, dy, dz, rand() % 360, rand() % 360,
					       rand() % 360, 0, NULL), 0);
		const int64_t c[3] = { dx / 2, dy / 2, dz / 2 };
		const int64_t half[3] = { v.w / 2, v.h / 2, v.id / 2 };
		for (int k = 0; k < 3; k++) {
			int64_t pos = v.origin[k] + c[0] * v.step[0][k] + c[1] * v.step[1][k] +
				      c[2] * v.step[2][k];
			assert_int_equal(pos, half[k] * 65536 + 32768);
		}
	}
}

static void test_image_id_holds_the_volume_at_every_angle(void **state)
{
	struct vox_view v;

	(void)state;
	assert_int_equal(vox_image_id(128, 128, 128), 224);
	assert_int_equal(vox_image_id(1, 1, 1), 2);
	srand(5);
	for (int n = 0; n < 300; n++) {
		uint32_t dx = 1 + rand() % 4096, dy = 1 + rand() % 4096, dz = 1 + rand() % 512;
		assert_int_equal(vox_view_init(&v, dx, dy, dz, rand() % 3600 / 10.0,
					       rand() % 3600 / 10.0, rand() % 3600 / 10.0, 0, NULL), 0);
		assert_int_equal(v.id % 2, 0);
		for (int corner = 0; corner < 8; corner++) {
			int64_t p[3] = { corner & 1 ? dx - 1 : 0, corner & 2 ? dy - 1 : 0,
					 corner & 4 ? dz - 1 : 0 };
			for (int k = 0; k < 3; k++) {
				int64_t pos = v.origin[k] + p[0] * v.step[0][k] + p[1] * v.step[1][k] +
					      p[2] * v.step[2][k];
				assert_true(pos >= 0);
				assert_true((pos >> 16) < (int64_t)v.id);
			}
		}
	}
}

/*
 * The fixed-point drift bound of docs/geometry.md: a voxel's 16.16 position
 * differs from the exact one by at most (|x-cx| + |y-cy| + |z-cz|) * 2^-17
 * pixel, <= 3 * 2048 * 2^-17 = 0.047 pixel for dimensions up to 4096 (each
 * step is rounded to within 2^-17, the centre is exact).  Checked on the
 * corners and random voxels of descriptors up to 4096^3 (nothing allocated),
 * at random, 45-degree, edge-on, negative and past-360 angles.
 */
static void test_fixed_point_drift_stays_within_the_derived_bound(void **state)
{
	static const double special[][3] = { { 45, 45, 45 }, { 0, 89.9999, 0 }, { -30, -400, 725 },
					     { 90, 180, 270 }, { 33.3, 0.001, 359.999 } };
	double worst = 0;
	(void)state;

	srand(17);
	for (int n = 0; n < 400; n++) {
		uint32_t d[3] = { n < 5 ? 4096u : 1u + (uint32_t)rand() % 4096,
				  n < 5 ? 4096u : 1u + (uint32_t)rand() % 4096,
				  n < 5 ? 4096u : 1u + (uint32_t)rand() % 4096 };
		double rot[3], r[3][3];
		struct vox_view v;

		for (int k = 0; k < 3; k++)
			rot[k] = n < 5 ? special[n][k] : (rand() % 7200 - 3600) / 10.0;
		assert_int_equal(vox_view_init(&v, d[0], d[1], d[2], rot[0], rot[1], rot[2], 0, NULL), 0);
		vox_rotation(rot[0], rot[1], rot[2], r);
		for (int s = 0; s < 16; s++) {
			int64_t p[3];
			double dist = 0;

			for (int a = 0; a < 3; a++) {
				p[a] = s < 8 ? ((s >> a) & 1 ? d[a] - 1 : 0) : rand() % d[a];
				dist += fabs((double)(p[a] - d[a] / 2));
			}
			for (int k = 0; k < 3; k++) {
				int64_t pos = v.origin[k] + p[0] * v.step[0][k] + p[1] * v.step[1][k] +
					      p[2] * v.step[2][k];
				uint32_t half = k == 0 ? v.w / 2 : k == 1 ? v.h / 2 : v.id / 2;
				double exact = half + 0.5, err;

				for (int a = 0; a < 3; a++)
					exact += r[k][a] * (double)(p[a] - d[a] / 2);
				err = fabs((double)pos / VOX_FIX_ONE - exact);
				worst = err > worst ? err : worst;
				if (err > dist / 131072.0 + 1e-9 || err > 3 * 2048 / 131072.0)
					fail_msg("%ux%ux%u (%g,%g,%g) voxel (%lld,%lld,%lld) axis %d: drift %.6f",
						 d[0], d[1], d[2], rot[0], rot[1], rot[2], (long long)p[0],
						 (long long)p[1], (long long)p[2], k, err);
			}
		}
	}
	print_message("largest drift seen: %.5f pixel (bound 0.04688)\n", worst);
}

static void test_view_rejects_bad_sizes_and_angles(void **state)
{
	struct vox_view v;
	struct vox_err err = { 0 };

	(void)state;
	assert_int_equal(vox_view_init(&v, 0, 4, 4, 0, 0, 0, 0, &err), -EINVAL);
	assert_int_equal(vox_view_init(&v, 4097, 4, 4, 0, 0, 0, 0, &err), -EINVAL);
	assert_int_equal(vox_view_init(&v, 4, 4, 4, NAN, 0, 0, 0, &err), -EINVAL);
	assert_int_equal(vox_view_init(&v, 4, 4, 4, 0, 0, 0, 1, &err), -EINVAL);
	assert_int_equal(vox_view_init(&v, 4, 4, 4, 0, 0, 0, VOX_IMAGE_MAX + 1, &err), -EINVAL);
	assert_non_null(err.msg[0] ? err.msg : NULL);
	assert_int_equal(vox_view_init(&v, 4, 4, 4, 0, 0, 0, 3, &err), 0);
	assert_int_equal(v.w, 3);
	assert_int_equal(v.id, 10);
}

static void test_mode_names_round_trip(void **state)
{
	(void)state;
	for (int m = 0; m < VOX_MODE_COUNT; m++)
		assert_int_equal(vox_mode_parse(vox_mode_name((enum vox_mode)m)), m);
	assert_int_equal(vox_mode_parse("bogus"), -EINVAL);
	assert_null(vox_mode_name(VOX_MODE_COUNT));
}

static void test_voi_check_names_the_bad_axis(void **state)
{
	struct vox_err err = { 0 };
	struct vox_voi voi = { 0, 4, 2, 2, 0, 4 };

	(void)state;
	assert_int_equal(vox_voi_check(&voi, 4, 4, 4, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "y range"));
	voi = (struct vox_voi){ 0, 5, 0, 4, 0, 4 };
	assert_int_equal(vox_voi_check(&voi, 4, 4, 4, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "x range"));
	voi = vox_voi_all(4, 4, 4);
	assert_int_equal(vox_voi_check(&voi, 4, 4, 4, &err), 0);
}

static void test_slabs_are_contiguous_and_balanced_for_any_depth(void **state)
{
	(void)state;
	for (uint32_t dz = 1; dz <= 70; dz++) {
		for (uint32_t n = 1; n <= dz; n++) {
			uint32_t prev = 0, z0, z1, lo = UINT32_MAX, hi = 0;
			for (uint32_t i = 0; i < n; i++) {
				assert_int_equal(vox_slab_bounds(dz, n, i, &z0, &z1), 0);
				assert_int_equal(z0, prev);
				assert_true(z1 > z0);
				lo = z1 - z0 < lo ? z1 - z0 : lo;
				hi = z1 - z0 > hi ? z1 - z0 : hi;
				prev = z1;
			}
			assert_int_equal(prev, dz);
			assert_true(hi - lo <= 1);
		}
		uint32_t a, b;
		assert_int_equal(vox_slab_bounds(dz, dz + 1, 0, &a, &b), -EINVAL);
		assert_int_equal(vox_slab_bounds(dz, 0, 0, &a, &b), -EINVAL);
		assert_int_equal(vox_slab_bounds(dz, 1, 1, &a, &b), -EINVAL);
	}
}

static void test_view_check_takes_every_view_init_makes_and_refuses_wild_steps(void **state)
{
	struct vox_view v;
	struct vox_err err = { 0 };

	(void)state;
	for (int a = 0; a < 360; a += 7) {
		assert_int_equal(vox_view_init(&v, 64, 48, 32, a, 2 * a, 3 * a, 0, NULL), 0);
		assert_int_equal(vox_view_check(&v, NULL), 0);
	}
	v.step[2][1] = VOX_FIX_ONE + 1;
	assert_int_equal(vox_view_check(&v, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "step[2][1] = 65537 outside -65536..65536"));
	v.step[2][1] = INT32_MIN;
	assert_int_equal(vox_view_check(&v, NULL), -EINVAL);
	v.step[2][1] = 0;
	v.w = VOX_IMAGE_MAX + 1;
	assert_int_equal(vox_view_check(&v, NULL), -EINVAL);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_rotation_about_x_by_30_degrees_matches_hand_values),
		cmocka_unit_test(test_rotation_quarter_turns_are_exact),
		cmocka_unit_test(test_rotation_matches_the_seed_formula),
		cmocka_unit_test(test_rotated_unit_vectors_are_orthonormal),
		cmocka_unit_test(test_view_steps_are_rounded_16_16_of_the_matrix),
		cmocka_unit_test(test_view_puts_the_centre_voxel_on_the_image_centre),
		cmocka_unit_test(test_image_id_holds_the_volume_at_every_angle),
		cmocka_unit_test(test_fixed_point_drift_stays_within_the_derived_bound),
		cmocka_unit_test(test_view_rejects_bad_sizes_and_angles),
		cmocka_unit_test(test_mode_names_round_trip),
		cmocka_unit_test(test_voi_check_names_the_bad_axis),
		cmocka_unit_test(test_slabs_are_contiguous_and_balanced_for_any_depth),
		cmocka_unit_test(test_view_check_takes_every_view_init_makes_and_refuses_wild_steps),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
