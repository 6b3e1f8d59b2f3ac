/* Tests for firmware/node/histogram.c: counting, merging, the tables, the transform. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "common/slab.h"
#include "node/histogram.h"
#include "support/scene.h"

static void fill_pattern(struct vox_volume *v)
{
	size_t n = (size_t)v->dx * v->dy * v->dz;

	for (size_t i = 0; i < n; i++)
		v->src[i] = v->dst[i] = (uint8_t)(i * 37 % 251);
	vox_volume_dst_changed(v);
}

static void test_histogram_counts_the_voi_above_the_threshold(void **state)
{
	struct vox_volume *v = scene_volume(6, 5, 4);
	struct vox_voi voi = { 1, 4, 2, 5, 1, 3 };
	struct vox_histogram h = { { 0 } }, want = { { 0 } };
	struct vox_err err = { 0 };
	(void)state;

	fill_pattern(v);
	for (uint32_t z = 1; z < 3; z++)
		for (uint32_t y = 2; y < 5; y++)
			for (uint32_t x = 1; x < 4; x++) {
				uint8_t val = v->src[(z * 5 + y) * 6 + x];

				if (val > 40)
					want.bin[val]++;
			}
	assert_int_equal(vox_histogram_count(&h, v->src, 6, 5, 4, 0, 4, &voi, 40, &err), 0);
	assert_memory_equal(&h, &want, sizeof(h));
	assert_true(vox_histogram_total(&h) <= 18);
	for (int b = 0; b <= 40; b++)
		assert_true(h.bin[b] == 0);
	/* counting adds: twice is double */
	assert_int_equal(vox_histogram_count(&h, v->src, 6, 5, 4, 0, 4, &voi, 40, &err), 0);
	assert_true(vox_histogram_total(&h) == 2 * vox_histogram_total(&want));
	vox_volume_free(v);
}

static void test_slab_histograms_merge_into_the_whole(void **state)
{
	struct vox_volume *v = scene_volume(9, 8, 13);
	struct vox_voi voi = { 2, 9, 0, 6, 3, 11 };
	struct vox_histogram whole = { { 0 } };
	struct vox_err err = { 0 };
	size_t slice = 9 * 8;
	(void)state;

	fill_pattern(v);
	assert_int_equal(vox_histogram_count(&whole, v->src, 9, 8, 13, 0, 13, &voi, 0, &err), 0);
	for (uint32_t n = 1; n <= 13; n++) {
		struct vox_histogram acc = { { 0 } };

		for (uint32_t i = 0; i < n; i++) {
			struct vox_histogram part = { { 0 } };
			uint32_t z0, z1;

			assert_int_equal(vox_slab_bounds(13, n, i, &z0, &z1), 0);
			assert_int_equal(vox_histogram_count(&part, v->src + slice * z0, 9, 8, 13,
							     z0, z1, &voi, 0, &err), 0);
			vox_histogram_merge(&acc, &part);
		}
		assert_memory_equal(&acc, &whole, sizeof(acc));
	}
	vox_volume_free(v);
}

static void test_equalisation_of_a_known_volume_gives_the_expected_table(void **state)
{
	/* values 10 (1 voxel), 20 (2), 30 (1), and background 0 */
	struct vox_volume *v = scene_volume(4, 2, 1);
	struct vox_histogram h = { { 0 } };
	struct vox_err err = { 0 };
	uint8_t t[256];
	const uint8_t vals[8] = { 0, 10, 20, 0, 20, 30, 0, 0 };
	(void)state;

	memcpy(v->src, vals, 8);
	struct vox_voi all = vox_voi_all(4, 2, 1);
	assert_int_equal(vox_histogram_count(&h, v->src, 4, 2, 1, 0, 1, &all, 0, &err), 0);
	assert_true(h.bin[0] == 0 && h.bin[10] == 1 && h.bin[20] == 2 && h.bin[30] == 1);
	vox_histogram_equalise(&h, 0, t);
	/* N = 4, c_min = 1: t = 1 + round(254 (c - 1) / 3) */
	assert_int_equal(t[0], 0);
	assert_int_equal(t[5], 1);     /* below the lowest present value */
	assert_int_equal(t[10], 1);
	assert_int_equal(t[19], 1);
	assert_int_equal(t[20], 170);  /* 1 + round(169.33) */
	assert_int_equal(t[29], 170);
	assert_int_equal(t[30], 255);
	assert_int_equal(t[255], 255);
	/* threshold 15: 10 is background now and stays; 20 -> 16, 30 -> 255 */
	memset(&h, 0, sizeof(h));
	assert_int_equal(vox_histogram_count(&h, v->src, 4, 2, 1, 0, 1, &all, 15, &err), 0);
	vox_histogram_equalise(&h, 15, t);
	assert_int_equal(t[10], 10);
	assert_int_equal(t[15], 15);
	assert_int_equal(t[20], 16);
	assert_int_equal(t[30], 255);
	/* a single value, or nothing: identity */
	memset(&h, 0, sizeof(h));
	vox_histogram_equalise(&h, 0, t);
	for (int i = 0; i < 256; i++)
		assert_int_equal(t[i], i);
	h.bin[77] = 5;
	vox_histogram_equalise(&h, 0, t);
	assert_int_equal(t[77], 77);
	vox_histogram_equalise(&h, 255, t);
	assert_int_equal(t[255], 255);
	/* a flat histogram over 1..255 is (nearly) the identity */
	for (int i = 1; i < 256; i++)
		h.bin[i] = 3;
	vox_histogram_equalise(&h, 0, t);
	for (int i = 1; i < 256; i++)
		assert_int_equal(t[i], i);
	vox_volume_free(v);
}

static void test_gamma_table_is_exact_and_checked(void **state)
{
	struct vox_err err = { 0 };
	uint8_t t[256];
	(void)state;

	assert_int_equal(vox_histogram_gamma(1.0, t, &err), 0);
	for (int i = 0; i < 256; i++)
		assert_int_equal(t[i], i);
	assert_int_equal(vox_histogram_gamma(2.0, t, &err), 0);
	assert_int_equal(t[0], 0);
	assert_int_equal(t[128], 64);    /* 255 (128/255)^2 = 64.25 */
	assert_int_equal(t[255], 255);
	assert_int_equal(vox_histogram_gamma(0.5, t, &err), 0);
	assert_int_equal(t[64], 128);    /* sqrt(64 * 255) = 127.75 */
	assert_int_equal(vox_histogram_gamma(0, t, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "gamma"));
	assert_int_equal(vox_histogram_gamma(NAN, t, &err), -EINVAL);
	assert_int_equal(vox_histogram_gamma(1000, t, &err), -EINVAL);
}

static void test_grey_transform_touches_only_the_voi(void **state)
{
	struct vox_volume *v = scene_volume(7, 6, 5);
	struct vox_voi voi = { 1, 6, 2, 4, 0, 3 };
	struct vox_err err = { 0 };
	uint8_t t[256], orig[7 * 6 * 5];
	(void)state;

	fill_pattern(v);
	memcpy(orig, v->src, sizeof(orig));
	for (int i = 0; i < 256; i++)
		t[i] = (uint8_t)(255 - i);
	assert_int_equal(vox_histogram_transform(v, &voi, t, &err), 0);
	assert_memory_equal(v->src, orig, sizeof(orig));
	for (uint32_t z = 0; z < 5; z++)
		for (uint32_t y = 0; y < 6; y++)
			for (uint32_t x = 0; x < 7; x++) {
				size_t i = ((size_t)z * 6 + y) * 7 + x;
				bool in = x >= 1 && x < 6 && y >= 2 && y < 4 && z < 3;

				assert_int_equal(v->dst[i], in ? 255 - orig[i] : orig[i]);
			}
	for (uint32_t r = 0; r < 6 * 5; r++) {
		uint8_t m = 0;

		for (uint32_t x = 0; x < 7; x++)
			m = v->dst[r * 7 + x] > m ? v->dst[r * 7 + x] : m;
		assert_int_equal(v->span[r].max, m);
	}
	/* slab by slab into a separate buffer gives the same */
	uint8_t out[7 * 6 * 5];
	memcpy(out, orig, sizeof(out));
	for (uint32_t i = 0; i < 5; i++)
		assert_int_equal(vox_histogram_transform_slab(orig + 42 * i, out + 42 * i, 7, 6, 5,
							      i, i + 1, &voi, t, &err), 0);
	assert_memory_equal(out, v->dst, sizeof(out));
	vox_volume_free(v);
}

static void test_histogram_rejects_a_bad_voi_or_slab(void **state)
{
	struct vox_histogram h = { { 0 } };
	struct vox_err err = { 0 };
	struct vox_voi voi = { 0, 4, 0, 4, 0, 5 };
	uint8_t data[4 * 4 * 4] = { 0 }, t[256] = { 0 };
	(void)state;

	assert_int_equal(vox_histogram_count(&h, data, 4, 4, 4, 0, 4, &voi, 0, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "z"));
	voi.z1 = 4;
	assert_int_equal(vox_histogram_count(&h, data, 4, 4, 4, 2, 5, &voi, 0, &err), -EINVAL);
	assert_int_equal(vox_histogram_transform_slab(data, data, 4, 4, 4, 3, 2, &voi, t, &err),
			 -EINVAL);
	assert_int_equal(vox_histogram_count(&h, data, 4, 4, 4, 2, 2, &voi, 0, &err), 0);
	assert_true(vox_histogram_total(&h) == 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_histogram_counts_the_voi_above_the_threshold),
		cmocka_unit_test(test_slab_histograms_merge_into_the_whole),
		cmocka_unit_test(test_equalisation_of_a_known_volume_gives_the_expected_table),
		cmocka_unit_test(test_gamma_table_is_exact_and_checked),
		cmocka_unit_test(test_grey_transform_touches_only_the_voi),
		cmocka_unit_test(test_histogram_rejects_a_bad_voi_or_slab),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
