/*
 * test_slices.c - a folder of numbered slices (slices.c, pgm.c): natural
 * number order, PGM (8 and 16-bit, written by numpy), one-page TIFFs
 * (tifffile), PNG, globs, and the mismatches and bad slices refused.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "common/dataset.h"
#include "common/grid.h"
#include "common/png.h"
#include "common/slices.h"
#include "support/fixture.h"
#include "support/python.h"
#include "support/volfile.h"

static const char write_slices[] =
	"import tifffile\n"
	"import numpy as np\n"
	"os.mkdir('pgm'); os.mkdir('pgm16'); os.mkdir('tif'); os.mkdir('mixed')\n"
	"for k in range(12):\n"
	"    a = np.full((5, 7), 10 * k, dtype=np.uint8); a[0, 0] = k\n"
	"    with open('pgm/slice%d.pgm' % (k + 1), 'wb') as f:\n"
	"        f.write(b'P5\\n# made by numpy\\n7 5\\n255\\n' + a.tobytes())\n"
	"    b = (a.astype('>u2') * 257)\n"
	"    with open('pgm16/s_%03d.pgm' % k, 'wb') as f:\n"
	"        f.write(b'P5 7 5 65535\\n' + b.tobytes())\n"
	"    tifffile.imwrite('tif/img%d.tif' % (k + 1), a.astype(np.uint16) * 100,\n"
	"                     resolution=(4.0, 4.0), photometric='minisblack')\n"
	"open('pgm/notes.txt', 'w').write('not a slice')\n"
	"tifffile.imwrite('mixed/a1.tif', np.zeros((5, 7), np.uint8), photometric='minisblack')\n"
	"tifffile.imwrite('mixed/a2.tif', np.zeros((6, 7), np.uint8), photometric='minisblack')\n"
	"tifffile.imwrite('stack.tif', np.zeros((2, 5, 7), np.uint8), photometric='minisblack')\n"
	"open('bad.pgm', 'wb').write(b'P5\\n7 5\\n255\\n' + bytes(20))\n";

static void load_grid(const char *where, struct vox_grid *g)
{
	struct vox_err err = { 0 };

	vox_grid_init(g);
	if (vox_slices_read(where, g, &err))
		fail_msg("%s: %s", where, err.msg);
}

static void test_slices_natural_order_compares_numbers(void **state)
{
	(void)state;
	assert_true(vox_slices_natcmp("s2.png", "s10.png") < 0);
	assert_true(vox_slices_natcmp("s10.png", "s9.png") > 0);
	assert_true(vox_slices_natcmp("s007.png", "s7.png") == 0);
	assert_true(vox_slices_natcmp("a1b2", "a1b10") < 0);
	assert_true(vox_slices_natcmp("a", "ab") < 0);
	assert_true(vox_slices_natcmp("img_99", "img_100") < 0);
}

static void test_slices_reads_pgm_and_tiff_folders_in_number_order(void **state)
{
	char where[PATH_LEN];
	struct vox_grid g;

	py_run(state, write_slices, "python3-tifffile");
	fx_path(state, "pgm", where);
	load_grid(where, &g);
	assert_int_equal(g.dim[0], 7);
	assert_int_equal(g.dim[1], 5);
	assert_int_equal(g.dim[2], 12);
	assert_int_equal(g.type, VOX_SAMPLE_U8);
	for (unsigned k = 0; k < 12; k++) {
		const uint8_t *s = (const uint8_t *)g.data + k * 35;

		assert_int_equal(s[0], k);          /* slice10 after slice9, not after slice1 */
		assert_int_equal(s[34], 10 * k);
	}
	vox_grid_release(&g);

	fx_path(state, "pgm16", where);
	load_grid(where, &g);
	assert_int_equal(g.type, VOX_SAMPLE_U16);
	assert_int_equal(((uint16_t *)g.data)[11 * 35 + 1], 110 * 257);
	vox_grid_release(&g);

	fx_path(state, "tif/img*.tif", where);
	load_grid(where, &g);
	assert_int_equal(g.dim[2], 12);
	assert_int_equal(g.type, VOX_SAMPLE_U16);
	assert_int_equal(((uint16_t *)g.data)[10 * 35 + 1], 10000);
	/* tifffile's resolution unit is the inch: 4 pixels per inch, 6.35 mm each */
	assert_float_equal(g.spacing[0], 25.4 / 4, 1e-6);
	assert_string_equal(g.unit, "mm");
	vox_grid_release(&g);
}

static void test_slices_load_as_a_volume_through_the_spec(void **state)
{
	struct vox_volume *v = NULL;
	struct vox_err err = { 0 };
	char spec[PATH_LEN + 32], path[PATH_LEN];
	uint8_t pix[4 * 3];

	fx_path(state, "png", path);
	assert_int_equal(mkdir(path, 0755), 0);
	for (int k = 0; k < 3; k++) {
		memset(pix, 50 * k + 1, sizeof(pix));
		snprintf(spec, sizeof(spec), "%s/p%d.png", path, k + 1);
		assert_int_equal(vox_png_write_grey(spec, pix, 4, 3, &err), 0);
	}
	snprintf(spec, sizeof(spec), "slices:%s", path);
	v = vf_load_ok(spec, &err);
	assert_int_equal(v->dz, 3);
	assert_int_equal(v->dst[2 * 12], 101);
	vox_volume_free(v);
}

static void test_slices_refuse_mismatches_and_bad_slices(void **state)
{
	char spec[PATH_LEN + 16], path[PATH_LEN];

	py_run(state, write_slices, "python3-tifffile");
	fx_path(state, "mixed", path);
	snprintf(spec, sizeof(spec), "slices:%s", path);
	vf_expect_load_error(spec, -EINVAL, "a2.tif: 7x6", false);
	fx_path(state, "stack.tif", path);
	snprintf(spec, sizeof(spec), "slices:%s", path);
	vf_expect_load_error(spec, -EINVAL, "several pages", false);
	fx_path(state, "bad.pgm", path);
	snprintf(spec, sizeof(spec), "slices:%s", path);
	vf_expect_load_error(spec, -EPROTO, "bad.pgm", false);
	fx_path(state, "none*.png", path);
	snprintf(spec, sizeof(spec), "slices:%s", path);
	vf_expect_load_error(spec, -ENOENT, "no slice images", false);
}

#define T(name) cmocka_unit_test_setup_teardown(name, fx_setup, fx_teardown)

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_slices_natural_order_compares_numbers),
		T(test_slices_reads_pgm_and_tiff_folders_in_number_order),
		T(test_slices_load_as_a_volume_through_the_spec),
		T(test_slices_refuse_mismatches_and_bad_slices),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
