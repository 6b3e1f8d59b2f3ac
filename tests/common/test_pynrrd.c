/*
 * test_pynrrd.c - NRRD against pynrrd (independent software, in the venv
 * `make deps` makes: tools/deps.sh): we read what pynrrd writes (attached and
 * detached, raw and gzip, either byte order, 8/16-bit and float, spacings),
 * and pynrrd reads what we write (the 8-bit voxels and the original 16-bit
 * and float samples), values and spacing alike.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "common/grid.h"
#include "common/nrrd.h"
#include "common/volume.h"
#include "support/fixture.h"
#include "support/python.h"
#include "support/volfile.h"

/* The venv's interpreter, for py_run (VOX_PYVENV, default build/venv from the tree's top). */
static void use_venv(void)
{
	const char *venv = getenv("VOX_PYVENV");
	char dir[PATH_MAX], py[PATH_MAX + 16];

	/* the venv's python3 is a link to the system's: only its path makes it the venv's */
	if (!realpath(venv && *venv ? venv : "build/venv", dir))
		fail_msg("%s: no pynrrd venv (make deps makes it: tools/deps.sh)",
			 venv && *venv ? venv : "build/venv");
	snprintf(py, sizeof(py), "%s/bin/python3", dir);
	if (access(py, X_OK) != 0)
		fail_msg("%s: no pynrrd venv (make deps makes it: tools/deps.sh)", py);
	setenv("VOX_PYTHON", py, 1);
}

static const char pynrrd_writes[] =
	"import nrrd\n"
	"import numpy as np\n"
	"rng = np.random.default_rng(9)\n"
	"u16 = rng.integers(0, 65535, (7, 5, 4), dtype=np.uint16)\n"
	"hdr = {'spacings': [0.5, 0.75, 2.0], 'units': ['mm', 'mm', 'mm']}\n"
	"nrrd.write('u16.nrrd', u16, hdr, index_order='F')\n"
	"nrrd.write('u16gz.nrrd', u16, dict(hdr, encoding='gzip'), index_order='F')\n"
	"nrrd.write('u16.nhdr', u16, hdr, detached_header=True, index_order='F')\n"
	"be = rng.integers(-3000, 3000, (6, 3, 2), dtype=np.int16).astype('>i2')\n"
	"nrrd.write('be.nrrd', be, {'endian': 'big'}, index_order='F')\n"
	"f32 = rng.standard_normal((4, 4, 3)).astype(np.float32)\n"
	"nrrd.write('f32.nrrd', f32, {'space directions': np.diag([0.3, 0.3, 0.9]),\n"
	"                             'space': 'left-posterior-superior'}, index_order='F')\n"
	"u8 = rng.integers(0, 256, (5, 4, 3), dtype=np.uint8)\n"
	"nrrd.write('u8.nrrd', u8, index_order='F')\n"
	"for n, a in (('u16', u16), ('be', be), ('f32', f32), ('u8', u8)):\n"
	"    np.asfortranarray(a.astype(a.dtype.newbyteorder('='))).T.tofile(n + '.raw')\n";

static void read_ok(void **state, const char *name, struct vox_grid *g)
{
	char path[PATH_LEN];
	struct vox_err err = { 0 };

	fx_path(state, name, path);
	vox_grid_init(g);
	if (vox_nrrd_read(path, g, &err))
		fail_msg("%s: %s", name, err.msg);
}

static void test_nrrd_reads_what_pynrrd_writes(void **state)
{
	static const char *const u16[] = { "u16.nrrd", "u16gz.nrrd", "u16.nhdr" };
	struct vox_grid g;

	use_venv();
	py_run(state, pynrrd_writes, "pynrrd (venv)");
	for (size_t i = 0; i < sizeof(u16) / sizeof(u16[0]); i++) {
		read_ok(state, u16[i], &g);
		assert_int_equal(g.type, VOX_SAMPLE_U16);
		assert_int_equal(g.dim[0], 7);
		assert_int_equal(g.dim[2], 4);
		assert_float_equal(g.spacing[1], 0.75, 1e-9);
		assert_float_equal(g.spacing[2], 2.0, 1e-9);
		assert_string_equal(g.unit, "mm");
		py_expect_samples(state, &g, "u16.raw");
		vox_grid_release(&g);
	}
	read_ok(state, "be.nrrd", &g);
	assert_int_equal(g.type, VOX_SAMPLE_I16);
	py_expect_samples(state, &g, "be.raw");
	vox_grid_release(&g);
	read_ok(state, "f32.nrrd", &g);
	assert_int_equal(g.type, VOX_SAMPLE_F32);
	assert_float_equal(g.spacing[2], 0.9, 1e-9);
	py_expect_samples(state, &g, "f32.raw");
	vox_grid_release(&g);
	read_ok(state, "u8.nrrd", &g);
	assert_int_equal(g.type, VOX_SAMPLE_U8);
	py_expect_samples(state, &g, "u8.raw");
	vox_grid_release(&g);
}

/* pynrrd reads ours: the 8-bit voxels, and 16-bit and float samples (save-original). */
static void test_pynrrd_reads_what_we_write(void **state)
{
	static const char check[] =
		"import nrrd\n"
		"import numpy as np\n"
		"for name, dt in (('v8', np.uint8), ('s16', np.int16), ('f32', np.float32),\n"
		"                 ('s16gz', np.int16)):\n"
		"    a, h = nrrd.read(name + '.nrrd', index_order='C')\n"
		"    want = np.fromfile(name + '.raw', dtype=dt).reshape(a.shape)\n"
		"    assert a.dtype == dt, (name, a.dtype)\n"
		"    assert a.shape == (5, 6, 7), (name, a.shape)\n"
		"    assert (a == want).all(), name\n"
		"    assert list(h['spacings']) == [0.25, 0.5, 1.5], (name, h['spacings'])\n"
		"    assert list(h['units']) == ['mm'] * 3, (name, h['units'])\n";
	char path[PATH_LEN];
	struct vox_err err = { 0 };
	struct vox_volume *v = vf_pattern_volume(7, 6, 5, 3);
	const double sp[3] = { 0.25, 0.5, 1.5 };
	int16_t s16[5][6][7];
	float f32[5][6][7];
	struct vox_grid g;

	use_venv();
	memcpy(v->spacing, sp, sizeof(sp));
	snprintf(v->unit, sizeof(v->unit), "mm");
	fx_path(state, "v8.nrrd", path);
	assert_int_equal(vox_nrrd_save(v, path, false, &err), 0);
	fx_path(state, "v8.raw", path);
	fx_write_file(path, v->dst, 7 * 6 * 5);
	for (int i = 0; i < 7 * 6 * 5; i++) {
		(&s16[0][0][0])[i] = (int16_t)(i * 211 - 30000);
		(&f32[0][0][0])[i] = (float)i / 7.0f - 3.0f;
	}
	vox_grid_init(&g);
	g.dim[0] = 7;
	g.dim[1] = 6;
	g.dim[2] = 5;
	g.type = VOX_SAMPLE_I16;
	g.data = s16;
	fx_path(state, "s16.nrrd", path);
	assert_int_equal(vox_nrrd_save_grid(&g, sp, "mm", path, false, &err), 0);
	fx_path(state, "s16gz.nrrd", path);
	assert_int_equal(vox_nrrd_save_grid(&g, sp, "mm", path, true, &err), 0);
	fx_path(state, "s16.raw", path);
	fx_write_file(path, s16, sizeof(s16));
	fx_path(state, "s16gz.raw", path);
	fx_write_file(path, s16, sizeof(s16));
	g.type = VOX_SAMPLE_F32;
	g.data = f32;
	fx_path(state, "f32.nrrd", path);
	assert_int_equal(vox_nrrd_save_grid(&g, sp, "mm", path, false, &err), 0);
	fx_path(state, "f32.raw", path);
	fx_write_file(path, f32, sizeof(f32));
	py_run(state, check, "pynrrd (venv)");
	vox_volume_free(v);
}

#define T(name) cmocka_unit_test_setup_teardown(name, fx_setup, fx_teardown)

int main(void)
{
	const struct CMUnitTest tests[] = {
		T(test_nrrd_reads_what_pynrrd_writes),
		T(test_pynrrd_reads_what_we_write),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
