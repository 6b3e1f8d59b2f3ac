/*
 * test_volume.c - the volume object: dimensions, allocation, the row
 * summary, reload-orig and result-as-orig.  The file formats are tested in
 * test_nrrd.c and test_rawvol.c, the specs in test_dataset.c.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "common/alloc.h"
#include "common/dataset.h"
#include "common/error.h"
#include "common/volume.h"
#include "support/fixture.h"
#include "support/volfile.h"

static void test_volume_count_accepts_limits_and_rejects_outside(void **state)
{
	(void)state;
	assert_int_equal(vox_volume_count(7, 5, 3), 105);
	assert_int_equal(vox_volume_count(1, 1, 1), 1);
	assert_int_equal(vox_volume_count(4096, 4096, 64), (size_t)1 << 30);
	assert_int_equal(vox_volume_count(4096, 4096, 65), 0);
	assert_int_equal(vox_volume_count(4096, 4096, 4096), 0);
	assert_int_equal(vox_volume_count(0, 5, 3), 0);
	assert_int_equal(vox_volume_count(7, 4097, 3), 0);
	assert_int_equal(vox_volume_count(7, 5, UINT64_MAX), 0);
}

static void test_volume_check_dims_names_what_and_sizes(void **state)
{
	struct vox_err err;

	(void)state;
	vox_err_clear(&err);
	assert_int_equal(vox_volume_check_dims(7, 5, 3, "x.raw", &err), 0);
	assert_int_equal(err.code, 0);
	assert_int_equal(vox_volume_check_dims(7, 0, 3, "x.raw", &err), -EINVAL);
	vf_assert_msg_names(&err, "x.raw");
	vf_assert_msg_names(&err, "7x0x3");
	assert_int_equal(vox_volume_check_dims(4096, 4096, 4096, "big.nrrd", &err), -EOVERFLOW);
	vf_assert_msg_names(&err, "big.nrrd");
	vf_assert_msg_names(&err, "4096x4096x4096");
	assert_int_equal(vox_volume_check_dims(5000, 1, 1, NULL, NULL), -EINVAL);
}

static void test_volume_new_is_zeroed_with_empty_spans(void **state)
{
	struct vox_volume *v = vox_volume_new(7, 5, 3);

	(void)state;
	assert_non_null(v);
	assert_int_equal(v->dx, 7);
	assert_int_equal(v->dy, 5);
	assert_int_equal(v->dz, 3);
	for (size_t i = 0; i < 105; i++) {
		assert_int_equal(v->src[i], 0);
		assert_int_equal(v->dst[i], 0);
	}
	for (size_t r = 0; r < 15; r++) {
		assert_int_equal(v->span[r].lo, 0);
		assert_int_equal(v->span[r].hi, 0);
		assert_int_equal(v->span[r].max, 0);
	}
	vox_volume_free(v);
}

static void test_volume_new_rejects_bad_dims_with_errno_and_no_allocation(void **state)
{
	unsigned long before = vox_alloc_count();

	(void)state;
	errno = 0;
	assert_null(vox_volume_new(0, 5, 3));
	assert_int_equal(errno, EINVAL);
	errno = 0;
	assert_null(vox_volume_new(7, 4097, 3));
	assert_int_equal(errno, EINVAL);
	errno = 0;
	assert_null(vox_volume_new(4096, 4096, 4096));
	assert_int_equal(errno, EOVERFLOW);
	assert_int_equal(vox_alloc_count(), before);
}

static void test_volume_new_reports_enomem_without_leaking(void **state)
{
	(void)state;
	for (unsigned long n = 1; n <= 4; n++) {
		vox_alloc_fail_after(n);
		errno = 0;
		assert_null(vox_volume_new(7, 5, 3));
		assert_int_equal(errno, ENOMEM);
	}
	vox_alloc_fail_after(0);
}

static void test_volume_free_null_is_noop(void **state)
{
	(void)state;
	vox_volume_free(NULL);
}

static void test_volume_dst_changed_finds_row_extent_and_max(void **state)
{
	struct vox_volume *v = vox_volume_new(10, 4, 1);

	(void)state;
	assert_non_null(v);
	*vox_volume_dst_at(v, 0, 0, 0) = 5;            /* row 0: only x = 0 */
	*vox_volume_dst_at(v, 9, 1, 0) = 200;          /* row 1: only the last x */
	*vox_volume_dst_at(v, 2, 2, 0) = 3;            /* row 2: zeros inside */
	*vox_volume_dst_at(v, 5, 2, 0) = 255;
	*vox_volume_dst_at(v, 7, 2, 0) = 1;
	vox_volume_dst_changed(v);                     /* row 3: all zero */
	assert_int_equal(v->span[0].lo, 0);
	assert_int_equal(v->span[0].hi, 1);
	assert_int_equal(v->span[0].max, 5);
	assert_int_equal(v->span[1].lo, 9);
	assert_int_equal(v->span[1].hi, 10);
	assert_int_equal(v->span[1].max, 200);
	assert_int_equal(v->span[2].lo, 2);
	assert_int_equal(v->span[2].hi, 8);
	assert_int_equal(v->span[2].max, 255);
	assert_int_equal(v->span[3].lo, 0);
	assert_int_equal(v->span[3].hi, 0);
	assert_int_equal(v->span[3].max, 0);

	memset(v->dst, 0, 40);                         /* stale spans are replaced */
	vox_volume_dst_changed(v);
	assert_int_equal(v->span[2].hi, 0);
	assert_int_equal(v->span[2].max, 0);
	vox_volume_free(v);
}

static void test_volume_dst_changed_handles_full_width_rows(void **state)
{
	struct vox_volume *v = vox_volume_new(4096, 2, 1);

	(void)state;
	assert_non_null(v);
	memset(v->dst, 7, 4096);
	v->dst[4095] = 9;
	vox_volume_dst_changed(v);
	assert_int_equal(v->span[0].lo, 0);
	assert_int_equal(v->span[0].hi, 4096);
	assert_int_equal(v->span[0].max, 9);
	assert_int_equal(v->span[1].hi, 0);
	vox_volume_free(v);
}

static void test_volume_dst_changed_matches_a_plain_scan(void **state)
{
	static const uint32_t dims[][3] = { { 37, 11, 5 }, { 61, 40, 2 }, { 64, 33, 1 }, { 1, 9, 2 } };

	(void)state;
	for (size_t i = 0; i < sizeof(dims) / sizeof(dims[0]); i++) {
		uint32_t dx = dims[i][0], rows = dims[i][1] * dims[i][2];
		struct vox_volume *v = vf_pattern_volume(dx, dims[i][1], dims[i][2], 3);

		vf_assert_spans(v);
		/* Margins of every width, zeros and the maximum anywhere inside. */
		memset(v->dst, 0, (size_t)dx * rows);
		for (uint32_t r = 0; r < rows; r++) {
			uint8_t *row = v->dst + (size_t)r * dx;
			uint32_t lo = r % dx, hi = lo + 1 + (r * 7) % (dx - lo);

			vf_random_bytes(row + lo, hi - lo, r);
			for (uint32_t x = lo; x < hi; x++)
				row[x] &= 0x7f;
			row[lo] |= 1;
			row[hi - 1] |= 1;
			row[lo + (r * 5) % (hi - lo)] = (uint8_t)(128 + r % 128);
		}
		vox_volume_dst_changed(v);
		vf_assert_spans(v);
		vox_volume_free(v);
	}
}

static void test_volume_reload_orig_copies_src_and_rebuilds_spans(void **state)
{
	struct vox_volume *v = vox_volume_new(7, 5, 3);

	(void)state;
	assert_non_null(v);
	vf_fill_pattern(v->src, 7, 5, 3, 1);
	memset(v->dst, 42, 105);
	vox_volume_dst_changed(v);
	vox_volume_reload_orig(v);
	assert_memory_equal(v->dst, v->src, 105);
	vf_assert_spans(v);
	vox_volume_free(v);
}

static void test_volume_result_as_orig_copies_dst_to_src(void **state)
{
	struct vox_volume *v = vf_pattern_volume(7, 5, 3, 2);

	(void)state;
	vox_volume_result_as_orig(v);
	assert_memory_equal(v->src, v->dst, 105);
	vox_volume_free(v);
}

#define T(name) cmocka_unit_test_setup_teardown(name, fx_setup, fx_teardown)

int main(void)
{
	const struct CMUnitTest tests[] = {
		T(test_volume_count_accepts_limits_and_rejects_outside),
		T(test_volume_check_dims_names_what_and_sizes),
		T(test_volume_new_is_zeroed_with_empty_spans),
		T(test_volume_new_rejects_bad_dims_with_errno_and_no_allocation),
		T(test_volume_new_reports_enomem_without_leaking),
		T(test_volume_free_null_is_noop),
		T(test_volume_dst_changed_finds_row_extent_and_max),
		T(test_volume_dst_changed_handles_full_width_rows),
		T(test_volume_dst_changed_matches_a_plain_scan),
		T(test_volume_reload_orig_copies_src_and_rebuilds_spans),
		T(test_volume_result_as_orig_copies_dst_to_src),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
