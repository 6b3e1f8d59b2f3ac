/* Tests for firmware/common/image.c: the compositing contract. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <string.h>

#include "common/alloc.h"
#include "common/image.h"

/* A view whose z axis goes away from the viewer (slice 0 nearest) or towards it. */
static struct vox_view view_z(bool slice0_near)
{
	struct vox_view v;

	assert_int_equal(vox_view_init(&v, 4, 4, 4, 0, slice0_near ? 0 : 180, 0, 0, NULL), 0);
	assert_true(vox_view_forward(&v, 2) == !slice0_near);
	return v;
}

static struct vox_image *part(enum vox_mode mode, uint32_t z0, uint32_t z1,
			      const int covered[4], const uint8_t val[4])
{
	struct vox_image *img = vox_image_new(2, 2, mode);

	assert_non_null(img);
	vox_image_clear(img, z0, z1);
	for (int i = 0; i < 4; i++) {
		img->mask[i] = (uint8_t)(covered[i] != 0);
		if (img->count)
			img->count[i] = covered[i] ? (uint32_t)covered[i] : 0;
		else
			img->val[i] = val[i];
	}
	return img;
}

static void test_nearer_slab_wins_where_it_covers(void **state)
{
	const int cov_a[4] = { 1, 1, 0, 0 }, cov_b[4] = { 1, 0, 1, 0 };
	const uint8_t val_a[4] = { 0, 7, 0, 0 }, val_b[4] = { 9, 0, 5, 0 };
	uint8_t out[4];
	(void)state;

	for (int near0 = 0; near0 < 2; near0++) {
		struct vox_view v = view_z(near0);
		for (int order = 0; order < 2; order++) {
			/* a covers slices [0,2), b [2,4); a covered value 0 at pixel 0 */
			struct vox_image *a = part(VOX_MODE_VIEW, 0, 2, cov_a, val_a);
			struct vox_image *b = part(VOX_MODE_VIEW, 2, 4, cov_b, val_b);
			struct vox_image *acc = order ? b : a, *other = order ? a : b;

			assert_int_equal(vox_image_combine(acc, other, &v, NULL), 0);
			assert_int_equal(acc->z0, 0);
			assert_int_equal(acc->z1, 4);
			vox_image_final(acc, out);
			/* pixel 0: both cover: the nearer wins (a's 0 when slice 0 is near) */
			assert_int_equal(out[0], near0 ? 0 : 9);
			assert_int_equal(acc->mask[0], 1);
			assert_int_equal(out[1], 7);
			assert_int_equal(out[2], 5);
			assert_int_equal(out[3], 0);
			assert_int_equal(acc->mask[3], 0);
			vox_image_free(a);
			vox_image_free(b);
		}
	}
}

static void test_mip_takes_the_maximum_and_integrate_sums_counts(void **state)
{
	const int cov_a[4] = { 1, 1, 0, 0 }, cov_b[4] = { 1, 0, 1, 0 };
	const uint8_t val_a[4] = { 3, 7, 0, 0 }, val_b[4] = { 9, 0, 5, 0 };
	struct vox_view v = view_z(true);
	uint8_t out[4];
	(void)state;

	struct vox_image *a = part(VOX_MODE_MIP, 4, 6, cov_a, val_a);
	struct vox_image *b = part(VOX_MODE_MIP, 0, 4, cov_b, val_b);
	assert_int_equal(vox_image_combine(a, b, &v, NULL), 0);
	vox_image_final(a, out);
	assert_int_equal(out[0], 9);
	assert_int_equal(out[1], 7);
	assert_int_equal(out[2], 5);
	assert_int_equal(a->z0, 0);
	assert_int_equal(a->z1, 6);
	vox_image_free(a);
	vox_image_free(b);

	const int cnt_a[4] = { 200, 1, 0, 0 }, cnt_b[4] = { 100, 0, 3, 0 };
	a = part(VOX_MODE_INTEGRATE, 0, 1, cnt_a, NULL);
	b = part(VOX_MODE_INTEGRATE, 1, 2, cnt_b, NULL);
	assert_int_equal(vox_image_combine(a, b, &v, NULL), 0);
	assert_int_equal(a->count[0], 300); /* 32-bit until the end */
	vox_image_final(a, out);
	assert_int_equal(out[0], 255);
	assert_int_equal(out[1], 1);
	assert_int_equal(out[2], 3);
	assert_int_equal(out[3], 0);
	vox_image_free(a);
	vox_image_free(b);
}

static void test_minip_takes_the_minimum_where_both_cover(void **state)
{
	const int cov_a[4] = { 1, 1, 0, 0 }, cov_b[4] = { 1, 0, 1, 0 };
	const uint8_t val_a[4] = { 3, 7, 0, 0 }, val_b[4] = { 9, 0, 5, 0 };
	struct vox_view v = view_z(true);
	uint8_t out[4];
	(void)state;

	struct vox_image *a = part(VOX_MODE_MINIP, 4, 6, cov_a, val_a);
	struct vox_image *b = part(VOX_MODE_MINIP, 0, 4, cov_b, val_b);
	assert_int_equal(vox_image_combine(b, a, &v, NULL), 0);
	vox_image_final(b, out);
	assert_int_equal(out[0], 3);
	assert_int_equal(out[1], 7); /* only a covers: its value, not the empty 0 of b */
	assert_int_equal(out[2], 5);
	assert_int_equal(out[3], 0);
	assert_int_equal(b->mask[3], 0);
	vox_image_free(a);
	vox_image_free(b);
}

static void test_mean_adds_sums_and_counts_and_divides_at_the_end(void **state)
{
	struct vox_view v = view_z(false);
	struct vox_image *a = vox_image_new(2, 2, VOX_MODE_MEAN);
	struct vox_image *b = vox_image_new(2, 2, VOX_MODE_MEAN);
	uint8_t out[4];
	(void)state;

	assert_non_null(a);
	assert_non_null(b);
	assert_null(a->val);
	vox_image_clear(a, 0, 2);
	vox_image_clear(b, 2, 3);
	/* pixel 0: 200 + 255 over 2 voxels in a, 100 over 1 in b: 555 / 3 = 185 */
	a->sum[0] = 455; a->count[0] = 2; a->mask[0] = 1;
	b->sum[0] = 100; b->count[0] = 1; b->mask[0] = 1;
	/* pixel 1: 5 / 2 = 2.5 rounds up; pixel 2: 7 / 4 = 1.75 -> 2; pixel 3 empty */
	a->sum[1] = 5; a->count[1] = 2; a->mask[1] = 1;
	b->sum[2] = 7; b->count[2] = 4; b->mask[2] = 1;
	assert_int_equal(vox_image_combine(a, b, &v, NULL), 0);
	assert_int_equal(a->sum[0], 555);
	assert_int_equal(a->count[0], 3);
	assert_int_equal(a->z1, 3);
	vox_image_final(a, out);
	assert_int_equal(out[0], 185);
	assert_int_equal(out[1], 3);
	assert_int_equal(out[2], 2);
	assert_int_equal(out[3], 0);
	vox_image_free(a);
	vox_image_free(b);
}

static void test_cue_composites_like_the_view(void **state)
{
	const int cov_a[4] = { 1, 1, 0, 0 }, cov_b[4] = { 1, 0, 1, 0 };
	const uint8_t val_a[4] = { 0, 7, 0, 0 }, val_b[4] = { 9, 0, 5, 0 };
	uint8_t out[4];
	(void)state;

	for (int near0 = 0; near0 < 2; near0++) {
		struct vox_view v = view_z(near0);
		struct vox_image *a = part(VOX_MODE_CUE, 0, 2, cov_a, val_a);
		struct vox_image *b = part(VOX_MODE_CUE, 2, 4, cov_b, val_b);

		assert_int_equal(vox_image_combine(a, b, &v, NULL), 0);
		vox_image_final(a, out);
		assert_int_equal(out[0], near0 ? 0 : 9);
		assert_int_equal(out[1], 7);
		assert_int_equal(out[2], 5);
		vox_image_free(a);
		vox_image_free(b);
	}
}

static void test_combine_rejects_images_that_do_not_fit(void **state)
{
	const int cov[4] = { 0 };
	const uint8_t val[4] = { 0 };
	struct vox_view v = view_z(true);
	struct vox_err err = { 0 };
	(void)state;

	struct vox_image *a = part(VOX_MODE_VIEW, 0, 2, cov, val);
	struct vox_image *gap = part(VOX_MODE_VIEW, 3, 4, cov, val);
	struct vox_image *mip = part(VOX_MODE_MIP, 2, 4, cov, val);
	struct vox_image *big = vox_image_new(3, 2, VOX_MODE_VIEW);
	struct vox_image *empty = vox_image_new(2, 2, VOX_MODE_VIEW);

	assert_int_equal(vox_image_combine(a, gap, &v, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "not adjacent"));
	assert_int_equal(vox_image_combine(a, mip, &v, &err), -EINVAL);
	assert_int_equal(vox_image_combine(a, big, &v, &err), -EINVAL);
	/* an empty range fits anywhere and changes nothing */
	assert_int_equal(vox_image_combine(a, empty, &v, &err), 0);
	assert_int_equal(a->z0, 0);
	assert_int_equal(a->z1, 2);
	assert_int_equal(vox_image_combine(empty, a, &v, &err), 0);
	assert_int_equal(empty->z1, 2);
	vox_image_free(a);
	vox_image_free(gap);
	vox_image_free(mip);
	vox_image_free(big);
	vox_image_free(empty);
}

static struct vox_image *random_part(enum vox_mode mode, uint32_t z0, uint32_t z1, unsigned seed)
{
	struct vox_image *img = vox_image_new(7, 9, mode);

	assert_non_null(img);
	vox_image_clear(img, z0, z1);
	for (size_t i = 0; i < 63; i++) {
		seed = seed * 1103515245u + 12345u;
		img->mask[i] = (seed >> 16) % 3 != 0;
		if (img->sum)
			img->sum[i] = img->mask[i] ? (seed >> 4) % 100000 : 0;
		if (img->count)
			img->count[i] = img->mask[i] ? (seed >> 8) % 500 + 1 : 0;
		else
			img->val[i] = img->mask[i] ? (uint8_t)(seed >> 20) : 0;
	}
	return img;
}

static void test_combining_band_by_band_equals_combining_whole(void **state)
{
	(void)state;
	for (int m = 0; m < VOX_MODE_COUNT; m++)
		for (int near0 = 0; near0 < 2 && m != VOX_MODE_ALPHA; near0++) { /* test_alpha.c */
			struct vox_view v = view_z(near0);
			struct vox_image *whole = random_part((enum vox_mode)m, 2, 3, 1);
			struct vox_image *banded = random_part((enum vox_mode)m, 2, 3, 1);
			struct vox_image *lo = random_part((enum vox_mode)m, 0, 2, 2);
			struct vox_image *hi = random_part((enum vox_mode)m, 3, 4, 3);

			assert_int_equal(vox_image_combine(whole, lo, &v, NULL), 0);
			assert_int_equal(vox_image_combine(whole, hi, &v, NULL), 0);
			for (uint32_t row0 = 0; row0 < 9; row0 += 4) {
				uint32_t n = row0 + 4 <= 9 ? 4 : 9 - row0;
				banded->z0 = 2; /* the merger's own range before each band */
				banded->z1 = 3;
				assert_int_equal(vox_image_combine_rows(banded, hi, &v, row0, n, NULL), 0);
				assert_int_equal(vox_image_combine_rows(banded, lo, &v, row0, n, NULL), 0);
			}
			assert_int_equal(banded->z0, 0);
			assert_int_equal(banded->z1, 4);
			assert_memory_equal(whole->mask, banded->mask, 63);
			if (whole->val)
				assert_memory_equal(whole->val, banded->val, 63);
			else
				assert_memory_equal(whole->count, banded->count, 63 * 4);
			if (whole->sum)
				assert_memory_equal(whole->sum, banded->sum, 63 * 4);
			assert_int_equal(vox_image_combine_rows(banded, lo, &v, 8, 2, NULL), -EINVAL);
			vox_image_free(whole);
			vox_image_free(banded);
			vox_image_free(lo);
			vox_image_free(hi);
		}
}

/*
 * Rows [row0, row0 + nrows) of @img packed by hand as a patch (each row's
 * runs, samples of @cb/@sb bytes), in @buf (room for the band at 4 bytes
 * per sample and plane, plus the run lists).
 */
static void pack_patch(const struct vox_image *img, uint32_t row0, uint32_t nrows, unsigned cb,
		       unsigned sb, uint8_t *buf, struct vox_image_patch *p)
{
	size_t band = (size_t)img->w * nrows, k = 0;
	uint8_t *rowruns = buf, *runs = buf + 2 * nrows, *val = runs + 4 * band, *cnt = val + band;
	uint8_t *sum = cnt + 4 * band;

	*p = (struct vox_image_patch){ .w = img->w, .h = img->h, .mode = img->mode, .z0 = img->z0,
				       .z1 = img->z1, .row0 = row0, .nrows = nrows, .y0 = row0,
				       .ny = nrows, .rowruns = rowruns, .runs = runs };
	for (uint32_t r = 0; r < nrows; r++) {
		uint32_t n = vox_image_row_runs(img, row0 + r, runs + 4 * p->nruns, &p->npix);

		rowruns[2 * r] = (uint8_t)n, rowruns[2 * r + 1] = (uint8_t)(n >> 8);
		for (uint32_t j = 0; j < n; j++, p->nruns++) {
			const uint8_t *run = runs + 4 * p->nruns;
			uint32_t x0 = run[0] | run[1] << 8, x1 = run[2] | run[3] << 8;

			for (uint32_t x = x0; x < x1; x++, k++) {
				size_t i = (size_t)(row0 + r) * img->w + x;

				assert_int_equal(img->mask[i], 1);
				if (img->val)
					val[k] = img->val[i];
				for (unsigned b = 0; img->count && b < cb; b++)
					cnt[k * cb + b] = (uint8_t)(img->count[i] >> 8 * b);
				for (unsigned b = 0; img->sum && b < sb; b++)
					sum[k * sb + b] = (uint8_t)(img->sum[i] >> 8 * b);
			}
		}
	}
	assert_int_equal(p->npix, k);
	p->val = img->val ? val : NULL;
	p->count = img->count ? cnt : NULL;
	p->sum = img->sum ? sum : NULL;
	p->count_bytes = img->count ? cb : 0;
	p->sum_bytes = img->sum ? sb : 0;
}

/* Pixels [i, i + n) of @img uncovered, as a renderer leaves them (no count, no sum). */
static void uncover(struct vox_image *img, size_t i, size_t n)
{
	memset(img->mask + i, 0, n);
	if (img->count)
		memset(img->count + i, 0, n * 4);
	if (img->sum)
		memset(img->sum + i, 0, n * 4);
}

static void assert_same_image(const struct vox_image *a, const struct vox_image *b)
{
	size_t n = (size_t)a->w * a->h;

	assert_int_equal(a->z0, b->z0);
	assert_int_equal(a->z1, b->z1);
	assert_memory_equal(a->mask, b->mask, n);
	if (a->val)
		assert_memory_equal(a->val, b->val, n);
	if (a->count)
		assert_memory_equal(a->count, b->count, n * 4);
	if (a->sum)
		assert_memory_equal(a->sum, b->sum, n * 4);
}

static void test_combining_from_patches_equals_combining_rows(void **state)
{
	static uint8_t buf[7 * 9 * 24 + 64];
	(void)state;

	for (int m = 0; m < VOX_MODE_COUNT; m++)
		for (int near0 = 0; near0 < 2 && m != VOX_MODE_ALPHA; near0++) { /* no patches */
			struct vox_view v = view_z(near0);
			struct vox_image *rows = random_part((enum vox_mode)m, 2, 3, 1);
			struct vox_image *patched = random_part((enum vox_mode)m, 2, 3, 1);
			struct vox_image *lo = random_part((enum vox_mode)m, 0, 2, 2);
			struct vox_image *hi = random_part((enum vox_mode)m, 3, 4, 3);

			/* a row of lo with nothing covered, one of hi covered only at its ends */
			uncover(lo, 7, 7);
			uncover(hi, 15, 5);
			hi->mask[14] = hi->mask[20] = 1;
			/* bands [0,4), [4,8) and the partial band [8,9) at the image edge */
			for (uint32_t row0 = 0; row0 < 9; row0 += 4) {
				uint32_t n = row0 + 4 <= 9 ? 4 : 9 - row0;
				struct vox_image_patch p;

				rows->z0 = patched->z0 = 2;
				rows->z1 = patched->z1 = 3;
				assert_int_equal(vox_image_combine_rows(rows, hi, &v, row0, n, NULL), 0);
				assert_int_equal(vox_image_combine_rows(rows, lo, &v, row0, n, NULL), 0);
				/* counts in 2 bytes fit (< 501), sums need 4 */
				pack_patch(hi, row0, n, 2, 4, buf, &p);
				assert_int_equal(vox_image_combine_patch(patched, &p, &v, NULL), 0);
				pack_patch(lo, row0, n, 4, 4, buf, &p);
				assert_int_equal(vox_image_combine_patch(patched, &p, &v, NULL), 0);
			}
			assert_same_image(rows, patched);
			vox_image_free(rows);
			vox_image_free(patched);
			vox_image_free(lo);
			vox_image_free(hi);
		}
}

static void test_patch_apply_rebuilds_bands_empty_partial_and_full(void **state)
{
	static uint8_t buf[7 * 9 * 24 + 64];
	(void)state;

	for (int m = 0; m < VOX_MODE_COUNT; m++)
		for (int fill = 0; fill < 3 && m != VOX_MODE_ALPHA; fill++) { /* no patches */
			struct vox_image *a = random_part((enum vox_mode)m, 1, 5, 9);
			struct vox_image *b = random_part((enum vox_mode)m, 0, 0, 4);
			struct vox_image_patch p;

			if (fill != 1) {    /* 0: nothing covered, 2: everything */
				vox_image_clear(a, 1, 5);
				memset(a->mask, fill ? 1 : 0, 63);
			}
			for (uint32_t row0 = 0; row0 < 9; row0 += 4) {
				uint32_t n = row0 + 4 <= 9 ? 4 : 9 - row0;

				pack_patch(a, row0, n, 4, 4, buf, &p);
				assert_int_equal(p.npix, fill == 0 ? 0 : fill == 2 ? 7 * n : p.npix);
				assert_int_equal(vox_image_patch_apply(b, &p, NULL), 0);
			}
			assert_same_image(a, b);
			vox_image_free(a);
			vox_image_free(b);
		}
}

static void test_patches_that_do_not_fit_are_refused(void **state)
{
	static uint8_t buf[7 * 9 * 24 + 64];
	struct vox_image *a = random_part(VOX_MODE_INTEGRATE, 0, 2, 5);
	struct vox_image *b = random_part(VOX_MODE_INTEGRATE, 2, 4, 6);
	struct vox_image *keep = random_part(VOX_MODE_INTEGRATE, 2, 4, 6);
	struct vox_view v = view_z(true);
	struct vox_image_patch p, bad;
	struct vox_err err = { 0 };
	(void)state;

	/* row 0: runs [0,2), [3,5), [6,7) */
	for (int i = 0; i < 7; i++) {
		a->mask[i] = i % 3 != 2;
		a->count[i] = a->mask[i] ? 7 : 0;
	}
	pack_patch(a, 0, 4, 2, 0, buf, &p);
	bad = p;
	bad.npix--;          /* the runs hold more samples than the planes */
	assert_int_equal(vox_image_combine_patch(b, &bad, &v, &err), -EINVAL);
	bad = p;
	bad.nruns--;         /* more runs in the rows than the count */
	assert_int_equal(vox_image_combine_patch(b, &bad, &v, &err), -EINVAL);
	bad = p;
	bad.y0 = 600;        /* rows past the band: y0 + ny must not wrap */
	assert_int_equal(vox_image_combine_patch(b, &bad, &v, &err), -EINVAL);
	bad = p;
	bad.ny = 5;          /* rows outside the band */
	assert_int_equal(vox_image_combine_patch(b, &bad, &v, &err), -EINVAL);
	bad = p;
	bad.count_bytes = 3;
	assert_int_equal(vox_image_combine_patch(b, &bad, &v, &err), -EINVAL);
	bad = p;
	bad.mode = VOX_MODE_VIEW;
	assert_int_equal(vox_image_combine_patch(b, &bad, &v, &err), -EINVAL);
	bad = p;
	bad.z0 = 5, bad.z1 = 6;  /* not adjacent */
	assert_int_equal(vox_image_combine_patch(b, &bad, &v, &err), -EINVAL);
	assert_same_image(b, keep);
	/* the first run past the row's end, then overlapping the next */
	assert_true(p.nruns >= 2 && (buf[0] | buf[1] << 8) >= 2);
	buf[8 + 2] = 8;
	assert_int_equal(vox_image_combine_patch(b, &p, &v, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "run"));
	buf[8 + 2] = buf[8 + 4 + 0] + 1;   /* x1 of run 0 beyond x0 of run 1 */
	assert_int_equal(vox_image_combine_patch(b, &p, &v, &err), -EINVAL);
	vox_image_free(a);
	vox_image_free(b);
	vox_image_free(keep);
}

static void test_image_new_fails_cleanly(void **state)
{
	(void)state;
	assert_null(vox_image_new(0, 4, VOX_MODE_VIEW));
	assert_int_equal(errno, EINVAL);
	assert_null(vox_image_new(4, VOX_IMAGE_MAX + 1, VOX_MODE_VIEW));
	assert_null(vox_image_new(4, 4, VOX_MODE_COUNT));
	for (unsigned long n = 1; n <= 3; n++) {
		vox_alloc_fail_after(n);
		struct vox_image *img = vox_image_new(4, 4, n == 3 ? VOX_MODE_INTEGRATE : VOX_MODE_VIEW);
		vox_alloc_fail_after(0);
		assert_null(img);
		assert_int_equal(errno, ENOMEM);
	}
	for (unsigned long n = 1; n <= 4; n++) {
		vox_alloc_fail_after(n);
		struct vox_image *img = vox_image_new(4, 4, VOX_MODE_MEAN);
		vox_alloc_fail_after(0);
		assert_null(img);
		assert_int_equal(errno, ENOMEM);
	}
	vox_image_free(NULL);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_nearer_slab_wins_where_it_covers),
		cmocka_unit_test(test_mip_takes_the_maximum_and_integrate_sums_counts),
		cmocka_unit_test(test_minip_takes_the_minimum_where_both_cover),
		cmocka_unit_test(test_mean_adds_sums_and_counts_and_divides_at_the_end),
		cmocka_unit_test(test_cue_composites_like_the_view),
		cmocka_unit_test(test_combine_rejects_images_that_do_not_fit),
		cmocka_unit_test(test_combining_band_by_band_equals_combining_whole),
		cmocka_unit_test(test_combining_from_patches_equals_combining_rows),
		cmocka_unit_test(test_patch_apply_rebuilds_bands_empty_partial_and_full),
		cmocka_unit_test(test_patches_that_do_not_fit_are_refused),
		cmocka_unit_test(test_image_new_fails_cleanly),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
