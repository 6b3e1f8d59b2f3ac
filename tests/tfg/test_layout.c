/*
 * test_layout.c - the fixed screen layout: image placement (centred, too
 * big refused naming both sizes), image bands and slices read back, the
 * histogram scaled to 255, the grey bar, slice border, test pattern,
 * parameter lines and the axis cross with its upper/lower case letters.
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
#include "common/geometry.h"
#include "support/fixture.h"
#include "tfg/display.h"
#include "tfg/draw.h"
#include "tfg/font.h"
#include "tfg/layout.h"

static struct vox_display *screen_of(void **state, uint32_t w, uint32_t h)
{
	char path[PATH_LEN];
	struct vox_err err = { 0 };
	struct vox_display *d;

	fx_path(state, "screen.png", path);
	d = vox_display_new(vox_png_backend_new(path, w, h, &err), &err);
	assert_non_null(d);
	return d;
}

static struct vox_display *screen(void **state)
{
	return screen_of(state, VOX_TFG_SCREEN_W, VOX_TFG_SCREEN_H);
}

static void done(struct vox_display *d)
{
	struct vox_err err = { 0 };

	assert_int_equal(vox_display_close(d, &err), 0);
}

static uint8_t px(const struct vox_display *d, uint32_t x, uint32_t y)
{
	return vox_display_cmem(d)[y * vox_display_width(d) + x];
}

/* The 16x16 cell at (x0, y0) shows character @c (fg 255 on bg 0). */
static bool cell_is(const struct vox_display *d, uint32_t x0, uint32_t y0, unsigned char c)
{
	const struct vox_font *f = vox_display_font(d);
	const uint8_t *g = vox_font_glyph(f, vox_font_index(f, c));

	for (uint32_t cy = 0; cy < 16; cy++)
		for (uint32_t cx = 0; cx < 16; cx++)
			if (px(d, x0 + cx, y0 + cy) != (((g[cy] >> (7 - cx / 2)) & 1) ? 255 : 0))
				return false;
	return true;
}

static bool text_is(const struct vox_display *d, uint32_t x0, uint32_t y0, const char *s)
{
	for (size_t i = 0; s[i]; i++)
		if (!cell_is(d, x0 + 16 * (uint32_t)i, y0, (unsigned char)s[i]))
			return false;
	return true;
}

static void test_layout_places_images_centred_and_refuses_too_big(void **state)
{
	struct vox_err err = { 0 };
	struct vox_rect r;

	(void)state;
	assert_int_equal(vox_tfg_place(256, 256, &r, &err), 0);
	assert_true(r.x == 16 + 256 && r.y == 16 + 256 && r.w == 256 && r.h == 256);
	assert_int_equal(vox_tfg_place(768, 768, &r, &err), 0);
	assert_true(r.x == 16 && r.y == 16);
	assert_int_equal(vox_tfg_place(101, 3, &r, &err), 0);
	assert_true(r.x == 16 + 333 && r.y == 16 + 382);
	assert_int_equal(vox_tfg_place(769, 10, &r, &err), -ERANGE);
	assert_non_null(strstr(err.msg, "769x10"));
	assert_non_null(strstr(err.msg, "768x768"));
	assert_int_equal(vox_tfg_place(0, 10, &r, &err), -EINVAL);
}

static void test_layout_image_bands_land_at_the_place_and_read_back(void **state)
{
	struct vox_display *d = screen(state);
	struct vox_err err = { 0 };
	uint8_t img[40 * 30], *back;
	uint32_t w, h;

	for (int i = 0; i < 40 * 30; i++)
		img[i] = (uint8_t)(i % 251 + 1);
	assert_int_equal(vox_tfg_read_image(d, &back, &w, &h, &err), -ENODATA);
	assert_int_equal(vox_tfg_load_image(d, 40, 30, 0, 10, img, &err), 0);
	assert_int_equal(vox_tfg_load_image(d, 40, 30, 10, 20, img + 400, &err), 0);
	for (uint32_t y = 0; y < 30; y++)
		for (uint32_t x = 0; x < 40; x++)
			assert_int_equal(px(d, 16 + 364 + x, 16 + 369 + y), img[y * 40 + x]);
	assert_int_equal(px(d, 16 + 363, 16 + 369), 0);
	assert_int_equal(vox_tfg_read_image(d, &back, &w, &h, &err), 0);
	assert_int_equal(w, 40);
	assert_int_equal(h, 30);
	assert_memory_equal(back, img, sizeof(img));
	vox_free(back);
	vox_alloc_fail_after(1);
	back = NULL;
	assert_int_equal(vox_tfg_read_image(d, &back, &w, &h, &err), -ENOMEM);
	vox_alloc_fail_after(0);
	assert_null(back);
	done(d);
}

static void test_layout_image_rows_beyond_the_image_are_refused(void **state)
{
	struct vox_display *d = screen(state);
	struct vox_err err = { 0 };
	uint8_t img[64] = { 1 };

	assert_int_equal(vox_tfg_load_image(d, 8, 8, 6, 3, img, &err), -ERANGE);
	assert_non_null(strstr(err.msg, "rows 6..8"));
	assert_int_equal(vox_tfg_load_image(d, 8, 8, 8, 1, img, &err), -ERANGE);
	assert_int_equal(vox_tfg_load_image(d, 8, 8, UINT32_MAX, 2, img, &err), -ERANGE);
	assert_int_equal(vox_tfg_load_image(d, 8, 8, 0, 0, img, &err), -EINVAL);
	assert_int_equal(vox_tfg_load_image(d, 800, 8, 0, 1, img, &err), -ERANGE);
	assert_non_null(strstr(err.msg, "800x8"));
	assert_int_equal(vox_display_image_rect(d).w, 0);
	for (uint32_t i = 0; i < VOX_TFG_SCREEN_W * VOX_TFG_SCREEN_H; i++)
		assert_int_equal(vox_display_cmem(d)[i], 0);
	done(d);
}

static void test_layout_a_new_image_size_clears_the_area_and_slices_replace_images(void **state)
{
	struct vox_display *d = screen(state);
	struct vox_err err = { 0 };
	uint8_t big[100 * 100], small[4 * 2] = { 9, 9, 9, 9, 9, 9, 9, 9 };

	memset(big, 200, sizeof(big));
	assert_int_equal(vox_tfg_load_image(d, 100, 100, 0, 100, big, &err), 0);
	assert_int_equal(vox_tfg_load_slice(d, 4, 2, small, &err), 0);
	assert_int_equal(px(d, 16 + 334, 16 + 334), 0);    /* the big image's corner is gone */
	assert_int_equal(px(d, 16 + 382, 16 + 383), 9);
	assert_true(vox_display_image_rect(d).w == 4 && vox_display_image_rect(d).h == 2);
	done(d);
}

static void test_layout_histogram_largest_bin_is_255_px(void **state)
{
	struct vox_display *d = screen(state);
	struct vox_err err = { 0 };
	uint64_t bins[256] = { 0 };
	const uint32_t bottom = VOX_TFG_HIST_Y + VOX_TFG_HIST_H - 1;

	bins[10] = 1000;
	bins[11] = 500;
	bins[12] = 3;        /* 0.765 px: rounds down to nothing */
	bins[255] = 999;
	assert_int_equal(vox_tfg_draw_histogram(d, bins, &err), 0);
	for (uint32_t i = 0; i < 256; i++) {
		uint32_t want = (uint32_t)(bins[i] * 255 / 1000), got = 0;

		for (uint32_t y = VOX_TFG_HIST_Y; y <= bottom; y++)
			got += px(d, VOX_TFG_HIST_X + i, y) == VOX_TFG_FG;
		assert_int_equal(got, want);
		if (want)
			assert_int_equal(px(d, VOX_TFG_HIST_X + i, bottom), VOX_TFG_FG);
	}
	assert_int_equal(px(d, VOX_TFG_HIST_X + 10, bottom - 254), VOX_TFG_FG);
	assert_int_equal(px(d, VOX_TFG_HIST_X + 10, bottom - 255), VOX_TFG_BG);
	/* A second plot replaces the first; all-zero plots nothing. */
	memset(bins, 0, sizeof(bins));
	assert_int_equal(vox_tfg_draw_histogram(d, bins, &err), 0);
	assert_int_equal(px(d, VOX_TFG_HIST_X + 10, bottom), VOX_TFG_BG);
	bins[0] = UINT64_MAX;
	bins[1] = UINT64_MAX / 2;
	assert_int_equal(vox_tfg_draw_histogram(d, bins, &err), 0);
	assert_int_equal(px(d, VOX_TFG_HIST_X, bottom - 254), VOX_TFG_FG);
	assert_int_equal(px(d, VOX_TFG_HIST_X + 1, bottom - 126), VOX_TFG_FG);
	assert_int_equal(px(d, VOX_TFG_HIST_X + 1, bottom - 127), VOX_TFG_BG);
	done(d);
}

static void test_layout_grey_bar_ramps_over_its_rectangle(void **state)
{
	struct vox_display *d = screen(state);
	struct vox_err err = { 0 };

	assert_int_equal(vox_tfg_grey_bar(d, 0, 0, 0, 0, &err), 0);
	for (uint32_t y = VOX_TFG_BAR_Y; y < VOX_TFG_BAR_Y + VOX_TFG_BAR_H; y++)
		for (uint32_t i = 0; i < 256; i++)
			assert_int_equal(px(d, VOX_TFG_BAR_X + i, y), i);
	assert_int_equal(vox_tfg_grey_bar(d, 5, 6, 3, 2, &err), 0);
	assert_int_equal(px(d, 5, 7), 0);
	assert_int_equal(px(d, 6, 7), 127);
	assert_int_equal(px(d, 7, 7), 255);
	assert_int_equal(vox_tfg_grey_bar(d, 1279, 0, 2, 2, &err), -ERANGE);
	done(d);
}

static void test_layout_slice_border_surrounds_the_last_image(void **state)
{
	struct vox_display *d = screen(state);
	struct vox_err err = { 0 };
	uint8_t img[16] = { 0 };

	assert_int_equal(vox_tfg_slice_border(d, 0, 0, 0, 0, 7, &err), -ENODATA);
	assert_int_equal(vox_tfg_load_image(d, 4, 4, 0, 4, img, &err), 0);
	assert_int_equal(vox_tfg_slice_border(d, 0, 0, 0, 0, 7, &err), 0);
	/* image at (398, 398): border from (397, 397) to (402, 402) */
	assert_int_equal(px(d, 397, 397), 7);
	assert_int_equal(px(d, 402, 402), 7);
	assert_int_equal(px(d, 397, 400), 7);
	assert_int_equal(px(d, 398, 398), 0);
	assert_int_equal(vox_tfg_slice_border(d, 10, 10, 3, 3, 8, &err), 0);
	assert_int_equal(px(d, 12, 10), 8);
	assert_int_equal(px(d, 11, 11), 0);
	done(d);
}

static void test_layout_test_pattern_has_grid_grey_and_colour_bars(void **state)
{
	struct vox_display *d = screen(state);
	struct vox_err err = { 0 };

	assert_int_equal(vox_tfg_test_pattern(d, &err), 0);
	assert_int_equal(px(d, 0, 10), 255);
	assert_int_equal(px(d, 64, 10), 255);
	assert_int_equal(px(d, 65, 10), 0);
	assert_int_equal(px(d, 1279, 10), 255);
	assert_int_equal(px(d, 10, 799), 255);
	assert_int_equal(px(d, 10, 128), 255);
	assert_int_equal(px(d, 90, 400), 17);          /* grey step 1 (x 80..159), rows 320..479 */
	assert_int_equal(px(d, 1270, 400), 255);
	assert_int_equal(px(d, 170, 500), 36);         /* colour bar 1 (x 160..319), rows 480..639 */
	assert_int_equal(px(d, 1270, 600), 252);
	assert_int_equal(px(d, 10, 700), 0);
	done(d);
}

static struct vox_tfg_params params(int32_t ax, int32_t ay, int32_t az)
{
	struct vox_tfg_params p = { .angle_cdeg = { ax, ay, az }, .mode = VOX_MODE_MIP,
				    .threshold = 40, .lut = 2, .zcut = 12 };

	strcpy(p.desc, "phantom:head");
	vox_tfg_params_axes(&p);
	return p;
}

static void test_layout_params_axes_follow_the_render_rotation(void **state)
{
	struct vox_tfg_params p = params(0, 0, 0);

	(void)state;
	assert_int_equal(p.axis[0][0], 16384);
	assert_int_equal(p.axis[1][1], 16384);
	assert_int_equal(p.axis[2][2], -16384);          /* +z goes away from the viewer */
	p = params(0, 9000, 0);
	assert_int_equal(p.axis[0][2], 16384);           /* x now points at the viewer */
	assert_int_equal(p.axis[2][0], 16384);           /* z points right */
	p = params(3000, 4500, 0);
	for (int a = 0; a < 3; a++) {
		double n = 0;

		for (int k = 0; k < 3; k++)
			n += (double)p.axis[a][k] * p.axis[a][k];
		assert_true(n > 16383.0 * 16383.0 && n < 16385.0 * 16385.0);
	}
}

static void test_layout_params_lines_show_the_values(void **state)
{
	struct vox_display *d = screen(state);
	struct vox_err err = { 0 };
	struct vox_tfg_params p = params(3000, -4550, 5);
	const uint32_t x = VOX_TFG_PANEL_X, y = VOX_TFG_PARAMS_Y;

	memset(p.desc, 'd', 64);
	p.desc[64] = '\0';
	memcpy(p.desc, "head", 4);
	assert_int_equal(vox_tfg_draw_params(d, &p, &err), 0);
	assert_true(text_is(d, x, y, "rot  30.00 -45.50 0.05"));
	assert_true(text_is(d, x, y + 16, "mode mip"));
	assert_true(text_is(d, x, y + 32, "threshold 40"));
	assert_true(text_is(d, x, y + 48, "z-cut 12"));
	assert_true(text_is(d, x, y + 64, "lut 2"));
	assert_true(text_is(d, x, y + 80, "desc headddddddddddddddddddd"));  /* 25 of 64 */
	assert_true(text_is(d, x, y + 96, "dddddddddddddddddddddddddddddd"));
	assert_true(text_is(d, x, y + 112, "ddddddddd"));
	assert_true(cell_is(d, x + 16 * 9, y + 112, ' '));
	done(d);
}

static void test_layout_axis_letters_are_upper_case_towards_the_viewer(void **state)
{
	struct vox_display *d = screen(state);
	struct vox_err err = { 0 };
	struct vox_tfg_params p = params(0, 0, 0);
	const uint32_t cx = VOX_TFG_AXES_X + 80, cy = VOX_TFG_AXES_Y + 80;

	assert_int_equal(vox_tfg_draw_params(d, &p, &err), 0);
	/* x right, y down: lines of 56 px, letters 68 px out; z (away) on the centre, lower case. */
	for (uint32_t i = 8; i <= 56; i++) {             /* beyond the centre letter's cell */
		assert_int_equal(px(d, cx + i, cy), 255);
		assert_int_equal(px(d, cx, cy + i), 255);
	}
	assert_int_equal(px(d, cx + 57, cy), 0);
	assert_int_equal(px(d, cx + 30, cy + 1), 0);
	assert_true(cell_is(d, cx + 68 - 8, cy - 8, 'x'));
	assert_true(cell_is(d, cx - 8, cy + 68 - 8, 'y'));
	assert_true(cell_is(d, cx - 8, cy - 8, 'z'));
	p = params(0, 18000, 0);                         /* x left, z towards the viewer */
	assert_int_equal(vox_tfg_draw_params(d, &p, &err), 0);
	assert_true(cell_is(d, cx - 68 - 8, cy - 8, 'x'));
	assert_true(cell_is(d, cx - 8, cy - 8, 'Z'));
	assert_int_equal(px(d, cx + 40, cy), 0);         /* the old cross was cleared */
	done(d);
}

static void test_layout_params_errors_name_the_field(void **state)
{
	struct vox_display *d = screen(state);
	struct vox_err err = { 0 };
	struct vox_tfg_params p = params(0, 0, 0);

	p.mode = 99;
	assert_int_equal(vox_tfg_draw_params(d, &p, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "mode 99"));
	p = params(0, 0, 0);
	p.lut = 4;
	assert_int_equal(vox_tfg_draw_params(d, &p, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "LUT 4"));
	p = params(0, 0, 0);
	memset(p.desc, 'a', sizeof(p.desc));
	assert_int_equal(vox_tfg_draw_params(d, &p, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "descriptor"));
	done(d);
}

static void test_layout_message_line_is_cut_at_80_cells(void **state)
{
	struct vox_display *d = screen(state);
	struct vox_err err = { 0 };
	char msg[100];

	memset(msg, 'm', sizeof(msg));
	msg[0] = 'M';
	assert_int_equal(vox_tfg_draw_message(d, msg, sizeof(msg), &err), 0);
	assert_true(cell_is(d, 0, VOX_TFG_MSG_Y, 'M'));
	assert_true(cell_is(d, 79 * 16, VOX_TFG_MSG_Y, 'm'));
	assert_int_equal(vox_tfg_draw_message(d, "ok", 2, &err), 0);
	assert_true(cell_is(d, 16, VOX_TFG_MSG_Y, 'k'));
	assert_true(cell_is(d, 32, VOX_TFG_MSG_Y, ' '));
	assert_int_equal(px(d, 79 * 16 + 8, VOX_TFG_MSG_Y + 8), 0);
	done(d);
}

static void test_layout_logo_draws_in_its_area(void **state)
{
	struct vox_display *d = screen(state);
	struct vox_err err = { 0 };
	unsigned set = 0;

	assert_int_equal(vox_tfg_draw_logo(d, &err), 0);
	for (uint32_t y = 0; y < VOX_TFG_SCREEN_H; y++)
		for (uint32_t x = 0; x < VOX_TFG_SCREEN_W; x++) {
			bool in = x >= VOX_TFG_PANEL_X && y >= VOX_TFG_LOGO_Y &&
				  y < VOX_TFG_LOGO_Y + VOX_TFG_LOGO_H;

			if (px(d, x, y)) {
				assert_true(in);
				set++;
			}
		}
	assert_true(set > 500);
	assert_int_equal(px(d, 808, 40), 255);           /* the cube's front corner */
	done(d);
}

static void test_layout_on_a_small_screen_is_refused_naming_the_sizes(void **state)
{
	struct vox_display *d = screen_of(state, 320, 200);
	struct vox_err err = { 0 };
	struct vox_tfg_params p = params(0, 0, 0);
	uint64_t bins[256] = { 1 };
	uint8_t img[4] = { 0 };

	assert_int_equal(vox_tfg_draw_params(d, &p, &err), -ERANGE);
	assert_non_null(strstr(err.msg, "320x200"));
	assert_non_null(strstr(err.msg, "1280x800"));
	assert_int_equal(vox_tfg_draw_histogram(d, bins, &err), -ERANGE);
	assert_int_equal(vox_tfg_load_image(d, 2, 2, 0, 2, img, &err), -ERANGE);
	assert_int_equal(vox_tfg_draw_message(d, "x", 1, &err), -ERANGE);
	assert_int_equal(vox_tfg_draw_logo(d, &err), -ERANGE);
	assert_int_equal(vox_tfg_test_pattern(d, &err), 0);   /* fits any screen */
	done(d);
}

int main(void)
{
#define T(f) cmocka_unit_test_setup_teardown(f, fx_setup, fx_teardown)
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_layout_places_images_centred_and_refuses_too_big),
		T(test_layout_image_bands_land_at_the_place_and_read_back),
		T(test_layout_image_rows_beyond_the_image_are_refused),
		T(test_layout_a_new_image_size_clears_the_area_and_slices_replace_images),
		T(test_layout_histogram_largest_bin_is_255_px),
		T(test_layout_grey_bar_ramps_over_its_rectangle),
		T(test_layout_slice_border_surrounds_the_last_image),
		T(test_layout_test_pattern_has_grid_grey_and_colour_bars),
		cmocka_unit_test(test_layout_params_axes_follow_the_render_rotation),
		T(test_layout_params_lines_show_the_values),
		T(test_layout_axis_letters_are_upper_case_towards_the_viewer),
		T(test_layout_params_errors_name_the_field),
		T(test_layout_message_line_is_cut_at_80_cells),
		T(test_layout_logo_draws_in_its_area),
		T(test_layout_on_a_small_screen_is_refused_naming_the_sizes),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
