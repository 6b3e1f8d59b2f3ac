/*
 * test_dicom.c - DICOM series (dicom.c over GDCM): read series that pydicom
 * (python3-pydicom, independent software) writes at test time, ordered by
 * position and not by name, spaced by PixelSpacing and position (never
 * SliceThickness), rescaled, masked to the bits stored; found by content
 * through dataset.h; and bad files and series refused with their reason.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/dataset.h"
#include "common/dicom.h"
#include "common/dicom_file.h"
#include "common/grid.h"
#include "support/fixture.h"
#include "support/python.h"

#ifndef VOX_HAVE_DICOM
#error "the Makefile says whether this build has a DICOM backend"
#endif

/*
 * write(dir, name, pixels, position, ...) writes one slice; each series'
 * expected samples go to DIR.raw in the order along the slice normal.  The
 * file names run against the positions, and SliceThickness lies (9 mm).
 */
static const char pydicom_writes[] =
	"import os, numpy as np, pydicom\n"
	"from pydicom.dataset import Dataset, FileMetaDataset\n"
	"from pydicom.uid import ExplicitVRLittleEndian, ExplicitVRBigEndian, generate_uid\n"
	"CT = '1.2.840.10008.5.1.4.1.1.2'\n"
	"series = {}\n"
	"def write(d, name, a, pos, orient=(1, 0, 0, 0, 1, 0), ps=(0.6, 0.7), slope=None,\n"
	"          inter=None, stored=None, uid=None, pixels=True, big=False):\n"
	"    os.makedirs(d, exist_ok=True)\n"
	"    m = FileMetaDataset()\n"
	"    m.MediaStorageSOPClassUID = CT\n"
	"    m.MediaStorageSOPInstanceUID = generate_uid()\n"
	"    m.TransferSyntaxUID = ExplicitVRBigEndian if big else ExplicitVRLittleEndian\n"
	"    ds = Dataset()\n"
	"    ds.file_meta = m\n"
	"    ds.is_little_endian = not big\n"
	"    ds.is_implicit_VR = False\n"
	"    ds.SOPClassUID = CT\n"
	"    ds.SOPInstanceUID = m.MediaStorageSOPInstanceUID\n"
	"    ds.StudyInstanceUID = '1.2.3.4'\n"
	"    ds.SeriesInstanceUID = uid or series.setdefault(d, generate_uid())\n"
	"    ds.Modality = 'CT'\n"
	"    ds.Rows, ds.Columns = a.shape\n"
	"    ds.SamplesPerPixel = 1\n"
	"    ds.PhotometricInterpretation = 'MONOCHROME2'\n"
	"    bits = a.dtype.itemsize * 8\n"
	"    ds.BitsAllocated = bits\n"
	"    ds.BitsStored = stored or bits\n"
	"    ds.HighBit = ds.BitsStored - 1\n"
	"    ds.PixelRepresentation = 1 if a.dtype.kind == 'i' else 0\n"
	"    ds.PixelSpacing = list(ps)\n"
	"    ds.SliceThickness = 9\n"
	"    if pos is not None: ds.ImagePositionPatient = list(pos)\n"
	"    ds.ImageOrientationPatient = list(orient)\n"
	"    if slope is not None: ds.RescaleSlope = slope\n"
	"    if inter is not None: ds.RescaleIntercept = inter\n"
	"    if pixels:\n"
	"        ds.PixelData = (a.astype(a.dtype.newbyteorder('>')) if big else a).tobytes()\n"
	"    ds.save_as(os.path.join(d, name), write_like_original=False)\n"
	"rng = np.random.default_rng(5)\n"
	"ct = rng.integers(-1000, 3000, (5, 6, 7), dtype=np.int16)\n"
	"for k in range(5):\n"
	"    write('ct', 'im%d.dcm' % (5 - k), ct[k], (-20, 30, 10 + 2.5 * k), slope=1,\n"
	"          inter=-1024)\n"
	"ct.tofile('ct.raw')\n"
	"u8 = rng.integers(0, 256, (3, 4, 5), dtype=np.uint8)\n"
	"for k in range(3):\n"
	"    write('u8', 'a%d' % k, u8[k], (0, 0, -4.0 * k), ps=(1.5, 1.5))\n"
	"u8[::-1].tofile('u8.raw')\n"
	"u12 = rng.integers(0, 4096, (2, 3, 4), dtype=np.uint16)\n"
	"overlay = u12 | (rng.integers(0, 16, u12.shape, dtype=np.uint16) << 12)\n"
	"for k in range(2):\n"
	"    write('u12', 's%d' % k, overlay[k], (0, 0, k), stored=12, ps=(1, 1), big=True)\n"
	"u12.tofile('u12.raw')\n"
	"# sagittal: rows along +y (P), columns along -z (I), normal -x (R)\n"
	"sag = rng.integers(0, 60000, (4, 3, 5), dtype=np.uint16)\n"
	"for k in range(4):\n"
	"    write('sag', 'x%d' % k, sag[k], (7.0 - 2 * k, 0, 0), orient=(0, 1, 0, 0, 0, -1))\n"
	"sag.tofile('sag.raw')\n"
	"pet = rng.integers(0, 1000, (3, 2, 2), dtype=np.uint16)\n"
	"for k in range(3):\n"
	"    write('pet', 'p%d' % k, pet[k], (0, 0, 3 * k), slope=0.5 * (k + 1), inter=k)\n"
	"np.array([pet[k] * 0.5 * (k + 1) + k for k in range(3)], dtype=np.float32).tofile('pet.raw')\n"
	"# bad series\n"
	"for k in range(3):\n"
	"    write('gap', 'g%d' % k, ct[k], (0, 0, [0, 2, 6][k]))\n"
	"    write('dup', 'd%d' % k, ct[k], (0, 0, [0, 2, 2][k]))\n"
	"    write('nopos', 'n%d' % k, ct[k], None if k == 2 else (0, 0, k))\n"
	"    write('sizes', 'z%d' % k, ct[k][:, :(7 if k < 2 else 5)], (0, 0, k))\n"
	"    write('two', 't%d' % k, ct[k], (0, 0, k), uid='1.2.3.%d' % (k % 2 + 7))\n"
	"    write('nopix', 'q%d' % k, ct[k], (0, 0, k), pixels=(k != 1))\n"
	"write('huge', 'h0', np.zeros((1, 1), dtype=np.uint16), (0, 0, 0))\n"
	"d = pydicom.dcmread('huge/h0')\n"
	"d.Rows = 60000\n"
	"d.Columns = 60000\n"
	"d.save_as('huge/h0')\n"
	"b = open('ct/im1.dcm', 'rb').read()\n"
	"os.makedirs('trunc')\n"
	"open('trunc/t0', 'wb').write(b[:len(b) - 30])\n"
	"open('trunc/t1', 'wb').write(b[:200])\n"
	"os.makedirs('magic')\n"
	"open('magic/m0', 'wb').write(b[:128] + b'DICX' + b[132:])\n"
	"os.makedirs('empty')\n"
	"open('empty/readme.txt', 'w').write('no dicom here')\n";

static void write_series(void **state)
{
	assert_non_null(vox_dicom_backend());
	py_run(state, pydicom_writes, "python3-pydicom");
}

static void read_ok(void **state, const char *where, struct vox_grid *g)
{
	char path[PATH_LEN];
	struct vox_err err;

	fx_path(state, where, path);
	vox_grid_init(g);
	vox_err_clear(&err);
	if (vox_dicom_read(path, g, &err))
		fail_msg("%s: %s", where, err.msg);
}

static void expect_fail(void **state, const char *where, int code, const char *words)
{
	char path[PATH_LEN];
	struct vox_err err;
	struct vox_grid g;

	fx_path(state, where, path);
	vox_grid_init(&g);
	vox_err_clear(&err);
	assert_int_equal(vox_dicom_read(path, &g, &err), code);
	assert_null(g.data);
	if (!strstr(err.msg, words))
		fail_msg("%s: '%s' does not say '%s'", where, err.msg, words);
}

/*
 * The Makefile says whether it found GDCM for this target (VOX_HAVE_DICOM):
 * on the host tools/deps.sh installs it; a cross build has none, and there
 * every read must say so.
 */
static void test_dicom_backend_is_the_one_the_build_found(void **state)
{
	char path[PATH_LEN];
	uint8_t head[256];
	struct vox_err err;
	struct vox_grid g;
	FILE *f;

	vox_grid_init(&g);
	if (VOX_HAVE_DICOM) {
		assert_non_null(vox_dicom_backend());
		assert_non_null(strstr(vox_dicom_backend(), "GDCM"));
		return;
	}
	assert_null(vox_dicom_backend());
	/* a folder without DICOM files is that, backend or not */
	assert_int_equal(vox_dicom_read("/", &g, &err), -EISDIR);
	/* one with a file our own listing takes for DICOM ('DICM' at 128) is refused */
	fx_path(state, "one.dcm", path);
	f = fopen(path, "wb");
	assert_non_null(f);
	memset(head, 0, sizeof(head));
	memcpy(head + 128, "DICM", 4);
	assert_int_equal(fwrite(head, 1, sizeof(head), f), sizeof(head));
	assert_int_equal(fclose(f), 0);
	fx_path(state, "", path);
	assert_int_equal(vox_dicom_read(path, &g, &err), -ENOTSUP);
	assert_non_null(strstr(err.msg, "DICOM: not built"));
	assert_int_equal(vox_dicom_read_mem("x", 1, &g, &err), -ENOTSUP);
	assert_null(g.data);
}

/* Without a backend only the test above applies (it checks the refusal). */
#define NEED_BACKEND() do { if (!VOX_HAVE_DICOM) return; } while (0)

static void test_dicom_series_orders_by_position_and_spaces_by_it(void **state)
{
	struct vox_grid g;

	NEED_BACKEND();
	write_series(state);
	read_ok(state, "ct", &g);
	assert_int_equal(g.dim[0], 7);
	assert_int_equal(g.dim[1], 6);
	assert_int_equal(g.dim[2], 5);
	assert_int_equal(g.type, VOX_SAMPLE_I16);
	/* x between columns (PixelSpacing[1]), y between rows, z from positions, not 9 */
	assert_float_equal(g.spacing[0], 0.7, 1e-9);
	assert_float_equal(g.spacing[1], 0.6, 1e-9);
	assert_float_equal(g.spacing[2], 2.5, 1e-9);
	assert_true(g.have_spacing[2]);
	assert_string_equal(g.unit, "mm");
	assert_float_equal(g.slope, 1, 0);
	assert_float_equal(g.inter, -1024, 0);
	assert_string_equal(g.format, "DICOM");
	assert_non_null(strstr(g.orient, "x->L y->P z->S"));
	py_expect_samples(state, &g, "ct.raw");
	vox_grid_release(&g);

	/* positions falling with the file names: the order is reversed */
	read_ok(state, "u8", &g);
	assert_int_equal(g.type, VOX_SAMPLE_U8);
	assert_float_equal(g.spacing[2], 4.0, 1e-9);
	py_expect_samples(state, &g, "u8.raw");
	vox_grid_release(&g);

	/* a sagittal series: its normal is -x, so the slices go by falling x */
	read_ok(state, "sag", &g);
	assert_int_equal(g.type, VOX_SAMPLE_U16);
	assert_float_equal(g.spacing[2], 2.0, 1e-9);
	assert_non_null(strstr(g.orient, "x->P y->I z->R"));
	py_expect_samples(state, &g, "sag.raw");
	vox_grid_release(&g);
}

static void test_dicom_keeps_the_bits_stored_and_scales_per_slice(void **state)
{
	struct vox_grid g;

	NEED_BACKEND();
	write_series(state);
	/* 12 bits in 16, big-endian, overlay bits above them */
	read_ok(state, "u12", &g);
	assert_int_equal(g.type, VOX_SAMPLE_U16);
	py_expect_samples(state, &g, "u12.raw");
	vox_grid_release(&g);

	/* every slice scaled differently: float values */
	read_ok(state, "pet", &g);
	assert_int_equal(g.type, VOX_SAMPLE_F32);
	assert_float_equal(g.slope, 1, 0);
	py_expect_samples(state, &g, "pet.raw");
	vox_grid_release(&g);
}

static void test_dicom_found_by_content_and_windowed(void **state)
{
	char dir[PATH_LEN], file[PATH_LEN], spec[PATH_LEN + 8], pat[PATH_LEN + 16];
	struct vox_dataset_info info;
	struct vox_volume *a = NULL, *b = NULL, *c = NULL;
	struct vox_err err;

	NEED_BACKEND();
	write_series(state);
	fx_path(state, "ct", dir);
	fx_path(state, "ct/im3.dcm", file);
	snprintf(spec, sizeof(spec), "dicom:%s", dir);
	snprintf(pat, sizeof(pat), "dicom:%s/im*.dcm", dir);
	vox_err_clear(&err);
	if (vox_dataset_load_opts(dir, NULL, &a, &info, &err))
		fail_msg("%s", err.msg);
	assert_string_equal(info.format, "DICOM");
	assert_true(info.windowed && info.window.automatic);
	assert_true(info.resampled);
	/* resampled to the finest spacing, 0.6 mm: 2.5 mm * 4 gaps = 10 mm */
	assert_float_equal(a->spacing[2], 0.6, 1e-9);
	/* one file of the series: the whole series */
	if (vox_dataset_load_opts(file, NULL, &b, &info, &err))
		fail_msg("%s", err.msg);
	if (vox_dataset_load_opts(pat, NULL, &c, &info, &err))
		fail_msg("%s", err.msg);
	assert_int_equal(a->dz, b->dz);
	assert_memory_equal(a->src, b->src, (size_t)a->dx * a->dy * a->dz);
	assert_memory_equal(a->src, c->src, (size_t)a->dx * a->dy * a->dz);
	vox_volume_free(a);
	vox_volume_free(b);
	vox_volume_free(c);
	/* a DICOM spec is an input only */
	assert_int_equal(vox_dataset_save(NULL, spec, false, &err), -EINVAL);
}

static void test_dicom_refuses_bad_series_with_the_reason(void **state)
{
	NEED_BACKEND();
	write_series(state);
	expect_fail(state, "gap", -EINVAL, "not evenly spaced");
	expect_fail(state, "dup", -EINVAL, "two slices at one position");
	expect_fail(state, "nopos", -EINVAL, "no ImagePositionPatient");
	expect_fail(state, "sizes", -EINVAL, "not one series");
	expect_fail(state, "two", -EINVAL, "two series");
	expect_fail(state, "nopix", -EINVAL, "no pixel data");
	expect_fail(state, "huge", -EINVAL, "60000");
	expect_fail(state, "trunc/t0", -EINVAL, "trunc/t0");
	expect_fail(state, "trunc/t1", -EINVAL, "trunc/t1");
	expect_fail(state, "magic/m0", -EINVAL, "not a DICOM file");
	expect_fail(state, "magic/m*", -EINVAL, "not a DICOM file");
	expect_fail(state, "empty", -EISDIR, "a folder without DICOM files");
	expect_fail(state, "nothing/here*", -ENOENT, "no DICOM files");
}

/* One file in memory, what the fuzz target drives: the same checks, no crash. */
static void test_dicom_reads_a_file_from_memory(void **state)
{
	char path[PATH_LEN];
	struct vox_err err;
	struct vox_grid g;
	uint8_t *b;
	size_t n;

	NEED_BACKEND();
	write_series(state);
	fx_path(state, "ct/im5.dcm", path);
	b = fx_read_file(path, &n);
	vox_grid_init(&g);
	assert_int_equal(vox_dicom_read_mem(b, n, &g, &err), 0);
	assert_int_equal(g.dim[2], 1);
	assert_memory_equal(g.data, b + n - 7 * 6 * 2, 7 * 6 * 2);
	vox_grid_release(&g);
	for (size_t cut = 0; cut < n; cut += 37) {
		vox_grid_init(&g);
		if (vox_dicom_read_mem(b, cut, &g, &err) == 0) {
			assert_int_equal(vox_grid_count(&g), 7 * 6);
			vox_grid_release(&g);
		} else {
			assert_null(g.data);
		}
	}
	free(b);
}

#define T(name) cmocka_unit_test_setup_teardown(name, fx_setup, fx_teardown)

int main(void)
{
	const struct CMUnitTest tests[] = {
		T(test_dicom_backend_is_the_one_the_build_found),
		T(test_dicom_series_orders_by_position_and_spaces_by_it),
		T(test_dicom_keeps_the_bits_stored_and_scales_per_slice),
		T(test_dicom_found_by_content_and_windowed),
		T(test_dicom_refuses_bad_series_with_the_reason),
		T(test_dicom_reads_a_file_from_memory),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
