/*
 * test_phantom.c - the built-in datasets: sizes, the marker contract, the
 * anatomy/layers each model promises, noise, determinism, errors.
 *
 * The golden CRCs pin the exact bytes: the same numbers must come out on
 * x86_64 and (under qemu) on aarch64.  A deliberate change to a model means
 * updating its CRC here, and saying so in the commit.  ct512 is built once
 * only (it is 33 M voxels, slow under emulation with ASan).
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "common/alloc.h"
#include "common/error.h"
#include "common/phantom.h"
#include "common/volume.h"

static struct vox_volume *build(const char *name, unsigned noise, uint32_t seed)
{
	struct vox_phantom_opts o = { noise, seed };
	struct vox_err err = { 0 };
	struct vox_volume *v = NULL;

	if (vox_phantom_new(name, &o, &v, &err))
		fail_msg("phantom %s: %s", name, err.msg);
	assert_non_null(v);
	return v;
}

static size_t count(const struct vox_volume *v)
{
	return (size_t)v->dx * v->dy * v->dz;
}

static size_t nonzero(const struct vox_volume *v)
{
	size_t n = 0;

	for (size_t i = 0; i < count(v); i++)
		n += v->dst[i] != 0;
	return n;
}

static uint8_t at(const struct vox_volume *v, uint32_t x, uint32_t y, uint32_t z)
{
	return *vox_volume_dst_at(v, x, y, z);
}

static unsigned long crc_of(const struct vox_volume *v)
{
	uLong crc = crc32(0L, Z_NULL, 0);

	return crc32_z(crc, v->dst, count(v));
}

/* Both sets hold the data, and the row summary matches .dst. */
static void check_sets_and_summary(const struct vox_volume *v)
{
	assert_memory_equal(v->src, v->dst, count(v));
	for (uint32_t z = 0; z < v->dz; z++)
		for (uint32_t y = 0; y < v->dy; y++) {
			const struct vox_rowspan *s = &v->span[(size_t)z * v->dy + y];
			uint32_t lo = v->dx, hi = 0;
			uint8_t max = 0;

			for (uint32_t x = 0; x < v->dx; x++) {
				uint8_t c = at(v, x, y, z);

				if (c) {
					if (lo == v->dx)
						lo = x;
					hi = x + 1;
				}
				if (c > max)
					max = c;
			}
			if (hi == 0)
				lo = 0;
			assert_int_equal(s->lo, lo);
			assert_int_equal(s->hi, hi);
			assert_int_equal(s->max, max);
		}
}

/* ---- names, sizes, errors --------------------------------------------------- */

static void test_phantom_names_list_the_five_datasets(void **state)
{
	static const char *const want[] = { "head", "ic", "pollen", "ct512", "marker" };
	size_t n = 0;

	(void)state;
	while (vox_phantom_names[n])
		n++;
	assert_int_equal(n, 5);
	for (size_t i = 0; i < 5; i++)
		assert_string_equal(vox_phantom_names[i], want[i]);
}

static void test_phantom_small_ones_have_their_documented_sizes(void **state)
{
	static const struct {
		const char *name;
		uint32_t dx, dy, dz;
	} want[] = {
		{ "head", 128, 128, 128 },
		{ "ic", 256, 256, 32 },
		{ "pollen", 256, 256, 32 },
		{ "marker", 16, 12, 8 },
	};

	(void)state;
	for (size_t i = 0; i < sizeof(want) / sizeof(want[0]); i++) {
		struct vox_volume *v = build(want[i].name, 3, 1);

		assert_int_equal(v->dx, want[i].dx);
		assert_int_equal(v->dy, want[i].dy);
		assert_int_equal(v->dz, want[i].dz);
		check_sets_and_summary(v);
		vox_volume_free(v);
	}
}

/* The one ct512 build: size, sets, and the same anatomy as head at 4x in plane. */
static void test_phantom_ct512_is_the_head_model_at_ct_size(void **state)
{
	struct vox_volume *v = build("ct512", 0, 0), *head = build("head", 0, 0);
	double f = (double)nonzero(v) / (double)count(v);
	double fh = (double)nonzero(head) / (double)count(head);

	(void)state;
	assert_int_equal(v->dx, 512);
	assert_int_equal(v->dy, 512);
	assert_int_equal(v->dz, 128);
	assert_memory_equal(v->src, v->dst, count(v));
	assert_true(f > fh - 0.01 && f < fh + 0.01);
	/* the skull meets the x axis of the middle slice at the same place, scaled */
	for (uint32_t x = 0; x < 60; x++)
		assert_int_equal(at(v, 4 * x + 1, 256, 64) != 0, at(head, x, 64, 64) != 0);
	assert_true(at(v, 256, 256, 64) >= 60 && at(v, 256, 256, 64) <= 140);
	/* the middle row's summary: inside the plane, bone its brightest */
	assert_true(v->span[64 * 512 + 256].lo > 0 && v->span[64 * 512 + 256].hi < 512);
	assert_true(v->span[64 * 512 + 256].max >= 240);
	vox_volume_free(head);
	vox_volume_free(v);
}

static void test_phantom_unknown_name_is_einval_listing_the_known_ones(void **state)
{
	struct vox_volume *v = (struct vox_volume *)&v;
	struct vox_err err = { 0 };

	(void)state;
	assert_int_equal(vox_phantom_new("brain", NULL, &v, &err), -EINVAL);
	assert_ptr_equal(v, (struct vox_volume *)&v);
	assert_non_null(strstr(err.msg, "brain"));
	for (size_t i = 0; vox_phantom_names[i]; i++)
		assert_non_null(strstr(err.msg, vox_phantom_names[i]));
	assert_int_equal(vox_phantom_new("", NULL, &v, &err), -EINVAL);
	assert_int_equal(vox_phantom_new("HEAD", NULL, &v, &err), -EINVAL);
	assert_int_equal(vox_phantom_new(NULL, NULL, &v, &err), -EINVAL);
	assert_ptr_equal(v, (struct vox_volume *)&v);
}

static void test_phantom_noise_above_255_is_einval(void **state)
{
	struct vox_volume *v = (struct vox_volume *)&v;
	struct vox_phantom_opts o = { 256, 1 };
	struct vox_err err = { 0 };

	(void)state;
	assert_int_equal(vox_phantom_new("marker", &o, &v, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "256"));
	assert_ptr_equal(v, (struct vox_volume *)&v);
}

static void test_phantom_out_of_memory_is_enomem_at_every_allocation(void **state)
{
	struct vox_volume *v;
	struct vox_err err = { 0 };
	unsigned long n;
	int ret;

	(void)state;
	for (n = 1; n < 100; n++) {
		v = (struct vox_volume *)&v;
		vox_alloc_fail_after(n);
		ret = vox_phantom_new("head", NULL, &v, &err);
		vox_alloc_fail_after(0);
		if (ret == 0)
			break;
		assert_int_equal(ret, -ENOMEM);
		assert_ptr_equal(v, (struct vox_volume *)&v);
		assert_non_null(strstr(err.msg, "head"));
	}
	assert_int_equal(ret, 0);
	assert_true(n > 2);     /* the head's own tables were reached */
	vox_volume_free(v);
}

/* ---- the marker contract ------------------------------------------------------ */

static void test_phantom_marker_has_exactly_the_documented_voxels(void **state)
{
	struct vox_volume *v = build("marker", 0, 0);
	uint8_t want[8][12][16];

	(void)state;
	memset(want, 0, sizeof(want));
	want[1][3][2] = 100;
	want[1][3][12] = 150;
	want[5][9][2] = 200;
	for (int x = 4; x <= 10; x++)
		want[3][6][x] = 250;
	for (int y = 7; y <= 10; y++)
		want[3][y][4] = 250;
	assert_memory_equal(v->dst, want, sizeof(want));
	check_sets_and_summary(v);
	assert_int_equal(v->span[3 * 12 + 6].lo, 4);
	assert_int_equal(v->span[3 * 12 + 6].hi, 11);
	assert_int_equal(v->span[3 * 12 + 6].max, 250);
	vox_volume_free(v);
}

/* ---- the models ------------------------------------------------------------- */

static void test_phantom_head_is_35_to_50_percent_non_zero(void **state)
{
	struct vox_volume *v = build("head", 0, 0);
	double f = (double)nonzero(v) / (double)count(v);

	(void)state;
	assert_true(f >= 0.35 && f <= 0.50);
	vox_volume_free(v);
}

static void test_phantom_head_values_fall_in_the_documented_classes(void **state)
{
	struct vox_volume *v = build("head", 0, 0);
	size_t hist[256] = { 0 }, skull = 0, tissue = 0, ventricle = 0;
	uint32_t x;

	(void)state;
	for (size_t i = 0; i < count(v); i++)
		hist[v->dst[i]]++;
	for (int c = 1; c < 256; c++) {
		int known = (c >= 15 && c <= 30) || (c >= 60 && c <= 140) ||
			    (c >= 185 && c <= 195) || c >= 200;

		if (hist[c] && !known)
			fail_msg("value %d (%zu voxels) is in no class", c, hist[c]);
		skull += c >= 200 ? hist[c] : 0;
		tissue += (c >= 60 && c <= 140) ? hist[c] : 0;
		ventricle += (c >= 15 && c <= 30) ? hist[c] : 0;
	}
	assert_true(skull > count(v) / 50);
	assert_true(tissue > count(v) / 4);
	assert_true(ventricle > 1000);
	/* outside is air; the middle row meets bone first, then tissue */
	assert_int_equal(at(v, 0, 0, 0), 0);
	assert_int_equal(at(v, 127, 127, 127), 0);
	assert_int_equal(at(v, 64, 64, 0), 0);
	for (x = 0; at(v, x, 64, 64) == 0; x++)
		;
	assert_true(x > 4 && x < 16);
	assert_true(at(v, x, 64, 64) >= 200);
	assert_true(at(v, 64, 30, 64) >= 60 && at(v, 64, 30, 64) <= 140);
	/* the ventricles: dark, one each side of the midline, none on it */
	assert_true(at(v, 64 - 10, 64, 72) >= 15 && at(v, 64 - 10, 64, 72) <= 30);
	assert_true(at(v, 64 + 9, 64, 72) >= 15 && at(v, 64 + 9, 64, 72) <= 30);
	assert_true(at(v, 64, 64, 72) > 30);
	vox_volume_free(v);
}

/* Heights h above the bottom of the die; slice z = 31 - h (slice 0 nearest the objective). */
static void test_phantom_ic_has_one_value_per_layer_and_air_on_top(void **state)
{
	static const struct {
		uint8_t val;
		uint32_t h0, h1;
	} layer[] = {
		{ 40, 0, 4 }, { 60, 3, 4 }, { 90, 4, 6 }, { 120, 6, 8 }, { 140, 8, 10 },
		{ 160, 10, 13 }, { 180, 13, 15 }, { 195, 15, 18 }, { 210, 18, 21 },
		{ 225, 21, 24 }, { 245, 24, 27 },
	};
	struct vox_volume *v = build("ic", 0, 0);
	size_t seen[sizeof(layer) / sizeof(layer[0])] = { 0 };

	(void)state;
	for (uint32_t z = 0; z < v->dz; z++)
		for (uint32_t y = 0; y < v->dy; y++)
			for (uint32_t x = 0; x < v->dx; x++) {
				uint8_t c = at(v, x, y, z);
				uint32_t h = 31 - z;
				size_t k;

				if (c == 0)
					continue;
				for (k = 0; k < sizeof(layer) / sizeof(layer[0]); k++)
					if (layer[k].val == c)
						break;
				if (k == sizeof(layer) / sizeof(layer[0]))
					fail_msg("unexpected value %d at (%u,%u,%u)", c, x, y, z);
				if (h < layer[k].h0 || h >= layer[k].h1)
					fail_msg("value %d at height %u, outside its layer", c, h);
				seen[k]++;
			}
	for (size_t k = 0; k < sizeof(layer) / sizeof(layer[0]); k++)
		if (seen[k] == 0)
			fail_msg("layer of value %d is empty", layer[k].val);
	for (uint32_t z = 0; z < 5; z++)            /* air above the pads */
		for (uint32_t y = 0; y < 256; y++)
			assert_int_equal(v->span[z * 256 + y].hi, 0);
	assert_int_equal(v->span[31 * 256].lo, 0);  /* the substrate is solid */
	assert_int_equal(v->span[31 * 256].hi, 256);
	assert_int_equal(at(v, 12, 28, 5), 245);     /* a pad, first thing seen from the front */
	vox_volume_free(v);
}

static void test_phantom_pollen_is_a_hollow_grain_with_bright_spines(void **state)
{
	struct vox_volume *v = build("pollen", 0, 0);
	size_t spine = 0, shell = 0;
	uint32_t x;

	(void)state;
	for (size_t i = 0; i < count(v); i++) {
		spine += v->dst[i] >= 220;
		shell += v->dst[i] >= 170 && v->dst[i] < 200;
	}
	assert_true(spine > 2000);
	assert_true(shell > 50000);
	/* dim inside, bright wall, nothing in the corners */
	assert_true(at(v, 100, 128, 16) >= 30 && at(v, 100, 128, 16) <= 50);
	for (x = 0; at(v, x, 120, 16) == 0; x++)
		;
	assert_true(x >= 10 && x < 30);
	assert_true(at(v, x, 120, 16) >= 170);
	assert_int_equal(at(v, 0, 0, 0), 0);
	assert_int_equal(at(v, 255, 255, 31), 0);
	assert_int_equal(at(v, 128, 128, 31), 0);  /* above the pole, beside the spines */
	vox_volume_free(v);
}

/* ---- noise and determinism ---------------------------------------------------- */

static void test_phantom_builds_are_byte_identical(void **state)
{
	(void)state;
	for (int noisy = 0; noisy < 2; noisy++) {
		struct vox_volume *a = build("head", noisy ? 10 : 0, 5);
		struct vox_volume *b = build("head", noisy ? 10 : 0, 5);

		assert_memory_equal(a->dst, b->dst, count(a));
		vox_volume_free(a);
		vox_volume_free(b);
	}
}

static void test_phantom_noise_zero_is_no_noise_whatever_the_seed(void **state)
{
	struct vox_volume *a = build("pollen", 0, 1), *b = build("pollen", 0, 987654321);
	struct vox_volume *c = NULL;
	struct vox_err err = { 0 };

	(void)state;
	assert_memory_equal(a->dst, b->dst, count(a));
	assert_int_equal(vox_phantom_new("pollen", NULL, &c, &err), 0);
	assert_memory_equal(a->dst, c->dst, count(a));
	vox_volume_free(a);
	vox_volume_free(b);
	vox_volume_free(c);
}

static void test_phantom_different_seeds_give_different_noise(void **state)
{
	struct vox_volume *a = build("head", 8, 1), *b = build("head", 8, 2);
	struct vox_volume *c = build("head", 0, 0);

	(void)state;
	assert_memory_not_equal(a->dst, b->dst, count(a));
	assert_memory_not_equal(a->dst, c->dst, count(a));
	vox_volume_free(a);
	vox_volume_free(b);
	vox_volume_free(c);
}

static void test_phantom_noise_keeps_zeros_and_stays_within_its_amplitude(void **state)
{
	static const struct {
		const char *name;
		unsigned noise;
	} run[] = { { "head", 20 }, { "ic", 7 }, { "marker", 255 }, { "pollen", 1 } };

	(void)state;
	for (size_t r = 0; r < sizeof(run) / sizeof(run[0]); r++) {
		struct vox_volume *clean = build(run[r].name, 0, 0);
		struct vox_volume *noisy = build(run[r].name, run[r].noise, 42);
		size_t changed = 0;

		for (size_t i = 0; i < count(clean); i++) {
			int a = clean->dst[i], b = noisy->dst[i];

			if (a == 0) {
				assert_int_equal(b, 0);
				continue;
			}
			assert_true(b >= 1);
			assert_true(abs(a - b) <= (int)run[r].noise);
			changed += a != b;
		}
		assert_true(changed > nonzero(clean) / 4);
		check_sets_and_summary(noisy);
		vox_volume_free(clean);
		vox_volume_free(noisy);
	}
}

static void test_phantom_bytes_match_the_golden_crcs(void **state)
{
	static const struct {
		const char *name;
		unsigned noise;
		uint32_t seed;
		unsigned long crc;
	} golden[] = {
		{ "head", 0, 0, 0x1281298dUL },
		{ "head", 12, 7, 0x709d4198UL },
		{ "ic", 0, 0, 0xd06b03a7UL },
		{ "pollen", 0, 0, 0x0d54a074UL },
		{ "pollen", 5, 3, 0x571a7a8aUL },
		{ "marker", 0, 0, 0x8d1d78b8UL },
	};

	(void)state;
	for (size_t i = 0; i < sizeof(golden) / sizeof(golden[0]); i++) {
		struct vox_volume *v = build(golden[i].name, golden[i].noise, golden[i].seed);
		unsigned long crc = crc_of(v);

		if (crc != golden[i].crc)
			fail_msg("%s noise=%u seed=%u: crc 0x%08lx, expected 0x%08lx",
				 golden[i].name, golden[i].noise, golden[i].seed, crc,
				 golden[i].crc);
		vox_volume_free(v);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_phantom_names_list_the_five_datasets),
		cmocka_unit_test(test_phantom_small_ones_have_their_documented_sizes),
		cmocka_unit_test(test_phantom_ct512_is_the_head_model_at_ct_size),
		cmocka_unit_test(test_phantom_unknown_name_is_einval_listing_the_known_ones),
		cmocka_unit_test(test_phantom_noise_above_255_is_einval),
		cmocka_unit_test(test_phantom_out_of_memory_is_enomem_at_every_allocation),
		cmocka_unit_test(test_phantom_marker_has_exactly_the_documented_voxels),
		cmocka_unit_test(test_phantom_head_is_35_to_50_percent_non_zero),
		cmocka_unit_test(test_phantom_head_values_fall_in_the_documented_classes),
		cmocka_unit_test(test_phantom_ic_has_one_value_per_layer_and_air_on_top),
		cmocka_unit_test(test_phantom_pollen_is_a_hollow_grain_with_bright_spines),
		cmocka_unit_test(test_phantom_builds_are_byte_identical),
		cmocka_unit_test(test_phantom_noise_zero_is_no_noise_whatever_the_seed),
		cmocka_unit_test(test_phantom_different_seeds_give_different_noise),
		cmocka_unit_test(test_phantom_noise_keeps_zeros_and_stays_within_its_amplitude),
		cmocka_unit_test(test_phantom_bytes_match_the_golden_crcs),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
