/*
 * Tests for firmware/node/filter.c: every filter against a plain reference
 * written here from docs/filters.md (one voxel at a time, clamped reads,
 * all 27 values sorted), slab-by-slab runs with halo slices, and SciPy's
 * ndimage on the same volumes (tests/scipy/check_filters.py).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/slab.h"
#include "node/filter.h"
#include "support/fixture.h"
#include "support/scene.h"

/* ---- the reference ------------------------------------------------------ */

static int ref_get(const struct vox_volume *v, int64_t x, int64_t y, int64_t z)
{
	x = x < 0 ? 0 : x >= v->dx ? v->dx - 1 : x;
	y = y < 0 ? 0 : y >= v->dy ? v->dy - 1 : y;
	z = z < 0 ? 0 : z >= v->dz ? v->dz - 1 : z;
	return v->src[((size_t)z * v->dy + (size_t)y) * v->dx + (size_t)x];
}

static int ref_cmp(const void *a, const void *b)
{
	return *(const int *)a - *(const int *)b;
}

/* Largest n >= 0 with (2 * scale * n - scale)^2 <= s: floor(sqrt(s) / (2 scale) + 1/2). */
static int64_t ref_round_root(int64_t s, int64_t scale)
{
	int64_t n = 0;

	while ((2 * scale * (n + 1) - scale) * (2 * scale * (n + 1) - scale) <= s)
		n++;
	return n;
}

static int ref_clip(int64_t v)
{
	return v < 0 ? 0 : v > 255 ? 255 : (int)v;
}

static int ref_voxel(const struct vox_filter_params *p, const struct vox_volume *v, int x,
		     int y, int z)
{
	static const int d[3] = { -1, 0, 1 }, s[3] = { 1, 2, 1 };
	int n[27], k = 0, c = ref_get(v, x, y, z), e = 0;
	int64_t sum = 0;

	for (int dz = -1; dz <= 1; dz++)
		for (int dy = -1; dy <= 1; dy++)
			for (int dx = -1; dx <= 1; dx++)
				n[k++] = ref_get(v, x + dx, y + dy, z + dz);
	switch (p->op) {
	case VOX_FILTER_MEAN:
		for (int i = 0; i < 27; i++)
			sum += n[i];
		/* round half up of sum / 27, in steps of 1/54 */
		return (int)((sum * 2 + 27) / 54);
	case VOX_FILTER_MEDIAN:
	case VOX_FILTER_MIN:
	case VOX_FILTER_MAX:
		qsort(n, 27, sizeof(n[0]), ref_cmp);
		return p->op == VOX_FILTER_MEDIAN ? n[13] : p->op == VOX_FILTER_MIN ? n[0] : n[26];
	case VOX_FILTER_LAPLACE: {
		int fx = ref_get(v, x - 1, y, z) + ref_get(v, x + 1, y, z);
		int fy = ref_get(v, x, y - 1, z) + ref_get(v, x, y + 1, z);
		int fz = ref_get(v, x, y, z - 1) + ref_get(v, x, y, z + 1);
		int l[3] = { 4 * c - fx - fy, 4 * c - fx - fz, 4 * c - fy - fz };

		e = l[0];
		for (int i = 1; i < 3; i++)
			e = l[i] > e ? l[i] : e;
		e = ref_clip(e);
		break;
	}
	case VOX_FILTER_SOBEL: {
		int64_t g[3] = { 0, 0, 0 };

		for (int a = 0; a < 3; a++)
			for (int dz = 0; dz < 3; dz++)
				for (int dy = 0; dy < 3; dy++)
					for (int dx = 0; dx < 3; dx++) {
						int w = (a == 0 ? d[dx] : s[dx]) *
							(a == 1 ? d[dy] : s[dy]) *
							(a == 2 ? d[dz] : s[dz]);

						g[a] += w * ref_get(v, x + dx - 1, y + dy - 1,
								    z + dz - 1);
					}
		e = ref_clip(ref_round_root(g[0] * g[0] + g[1] * g[1] + g[2] * g[2], 8));
		break;
	}
	case VOX_FILTER_ROBERTS: {
		int64_t q = 0;

		for (int i = 0; i < 4; i++) {
			/* diagonal from corner (a, b, c) of the forward 2x2x2 cube to its opposite */
			int a = i == 1, b = i == 2, cz = i == 3;
			int64_t t = ref_get(v, x + a, y + b, z + cz) -
				    ref_get(v, x + 1 - a, y + 1 - b, z + 1 - cz);

			q += t * t;
		}
		e = ref_clip(ref_round_root(q, 1));
		break;
	}
	case VOX_FILTER_CONV:
	case VOX_FILTER_COUNT: {
		int64_t div = p->kernel.divisor, num;

		for (int i = 0; i < 27; i++)
			sum += (int64_t)p->kernel.w[i] * n[i];
		if (div < 0) {
			div = -div;
			sum = -sum;
		}
		/* floor(sum / div + 1/2) as a floor division of (2 sum + div) by 2 div */
		num = 2 * sum + div;
		if (num >= 0)
			return ref_clip(num / (2 * div));
		return ref_clip(-((-num + 2 * div - 1) / (2 * div)));
	}
	}
	if (p->add)
		return c + e > 255 ? 255 : c + e;
	return e;
}

static uint8_t *ref_filter(const struct vox_filter_params *p, const struct vox_volume *v)
{
	uint8_t *out = malloc((size_t)v->dx * v->dy * v->dz);
	size_t i = 0;

	assert_non_null(out);
	for (uint32_t z = 0; z < v->dz; z++)
		for (uint32_t y = 0; y < v->dy; y++)
			for (uint32_t x = 0; x < v->dx; x++)
				out[i++] = (uint8_t)ref_voxel(p, v, (int)x, (int)y, (int)z);
	return out;
}

/* ---- helpers ------------------------------------------------------------ */

/* An asymmetric kernel: every weight different, mixed signs, divisor 7. */
static const struct vox_kernel kernel_asym = {
	{ 1, -2, 3, 0, 4, -1, 2, 0, 1,  -3, 5, 2, 1, 9, -4, 0, 2, 1,  2, 1, -1, 3, 0, 2, -2, 1, 6 },
	7,
};

/* Weights so large that the sums need 64 bits (filter.c's second conv path), negative divisor. */
static const struct vox_kernel kernel_big = {
	{ -1000000, 999999, 3, 0, -1000000, -1, 2, 0, 1,  -3, 5, 2, 1, -1000000, -4, 0, 2, 1,
	  2, 1, -1, 3, 0, 2, -2, 1, -999999 },
	-3000001,
};

/* The parameter sets every test walks: each op, edges also with add, conv twice. */
static size_t all_params(struct vox_filter_params *p)
{
	size_t n = 0;

	for (int op = 0; op < VOX_FILTER_COUNT; op++) {
		p[n++] = (struct vox_filter_params){ (enum vox_filter_op)op, false, kernel_asym };
		if (vox_filter_is_edge((enum vox_filter_op)op))
			p[n++] = (struct vox_filter_params){ .op = (enum vox_filter_op)op, .add = true };
	}
	p[n++] = (struct vox_filter_params){ VOX_FILTER_CONV, false, kernel_big };
	return n;
}

static void fill_random(struct vox_volume *v, uint32_t seed, unsigned levels)
{
	size_t n = (size_t)v->dx * v->dy * v->dz;
	uint32_t s = seed * 2654435761u + 1;

	for (size_t i = 0; i < n; i++) {
		s = s * 1664525u + 1013904223u;
		v->src[i] = v->dst[i] = (uint8_t)((s >> 16) % levels * (levels > 2 ? 1 : 255));
	}
	vox_volume_dst_changed(v);
}

static void check_against_reference(struct vox_volume *v, const char *what)
{
	struct vox_filter_params ps[VOX_FILTER_COUNT * 2 + 1];
	size_t np = all_params(ps);
	size_t n = (size_t)v->dx * v->dy * v->dz;

	for (size_t i = 0; i < np; i++) {
		struct vox_err err = { 0 };
		uint8_t *want = ref_filter(&ps[i], v);

		if (vox_filter_volume(&ps[i], v, NULL, &err))
			fail_msg("%s %s: %s", what, vox_filter_name(ps[i].op), err.msg);
		for (size_t k = 0; k < n; k++)
			if (v->dst[k] != want[k])
				fail_msg("%s %ux%ux%u %s%s: voxel %zu (x %zu y %zu z %zu) is %u, want %u",
					 what, v->dx, v->dy, v->dz, vox_filter_name(ps[i].op),
					 ps[i].add ? " add" : "", k, k % v->dx,
					 k / v->dx % v->dy, k / v->dx / v->dy, v->dst[k], want[k]);
		free(want);
	}
}

/* ---- tests -------------------------------------------------------------- */

static void test_filter_names_round_trip(void **state)
{
	(void)state;
	for (int op = 0; op < VOX_FILTER_COUNT; op++)
		assert_int_equal(vox_filter_parse(vox_filter_name((enum vox_filter_op)op)), op);
	assert_int_equal(vox_filter_parse("blur"), -EINVAL);
	assert_null(vox_filter_name(VOX_FILTER_COUNT));
	assert_true(vox_filter_is_edge(VOX_FILTER_SOBEL));
	assert_false(vox_filter_is_edge(VOX_FILTER_MEDIAN));
}

static void test_filters_match_the_reference_on_random_volumes(void **state)
{
	static const uint32_t dims[][3] = {
		{ 1, 1, 1 }, { 1, 5, 1 }, { 5, 1, 1 }, { 2, 2, 2 }, { 7, 5, 6 },
		{ 17, 9, 11 }, { 30, 3, 2 }, { 31, 2, 2 }, { 32, 2, 3 }, { 33, 3, 4 }, { 64, 2, 3 },
		{ 20, 20, 20 },
	};
	(void)state;

	for (size_t i = 0; i < sizeof(dims) / sizeof(dims[0]); i++) {
		struct vox_volume *v = scene_volume(dims[i][0], dims[i][1], dims[i][2]);

		fill_random(v, (uint32_t)i + 1, 256);
		check_against_reference(v, "random");
		vox_volume_free(v);
	}
}

static void test_median_matches_the_reference_on_few_grey_levels(void **state)
{
	struct vox_filter_params p = { .op = VOX_FILTER_MEDIAN, .add = false };
	(void)state;

	/* 0/1 volumes (the 0-1 principle's inputs) and 3 levels: many ties */
	for (unsigned levels = 2; levels <= 3; levels++)
		for (uint32_t seed = 1; seed <= 4; seed++) {
			struct vox_volume *v = scene_volume(37, 11, 9);
			struct vox_err err = { 0 };
			uint8_t *want;

			fill_random(v, seed * 7 + levels, levels);
			want = ref_filter(&p, v);
			assert_int_equal(vox_filter_volume(&p, v, NULL, &err), 0);
			assert_memory_equal(v->dst, want, (size_t)37 * 11 * 9);
			free(want);
			vox_volume_free(v);
		}
}

static void test_filters_match_the_reference_on_a_reduced_head(void **state)
{
	struct vox_volume *v = scene_phantom_reduced("head", 4, 4, 4);
	(void)state;

	memcpy(v->src, v->dst, (size_t)v->dx * v->dy * v->dz);
	check_against_reference(v, "head/4");
	vox_volume_free(v);
}

static uint8_t run1(struct vox_volume *v, enum vox_filter_op op, bool add, uint32_t x,
		    uint32_t y, uint32_t z)
{
	struct vox_filter_params p = { op, add, kernel_asym };
	struct vox_err err = { 0 };

	if (vox_filter_volume(&p, v, NULL, &err))
		fail_msg("%s", err.msg);
	return *vox_volume_dst_at(v, x, y, z);
}

static void test_filters_give_the_hand_computed_values(void **state)
{
	struct vox_volume *v = scene_volume(8, 6, 5);
	(void)state;

	/* constant: smoothing keeps it, edges vanish */
	memset(v->src, 77, 8 * 6 * 5);
	for (int op = VOX_FILTER_MEAN; op <= VOX_FILTER_MAX; op++)
		assert_int_equal(run1(v, (enum vox_filter_op)op, false, 0, 5, 4), 77);
	assert_int_equal(run1(v, VOX_FILTER_LAPLACE, false, 3, 3, 2), 0);
	assert_int_equal(run1(v, VOX_FILTER_SOBEL, false, 0, 0, 0), 0);
	assert_int_equal(run1(v, VOX_FILTER_ROBERTS, false, 7, 5, 4), 0);
	assert_int_equal(run1(v, VOX_FILTER_SOBEL, true, 4, 2, 2), 77);

	/* a spike of 255 at (3, 3, 2) */
	memset(v->src, 0, 8 * 6 * 5);
	v->src[(2 * 6 + 3) * 8 + 3] = 255;
	assert_int_equal(run1(v, VOX_FILTER_MEAN, false, 3, 3, 2), 9);   /* 255/27 = 9.44 */
	assert_int_equal(run1(v, VOX_FILTER_MEAN, false, 4, 4, 3), 9);
	assert_int_equal(run1(v, VOX_FILTER_MEDIAN, false, 3, 3, 2), 0);
	assert_int_equal(run1(v, VOX_FILTER_MAX, false, 2, 2, 1), 255);
	assert_int_equal(run1(v, VOX_FILTER_MAX, false, 1, 3, 2), 0);
	assert_int_equal(run1(v, VOX_FILTER_LAPLACE, false, 3, 3, 2), 255); /* 1020 clipped */
	assert_int_equal(run1(v, VOX_FILTER_LAPLACE, false, 4, 3, 2), 0);   /* -255 clipped */

	/* a step of 100 along x (x >= 4): Sobel and Roberts give the step height */
	for (uint32_t i = 0; i < 8 * 6 * 5; i++)
		v->src[i] = i % 8 >= 4 ? 100 : 0;
	assert_int_equal(run1(v, VOX_FILTER_SOBEL, false, 3, 2, 2), 100);
	assert_int_equal(run1(v, VOX_FILTER_SOBEL, false, 4, 0, 4), 100);
	assert_int_equal(run1(v, VOX_FILTER_SOBEL, false, 5, 2, 2), 0);
	assert_int_equal(run1(v, VOX_FILTER_SOBEL, true, 4, 2, 2), 200);
	assert_int_equal(run1(v, VOX_FILTER_ROBERTS, false, 3, 1, 1), 100);
	assert_int_equal(run1(v, VOX_FILTER_ROBERTS, false, 4, 1, 1), 0);   /* forward cube */
	assert_int_equal(run1(v, VOX_FILTER_LAPLACE, false, 4, 1, 1), 100);
	assert_int_equal(run1(v, VOX_FILTER_LAPLACE, true, 4, 1, 1), 200);
	assert_int_equal(run1(v, VOX_FILTER_LAPLACE, true, 3, 1, 1), 0);
	/* a step of 200: add mode clips at 255 */
	for (uint32_t i = 0; i < 8 * 6 * 5; i++)
		v->src[i] = i % 8 >= 4 ? 200 : 0;
	assert_int_equal(run1(v, VOX_FILTER_SOBEL, true, 4, 2, 2), 255);
	vox_volume_free(v);
}

static void test_conv_uses_the_kernel_in_correlation_order(void **state)
{
	/* w(+1,0,0) = 1, w(0,+1,0) = 2, w(0,0,-1) = -1, divisor 2 */
	struct vox_filter_params p = { VOX_FILTER_CONV, false, { { 0 }, 2 } };
	struct vox_kernel *k = &p.kernel;
	struct vox_volume *v = scene_volume(4, 4, 3);
	struct vox_err err = { 0 };
	(void)state;

	k->w[1 * 9 + 1 * 3 + 2] = 1;
	k->w[1 * 9 + 2 * 3 + 1] = 2;
	k->w[0 * 9 + 1 * 3 + 1] = -1;
	for (uint32_t z = 0; z < 3; z++)
		for (uint32_t y = 0; y < 4; y++)
			for (uint32_t x = 0; x < 4; x++)
				v->src[(z * 4 + y) * 4 + x] = (uint8_t)(x + 10 * y + 50 * z);
	assert_int_equal(vox_filter_volume(&p, v, NULL, &err), 0);
	/* (1,1,1): f(2,1,1) + 2 f(1,2,1) - f(1,1,0) = 62 + 142 - 11 = 193, /2 = 96.5 -> 97
	 * (a flipped kernel would give 60 + 102 - 111 = 51 -> 26) */
	assert_int_equal(*vox_volume_dst_at(v, 1, 1, 1), 97);
	/* (0,0,2): 101 + 2 * 110 - 50 = 271 -> 135.5 -> 136 */
	assert_int_equal(*vox_volume_dst_at(v, 0, 0, 2), 136);
	/* (3,3,0), clamped: f(3,3,0) + 2 f(3,3,0) - f(3,3,0) = 2 * 33 = 66 -> 33 */
	assert_int_equal(*vox_volume_dst_at(v, 3, 3, 0), 33);
	/* a negative divisor flips the sign: everything clips to 0 */
	k->divisor = -2;
	assert_int_equal(vox_filter_volume(&p, v, NULL, &err), 0);
	assert_int_equal(*vox_volume_dst_at(v, 1, 1, 1), 0);
	vox_volume_free(v);
}

/*
 * Slab i computed from its own copy of slices [z0 - 1, z1 + 1) (clipped):
 * a read outside the halo is a sanitizer error, not a silent pass.
 */
static void slab_run(const struct vox_filter_params *p, const struct vox_volume *v,
		     uint32_t n, uint8_t *out)
{
	size_t slice = (size_t)v->dx * v->dy;

	for (uint32_t i = 0; i < n; i++) {
		struct vox_err err = { 0 };
		uint32_t z0, z1, s0, s1;
		uint8_t *halo;

		assert_int_equal(vox_slab_bounds(v->dz, n, i, &z0, &z1), 0);
		s0 = z0 > 0 ? z0 - 1 : 0;
		s1 = z1 < v->dz ? z1 + 1 : v->dz;
		halo = vox_malloc(slice * (s1 - s0));
		assert_non_null(halo);
		memcpy(halo, v->src + slice * s0, slice * (s1 - s0));
		if (vox_filter_slab(p, v->dx, v->dy, v->dz, halo, s0, s1, z0, z1,
				    out + slice * z0, &err))
			fail_msg("slab %u/%u: %s", i, n, err.msg);
		vox_free(halo);
	}
}

static void test_slabs_with_halo_slices_equal_the_whole_volume(void **state)
{
	struct vox_filter_params ps[VOX_FILTER_COUNT * 2 + 1];
	size_t np = all_params(ps);
	struct vox_volume *v = scene_volume(9, 7, 19);
	size_t n = (size_t)9 * 7 * 19;
	uint8_t *out = malloc(n);
	static const uint32_t counts[] = { 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 19 };
	(void)state;

	assert_non_null(out);
	fill_random(v, 99, 256);
	for (size_t i = 0; i < np; i++) {
		struct vox_err err = { 0 };

		assert_int_equal(vox_filter_volume(&ps[i], v, NULL, &err), 0);
		/* 19 slices: no count but 1 and 19 divides them; 19 gives one-slice slabs */
		for (size_t c = 0; c < sizeof(counts) / sizeof(counts[0]); c++) {
			memset(out, 0xa5, n);
			slab_run(&ps[i], v, counts[c], out);
			if (memcmp(out, v->dst, n))
				fail_msg("%s%s in %u slabs differs from the whole volume",
					 vox_filter_name(ps[i].op), ps[i].add ? " add" : "",
					 counts[c]);
		}
	}
	free(out);
	vox_volume_free(v);
}

static void test_filter_rejects_bad_parameters_by_name(void **state)
{
	struct vox_volume *v = scene_volume(4, 4, 6);
	struct vox_err err = { 0 };
	struct vox_filter_params p = { VOX_FILTER_COUNT, false, { { 0 }, 0 } };
	struct vox_voi voi = { 0, 4, 0, 4, 2, 7 };
	uint8_t dst[4 * 4 * 6];
	(void)state;

	assert_int_equal(vox_filter_volume(&p, v, NULL, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "unknown op"));
	p.op = VOX_FILTER_CONV;
	assert_int_equal(vox_filter_volume(&p, v, NULL, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "kernel"));
	p.op = VOX_FILTER_MEAN;
	p.add = true;
	assert_int_equal(vox_filter_volume(&p, v, NULL, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "add"));
	p.add = false;
	assert_int_equal(vox_filter_volume(&p, v, &voi, &err), -EINVAL);
	/* slices [2, 4) need [1, 5) */
	assert_int_equal(vox_filter_slab(&p, 4, 4, 6, v->src, 2, 5, 2, 4, dst, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "need source slices [1, 5)"));
	assert_int_equal(vox_filter_slab(&p, 4, 4, 6, v->src, 1, 4, 2, 4, dst, &err), -EINVAL);
	assert_int_equal(vox_filter_slab(&p, 4, 4, 6, v->src, 1, 5, 2, 4, dst, &err), 0);
	assert_int_equal(vox_filter_slab(&p, 4, 4, 6, v->src, 0, 6, 3, 3, dst, &err), -EINVAL);
	assert_int_equal(vox_filter_slab(&p, 4, 4, 6, v->src, 0, 6, 5, 7, dst, &err), -EINVAL);
	assert_int_equal(vox_filter_slab(&p, 0, 4, 6, v->src, 0, 6, 0, 6, dst, &err), -EINVAL);
	vox_volume_free(v);
}

static void test_filter_fails_cleanly_without_memory(void **state)
{
	struct vox_filter_params p = { .op = VOX_FILTER_MEDIAN, .add = false };
	struct vox_voi voi = { 1, 3, 1, 3, 1, 3 };
	struct vox_volume *v = scene_volume(5, 5, 5);
	uint8_t before[125];
	(void)state;

	fill_random(v, 5, 256);
	memset(v->dst, 3, 125);
	memcpy(before, v->dst, 125);
	for (unsigned long n = 1; n <= 3; n++) {
		struct vox_err err = { 0 };
		int ret;

		vox_alloc_fail_after(n);
		ret = vox_filter_volume(&p, v, n == 3 ? &voi : NULL, &err);
		vox_alloc_fail_after(0);
		if (ret == 0)
			continue; /* fewer allocations than n on this path */
		assert_int_equal(ret, -ENOMEM);
		assert_non_null(strstr(err.msg, "memory"));
		assert_memory_equal(v->dst, before, 125);
	}
	vox_volume_free(v);
}

static void test_filter_volume_writes_only_the_voi_and_keeps_src(void **state)
{
	struct vox_filter_params p = { .op = VOX_FILTER_MAX, .add = false };
	struct vox_voi voi = { 2, 5, 1, 3, 3, 6 };
	struct vox_volume *v = scene_volume(7, 5, 8);
	struct vox_err err = { 0 };
	size_t n = (size_t)7 * 5 * 8;
	uint8_t *orig = malloc(n), *whole;
	(void)state;

	assert_non_null(orig);
	fill_random(v, 11, 256);
	memcpy(orig, v->src, n);
	whole = ref_filter(&p, v);
	assert_int_equal(vox_filter_volume(&p, v, &voi, &err), 0);
	assert_memory_equal(v->src, orig, n);
	for (uint32_t z = 0; z < 8; z++)
		for (uint32_t y = 0; y < 5; y++)
			for (uint32_t x = 0; x < 7; x++) {
				size_t i = ((size_t)z * 5 + y) * 7 + x;
				bool in = x >= 2 && x < 5 && y >= 1 && y < 3 && z >= 3 && z < 6;

				assert_int_equal(v->dst[i], in ? whole[i] : orig[i]);
			}
	/* the row summary follows dst; reload.orig undoes the filter */
	for (uint32_t r = 0; r < 5 * 8; r++) {
		uint8_t m = 0;

		for (uint32_t x = 0; x < 7; x++)
			m = v->dst[r * 7 + x] > m ? v->dst[r * 7 + x] : m;
		assert_int_equal(v->span[r].max, m);
	}
	vox_volume_reload_orig(v);
	assert_memory_equal(v->dst, orig, n);
	free(whole);
	free(orig);
	vox_volume_free(v);
}

/* ---- SciPy -------------------------------------------------------------- */

static void write_file(void **state, const char *name, const uint8_t *data, size_t n)
{
	char path[PATH_LEN];

	fx_path(state, name, path);
	fx_write_file(path, data, n);
}

/*
 * Write each volume and our mean, median, min, max and sobel of it, then
 * let SciPy recompute and compare (exit 0 equal, 1 different, 77 no SciPy).
 */
static void test_filters_match_scipy_ndimage(void **state)
{
	static const uint32_t dims[][3] = { { 23, 17, 13 }, { 32, 32, 32 }, { 1, 9, 4 } };
	static const enum vox_filter_op ops[] = {
		VOX_FILTER_MEAN, VOX_FILTER_MEDIAN, VOX_FILTER_MIN, VOX_FILTER_MAX, VOX_FILTER_SOBEL,
	};
	const char *py = getenv("VOX_PYTHON");
	char cmd[512], name[64];
	int st;

	/* Debian's python3-scipy belongs to /usr/bin/python3, which a PATH may shadow */
	if (!py)
		py = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";

	if (getenv("QEMU_RUN") && getenv("QEMU_RUN")[0]) {
		print_message("skipped: SciPy check runs natively only (QEMU_RUN is set)\n");
		skip();
	}
	for (size_t i = 0; i < sizeof(dims) / sizeof(dims[0]); i++) {
		struct vox_volume *v = scene_volume(dims[i][0], dims[i][1], dims[i][2]);
		size_t n = (size_t)v->dx * v->dy * v->dz;

		if (i == 1) {
			struct vox_volume *h = scene_phantom_reduced("head", 4, 4, 4);

			memcpy(v->src, h->dst, n);
			vox_volume_free(h);
		} else {
			fill_random(v, (uint32_t)i + 40, 256);
		}
		snprintf(name, sizeof(name), "v%zu.in", i);
		write_file(state, name, v->src, n);
		for (size_t k = 0; k < sizeof(ops) / sizeof(ops[0]); k++) {
			struct vox_filter_params p = { .op = ops[k], .add = false };
			struct vox_err err = { 0 };

			assert_int_equal(vox_filter_volume(&p, v, NULL, &err), 0);
			snprintf(name, sizeof(name), "v%zu.%s", i, vox_filter_name(ops[k]));
			write_file(state, name, v->dst, n);
		}
		vox_volume_free(v);
	}
	snprintf(cmd, sizeof(cmd),
		 "%s tests/scipy/check_filters.py %s %ux%ux%u %ux%ux%u %ux%ux%u", py, ((struct fx *)*state)->dir,
		 dims[0][0], dims[0][1], dims[0][2], dims[1][0], dims[1][1], dims[1][2],
		 dims[2][0], dims[2][1], dims[2][2]);
	st = system(cmd);
	assert_true(WIFEXITED(st));
	/* make deps installs python3-scipy: without it this is a failure, not a skip */
	if (WEXITSTATUS(st) == 77)
		fail_msg("python3-scipy is not installed (make deps installs it)");
	assert_int_equal(WEXITSTATUS(st), 0);
}

/* The node's unit: a slab filtered into its place, only inside the VOI. */
static void test_filter_slab_voi_writes_only_the_voi(void **state)
{
	struct vox_volume *v = scene_volume(7, 6, 9);
	struct vox_volume *want = scene_volume(7, 6, 9);
	struct vox_filter_params p = { .op = VOX_FILTER_MEDIAN };
	struct vox_voi voi = { 1, 6, 2, 5, 3, 8 };
	struct vox_err err = { 0 };
	size_t slice = 7 * 6;
	uint8_t dst[7 * 6 * 4];
	(void)state;

	scene_fill_random(v, 5, 80);
	memcpy(want->src, v->src, slice * 9);
	memcpy(want->dst, v->dst, slice * 9);
	assert_int_equal(vox_filter_volume(&p, want, &voi, &err), 0);
	/* slices [4, 8) from source slices [3, 9) (the halo), as a node holding [4, 8) does */
	memcpy(dst, v->dst + 4 * slice, sizeof(dst));
	assert_int_equal(vox_filter_slab_voi(&p, 7, 6, 9, v->src + 3 * slice, 3, 9, 4, 8, &voi, dst,
					     &err), 0);
	assert_memory_equal(dst, want->dst + 4 * slice, sizeof(dst));
	/* a VOI outside the slab leaves it as it was; a bad VOI or op is refused */
	struct vox_voi below = { 0, 7, 0, 6, 0, 2 };
	memcpy(dst, v->dst + 4 * slice, sizeof(dst));
	assert_int_equal(vox_filter_slab_voi(&p, 7, 6, 9, v->src + 3 * slice, 3, 9, 4, 8, &below,
					     dst, &err), 0);
	assert_memory_equal(dst, v->dst + 4 * slice, sizeof(dst));
	struct vox_voi bad = { 0, 8, 0, 6, 0, 9 };
	assert_int_equal(vox_filter_slab_voi(&p, 7, 6, 9, v->src + 3 * slice, 3, 9, 4, 8, &bad, dst,
					     &err), -EINVAL);
	p.op = VOX_FILTER_COUNT;
	assert_int_equal(vox_filter_slab_voi(&p, 7, 6, 9, v->src + 3 * slice, 3, 9, 4, 8, &voi, dst,
					     &err), -EINVAL);
	vox_volume_free(v);
	vox_volume_free(want);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_filter_names_round_trip),
		cmocka_unit_test(test_filters_match_the_reference_on_random_volumes),
		cmocka_unit_test(test_median_matches_the_reference_on_few_grey_levels),
		cmocka_unit_test(test_filters_match_the_reference_on_a_reduced_head),
		cmocka_unit_test(test_filters_give_the_hand_computed_values),
		cmocka_unit_test(test_conv_uses_the_kernel_in_correlation_order),
		cmocka_unit_test(test_filter_slab_voi_writes_only_the_voi),
		cmocka_unit_test(test_slabs_with_halo_slices_equal_the_whole_volume),
		cmocka_unit_test(test_filter_rejects_bad_parameters_by_name),
		cmocka_unit_test(test_filter_fails_cleanly_without_memory),
		cmocka_unit_test(test_filter_volume_writes_only_the_voi_and_keeps_src),
		cmocka_unit_test_setup_teardown(test_filters_match_scipy_ndimage, fx_setup, fx_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
