/* load with its N-th and every later allocation failing (tests/support/nomem.c; `make faults`). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <stdio.h>

#include "common/alloc.h"
#include "common/dataset.h"
#include "common/nrrd.h"
#include "support/fixture.h"
#include "support/scene.h"
#include "support/nomem.h"

#define WALK_MAX 4000

static void test_nomem_load_fails_cleanly_at_every_allocation(void **state)
{
	(void)state;
	nomem_walk(OP_LOAD, false);
}

/* The root's own load of a file: every allocation of the NRRD reader. */
static void test_nomem_reading_a_volume_file_fails_cleanly_at_every_allocation(void **state)
{
	char path[PATH_LEN];
	struct vox_volume *v = scene_volume(16, 12, 10), *got = NULL;
	struct vox_err err = { 0 };
	unsigned long n;
	int rc = -ENOMEM;

	scene_fill_random(v, 3, 50);
	fx_path(state, "v.nrrd", path);
	assert_int_equal(vox_nrrd_save(v, path, true, &err), 0);
	for (n = 1; n <= WALK_MAX && rc; n++) {
		struct vox_err e = { 0 };
		vox_alloc_fail_after(n);
		rc = vox_dataset_load(path, &got, &e);
		vox_alloc_fail_after(0);
		if (rc) {
			assert_null(got);
			assert_int_equal(rc, -ENOMEM);
			assert_true(e.msg[0] != '\0');
		}
	}
	printf("nomem: reading a gzip NRRD: %lu allocation points walked\n", n - 1);
	assert_int_equal(rc, 0);
	assert_memory_equal(got->dst, v->dst, (size_t)v->dx * v->dy * v->dz);
	vox_volume_free(got);
	vox_volume_free(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_nomem_load_fails_cleanly_at_every_allocation),
		cmocka_unit_test_setup_teardown(
			test_nomem_reading_a_volume_file_fails_cleanly_at_every_allocation, fx_setup,
			fx_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
