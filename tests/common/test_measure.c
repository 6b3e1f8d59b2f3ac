/* test_measure.c - measurements of label sets (common/measure.c) with known answers. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/measure.h"
#include "common/region.h"
#include "support/scene.h"

static const double unit[3] = { 1, 1, 1 };

/* A digitised ball of radius 30 (voxel centres within r), grown from a phantom, then measured. */
static void test_measure_ball_of_radius_30(void **state)
{
	const uint32_t n = 72;
	const double c = 35.5, r = 30;   /* off the lattice: no symmetric ties */
	struct vox_volume *v = scene_volume(n, n, n);
	uint8_t *l = malloc((size_t)n * n * n);
	struct vox_region_params p = { { 36, 36, 36 }, 100, 255, 6, vox_voi_all(n, n, n) };
	struct vox_measure m;
	uint64_t count;
	(void)state;

	memset(v->dst, 20, (size_t)n * n * n);
	for (uint32_t z = 0; z < n; z++)
		for (uint32_t y = 0; y < n; y++)
			for (uint32_t x = 0; x < n; x++)
				if ((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c) <= r * r)
					scene_set(v, x, y, z, 180);
	assert_int_equal(vox_region_grow(v, &p, l, &count, NULL), 0);
	assert_int_equal(vox_measure_label(l, n, n, n, unit, &m, NULL), 0);
	double vol = 4.0 / 3 * M_PI * r * r * r, area = 4 * M_PI * r * r;
	print_message("ball r 30: %llu voxels (%.4f of 4/3 pi r^3), area %.1f (%.4f of 4 pi r^2), "
		      "faces %.1f (%.3fx)\n", (unsigned long long)m.voxels, m.volume / vol, m.area,
		      m.area / area, m.area_faces, m.area_faces / area);
	assert_int_equal(m.voxels, count);
	assert_true(fabs(m.volume / vol - 1) <= 0.01);
	assert_true(fabs(m.area / area - 1) <= 0.05);
	assert_true(m.area_faces / area > 1.4);     /* the face count the estimate corrects */
	for (int a = 0; a < 3; a++) {
		assert_true(fabs(m.centroid[a] - c) < 1e-9);
		assert_int_equal(m.bbox[2 * a], 6);
		assert_int_equal(m.bbox[2 * a + 1], 66);
	}
	/* spacing scales volume by s^3 and area by s^2 */
	const double half[3] = { 0.5, 0.5, 0.5 };
	struct vox_measure h;
	assert_int_equal(vox_measure_label(l, n, n, n, half, &h, NULL), 0);
	assert_true(fabs(h.volume - m.volume / 8) < 1e-6);
	assert_true(fabs(h.area - m.area / 4) < 1e-6);
	free(l);
	vox_volume_free(v);
}

/* A 20^3 cube: exact count, volume, faces, box and centroid; the estimate's plane bias. */
static void test_measure_cube(void **state)
{
	const uint32_t n = 30;
	uint8_t *l = calloc((size_t)n * n * n, 1);
	const double sp[3] = { 0.5, 0.5, 0.5 };
	struct vox_measure m;
	(void)state;

	for (uint32_t z = 4; z < 24; z++)
		for (uint32_t y = 5; y < 25; y++)
			for (uint32_t x = 3; x < 23; x++)
				l[((size_t)z * n + y) * n + x] = 1;
	assert_int_equal(vox_measure_label(l, n, n, n, sp, &m, NULL), 0);
	print_message("cube 20: area %.2f of %.2f (%.4f), faces %.2f\n", m.area, 600.0,
		      m.area / 600, m.area_faces);
	assert_int_equal(m.voxels, 8000);
	assert_true(fabs(m.volume - 1000) < 1e-9);
	assert_true(fabs(m.area_faces - 600) < 1e-9);   /* 6 * 20^2 faces of 0.25 */
	/* the estimate's known bias: axis-parallel planes read 7.3 % low, a small cube's edges more */
	assert_true(m.area / 600 > 0.88 && m.area / 600 < 0.93);
	const uint32_t box[6] = { 3, 23, 5, 25, 4, 24 };
	assert_memory_equal(m.bbox, box, sizeof(box));
	assert_true(fabs(m.centroid[0] - 12.5) < 1e-9);
	assert_true(fabs(m.centroid[1] - 14.5) < 1e-9);
	assert_true(fabs(m.centroid[2] - 13.5) < 1e-9);
	/* a region touching the volume's faces: outside the volume is outside */
	memset(l, 1, (size_t)n * n * n);
	assert_int_equal(vox_measure_label(l, n, n, n, unit, &m, NULL), 0);
	assert_true(fabs(m.area_faces - 6.0 * n * n) < 1e-9);
	free(l);
}

static void test_measure_distance_and_bad_input(void **state)
{
	const double a[3] = { 1, 2, 3 }, b[3] = { 4, 6, 3 }, sp[3] = { 2, 1, 1 };
	const double aniso[3] = { 1, 1, 2 };
	uint8_t l[8] = { 0 };
	struct vox_measure m;
	struct vox_err err = { 0 };
	(void)state;

	assert_true(fabs(vox_measure_distance(a, b, unit) - 5) < 1e-12);
	assert_true(fabs(vox_measure_distance(a, b, sp) - sqrt(36 + 16)) < 1e-12);
	assert_int_equal(vox_measure_label(l, 2, 2, 2, aniso, &m, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "cubic"));
	assert_int_equal(vox_measure_label(l, 2, 2, 2, unit, &m, NULL), 0);
	assert_int_equal(m.voxels, 0);
	assert_true(m.area == 0 && m.volume == 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_measure_ball_of_radius_30),
		cmocka_unit_test(test_measure_cube),
		cmocka_unit_test(test_measure_distance_and_bad_input),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
