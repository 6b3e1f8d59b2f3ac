/*
 * test_root_window.c - the root keeps a 16-bit object's original samples
 * (root.c: load --window/--spacing, window, save-original,
 * histogram-original): a new window re-sends the slices and renders what a
 * fresh load with that window renders, here and on a cluster; a save of the
 * original values keeps them 16-bit; and objects without originals say so.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/grid.h"
#include "common/nifti.h"
#include "common/nrrd.h"
#include "common/tiff.h"
#include "root/root.h"
#include "support/fixture.h"
#include "support/volfile.h"
#include "support/roots.h"

#define DX 24
#define DY 20
#define DZ 12

/* A 16-bit ball of 3000 in a ramp of 0..999 (0.5 x 0.5 x 1 mm), written by hand. */
static void write_u16(void **state, char *path, uint16_t *samples)
{
	static uint16_t v[DZ][DY][DX];

	for (int z = 0; z < DZ; z++)
		for (int y = 0; y < DY; y++)
			for (int x = 0; x < DX; x++) {
				int dx = x - DX / 2, dy = y - DY / 2, dz = 2 * (z - DZ / 2);

				v[z][y][x] = dx * dx + dy * dy + dz * dz < 64 ? 3000 + (uint16_t)x
					     : (uint16_t)((x * 997 + y * 31 + z * 7) % 1000);
			}
	fx_path(state, "u16.nrrd", path);
	vf_write_nrrd(path, "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 24 20 12\n"
		      "spacings: 0.5 0.5 1\nunits: \"mm\" \"mm\" \"mm\"\nendian: little\n"
		      "encoding: raw\n", v, sizeof(v));
	if (samples)
		memcpy(samples, v, sizeof(v));
}

/* Render @script's object once and return a copy of the image (caller frees). */
static uint8_t *render_copy(struct vox_root *r, size_t *n)
{
	const uint8_t *pix;
	uint32_t w, h;
	uint8_t *copy;

	root_line(r, "rot 20,30,0; render");
	pix = vox_root_image(r, &w, &h);
	assert_non_null(pix);
	*n = (size_t)w * h;
	copy = malloc(*n);
	assert_non_null(copy);
	memcpy(copy, pix, *n);
	return copy;
}

static uint8_t *fresh(const char *cluster, const char *load, size_t *n)
{
	struct vox_root *r = vox_root_new();
	char line[3 * PATH_LEN];
	uint8_t *pix;

	assert_non_null(r);
	if (cluster) {
		snprintf(line, sizeof(line), "cluster %s", cluster);
		root_line(r, line);
	}
	root_line(r, load);
	pix = render_copy(r, n);
	vox_root_free(r);
	return pix;
}

static void window_equals_a_fresh_load(void **state, const char *cluster)
{
	char path[PATH_LEN], line[3 * PATH_LEN];
	struct vox_root *r = vox_root_new();
	uint8_t *a, *b, *auto_pix, *again;
	size_t na, nb, nc, nd;

	write_u16(state, path, NULL);
	if (cluster) {
		snprintf(line, sizeof(line), "cluster %s", cluster);
		root_line(r, line);
	}
	snprintf(line, sizeof(line), "load %s", path);
	root_line(r, line);
	assert_true(vox_root_settings(r)->windowed);
	assert_true(vox_root_settings(r)->window.automatic);
	assert_true(vox_root_settings(r)->have_orig);
	auto_pix = render_copy(r, &nc);
	root_line(r, "window 500:3010");
	assert_false(vox_root_settings(r)->window.automatic);
	assert_true(vox_root_settings(r)->window.lo == 500 && vox_root_settings(r)->window.hi == 3010);
	/* resampled at load (z twice x's spacing) and again by the window */
	assert_int_equal(vox_root_settings(r)->dz, 2 * DZ);
	a = render_copy(r, &na);
	snprintf(line, sizeof(line), "load %s --window 500:3010", path);
	b = fresh(cluster, line, &nb);
	assert_int_equal(na, nb);
	assert_memory_equal(a, b, na);
	assert_true(na == nc && memcmp(a, auto_pix, na) != 0);  /* the window changed the voxels */
	root_line(r, "window auto");
	assert_true(vox_root_settings(r)->window.automatic);
	again = render_copy(r, &nd);
	assert_int_equal(nd, nc);
	assert_memory_equal(again, auto_pix, nd);
	free(a);
	free(b);
	free(auto_pix);
	free(again);
	vox_root_free(r);
}

static void test_root_window_renders_as_a_fresh_load_with_it(void **state)
{
	window_equals_a_fresh_load(state, NULL);
}

static void test_root_window_resends_the_slices_to_a_cluster(void **state)
{
	window_equals_a_fresh_load(state, "1x2,pair");
}

static void read_back(const char *path, struct vox_grid *g)
{
	struct vox_err err = { 0 };
	size_t n = strlen(path);
	int rc;

	vox_grid_init(g);
	if (strcmp(path + n - 5, ".nrrd") == 0)
		rc = vox_nrrd_read(path, g, &err);
	else if (strcmp(path + n - 4, ".tif") == 0)
		rc = vox_tiff_read(path, g, &err);
	else
		rc = vox_nifti_read(path, g, &err);
	if (rc)
		fail_msg("%s: %s", path, err.msg);
}

static void test_root_saves_the_original_16_bit_values(void **state)
{
	static const char *const names[] = { "o.nrrd", "o.tif", "o.nii.gz" };
	static uint16_t want[DZ][DY][DX];
	char path[PATH_LEN], out[PATH_LEN], line[3 * PATH_LEN];
	struct vox_root *r = vox_root_new();
	struct vox_grid g;

	write_u16(state, path, &want[0][0][0]);
	snprintf(line, sizeof(line), "load %s --window 0:4000; window 100:200", path);
	root_line(r, line);
	for (size_t i = 0; i < sizeof(names) / sizeof(names[0]); i++) {
		fx_path(state, names[i], out);
		snprintf(line, sizeof(line), "save-original %s", out);
		root_line(r, line);
		read_back(out, &g);
		assert_int_equal(g.type, VOX_SAMPLE_U16);
		assert_int_equal(g.dim[0], DX);
		assert_int_equal(g.dim[1], DY);
		assert_int_equal(g.dim[2], DZ);       /* the file's slices, not the resampled ones */
		assert_true(g.spacing[0] == 0.5 && g.spacing[2] == 1);
		assert_memory_equal(g.data, want, sizeof(want));
		vox_grid_release(&g);
	}
	vox_root_free(r);
}

static void test_root_full_range_histogram_counts_every_original_value(void **state)
{
	char path[PATH_LEN], out[PATH_LEN], line[3 * PATH_LEN], first[128];
	struct vox_root *r = vox_root_new();
	const uint64_t *bins;
	uint64_t total = 0;
	FILE *f;

	write_u16(state, path, NULL);
	fx_path(state, "hist.txt", out);
	snprintf(line, sizeof(line), "load %s --window 0:100; histogram-original %s", path, out);
	root_line(r, line);
	bins = vox_root_histogram(r);
	for (int k = 0; k < 256; k++)
		total += bins[k];
	assert_int_equal(total, DX * DY * DZ);
	assert_true(bins[255] > 0);                   /* the ball at 3000+, beyond the window */
	f = fopen(out, "r");
	assert_non_null(f);
	assert_non_null(fgets(first, sizeof(first), f));
	fclose(f);
	if (!strstr(first, "original values 0 to 3019"))
		fail_msg("%s", first);
	vox_root_free(r);
}

static void test_root_load_options_and_objects_without_originals(void **state)
{
	char path[PATH_LEN], line[3 * PATH_LEN], out[PATH_LEN];
	struct vox_root *r = vox_root_new();
	struct vox_err err = { 0 };

	write_u16(state, path, NULL);
	snprintf(line, sizeof(line), "load %s --spacing 1,1,1", path);
	root_line(r, line);
	assert_int_equal(vox_root_settings(r)->dz, DZ);          /* taken as cubic */
	snprintf(line, sizeof(line), "load %s --spacing 1,1,3 --window 0:10", path);
	root_line(r, line);
	assert_int_equal(vox_root_settings(r)->dz, 3 * DZ);
	assert_true(vox_root_settings(r)->window.hi == 10);
	snprintf(line, sizeof(line), "load %s --frobnicate 1", path);
	assert_int_equal(vox_root_run(r, line, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "--frobnicate"));
	snprintf(line, sizeof(line), "load %s --window", path);
	assert_int_equal(vox_root_run(r, line, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "wants a value"));
	snprintf(line, sizeof(line), "load %s --window 9:1", path);
	assert_int_equal(vox_root_run(r, line, &err), -EINVAL);
	assert_int_equal(vox_root_settings(r)->dz, 3 * DZ);  /* failed loads change nothing */
	assert_int_equal(vox_root_run(r, "window 3:2", &err), -EINVAL);
	assert_true(vox_root_settings(r)->window.hi == 10);
	/* a phantom's voxels are its values */
	root_line(r, "load phantom:marker");
	assert_false(vox_root_settings(r)->windowed);
	assert_false(vox_root_settings(r)->have_orig);
	assert_int_equal(vox_root_run(r, "window auto", &err), -EINVAL);
	assert_non_null(strstr(err.msg, "no window to change"));
	fx_path(state, "x.nrrd", out);
	snprintf(line, sizeof(line), "save-original %s", out);
	assert_int_equal(vox_root_run(r, line, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "save-object"));
	vox_root_free(r);
	r = vox_root_new();
	assert_int_equal(vox_root_run(r, "window 1:2", &err), -ENOENT);
	vox_root_free(r);
}

#define T(name) cmocka_unit_test_setup_teardown(name, fx_setup, fx_teardown)

int main(void)
{
	const struct CMUnitTest tests[] = {
		T(test_root_window_renders_as_a_fresh_load_with_it),
		T(test_root_window_resends_the_slices_to_a_cluster),
		T(test_root_saves_the_original_16_bit_values),
		T(test_root_full_range_histogram_counts_every_original_value),
		T(test_root_load_options_and_objects_without_originals),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
