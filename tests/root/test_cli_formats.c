/*
 * test_cli_formats.c - the formats of voxfilter and voxrender as a user
 * meets them: the output format follows the name, a name no writer takes is
 * an error (exit 1, one line, no file), "-" writes to standard output, and
 * a load that windows or resamples says so on stderr.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <gif_lib.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/dataset.h"
#include "common/lut.h"
#include "common/volume.h"
#include "support/fixture.h"
#include "support/program.h"
#include "support/python.h"
#include "support/volfile.h"

/* Run @prog @args with stdout to @out and stderr to @errf (test dir names); returns the exit status. */
static int run(void **state, const char *prog, const char *args, const char *out,
	       const char *errf)
{
	char cmd[4 * PATH_LEN], o[PATH_LEN], e[PATH_LEN];
	int st;

	fx_path(state, out, o);
	fx_path(state, errf, e);
	program_command(cmd, sizeof(cmd) - 2 * PATH_LEN - 16, prog, args);
	strcat(cmd, " >");
	strcat(cmd, o);
	strcat(cmd, " 2>");
	strcat(cmd, e);
	st = system(cmd);
	assert_true(WIFEXITED(st));
	return WEXITSTATUS(st);
}

static char *read_text(void **state, const char *name)
{
	char path[PATH_LEN];
	uint8_t *buf;
	size_t n;

	fx_path(state, name, path);
	buf = fx_read_file(path, &n);
	buf[n] = '\0';
	return (char *)buf;
}

static void test_voxfilter_writes_the_format_its_output_name_says(void **state)
{
	static const char *const names[] = { "o.nrrd", "o.nrrd.gz", "o.tif", "o.nii", "o.nii.gz" };
	char args[3 * PATH_LEN], path[PATH_LEN];
	struct vox_volume *want = NULL;
	struct vox_err err = { 0 };

	for (size_t i = 0; i < sizeof(names) / sizeof(names[0]); i++) {
		struct vox_volume *v;

		fx_path(state, names[i], path);
		snprintf(args, sizeof(args), "phantom:marker %s --op mean --spacing 2,2,2", path);
		if (run(state, "voxfilter", args, "out.txt", "err.txt"))
			fail_msg("voxfilter %s: %s", args, read_text(state, "err.txt"));
		v = vf_load_ok(path, &err);
		/* the spacing goes into every format */
		assert_true(v->spacing[0] == 2.0 && v->spacing[2] == 2.0);
		if (!want)
			want = v;
		else {
			assert_memory_equal(v->dst, want->dst, 16 * 12 * 8);
			vox_volume_free(v);
		}
	}
	/* "-": NRRD on standard output, the same volume */
	if (run(state, "voxfilter", "phantom:marker - --op mean --spacing 2,2,2", "stdout.nrrd",
		"err.txt"))
		fail_msg("voxfilter to -: %s", read_text(state, "err.txt"));
	fx_path(state, "stdout.nrrd", path);
	{
		struct vox_volume *v = vf_load_ok(path, &err);

		assert_memory_equal(v->dst, want->dst, 16 * 12 * 8);
		vox_volume_free(v);
	}
	vox_volume_free(want);
}

static void test_programs_refuse_names_they_cannot_write_and_write_nothing(void **state)
{
	char args[3 * PATH_LEN], path[PATH_LEN];
	char *msg;
	unsigned files;

	fx_path(state, "o.jpg", path);
	snprintf(args, sizeof(args), "phantom:marker %s --op mean", path);
	files = fx_count_files(state);
	assert_int_equal(run(state, "voxfilter", args, "out.txt", "err.txt"), 1);
	msg = read_text(state, "err.txt");
	assert_non_null(strstr(msg, "o.jpg: cannot write a volume under this name"));
	free(msg);
	assert_int_equal(access(path, F_OK), -1);

	snprintf(args, sizeof(args), "phantom:marker -o %s", path);
	assert_int_equal(run(state, "voxrender", args, "out.txt", "err.txt"), 1);
	msg = read_text(state, "err.txt");
	assert_non_null(strstr(msg, "o.jpg: cannot write an image under this name"));
	free(msg);
	assert_int_equal(access(path, F_OK), -1);
	assert_int_equal(fx_count_files(state), files + 2);  /* out.txt and err.txt only */

	/* voxrender writes bare pixels to standard output */
	assert_int_equal(run(state, "voxrender", "phantom:marker -o - --raw", "pix.raw", "err.txt"), 0);
	fx_path(state, "pix.raw", path);
	{
		size_t n;
		uint8_t *pix = fx_read_file(path, &n);

		assert_true(n > 100);  /* the pixels, then the "WxH" line */
		free(pix);
	}
}

static void test_a_windowed_or_resampled_load_is_told_on_stderr(void **state)
{
	char args[3 * PATH_LEN], path[PATH_LEN], out[PATH_LEN];
	struct vox_volume *v = vf_pattern_volume(8, 8, 4, 1);
	struct vox_err err = { 0 };
	char *msg;

	fx_path(state, "in.nrrd", path);
	assert_int_equal(vox_dataset_save(v, path, false, &err), 0);
	vox_volume_free(v);
	fx_path(state, "o.png", out);
	snprintf(args, sizeof(args), "%s -o %s --spacing 1,1,2 --window 10:200", path, out);
	assert_int_equal(run(state, "voxrender", args, "out.txt", "err.txt"), 0);
	msg = read_text(state, "err.txt");
	assert_non_null(strstr(msg, "voxel 1x1x2 (--spacing), window 10:200, resampled to 8x8x8"));
	free(msg);
	snprintf(args, sizeof(args), "%s -o %s --window 9", path, out);
	assert_int_equal(run(state, "voxrender", args, "out.txt", "err.txt"), 1);
	msg = read_text(state, "err.txt");
	assert_non_null(strstr(msg, "--window '9': expected LO:HI"));
	free(msg);
}

/* --frames N -o OUT.tif: one multi-page TIFF, page k the frame k that --raw writes. */
static void test_voxrender_turntable_as_one_multi_page_tiff(void **state)
{
	static const char check[] =
		"import tifffile\n"
		"import numpy as np\n"
		"t = tifffile.TiffFile('turn.tif')\n"
		"assert len(t.pages) == 4, len(t.pages)\n"
		"for k in range(4):\n"
		"    raw = np.fromfile('f-%04d.raw' % k, dtype=np.uint8)\n"
		"    page = t.pages[k].asarray()\n"
		"    assert page.size == raw.size and (page.ravel() == raw).all(), k\n"
		"c = tifffile.TiffFile('colour.tif')\n"
		"assert len(c.pages) == 2 and c.pages[0].shape[2] == 3, c.pages[0].shape\n";
	char args[3 * PATH_LEN], path[PATH_LEN];

	fx_path(state, "turn.tif", path);
	snprintf(args, sizeof(args), "phantom:marker -o %s --frames 4 --step 0,40,0", path);
	assert_int_equal(run(state, "voxrender", args, "out.txt", "err.txt"), 0);
	fx_path(state, "f.raw", path);
	snprintf(args, sizeof(args), "phantom:marker -o %s --frames 4 --step 0,40,0 --raw", path);
	assert_int_equal(run(state, "voxrender", args, "out.txt", "err.txt"), 0);
	fx_path(state, "colour.tif", path);
	snprintf(args, sizeof(args), "phantom:marker -o %s --frames 2 --lut 2", path);
	assert_int_equal(run(state, "voxrender", args, "out.txt", "err.txt"), 0);
	py_run(state, check, "python3-tifffile");
}

/* --frames N -o OUT.gif: one looping GIF, frame k the pixels --raw writes for frame k. */
static void test_voxrender_turntable_as_one_animated_gif(void **state)
{
	char args[3 * PATH_LEN], path[PATH_LEN], raw[PATH_LEN];
	GifFileType *gf;
	int e = 0;

	fx_path(state, "turn.gif", path);
	snprintf(args, sizeof(args), "phantom:marker -o %s --frames 3 --step 0,40,0 --lut 3", path);
	assert_int_equal(run(state, "voxrender", args, "out.txt", "err.txt"), 0);
	fx_path(state, "f.raw", raw);
	snprintf(args, sizeof(args), "phantom:marker -o %s --frames 3 --step 0,40,0 --raw", raw);
	assert_int_equal(run(state, "voxrender", args, "out.txt", "err.txt"), 0);
	gf = DGifOpenFileName(path, &e);
	assert_non_null(gf);
	assert_int_equal(DGifSlurp(gf), GIF_OK);
	assert_int_equal(gf->ImageCount, 3);
	for (int k = 0; k < 3; k++) {
		uint8_t *want;
		size_t n;

		snprintf(raw, sizeof(raw), "%s/f-%04d.raw", ((struct fx *)*state)->dir, k);
		want = fx_read_file(raw, &n);
		assert_int_equal(n, (size_t)gf->SWidth * gf->SHeight);
		assert_memory_equal(gf->SavedImages[k].RasterBits, want, n);
		free(want);
	}
	assert_int_equal(gf->SColorMap->Colors[255].Red, vox_lut_builtin(3)->r[255]);
	DGifCloseFile(gf, &e);
}

#define T(name) cmocka_unit_test_setup_teardown(name, fx_setup, fx_teardown)

int main(void)
{
	const struct CMUnitTest tests[] = {
		T(test_voxfilter_writes_the_format_its_output_name_says),
		T(test_programs_refuse_names_they_cannot_write_and_write_nothing),
		T(test_a_windowed_or_resampled_load_is_told_on_stderr),
		T(test_voxrender_turntable_as_one_multi_page_tiff),
		T(test_voxrender_turntable_as_one_animated_gif),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
