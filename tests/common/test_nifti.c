/*
 * test_nifti.c - NIfTI-1 files (nifti.c): read what nibabel
 * (python3-nibabel, independent software) writes, read nibabel's own test
 * data (real MRI volumes no one here wrote), write files nibabel reads back,
 * and refuse bad files before allocating.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "common/dataset.h"
#include "common/grid.h"
#include "common/nifti.h"
#include "support/fixture.h"
#include "support/python.h"
#include "support/volfile.h"

/* Where Debian's python3-nibabel keeps its test data. */
#define NIB_DATA "/usr/lib/python3/dist-packages/nibabel/tests/data/"

static const char nibabel_writes[] =
	"import nibabel as nib\n"
	"import numpy as np\n"
	"rng = np.random.default_rng(3)\n"
	"a = rng.integers(-2000, 2000, (9, 7, 5), dtype=np.int16)\n"
	"img = nib.Nifti1Image(a, np.diag([0.5, 0.5, 2.0, 1.0]))\n"
	"img.header.set_xyzt_units('mm')\n"
	"img.header.set_slope_inter(0.5, 10.0)\n"
	"nib.save(img, 'i16.nii')\n"
	"a.T.tofile('i16.raw')\n"
	"f = rng.standard_normal((6, 5, 4)).astype(np.float32)\n"
	"nib.save(nib.Nifti1Image(f, np.eye(4)), 'f32.nii.gz')\n"
	"f.T.tofile('f32.raw')\n"
	"be = nib.Nifti1Image(a.astype(np.uint16), np.eye(4), nib.Nifti1Header(endianness='>'))\n"
	"be.set_data_dtype('>u2')\n"
	"nib.save(be, 'be.nii')\n"
	"assert open('be.nii', 'rb').read(4) == b'\\x00\\x00\\x01\\x5c'\n"
	"a.astype(np.uint16).T.tofile('be.raw')\n"
	"lps = np.array([[-1.5, 0, 0, 0], [0, 0, -1.0, 0], [0, 1.2, 0, 0], [0, 0, 0, 1]])\n"
	"nib.save(nib.Nifti1Image(a, lps), 'lps.nii')\n"
	"nib.save(nib.Nifti1Image(rng.integers(0, 9, (4, 3, 2, 3), dtype=np.uint8),\n"
	"                         np.eye(4)), 'four.nii')\n";

static void read_grid(void **state, const char *name, struct vox_grid *g, struct vox_err *err)
{
	char path[PATH_LEN];

	fx_path(state, name, path);
	vox_grid_init(g);
	vox_err_clear(err);
	if (vox_nifti_read(path, g, err))
		fail_msg("%s: %s", name, err->msg);
}

static void test_nifti_reads_what_nibabel_writes(void **state)
{
	struct vox_err err;
	struct vox_grid g;

	py_run(state, nibabel_writes, "python3-nibabel");
	read_grid(state, "i16.nii", &g, &err);
	assert_int_equal(g.dim[0], 9);
	assert_int_equal(g.dim[1], 7);
	assert_int_equal(g.dim[2], 5);
	assert_int_equal(g.type, VOX_SAMPLE_I16);
	assert_float_equal(g.spacing[0], 0.5, 1e-6);
	assert_float_equal(g.spacing[2], 2.0, 1e-6);
	assert_string_equal(g.unit, "mm");
	assert_float_equal(g.slope, 0.5, 1e-9);
	assert_float_equal(g.inter, 10.0, 1e-9);
	assert_non_null(strstr(g.orient, "x->R y->A z->S"));
	py_expect_samples(state, &g, "i16.raw");
	vox_grid_release(&g);

	read_grid(state, "f32.nii.gz", &g, &err);
	assert_int_equal(g.type, VOX_SAMPLE_F32);
	py_expect_samples(state, &g, "f32.raw");
	vox_grid_release(&g);

	read_grid(state, "be.nii", &g, &err);
	assert_int_equal(g.type, VOX_SAMPLE_U16);
	py_expect_samples(state, &g, "be.raw");
	vox_grid_release(&g);

	/* our x runs to the left, y up (superior), z backwards (posterior) */
	read_grid(state, "lps.nii", &g, &err);
	assert_non_null(strstr(g.orient, "x->L y->S z->P"));
	assert_float_equal(g.spacing[1], 1.2, 1e-6);
	vox_grid_release(&g);

	read_grid(state, "four.nii", &g, &err);
	assert_int_equal(g.dim[2], 2);
	assert_non_null(strstr(err.warn, "first"));
	vox_grid_release(&g);
}

/* nibabel's own test data: real scans, not written by us. */
static void test_nifti_reads_nibabels_real_mri_volumes(void **state)
{
	static const char dump[] =
		"import nibabel as nib\n"
		"import numpy as np\n"
		"d = '" NIB_DATA "'\n"
		"a = nib.load(d + 'anatomical.nii')\n"
		"np.asarray(a.dataobj.get_unscaled()).astype(np.int16).T.tofile('anat.raw')\n"
		"e = nib.load(d + 'example4d.nii.gz')\n"
		"np.asarray(e.dataobj.get_unscaled())[..., 0].astype(np.int16).T.tofile('ex4d.raw')\n"
		"print(a.shape, a.get_data_dtype(), e.shape, e.get_data_dtype())\n";
	struct vox_dataset_info info;
	struct vox_volume *v = NULL;
	struct vox_err err;
	struct vox_grid g;
	char path[PATH_LEN];

	py_run(state, dump, "python3-nibabel");
	vox_grid_init(&g);
	vox_err_clear(&err);
	if (vox_nifti_read(NIB_DATA "example4d.nii.gz", &g, &err))
		fail_msg("%s", err.msg);
	assert_int_equal(g.dim[0], 128);
	assert_int_equal(g.dim[1], 96);
	assert_int_equal(g.dim[2], 24);
	assert_int_equal(g.type, VOX_SAMPLE_I16);
	assert_float_equal(g.spacing[0], 2.0, 1e-6);
	assert_float_equal(g.spacing[2], 2.2, 1e-6);
	assert_non_null(strstr(err.warn, "2 volumes"));
	py_expect_samples(state, &g, "ex4d.raw");
	vox_grid_release(&g);

	vox_grid_init(&g);
	if (vox_nifti_read(NIB_DATA "anatomical.nii", &g, &err))
		fail_msg("%s", err.msg);
	assert_int_equal(g.type, VOX_SAMPLE_I16);
	py_expect_samples(state, &g, "anat.raw");
	vox_grid_release(&g);

	/* as a volume: windowed to 8 bits, 2.2 mm slices resampled to 2 mm: 24 -> 26 */
	if (vox_dataset_load_opts(NIB_DATA "example4d.nii.gz", NULL, &v, &info, &err))
		fail_msg("%s", err.msg);
	assert_int_equal(v->dx, 128);
	assert_int_equal(v->dy, 96);
	assert_int_equal(v->dz, 26);
	assert_true(info.windowed && info.window.automatic && info.resampled);
	assert_float_equal(v->spacing[2], 2.0, 1e-9);
	assert_string_equal(v->unit, "mm");
	vox_dataset_describe("example4d", &info, v, path, sizeof(path));
	assert_non_null(strstr(path, "NIfTI-1 int16 128x96x24, voxel 2x2x2.2 mm"));
	assert_non_null(strstr(path, "resampled to 128x96x26"));
	vox_volume_free(v);
}

static void test_nifti_written_files_are_read_back_by_nibabel(void **state)
{
	static const char check[] =
		"import nibabel as nib\n"
		"import numpy as np\n"
		"want = np.fromfile('ours.raw', dtype=np.uint8).reshape(4, 6, 10).T\n"
		"for name in ('ours.nii', 'ours.nii.gz'):\n"
		"    img = nib.load(name)\n"
		"    assert img.shape == (10, 6, 4), img.shape\n"
		"    assert np.allclose(img.header.get_zooms(), (0.8, 0.8, 0.8)), img.header.get_zooms()\n"
		"    assert img.header.get_xyzt_units()[0] == 'mm'\n"
		"    assert (np.asarray(img.dataobj) == want).all(), name\n";
	struct vox_volume *v = vf_pattern_volume(10, 6, 4, 5), *back;
	struct vox_err err = { 0 };
	char path[PATH_LEN];

	for (int i = 0; i < 3; i++)
		v->spacing[i] = 0.8;
	snprintf(v->unit, sizeof(v->unit), "mm");
	fx_path(state, "ours.raw", path);
	fx_write_file(path, v->dst, 240);
	fx_path(state, "ours.nii", path);
	assert_int_equal(vox_dataset_save(v, path, false, &err), 0);
	back = vf_load_ok(path, &err);
	assert_memory_equal(back->dst, v->dst, 240);
	assert_float_equal(back->spacing[1], 0.8, 1e-6);
	vox_volume_free(back);
	fx_path(state, "ours.nii.gz", path);
	assert_int_equal(vox_dataset_save(v, path, false, &err), 0);
	back = vf_load_ok(path, &err);
	assert_memory_equal(back->dst, v->dst, 240);
	vox_volume_free(back);
	py_run(state, check, "python3-nibabel");
	vox_volume_free(v);
}

static void put16(uint8_t *b, size_t off, int16_t v)
{
	memcpy(b + off, &v, 2);
}

static void test_nifti_rejects_bad_files_before_allocating(void **state)
{
	struct vox_volume *v = vf_pattern_volume(6, 5, 4, 2), *keep;
	struct vox_err err = { 0 };
	char path[PATH_LEN], bad[PATH_LEN];
	uint8_t *buf, *gz;
	size_t n, len;

	fx_path(state, "ok.nii", path);
	assert_int_equal(vox_dataset_save(v, path, false, &err), 0);
	buf = fx_read_file(path, &n);
	fx_path(state, "bad.nii", bad);
	/* truncated header, truncated data */
	fx_write_file(bad, buf, 200);
	vf_expect_load_error(bad, -EPROTO, "header truncated", true);
	fx_write_file(bad, buf, n - 10);
	vf_expect_load_error(bad, -EPROTO, "truncated", true);
	/* a header claiming 32767^3 voxels */
	for (int i = 0; i < 3; i++)
		put16(buf, 42 + 2 * (size_t)i, 32767);
	fx_write_file(bad, buf, n);
	vf_expect_load_error(bad, -EINVAL, "out of range", true);
	/* 1000^3 in a 472-byte file: refused before allocating the gigabyte */
	for (int i = 0; i < 3; i++)
		put16(buf, 42 + 2 * (size_t)i, 1000);
	fx_write_file(bad, buf, n);
	vf_expect_load_error(bad, -EPROTO, "cannot hold", true);
	gz = vf_gzip_bytes(buf, n, &len);
	fx_write_file(bad, gz, len);
	vf_expect_load_error(bad, -EPROTO, "gzip", true);
	/* corrupt gzip data after a good start */
	for (int i = 0; i < 3; i++)
		put16(buf, 42 + 2 * (size_t)i, (int16_t)(i == 0 ? 6 : i == 1 ? 5 : 4));
	free(gz);
	gz = vf_gzip_bytes(buf, n, &len);
	gz[len - 8] ^= 0xff;  /* the CRC of the data */
	fx_write_file(bad, gz, len);
	vf_expect_load_error(bad, -EPROTO, bad, false);
	free(gz);
	/* a datatype we do not read (complex64), a .hdr/.img pair, a bad offset */
	put16(buf, 70, 32);
	fx_write_file(bad, buf, n);
	vf_expect_load_error(bad, -EINVAL, "datatype 32", true);
	put16(buf, 70, 2);
	memcpy(buf + 344, "ni1", 4);
	fx_write_file(bad, buf, n);
	vf_expect_load_error(bad, -EINVAL, ".hdr/.img", true);
	memcpy(buf + 344, "n+1", 4);
	memset(buf + 108, 0, 4);
	fx_write_file(bad, buf, n);
	vf_expect_load_error(bad, -EPROTO, "vox_offset", true);
	free(buf);
	/* a failed load leaves what the caller holds */
	keep = v;
	assert_int_equal(vox_dataset_load(bad, &v, &err), -EPROTO);
	assert_ptr_equal(v, keep);
	vox_volume_free(v);
}

#define T(name) cmocka_unit_test_setup_teardown(name, fx_setup, fx_teardown)

int main(void)
{
	const struct CMUnitTest tests[] = {
		T(test_nifti_reads_what_nibabel_writes),
		T(test_nifti_reads_nibabels_real_mri_volumes),
		T(test_nifti_written_files_are_read_back_by_nibabel),
		T(test_nifti_rejects_bad_files_before_allocating),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
