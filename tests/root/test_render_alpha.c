/*
 * test_render_alpha.c - the alpha mode at the front ends: voxrender --tf
 * writes an RGB PNG for a colour function and a grey one for a grey
 * function, with the pixels of a direct render; the root's tf command
 * renders the same bytes; what alpha cannot do is refused by name.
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
#include "common/tf.h"
#include "root/local.h"
#include "root/render_cli.h"
#include "root/root.h"
#include "support/args.h"
#include "support/fixture.h"
#include "tfg/layout.h"

#define LINE_LEN 4096

static int voxrender(const char *line, struct vox_err *err)
{
	struct vox_render_cli cli;
	char *argv[48];
	int argc = args_split("voxrender", line, argv, 48);
	int ret = vox_render_cli_parse(argc, argv, &cli, err);

	return ret ? ret : vox_render_cli_run(&cli, stdout, err);
}

/* phantom:head at (20,30,0) through @spec with raycast: RGB (@rgb) or grey pixels. */
static uint8_t *direct(const char *spec, bool rgb, uint32_t *w, uint32_t *h)
{
	const double rot[3] = { 20, 30, 0 };
	struct vox_render_params p = { .mode = VOX_MODE_ALPHA, .skip_empty = true };
	struct vox_volume *v = NULL;
	struct vox_image *img;
	struct vox_tf tf;
	uint8_t *pix;

	assert_int_equal(vox_tf_parse(spec, &tf, NULL), 0);
	assert_int_equal(vox_dataset_load("phantom:head", &v, NULL), 0);
	p.tf = &tf;
	p.voi = vox_voi_all(v->dx, v->dy, v->dz);
	assert_int_equal(vox_view_init(&p.view, v->dx, v->dy, v->dz, rot[0], rot[1], rot[2], 0,
				       NULL), 0);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	pix = malloc((size_t)p.view.w * p.view.h * 3);
	assert_int_equal(vox_local_render_method(&p, VOX_METHOD_RAYCAST, rot, v, 1, img, NULL), 0);
	if (rgb)
		vox_image_final_rgb(img, pix);
	else
		vox_image_final(img, pix);
	*w = img->w;
	*h = img->h;
	vox_image_free(img);
	vox_volume_free(v);
	return pix;
}

static void test_voxrender_tf_writes_rgb_for_colour_and_grey_for_grey(void **state)
{
	static const struct {
		const char *spec;
		unsigned channels;
	} cases[] = { { "ramp:40:200:0.08:ffa060", 3 }, { "ramp:40:200:0.08", 1 } };
	char out[LINE_LEN], line[2 * LINE_LEN];
	struct vox_err err = { 0 };

	for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		uint32_t w, h, pw, ph;
		unsigned ch;
		uint8_t *got, *want = direct(cases[i].spec, cases[i].channels == 3, &w, &h);

		fx_path(state, "a.png", out);
		snprintf(line, sizeof(line), "phantom:head --method raycast --tf %s --rot 20,30,0 -o %s",
			 cases[i].spec, out);
		if (voxrender(line, &err))
			fail_msg("voxrender %s: %s", line, err.msg);
		assert_int_equal(vox_png_read(out, &got, &pw, &ph, &ch, NULL), 0);
		assert_int_equal(ch, cases[i].channels);
		assert_int_equal(pw, w);
		assert_int_equal(ph, h);
		assert_memory_equal(got, want, (size_t)w * h * ch);
		if (ch == 3) {   /* a colour picture: red above blue where the head shows */
			size_t warm = 0;

			for (size_t k = 0; k < (size_t)w * h; k++)
				warm += got[3 * k] > got[3 * k + 2] + 20;
			assert_true(warm > 1000);
		}
		free(got);
		free(want);
	}
}

static void test_root_tf_renders_and_saves_as_voxrender_does(void **state)
{
	char a[LINE_LEN], b[LINE_LEN], tfp[LINE_LEN], line[3 * LINE_LEN];
	struct vox_root *r = vox_root_new();
	struct vox_err err = { 0 };
	const char table[] = "# value r g b alpha\n0 0 0 0 0\n80 255 40 0 10\n200 255 255 200 120\n";
	size_t na, nb;
	uint8_t *x, *y;

	fx_path(state, "root.png", a);
	fx_path(state, "render.png", b);
	fx_path(state, "bone.tf", tfp);
	fx_write_file(tfp, table, strlen(table));
	snprintf(line, sizeof(line), "load phantom:head; method raycast; tf %s; rot 20,30,0; render; "
		 "save %s", tfp, a);
	if (vox_root_run(r, line, &err))
		fail_msg("%s: %s", line, err.msg);
	snprintf(line, sizeof(line), "phantom:head --method raycast --tf %s --rot 20,30,0 -o %s",
		 tfp, b);
	if (voxrender(line, &err))
		fail_msg("voxrender %s: %s", line, err.msg);
	x = fx_read_file(a, &na);
	y = fx_read_file(b, &nb);
	assert_int_equal(na, nb);
	assert_memory_equal(x, y, na);
	free(x);
	free(y);
	/* tf off: the default function, still alpha */
	assert_int_equal(vox_root_run(r, "tf off; render", &err), 0);
	assert_int_equal(vox_root_run(r, "tf ramp:9:3", &err), -EINVAL);
	assert_non_null(strstr(err.msg, "ramp:9:3"));
	vox_root_free(r);
}

/* The screen PNG @screen shows the RGB PNG @image at the image's place (tfg/layout.h). */
static void screen_shows(const char *screen, const char *image)
{
	struct vox_err err = { 0 };
	uint8_t *s, *p;
	uint32_t sw, sh, w, h;
	unsigned sc, pc;
	struct vox_rect r;

	assert_int_equal(vox_png_read(screen, &s, &sw, &sh, &sc, &err), 0);
	assert_int_equal(vox_png_read(image, &p, &w, &h, &pc, &err), 0);
	assert_int_equal(sc, 3);
	assert_int_equal(pc, 3);
	assert_int_equal(vox_tfg_place(w, h, &r, &err), 0);
	for (uint32_t y = 0; y < h; y++)
		assert_memory_equal(s + ((size_t)(r.y + y) * sw + r.x) * 3, p + (size_t)y * w * 3,
				    (size_t)w * 3);
	vox_free(s);
	vox_free(p);
}

/* A colour function's picture reaches the display in its own colours (tfg.load.image.rgb). */
static void test_colour_pictures_are_shown_in_their_colours(void **state)
{
	char out[LINE_LEN], screen[LINE_LEN], line[3 * LINE_LEN];
	struct vox_root *r = vox_root_new();
	struct vox_err err = { 0 };

	fx_path(state, "out.png", out);
	fx_path(state, "screen.png", screen);
	snprintf(line, sizeof(line), "phantom:head --method raycast --tf ramp:30:200:0.1:ff8040 "
		 "--rot 20,30,0 --lut 3 --display png:%s -o %s", screen, out);
	if (voxrender(line, &err))
		fail_msg("voxrender %s: %s", line, err.msg);
	screen_shows(screen, out);
	/* the root: the same picture on its display; a grey render after it through the LUT */
	snprintf(line, sizeof(line), "display png:%s; load phantom:head; method raycast; "
		 "tf ramp:30:200:0.1:ff8040; lut 2; render alpha 20,30,0; save %s; display none",
		 screen, out);
	if (vox_root_run(r, line, &err))
		fail_msg("%s: %s", line, err.msg);
	screen_shows(screen, out);
	snprintf(line, sizeof(line), "display png:%s; render alpha 20,30,0; render mip 20,30,0; "
		 "save %s; display none", screen, out);
	if (vox_root_run(r, line, &err))
		fail_msg("%s: %s", line, err.msg);
	screen_shows(screen, out);        /* LUT 2's colours: the colour layer ended */
	vox_root_free(r);
}

static void test_what_alpha_cannot_do_is_refused_by_name(void **state)
{
	static const struct {
		const char *args, *want;
	} bad[] = {
		{ "--tf ramp:1:2 --mode mip", "alpha mode's" },
		{ "--mode alpha --nodes 2", "here only" },
		{ "--tf ramp:1:2 --method reference", "forward, raycast or raycast-linear" },
		{ "--tf ramp:1:2 --method shear-warp", "forward, raycast or raycast-linear" },
		{ "--tf ramp:1:2 --method auto", "chart measures no alpha" },
		{ "--tf ramp:1", "HI" },
	};
	char out[LINE_LEN], tfp[LINE_LEN], line[3 * LINE_LEN];
	struct vox_err err = { 0 };

	fx_path(state, "x.png", out);
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		snprintf(line, sizeof(line), "phantom:marker %s -o %s", bad[i].args, out);
		memset(&err, 0, sizeof(err));
		assert_int_equal(voxrender(line, &err), -EINVAL);
		if (!strstr(err.msg, bad[i].want))
			fail_msg("%s: '%s', want '%s'", bad[i].args, err.msg, bad[i].want);
	}
	fx_path(state, "bad.tf", tfp);
	fx_write_file(tfp, "0 0 0\n10 20 30 40\n", 18);
	snprintf(line, sizeof(line), "phantom:marker --tf %s -o %s", tfp, out);
	assert_int_equal(voxrender(line, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "bad.tf:2: field"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_voxrender_tf_writes_rgb_for_colour_and_grey_for_grey,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_root_tf_renders_and_saves_as_voxrender_does,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_colour_pictures_are_shown_in_their_colours,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_what_alpha_cannot_do_is_refused_by_name,
						fx_setup, fx_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
