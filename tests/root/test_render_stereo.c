/*
 * test_render_stereo.c - voxrender --eye D --stereo SEP: OUT.png is the
 * left and right eyes' pictures side by side, OUT-anaglyph.png their
 * red-cyan anaglyph (red the left eye, green and blue the right, 16 levels).
 * Perspective and stereo on clusters (pe.render.eye) give the
 * single-process files, from voxrender and from the root; the anaglyph is
 * shown on the display in its colours.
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

#include "common/alloc.h"
#include "common/dataset.h"
#include "common/image.h"
#include "common/png.h"
#include "root/local.h"
#include "root/render_cli.h"
#include "support/args.h"
#include "support/fixture.h"
#include "support/roots.h"
#include "tfg/layout.h"

#define LINE_LEN 4096

/* The picture of phantom:head at (20,30,0), threshold 40, lit, eye 200, with the eye at view x @ex16/16. */
static uint8_t *eye_picture(const struct vox_volume *v, int32_t ex16, uint32_t *w, uint32_t *h)
{
	const double rot[3] = { 20, 30, 0 };
	struct vox_render_params p = { .mode = VOX_MODE_LIT, .threshold = 40, .skip_empty = true,
				       .eye = 200, .eye_x = ex16 };
	struct vox_image *img;
	uint8_t *pix;

	p.voi = vox_voi_all(v->dx, v->dy, v->dz);
	assert_int_equal(vox_view_init(&p.view, v->dx, v->dy, v->dz, rot[0], rot[1], rot[2], 0,
				       NULL), 0);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	pix = malloc((size_t)p.view.w * p.view.h);
	assert_int_equal(vox_local_render_method(&p, VOX_METHOD_RAYCAST, rot, v, 1, img, NULL), 0);
	vox_image_final(img, pix);
	*w = img->w;
	*h = img->h;
	vox_image_free(img);
	return pix;
}

static void test_voxrender_stereo_writes_the_pair_and_the_anaglyph(void **state)
{
	char out[LINE_LEN], ana[LINE_LEN + 16], line[2 * LINE_LEN];
	struct vox_render_cli cli;
	struct vox_err err = { 0 };
	struct vox_volume *v = NULL;
	uint8_t *pair, *rgb, *l, *r;
	uint32_t w, h, pw, ph, aw, ah;
	unsigned ch;
	char *argv[48];
	int argc;

	fx_path(state, "st.png", out);
	snprintf(ana, sizeof(ana), "%.*s-anaglyph.png", (int)strlen(out) - 4, out);
	snprintf(line, sizeof(line), "phantom:head --method raycast --eye 200 --stereo 6 --mode lit "
		 "--threshold 40 --rot 20,30,0 -o %s", out);
	argc = args_split("voxrender", line, argv, 48);
	if (vox_render_cli_parse(argc, argv, &cli, &err) || vox_render_cli_run(&cli, stdout, &err))
		fail_msg("voxrender %s: %s", line, err.msg);
	assert_int_equal(vox_dataset_load("phantom:head", &v, NULL), 0);
	l = eye_picture(v, -48, &w, &h);      /* -3 voxels */
	r = eye_picture(v, 48, &w, &h);
	assert_int_equal(vox_png_read(out, &pair, &pw, &ph, &ch, NULL), 0);
	assert_int_equal(ch, 1);
	assert_int_equal(pw, 2 * w);
	assert_int_equal(ph, h);
	size_t differ = 0;
	for (uint32_t y = 0; y < h; y++) {
		assert_memory_equal(pair + (size_t)y * pw, l + (size_t)y * w, w);
		assert_memory_equal(pair + (size_t)y * pw + w, r + (size_t)y * w, w);
		differ += memcmp(l + (size_t)y * w, r + (size_t)y * w, w) != 0;
	}
	assert_true(differ > h / 4);          /* the eyes see differently */
	assert_int_equal(vox_png_read(ana, &rgb, &aw, &ah, &ch, NULL), 0);
	assert_int_equal(ch, 3);
	assert_int_equal(aw, w);
	for (size_t i = 0; i < (size_t)w * h; i++) {
		assert_int_equal(rgb[3 * i], (l[i] >> 4) * 17);
		assert_int_equal(rgb[3 * i + 1], (r[i] >> 4) * 17);
		assert_int_equal(rgb[3 * i + 2], (r[i] >> 4) * 17);
	}
	vox_free(pair);
	vox_free(rgb);
	free(l);
	free(r);
	vox_volume_free(v);
}

static void test_voxrender_stereo_needs_perspective_and_a_png(void **state)
{
	static const char *const bad[] = {
		"phantom:head --method raycast --stereo 6 -o x.png",
		"phantom:head --method raycast --eye 200 --stereo 6 -o x.tif",
		"phantom:head --method raycast --eye 200 --stereo 6 --frames 3 -o x.png",
	};
	struct vox_render_cli cli;
	(void)state;

	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		struct vox_err err = { 0 };
		char *argv[48];
		int argc = args_split("voxrender", bad[i], argv, 48);

		assert_int_equal(vox_render_cli_parse(argc, argv, &cli, &err), -EINVAL);
		assert_non_null(strstr(err.msg, "--stereo"));
	}
}

/* @opts here, then on @cluster: the same picture (and anaglyph with --stereo), byte for byte. */
static void same_on_cluster(void **state, const char *opts, const char *cluster, bool stereo)
{
	char here[LINE_LEN], there[LINE_LEN], line[3 * LINE_LEN];

	fx_path(state, "here.png", here);
	fx_path(state, "there.png", there);
	snprintf(line, sizeof(line), "phantom:head %s -o %s", opts, here);
	run_voxrender(line);
	snprintf(line, sizeof(line), "phantom:head %s --cluster %s -o %s", opts, cluster, there);
	run_voxrender(line);
	same_files(here, there);
	if (stereo) {
		char a[LINE_LEN + 16], b[LINE_LEN + 16];

		snprintf(a, sizeof(a), "%.*s-anaglyph.png", (int)strlen(here) - 4, here);
		snprintf(b, sizeof(b), "%.*s-anaglyph.png", (int)strlen(there) - 4, there);
		same_files(a, b);
	}
}

static void test_perspective_and_stereo_on_clusters_are_the_single_process_files(void **state)
{
	static const char *const clusters[] = { "1x3,pair", "1x4,pair,tree", "2x1,tcp,tree",
						"2x1,uart" };
	char out[LINE_LEN], keep[LINE_LEN], line[3 * LINE_LEN];
	struct vox_root *r = vox_root_new();

	for (size_t i = 0; i < sizeof(clusters) / sizeof(clusters[0]); i++) {
		/* nearest and trilinear (the render halo), the front view's depth and mip */
		same_on_cluster(state, "--method raycast --eye 150 --mode view --threshold 40 "
				"--rot 20,30,10", clusters[i], false);
		same_on_cluster(state, "--method raycast-linear --eye 130 --stereo 6 --mode mip "
				"--rot 200,-40,15", clusters[i], true);
	}
	/* the anaglyph on the display, in its colours, at the image's place */
	{
		char ana[LINE_LEN + 16];
		struct vox_err err = { 0 };
		uint8_t *s, *a;
		uint32_t sw, sh, aw, ah;
		unsigned sc, ac;
		struct vox_rect place;

		fx_path(state, "screen.png", keep);
		fx_path(state, "st.png", out);
		snprintf(line, sizeof(line), "phantom:head --method raycast --eye 150 --stereo 6 "
			 "--mode mip --rot 20,30,0 --cluster 1x2,pair --display png:%s -o %s", keep,
			 out);
		run_voxrender(line);
		snprintf(ana, sizeof(ana), "%.*s-anaglyph.png", (int)strlen(out) - 4, out);
		assert_int_equal(vox_png_read(keep, &s, &sw, &sh, &sc, &err), 0);
		assert_int_equal(vox_png_read(ana, &a, &aw, &ah, &ac, &err), 0);
		assert_int_equal(sc, 3);
		assert_int_equal(ac, 3);
		assert_int_equal(vox_tfg_place(aw, ah, &place, &err), 0);
		for (uint32_t y = 0; y < ah; y++)
			assert_memory_equal(s + ((size_t)(place.y + y) * sw + place.x) * 3,
					    a + (size_t)y * aw * 3, (size_t)aw * 3);
		vox_free(s);
		vox_free(a);
	}
	/* the root's eye on a cluster: voxrender's picture */
	assert_non_null(r);
	fx_path(state, "root.png", out);
	fx_path(state, "keep.png", keep);
	snprintf(line, sizeof(line), "cluster 1x3,pair; load phantom:head; method raycast-linear; "
		 "eye 120; render mip 10,50,0; save %s", out);
	root_line(r, line);
	vox_root_free(r);
	snprintf(line, sizeof(line), "phantom:head --method raycast-linear --mode mip --eye 120 "
		 "--rot 10,50,0 -o %s", keep);
	run_voxrender(line);
	same_files(out, keep);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_voxrender_stereo_writes_the_pair_and_the_anaglyph,
						fx_setup, fx_teardown),
		cmocka_unit_test(test_voxrender_stereo_needs_perspective_and_a_png),
		cmocka_unit_test_setup_teardown(test_perspective_and_stereo_on_clusters_are_the_single_process_files,
						fx_setup, fx_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
