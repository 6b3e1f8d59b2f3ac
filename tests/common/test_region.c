/* test_region.c - region growing (common/region.c) on phantoms of known shape. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "common/region.h"
#include "support/scene.h"

/* A ball of value @v, radius @r, centred at (cx, cy, cz) (voxel centres within r). */
static void ball(struct vox_volume *vol, double cx, double cy, double cz, double r, uint8_t v)
{
	for (uint32_t z = 0; z < vol->dz; z++)
		for (uint32_t y = 0; y < vol->dy; y++)
			for (uint32_t x = 0; x < vol->dx; x++)
				if ((x - cx) * (x - cx) + (y - cy) * (y - cy) + (z - cz) * (z - cz) <= r * r)
					scene_set(vol, x, y, z, v);
}

static struct vox_region_params region(const struct vox_volume *v, uint32_t x, uint32_t y,
				       uint32_t z, uint8_t lo, uint8_t hi, unsigned conn)
{
	struct vox_region_params p = { { x, y, z }, lo, hi, conn,
				       vox_voi_all(v->dx, v->dy, v->dz) };

	return p;
}

static uint64_t label_count(const uint8_t *l, size_t n)
{
	uint64_t c = 0;

	for (size_t i = 0; i < n; i++)
		c += l[i] != 0;
	return c;
}

/* Two touching balls of 100 and 200: bounds that take only 200 split them, wider ones join them. */
static void test_region_two_touching_balls_split_by_bounds(void **state)
{
	struct vox_volume *v = scene_volume(64, 40, 40);
	size_t n = (size_t)64 * 40 * 40;
	uint8_t *l = malloc(n);
	struct vox_region_params p;
	uint64_t count, a, b;
	(void)state;

	memset(v->dst, 10, n);
	ball(v, 18, 20, 20, 12, 100);
	ball(v, 43, 20, 20, 12, 200);   /* A ends at x = 30, B starts at 31: one face touches */
	p = region(v, 43, 20, 20, 150, 255, 6);
	assert_int_equal(vox_region_grow(v, &p, l, &count, NULL), 0);
	b = count;
	assert_int_equal(count, label_count(l, n));
	assert_false(l[20 * 64 * 40 + 20 * 64 + 18]);  /* the other ball's centre */
	assert_true(l[20 * 64 * 40 + 20 * 64 + 43]);
	p = region(v, 18, 20, 20, 50, 150, 6);
	assert_int_equal(vox_region_grow(v, &p, l, &count, NULL), 0);
	a = count;
	assert_false(l[20 * 64 * 40 + 20 * 64 + 43]);
	assert_int_equal(a, b);                         /* the same ball, shifted */
	p = region(v, 18, 20, 20, 50, 255, 6);
	assert_int_equal(vox_region_grow(v, &p, l, &count, NULL), 0);
	assert_int_equal(count, a + b);                 /* touching: one region */
	/* the seed's own value outside the range: an empty region */
	p = region(v, 0, 0, 0, 50, 255, 6);
	assert_int_equal(vox_region_grow(v, &p, l, &count, NULL), 0);
	assert_int_equal(count, 0);
	assert_int_equal(label_count(l, n), 0);
	free(l);
	vox_volume_free(v);
}

/* Cubes meeting at one corner: 6-connected they are two regions, 26-connected one. */
static void test_region_connectivity_6_and_26(void **state)
{
	struct vox_volume *v = scene_volume(20, 20, 20);
	size_t n = 20 * 20 * 20;
	uint8_t *l = malloc(n);
	struct vox_region_params p;
	uint64_t count;
	(void)state;

	memset(v->dst, 0, n);
	for (uint32_t z = 0; z < 5; z++)
		for (uint32_t y = 0; y < 5; y++)
			for (uint32_t x = 0; x < 5; x++) {
				scene_set(v, 2 + x, 2 + y, 2 + z, 90);
				scene_set(v, 7 + x, 7 + y, 7 + z, 90);
			}
	p = region(v, 3, 3, 3, 50, 255, 6);
	assert_int_equal(vox_region_grow(v, &p, l, &count, NULL), 0);
	assert_int_equal(count, 125);
	p.connectivity = 26;
	assert_int_equal(vox_region_grow(v, &p, l, &count, NULL), 0);
	assert_int_equal(count, 250);
	/* a VOI that ends before the second cube keeps the region in */
	p.voi.x1 = 7;
	assert_int_equal(vox_region_grow(v, &p, l, &count, NULL), 0);
	assert_int_equal(count, 125);
	free(l);
	vox_volume_free(v);
}

/* A spiral-ish maze: a region that turns back on itself in every axis is found whole. */
static void test_region_follows_a_winding_path(void **state)
{
	struct vox_volume *v = scene_volume(30, 30, 30);
	size_t n = 30 * 30 * 30;
	uint8_t *l = malloc(n);
	struct vox_region_params p;
	uint64_t count, want = 0;
	unsigned seed = 7;
	(void)state;

	/* random blobs and the flood fill's answer against a plain breadth-first search */
	memset(v->dst, 0, n);
	for (size_t i = 0; i < n; i++)
		v->dst[i] = (uint8_t)(rand_r(&seed) % 100 < 55 ? 200 : 0);
	v->dst[15 * 900 + 15 * 30 + 15] = 200;
	uint32_t *q = malloc(n * sizeof(*q));
	uint8_t *seen = calloc(n, 1);
	size_t head = 0, tail = 0;
	q[tail++] = 15 * 900 + 15 * 30 + 15;
	seen[q[0]] = 1;
	while (head < tail) {
		uint32_t i = q[head++], x = i % 30, y = i / 30 % 30, z = i / 900;
		const int d[6][3] = { { 1, 0, 0 }, { -1, 0, 0 }, { 0, 1, 0 }, { 0, -1, 0 },
				      { 0, 0, 1 }, { 0, 0, -1 } };

		want++;
		for (int k = 0; k < 6; k++) {
			int64_t a = (int64_t)x + d[k][0], b = (int64_t)y + d[k][1], c = (int64_t)z + d[k][2];
			if (a < 0 || b < 0 || c < 0 || a >= 30 || b >= 30 || c >= 30)
				continue;
			uint32_t j = (uint32_t)(c * 900 + b * 30 + a);
			if (!seen[j] && v->dst[j] >= 150) {
				seen[j] = 1;
				q[tail++] = j;
			}
		}
	}
	p = region(v, 15, 15, 15, 150, 255, 6);
	assert_int_equal(vox_region_grow(v, &p, l, &count, NULL), 0);
	assert_int_equal(count, want);
	for (size_t i = 0; i < n; i++)
		assert_int_equal(l[i] != 0, seen[i]);
	assert_true(want > 1000);
	free(q);
	free(seen);
	free(l);
	vox_volume_free(v);
}

static void test_region_rejects_bad_requests_by_name(void **state)
{
	struct vox_volume *v = scene_volume(8, 8, 8);
	uint8_t l[512];
	struct vox_region_params p = region(v, 8, 0, 0, 1, 2, 6);
	struct vox_err err = { 0 };
	uint64_t count;
	uint8_t lo, hi;
	(void)state;

	assert_int_equal(vox_region_grow(v, &p, l, &count, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "seed"));
	p = region(v, 1, 1, 1, 9, 2, 6);
	assert_int_equal(vox_region_grow(v, &p, l, &count, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "range"));
	p = region(v, 1, 1, 1, 1, 2, 8);
	assert_int_equal(vox_region_grow(v, &p, l, &count, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "connectivity"));
	assert_int_equal(vox_region_parse_range("range", "10:200", &lo, &hi, &err), 0);
	assert_int_equal(lo, 10);
	assert_int_equal(hi, 200);
	assert_int_equal(vox_region_parse_range("range", "200:10", &lo, &hi, &err), -EINVAL);
	assert_int_equal(vox_region_parse_range("range", "10", &lo, &hi, &err), -EINVAL);
	assert_int_equal(vox_region_parse_range("range", "1:256", &lo, &hi, &err), -EINVAL);
	vox_volume_free(v);
}

/* Out of memory for the front: -ENOMEM, no leak (ASan), the label set cleared. */
static void test_region_fails_cleanly_without_memory(void **state)
{
	struct vox_volume *v = scene_volume(16, 16, 16);
	uint8_t l[4096];
	struct vox_region_params p = region(v, 1, 1, 1, 0, 255, 26);
	uint64_t count = 5;
	(void)state;

	vox_alloc_fail_after(1);
	assert_int_equal(vox_region_grow(v, &p, l, &count, NULL), -ENOMEM);
	vox_alloc_fail_after(0);
	assert_int_equal(count, 0);
	assert_int_equal(vox_region_grow(v, &p, l, &count, NULL), 0);
	assert_int_equal(count, 4096);
	vox_volume_free(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_region_two_touching_balls_split_by_bounds),
		cmocka_unit_test(test_region_connectivity_6_and_26),
		cmocka_unit_test(test_region_follows_a_winding_path),
		cmocka_unit_test(test_region_rejects_bad_requests_by_name),
		cmocka_unit_test(test_region_fails_cleanly_without_memory),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
