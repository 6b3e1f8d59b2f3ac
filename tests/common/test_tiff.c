/*
 * test_tiff.c - TIFF stacks (tiff.c): read what tifffile (python3-tifffile,
 * independent software) writes in every layout we claim, write stacks that
 * tifffile reads back with ImageJ's voxel size, and refuse bad files
 * before allocating.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/dataset.h"
#include "common/grid.h"
#include "common/lut.h"
#include "common/tiff.h"
#include "support/fixture.h"
#include "support/python.h"
#include "support/volfile.h"

static const char tifffile_writes[] =
	"import tifffile\n"
	"import numpy as np\n"
	"rng = np.random.default_rng(7)\n"
	"a = rng.integers(0, 256, (5, 12, 9), dtype=np.uint8)\n"
	"tifffile.imwrite('u8.tif', a, imagej=True, resolution=(2.0, 2.0),\n"
	"                 metadata={'spacing': 2.5, 'unit': 'um', 'axes': 'ZYX'})\n"
	"a.tofile('u8.raw')\n"
	"b = rng.integers(0, 4096, (4, 40, 33), dtype=np.uint16)\n"
	"tifffile.imwrite('u16tiles.tif', b, tile=(16, 16), compression='zlib',\n"
	"                 photometric='minisblack')\n"
	"b.tofile('u16tiles.raw')\n"
	"c = rng.standard_normal((3, 7, 6)).astype(np.float32)\n"
	"tifffile.imwrite('f32.tif', c, photometric='minisblack')\n"
	"c.tofile('f32.raw')\n"
	"d = rng.integers(-3000, 3000, (3, 8, 10), dtype=np.int16)\n"
	"tifffile.imwrite('i16strips.tif', d, rowsperstrip=3, compression='zlib',\n"
	"                 photometric='minisblack')\n"
	"d.tofile('i16strips.raw')\n"
	"tifffile.imwrite('white.tif', a, photometric='miniswhite')\n"
	"(255 - a).tofile('white.raw')\n"
	"tifffile.imwrite('be16.tif', b, byteorder='>', photometric='minisblack')\n"
	"tifffile.imwrite('rgb.tif', rng.integers(0, 256, (2, 5, 6, 3), dtype=np.uint8),\n"
	"                 photometric='rgb')\n"
	"tifffile.imwrite('cm.tif', a[0], resolution=(40.0, 20.0, 'CENTIMETER'))\n"
	"a[0].tofile('a0.raw')\n"
	"h = rng.integers(0, 256, (2, 3, 4, 5), dtype=np.uint8)\n"
	"tifffile.imwrite('hyper.tif', h, imagej=True, metadata={'axes': 'ZCYX'})\n";

/* Read @name into a grid and compare its samples with @raw (what numpy wrote). */
static void expect_grid(void **state, const char *name, const char *raw, uint32_t dx, uint32_t dy,
			uint32_t dz, enum vox_sample type, struct vox_grid *g)
{
	char path[PATH_LEN];
	struct vox_err err = { 0 };
	uint8_t *want;
	size_t n;

	fx_path(state, name, path);
	vox_grid_init(g);
	if (vox_tiff_read(path, g, &err))
		fail_msg("%s: %s", name, err.msg);
	assert_int_equal(g->dim[0], dx);
	assert_int_equal(g->dim[1], dy);
	assert_int_equal(g->dim[2], dz);
	assert_int_equal(g->type, type);
	fx_path(state, raw, path);
	want = fx_read_file(path, &n);
	assert_int_equal(n, vox_grid_count(g) * vox_sample_size(type));
	assert_memory_equal(g->data, want, n);
	free(want);
}

static void test_tiff_reads_what_tifffile_writes(void **state)
{
	struct vox_grid g;

	py_run(state, tifffile_writes, "python3-tifffile");
	expect_grid(state, "u8.tif", "u8.raw", 9, 12, 5, VOX_SAMPLE_U8, &g);
	assert_true(g.have_spacing[0] && g.have_spacing[1] && g.have_spacing[2]);
	assert_float_equal(g.spacing[0], 0.5, 1e-6);
	assert_float_equal(g.spacing[1], 0.5, 1e-6);
	assert_float_equal(g.spacing[2], 2.5, 1e-6);
	assert_string_equal(g.unit, "um");
	assert_string_equal(g.format, "TIFF");
	vox_grid_release(&g);
	expect_grid(state, "u16tiles.tif", "u16tiles.raw", 33, 40, 4, VOX_SAMPLE_U16, &g);
	vox_grid_release(&g);
	expect_grid(state, "be16.tif", "u16tiles.raw", 33, 40, 4, VOX_SAMPLE_U16, &g);
	vox_grid_release(&g);
	expect_grid(state, "f32.tif", "f32.raw", 6, 7, 3, VOX_SAMPLE_F32, &g);
	vox_grid_release(&g);
	expect_grid(state, "i16strips.tif", "i16strips.raw", 10, 8, 3, VOX_SAMPLE_I16, &g);
	vox_grid_release(&g);
	expect_grid(state, "white.tif", "white.raw", 9, 12, 5, VOX_SAMPLE_U8, &g);
	vox_grid_release(&g);
	/* 40 and 20 pixels per centimetre: 0.25 mm by 0.5 mm */
	expect_grid(state, "cm.tif", "a0.raw", 9, 12, 1, VOX_SAMPLE_U8, &g);
	assert_float_equal(g.spacing[0], 0.25, 1e-6);
	assert_float_equal(g.spacing[1], 0.5, 1e-6);
	assert_false(g.have_spacing[2]);
	assert_string_equal(g.unit, "mm");
	vox_grid_release(&g);
}

static void test_tiff_stack_loads_with_its_voxel_size_as_cubic_voxels(void **state)
{
	struct vox_dataset_info info;
	struct vox_volume *v = NULL;
	struct vox_err err = { 0 };
	char path[PATH_LEN];

	py_run(state, tifffile_writes, "python3-tifffile");
	fx_path(state, "u8.tif", path);
	if (vox_dataset_load_opts(path, NULL, &v, &info, &err))
		fail_msg("%s", err.msg);
	/* 0.5 x 0.5 x 2.5 um: five slices become 25 of 0.5 um */
	assert_int_equal(v->dx, 9);
	assert_int_equal(v->dy, 12);
	assert_int_equal(v->dz, 25);
	assert_true(info.resampled);
	assert_false(info.windowed);
	assert_float_equal(v->spacing[2], 0.5, 1e-9);
	assert_string_equal(v->unit, "um");
	vox_volume_free(v);
	/* 16-bit: the automatic window maps the 0.5..99.5 percentiles to 0..255 */
	fx_path(state, "u16tiles.tif", path);
	if (vox_dataset_load_opts(path, NULL, &v, &info, &err))
		fail_msg("%s", err.msg);
	assert_true(info.windowed && info.window.automatic);
	assert_true(info.window.lo >= 0 && info.window.lo < 100);
	assert_true(info.window.hi > 3990 && info.window.hi <= 4095);
	vox_volume_free(v);
}

static void test_tiff_written_stack_is_read_back_by_tifffile_with_imagej_spacing(void **state)
{
	static const char check[] =
		"import tifffile\n"
		"import numpy as np\n"
		"with tifffile.TiffFile('ours.tif') as t:\n"
		"    assert t.is_imagej, 'not an ImageJ file'\n"
		"    md = t.imagej_metadata\n"
		"    assert abs(md['spacing'] - 0.75) < 1e-6, md\n"
		"    assert md['unit'] == 'micron', md\n"
		"    assert md['images'] == 6, md\n"
		"    xr = t.pages[0].tags['XResolution'].value\n"
		"    assert abs(xr[0] / xr[1] - 1 / 0.75) < 1e-4, xr\n"
		"    data = t.asarray()\n"
		"want = np.fromfile('ours.raw', dtype=np.uint8).reshape(6, 10, 14)\n"
		"assert data.shape == want.shape, data.shape\n"
		"assert (data == want).all()\n";
	struct vox_volume *v = vf_pattern_volume(14, 10, 6, 3), *back = NULL;
	struct vox_err err = { 0 };
	char path[PATH_LEN];

	for (int i = 0; i < 3; i++)
		v->spacing[i] = 0.75;
	snprintf(v->unit, sizeof(v->unit), "um");
	fx_path(state, "ours.raw", path);
	fx_write_file(path, v->dst, 14 * 10 * 6);
	fx_path(state, "ours.tif", path);
	if (vox_dataset_save(v, path, false, &err))
		fail_msg("%s", err.msg);
	py_run(state, check, "python3-tifffile");
	back = vf_load_ok(path, &err);
	assert_int_equal(back->dz, 6);
	assert_memory_equal(back->dst, v->dst, 14 * 10 * 6);
	assert_float_equal(back->spacing[2], 0.75, 1e-6);
	assert_string_equal(back->unit, "um");
	vox_volume_free(back);
	vox_volume_free(v);
}

/* A one-page little-endian TIFF of @w x @h 16-bit samples whose one strip holds 10 bytes. */
static void write_lying_tiff(const char *path, uint32_t w, uint32_t h)
{
	uint8_t b[256] = { 'I', 'I', 42, 0, 8, 0, 0, 0 };
	static const uint16_t tags[][2] = { { 256, 4 }, { 257, 4 }, { 258, 3 }, { 259, 3 },
					    { 262, 3 }, { 273, 4 }, { 278, 4 }, { 279, 4 } };
	uint32_t vals[] = { w, h, 16, 1, 1, 200, h, 10 };
	size_t p = 10;

	b[8] = 8;
	for (int i = 0; i < 8; i++, p += 12) {
		memcpy(b + p, &tags[i][0], 2);
		memcpy(b + p + 2, &tags[i][1], 2);
		b[p + 4] = 1;
		memcpy(b + p + 8, &vals[i], 4);
	}
	fx_write_file(path, b, 210);
}

static void test_tiff_rejects_bad_files_and_leaves_the_volume_untouched(void **state)
{
	struct vox_volume *keep = (struct vox_volume *)&keep, *v = keep;
	struct vox_err err;
	char path[PATH_LEN], cut[PATH_LEN];
	unsigned long before;
	uint8_t *buf;
	size_t n;

	py_run(state, tifffile_writes, "python3-tifffile");
	fx_path(state, "rgb.tif", path);
	vf_expect_load_error(path, -EINVAL, "not grey", true);
	fx_path(state, "hyper.tif", path);
	vf_expect_load_error(path, -EINVAL, "channels", false);
	/* truncated: half the file */
	fx_path(state, "u16tiles.tif", path);
	buf = fx_read_file(path, &n);
	fx_path(state, "cut.tif", cut);
	fx_write_file(cut, buf, n / 2);
	vf_expect_load_error(cut, -EPROTO, cut, false);
	/* corrupt: the first directory's offset points past the end */
	memset(buf + 4, 0xf0, 4);
	fx_write_file(cut, buf, n);
	vf_expect_load_error(cut, -EPROTO, cut, true);
	free(buf);
	/* a header claiming 4000 x 4000 16-bit samples in 10 bytes: refused before allocating */
	fx_path(state, "lie.tif", path);
	write_lying_tiff(path, 4000, 4000);
	vf_expect_load_error(path, -EPROTO, "too few", true);
	write_lying_tiff(path, 5000, 4);
	vf_expect_load_error(path, -EINVAL, "out of range", true);
	vox_err_clear(&err);
	before = vox_alloc_count();
	assert_int_equal(vox_dataset_load(path, &v, &err), -EINVAL);
	assert_ptr_equal(v, keep);
	assert_int_equal(vox_alloc_count(), before);
}

static void test_tiff_pages_write_frames_and_survive_allocation_failures(void **state)
{
	uint8_t pix[6 * 4];
	char path[PATH_LEN];
	struct vox_err err = { 0 };
	struct vox_tiff_pages *t;
	struct vox_grid g;
	unsigned long n;

	for (size_t i = 0; i < sizeof(pix); i++)
		pix[i] = (uint8_t)(i * 9);
	fx_path(state, "pages.tif", path);
	t = vox_tiff_pages_new();
	assert_non_null(t);
	assert_int_equal(vox_tiff_pages_save(t, path, &err), -EINVAL);   /* no page */
	assert_int_equal(access(path, F_OK), -1);
	for (n = 1; n < 100; n++) {
		int rc = -ENOMEM;

		vox_alloc_fail_after(n);
		t = vox_tiff_pages_new();
		if (t) {
			rc = vox_tiff_pages_add(t, pix, 6, 4, NULL, &err);
			if (rc == 0)
				rc = vox_tiff_pages_add(t, pix, 6, 4, vox_lut_builtin(0), &err);
			if (rc == 0)
				rc = vox_tiff_pages_save(t, path, &err);
			else
				vox_tiff_pages_free(t);
		}
		vox_alloc_fail_after(0);
		if (rc == 0)
			break;
		assert_int_equal(rc, -ENOMEM);
		assert_int_equal(access(path, F_OK), -1);
	}
	assert_true(n > 1 && n < 100);
	/* two grey pages of the image, read back by our reader */
	vox_grid_init(&g);
	assert_int_equal(vox_tiff_read(path, &g, &err), 0);
	assert_int_equal(g.dim[2], 2);
	assert_memory_equal((uint8_t *)g.data + 24, pix, 24);
	vox_grid_release(&g);
}

#define T(name) cmocka_unit_test_setup_teardown(name, fx_setup, fx_teardown)

int main(void)
{
	const struct CMUnitTest tests[] = {
		T(test_tiff_reads_what_tifffile_writes),
		T(test_tiff_stack_loads_with_its_voxel_size_as_cubic_voxels),
		T(test_tiff_written_stack_is_read_back_by_tifffile_with_imagej_spacing),
		T(test_tiff_rejects_bad_files_and_leaves_the_volume_untouched),
		T(test_tiff_pages_write_frames_and_survive_allocation_failures),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
