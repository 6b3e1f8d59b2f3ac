/*
 * test_draw.c - every drawing primitive against the exact pixels it must
 * set: Bresenham lines, midpoint circles, boxes, fills, polygons, text from
 * the font's bits; clipping (a clipped figure keeps the pixels of the whole
 * one) and the error cases (nothing drawn).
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
#include "support/fixture.h"
#include "tfg/display.h"
#include "tfg/draw.h"
#include "tfg/font.h"

#define W 64
#define H 48

static struct vox_display *screen(void **state, uint32_t w, uint32_t h)
{
	char path[PATH_LEN];
	struct vox_err err = { 0 };
	struct vox_display *d;

	fx_path(state, "screen.png", path);
	d = vox_display_new(vox_png_backend_new(path, w, h, &err), &err);
	assert_non_null(d);
	return d;
}

static void done(struct vox_display *d)
{
	struct vox_err err = { 0 };

	assert_int_equal(vox_display_close(d, &err), 0);
}

static unsigned count(const struct vox_display *d, uint8_t colour)
{
	const uint8_t *m = vox_display_cmem(d);
	size_t n = (size_t)vox_display_width(d) * vox_display_height(d);
	unsigned k = 0;

	for (size_t i = 0; i < n; i++)
		k += m[i] == colour;
	return k;
}

static uint8_t px(const struct vox_display *d, uint32_t x, uint32_t y)
{
	return vox_display_cmem(d)[y * vox_display_width(d) + x];
}

/* The screen is 0 except exactly the @n pixels listed, which are @colour. */
static void expect_pixels(const struct vox_display *d, const int (*xy)[2], unsigned n, uint8_t colour)
{
	for (unsigned i = 0; i < n; i++)
		assert_int_equal(px(d, (uint32_t)xy[i][0], (uint32_t)xy[i][1]), colour);
	assert_int_equal(count(d, colour), n);
	assert_int_equal(count(d, 0), vox_display_width(d) * vox_display_height(d) - n);
}

static void test_draw_line_sets_the_exact_bresenham_pixels(void **state)
{
	static const int shallow[][2] = { { 1, 1 }, { 2, 1 }, { 3, 2 }, { 4, 2 }, { 5, 3 }, { 6, 3 } };
	static const int steep[][2] = { { 10, 10 }, { 10, 11 }, { 11, 12 }, { 11, 13 },
					{ 11, 14 }, { 12, 15 }, { 12, 16 } };
	/* Ties (the line exactly half-way between two pixels) go towards the end point. */
	static const int tie[][2] = { { 10, 10 }, { 11, 11 }, { 11, 12 }, { 12, 13 }, { 12, 14 } };
	struct vox_display *d = screen(state, W, H);
	struct vox_err err = { 0 };
	struct vox_rect r;

	assert_int_equal(vox_draw_line(d, 1, 1, 6, 3, 9, &err), 0);
	expect_pixels(d, shallow, 6, 9);
	r = vox_display_damaged(d);
	assert_true(r.x == 1 && r.y == 1 && r.w == 6 && r.h == 3);
	vox_display_preset(d, 0);
	assert_int_equal(vox_draw_line(d, 10, 10, 12, 16, 7, &err), 0);
	expect_pixels(d, steep, 7, 7);
	vox_display_preset(d, 0);
	assert_int_equal(vox_draw_line(d, 10, 10, 12, 14, 7, &err), 0);
	expect_pixels(d, tie, 5, 7);
	done(d);
}

static void test_draw_line_damage_is_its_bounding_box(void **state)
{
	struct vox_display *d = screen(state, W, H);
	struct vox_err err = { 0 };
	struct vox_rect r;

	assert_int_equal(vox_display_present(d, &err), 0);
	assert_int_equal(vox_display_damaged(d).w, 0);
	assert_int_equal(vox_draw_line(d, 20, 30, 5, 8, 1, &err), 0);
	r = vox_display_damaged(d);
	assert_int_equal(r.x, 5);
	assert_int_equal(r.y, 8);
	assert_int_equal(r.w, 16);
	assert_int_equal(r.h, 23);
	done(d);
}

static void test_draw_line_single_point_and_axis_aligned(void **state)
{
	struct vox_display *d = screen(state, W, H);
	struct vox_err err = { 0 };

	assert_int_equal(vox_draw_line(d, 3, 4, 3, 4, 5, &err), 0);
	assert_int_equal(count(d, 5), 1);
	assert_int_equal(px(d, 3, 4), 5);
	assert_int_equal(vox_draw_line(d, 0, 20, 63, 20, 6, &err), 0);
	assert_int_equal(count(d, 6), 64);
	assert_int_equal(vox_draw_line(d, 40, 47, 40, 0, 8, &err), 0);
	assert_int_equal(count(d, 8), 48);
	done(d);
}

/* The clipped line equals the window of the same line drawn whole on a bigger screen. */
static void test_draw_line_clipped_keeps_the_pixels_of_the_whole_line(void **state)
{
	static const int lines[][4] = { { -30, -7, 90, 60 }, { 70, -20, -15, 40 }, { -5, 47, 200, 46 } };
	struct vox_err err = { 0 };

	for (unsigned i = 0; i < 3; i++) {
		struct vox_display *d = screen(state, W, H), *big = screen(state, 400, 300);
		const int *l = lines[i];

		assert_int_equal(vox_draw_line(d, l[0], l[1], l[2], l[3], 1, &err), 0);
		assert_int_equal(vox_draw_line(big, l[0] + 100, l[1] + 100, l[2] + 100, l[3] + 100, 1, &err), 0);
		for (uint32_t y = 0; y < H; y++)
			for (uint32_t x = 0; x < W; x++)
				assert_int_equal(px(d, x, y), px(big, x + 100, y + 100));
		assert_true(count(d, 1) > 0);
		done(d);
		done(big);
	}
}

static void test_draw_line_beyond_the_coordinate_range_is_refused(void **state)
{
	struct vox_display *d = screen(state, W, H);
	struct vox_err err = { 0 };

	assert_int_equal(vox_draw_line(d, 0, 0, 40000, 5, 1, &err), -ERANGE);
	assert_non_null(strstr(err.msg, "40000"));
	assert_int_equal(vox_draw_line(d, INT32_MIN, 0, 5, 5, 1, &err), -ERANGE);
	assert_int_equal(count(d, 1), 0);
	done(d);
}

static void test_draw_circle_radius_3_is_the_midpoint_circle(void **state)
{
	static const char *want[7] = {
		"..###..",
		".#...#.",
		"#.....#",
		"#.....#",
		"#.....#",
		".#...#.",
		"..###..",
	};
	static const char *filled[7] = {
		"..###..",
		".#####.",
		"#######",
		"#######",
		"#######",
		".#####.",
		"..###..",
	};
	struct vox_display *d = screen(state, W, H);
	struct vox_err err = { 0 };

	assert_int_equal(vox_draw_circle(d, 10, 10, 3, false, 4, &err), 0);
	for (int y = 0; y < 7; y++)
		for (int x = 0; x < 7; x++)
			assert_int_equal(px(d, 7 + x, 7 + y), want[y][x] == '#' ? 4 : 0);
	assert_int_equal(count(d, 4), 16);
	vox_display_preset(d, 0);
	assert_int_equal(vox_draw_circle(d, 10, 10, 3, true, 4, &err), 0);
	for (int y = 0; y < 7; y++)
		for (int x = 0; x < 7; x++)
			assert_int_equal(px(d, 7 + x, 7 + y), filled[y][x] == '#' ? 4 : 0);
	assert_int_equal(count(d, 4), 37);
	vox_display_preset(d, 0);
	assert_int_equal(vox_draw_circle(d, 5, 5, 0, false, 4, &err), 0);
	assert_int_equal(count(d, 4), 1);
	assert_int_equal(px(d, 5, 5), 4);
	done(d);
}

/* Every circle pixel is within half a pixel of the true radius, and the outline is 8-symmetric. */
static void test_draw_circle_pixels_lie_on_the_circle_and_clip(void **state)
{
	struct vox_display *d = screen(state, W, H), *big = screen(state, 400, 300);
	struct vox_err err = { 0 };

	assert_int_equal(vox_draw_circle(big, 200, 150, 40, false, 1, &err), 0);
	for (int y = 0; y < 300; y++)
		for (int x = 0; x < 400; x++) {
			int dx = x - 200, dy = y - 150;

			if (px(big, (uint32_t)x, (uint32_t)y)) {
				double r2 = dx * dx + dy * dy;

				assert_true(r2 > 39.4 * 39.4 && r2 < 40.6 * 40.6);
				assert_int_equal(px(big, (uint32_t)(200 - dx), (uint32_t)y), 1);
				assert_int_equal(px(big, (uint32_t)(200 + dy), (uint32_t)(150 + dx)), 1);
			}
		}
	/* The same circle centred off-screen: the visible part is the window of the whole. */
	assert_int_equal(vox_draw_circle(d, 200 - 180, 150 - 130, 40, false, 1, &err), 0);
	for (uint32_t y = 0; y < H; y++)
		for (uint32_t x = 0; x < W; x++)
			assert_int_equal(px(d, x, y), px(big, x + 180, y + 130));
	assert_int_equal(vox_draw_circle(d, 0, 0, 40000, false, 1, &err), -ERANGE);
	done(d);
	done(big);
}

static void test_draw_box_outlines_and_fill_fills(void **state)
{
	struct vox_display *d = screen(state, W, H);
	struct vox_err err = { 0 };

	assert_int_equal(vox_draw_box(d, 2, 3, 5, 4, 9, &err), 0);
	for (uint32_t y = 0; y < H; y++)
		for (uint32_t x = 0; x < W; x++) {
			bool in = x >= 2 && x <= 6 && y >= 3 && y <= 6;
			bool edge = in && (x == 2 || x == 6 || y == 3 || y == 6);

			assert_int_equal(px(d, x, y), edge ? 9 : 0);
		}
	assert_int_equal(vox_draw_fill(d, 60, 40, 4, 8, 3, &err), 0);
	assert_int_equal(count(d, 3), 32);
	assert_int_equal(px(d, 63, 47), 3);
	assert_int_equal(vox_draw_box(d, 0, 0, 1, 1, 2, &err), 0);
	assert_int_equal(count(d, 2), 1);
	done(d);
}

static void test_draw_box_and_fill_off_the_screen_or_empty_are_refused(void **state)
{
	struct vox_display *d = screen(state, W, H);
	struct vox_err err = { 0 };

	assert_int_equal(vox_draw_box(d, 60, 0, 5, 5, 1, &err), -ERANGE);
	assert_non_null(strstr(err.msg, "64x48"));
	assert_int_equal(vox_draw_fill(d, -1, 0, 5, 5, 1, &err), -ERANGE);
	assert_int_equal(vox_draw_fill(d, 0, 0, 0, 5, 1, &err), -EINVAL);
	assert_int_equal(vox_draw_fill(d, 1, 1, UINT32_MAX, 1, 1, &err), -ERANGE);
	assert_int_equal(vox_draw_box(d, 0, 0, 5, 0, 1, &err), -EINVAL);
	assert_int_equal(count(d, 1), 0);
	done(d);
}

static void test_draw_polygon_is_its_closed_bresenham_edges(void **state)
{
	static const struct vox_point tri[3] = { { 5, 5 }, { 30, 9 }, { 12, 40 } };
	struct vox_display *d = screen(state, W, H), *ref = screen(state, W, H);
	struct vox_err err = { 0 };

	assert_int_equal(vox_draw_polygon(d, tri, 3, 1, &err), 0);
	for (unsigned i = 0; i < 3; i++)
		vox_draw_line(ref, tri[i].x, tri[i].y, tri[(i + 1) % 3].x, tri[(i + 1) % 3].y, 1, &err);
	assert_memory_equal(vox_display_cmem(d), vox_display_cmem(ref), W * H);
	assert_int_equal(vox_draw_polygon(d, tri, 0, 1, &err), -EINVAL);
	assert_int_equal(vox_draw_polygon(d, tri, VOX_DRAW_POINTS_MAX + 1, 1, &err), -EINVAL);
	done(d);
	done(ref);
}

static void test_draw_fill_polygon_samples_pixel_centres(void **state)
{
	static const struct vox_point rect[4] = { { 2, 2 }, { 6, 2 }, { 6, 5 }, { 2, 5 } };
	static const struct vox_point tri[3] = { { 0, 0 }, { 8, 0 }, { 0, 8 } };
	static const struct vox_point far[3] = { { -100, -100 }, { 300, -100 }, { -100, 300 } };
	struct vox_display *d = screen(state, W, H);
	struct vox_err err = { 0 };

	assert_int_equal(vox_draw_fill_polygon(d, rect, 4, 1, &err), 0);
	for (uint32_t y = 0; y < H; y++)
		for (uint32_t x = 0; x < W; x++)
			assert_int_equal(px(d, x, y), x >= 2 && x < 6 && y >= 2 && y < 5);
	vox_display_preset(d, 0);
	/* (x + .5) + (y + .5) < 8: x + y <= 6, 28 pixels. */
	assert_int_equal(vox_draw_fill_polygon(d, tri, 3, 1, &err), 0);
	assert_int_equal(count(d, 1), 28);
	for (uint32_t y = 0; y < 8; y++)
		for (uint32_t x = 0; x < 8; x++)
			assert_int_equal(px(d, x, y), x + y <= 6);
	/* Covering the screen: x + y < 200 everywhere here. */
	assert_int_equal(vox_draw_fill_polygon(d, far, 3, 2, &err), 0);
	assert_int_equal(count(d, 2), W * H);
	assert_int_equal(vox_draw_fill_polygon(d, tri, 2, 1, &err), -EINVAL);
	done(d);
}

static void test_draw_flood_fill_fills_the_inside_of_a_circle_only(void **state)
{
	struct vox_display *d = screen(state, W, H), *ref = screen(state, W, H);
	struct vox_err err = { 0 };
	unsigned outline, disc;

	assert_int_equal(vox_draw_circle(d, 30, 24, 15, false, 9, &err), 0);
	outline = count(d, 9);
	assert_int_equal(vox_draw_circle(ref, 30, 24, 15, true, 9, &err), 0);
	disc = count(ref, 9);
	assert_int_equal(vox_draw_flood_fill(d, 30, 24, 5, &err), 0);
	assert_int_equal(count(d, 5), disc - outline);
	for (uint32_t y = 0; y < H; y++)
		for (uint32_t x = 0; x < W; x++)
			if (px(d, x, y) == 5)
				assert_int_equal(px(ref, x, y), 9);
	/* Outside, from a corner: everything else. */
	assert_int_equal(vox_draw_flood_fill(d, 0, 0, 7, &err), 0);
	assert_int_equal(count(d, 7), W * H - disc);
	assert_int_equal(count(d, 0), 0);
	done(d);
	done(ref);
}

static void test_draw_flood_fill_edge_cases(void **state)
{
	struct vox_display *d = screen(state, W, H);
	struct vox_err err = { 0 };

	assert_int_equal(vox_draw_flood_fill(d, 5, 5, 0, &err), 0);       /* same colour: nothing */
	assert_int_equal(count(d, 0), W * H);
	assert_int_equal(vox_draw_flood_fill(d, W, 0, 1, &err), -ERANGE);
	assert_non_null(strstr(err.msg, "64x48"));
	assert_int_equal(vox_draw_flood_fill(d, 0, -1, 1, &err), -ERANGE);
	assert_int_equal(count(d, 0), W * H);
	vox_alloc_fail_after(1);
	assert_int_equal(vox_draw_flood_fill(d, 3, 3, 1, &err), -ENOMEM);
	vox_alloc_fail_after(0);
	assert_int_equal(vox_draw_flood_fill(d, 3, 3, 1, &err), 0);
	assert_int_equal(count(d, 1), W * H);
	done(d);
}

/* Cell pixel (cx, cy) is bit cx / 2 of row cy of the glyph, read here from the raw bytes. */
static void expect_glyph(const struct vox_display *d, uint32_t x0, uint32_t y0, unsigned scale,
			 unsigned char c, uint8_t bg, uint8_t fg)
{
	const struct vox_font *f = vox_display_font(d);
	const uint8_t *g = vox_font_glyph(f, vox_font_index(f, c));

	for (uint32_t cy = 0; cy < 16 * scale; cy++)
		for (uint32_t cx = 0; cx < 16 * scale; cx++) {
			unsigned bit = (g[cy / scale] >> (7 - cx / (2 * scale))) & 1;

			assert_int_equal(px(d, x0 + cx, y0 + cy), bit ? fg : bg);
		}
}

static void test_draw_string_shows_font_bits_doubled_in_width(void **state)
{
	struct vox_display *d = screen(state, W, H);
	struct vox_err err = { 0 };
	struct vox_rect r;

	assert_int_equal(vox_display_present(d, &err), 0);
	assert_int_equal(vox_draw_string(d, 3, 5, 1, 10, 20, "Ag\xe9", 3, &err), 0);
	expect_glyph(d, 3, 5, 1, 'A', 10, 20);
	expect_glyph(d, 19, 5, 1, 'g', 10, 20);
	expect_glyph(d, 35, 5, 1, 0xe9, 10, 20);
	assert_int_equal(count(d, 10) + count(d, 20), 3 * 256);
	r = vox_display_damaged(d);
	assert_true(r.x == 3 && r.y == 5 && r.w == 48 && r.h == 16);
	vox_display_preset(d, 0);
	assert_int_equal(vox_draw_string(d, 0, 0, 2, 1, 2, "W", 1, &err), 0);
	expect_glyph(d, 0, 0, 2, 'W', 1, 2);
	done(d);
}

/* A PSF2 font of 256 glyphs @fw x @fh, glyph g row r byte k = g * 7 + r * 3 + k. */
static struct vox_font *psf2_font(unsigned fw, unsigned fh)
{
	unsigned rowb = (fw + 7) / 8, size = 32 + 256 * fh * rowb;
	uint8_t *b = calloc(1, size);
	const uint32_t hdr[8] = { 0x864ab572u, 0, 32, 0, 256, fh * rowb, fh, fw };
	struct vox_err err = { 0 };
	struct vox_font *f;

	assert_non_null(b);
	for (int i = 0; i < 8; i++)
		for (int k = 0; k < 4; k++)
			b[4 * i + k] = (uint8_t)(hdr[i] >> (8 * k));
	for (unsigned g = 0; g < 256; g++)
		for (unsigned r = 0; r < fh; r++)
			for (unsigned k = 0; k < rowb; k++)
				b[32 + (g * fh + r) * rowb + k] = (uint8_t)(g * 7 + r * 3 + k);
	f = vox_font_parse(b, size, "mem.psfu", &err);
	free(b);
	assert_non_null(f);
	return f;
}

static void test_draw_string_scales_any_font_to_the_cell(void **state)
{
	struct vox_display *d = screen(state, W, H);
	struct vox_err err = { 0 };

	vox_display_set_font(d, psf2_font(16, 16));          /* 1:1 */
	assert_int_equal(vox_draw_string(d, 0, 0, 1, 0, 1, "\x05", 1, &err), 0);
	for (uint32_t y = 0; y < 16; y++)
		for (uint32_t x = 0; x < 16; x++) {
			uint8_t byte = (uint8_t)(5 * 7 + y * 3 + x / 8);

			assert_int_equal(px(d, x, y), (byte >> (7 - x % 8)) & 1);
		}
	vox_display_set_font(d, psf2_font(8, 8));            /* doubled both ways */
	assert_int_equal(vox_draw_string(d, 16, 0, 1, 0, 1, "\x09", 1, &err), 0);
	for (uint32_t y = 0; y < 16; y++)
		for (uint32_t x = 0; x < 16; x++) {
			uint8_t byte = (uint8_t)(9 * 7 + (y / 2) * 3);

			assert_int_equal(px(d, 16 + x, y), (byte >> (7 - x / 2)) & 1);
		}
	vox_display_set_font(d, NULL);                       /* back to the built-in font */
	assert_ptr_equal(vox_display_font(d), vox_font_builtin());
	done(d);
}

static void test_draw_string_past_the_edge_is_refused_and_draws_nothing(void **state)
{
	struct vox_display *d = screen(state, W, H);
	struct vox_err err = { 0 };

	assert_int_equal(vox_draw_string(d, 49, 0, 1, 1, 2, "ab", 2, &err), -ERANGE);
	assert_non_null(strstr(err.msg, "ends at (81,16)"));
	assert_non_null(strstr(err.msg, "64x48"));
	assert_int_equal(vox_draw_string(d, 48, 0, 1, 1, 2, "a", 1, &err), 0);   /* just fits */
	vox_display_preset(d, 0);
	assert_int_equal(vox_draw_string(d, 0, 33, 1, 1, 2, "a", 1, &err), -ERANGE);
	assert_int_equal(vox_draw_string(d, -1, 0, 1, 1, 2, "a", 1, &err), -ERANGE);
	assert_int_equal(vox_draw_string(d, 0, 0, 4, 1, 2, "a", 1, &err), -ERANGE);   /* 64 px tall */
	assert_int_equal(vox_draw_string(d, 0, 0, 0, 1, 2, "a", 1, &err), -EINVAL);
	assert_int_equal(vox_draw_string(d, 0, 0, 1, 1, 2, "", 0, &err), 0);
	assert_int_equal(count(d, 0), W * H);
	done(d);
}

int main(void)
{
#define T(f) cmocka_unit_test_setup_teardown(f, fx_setup, fx_teardown)
	const struct CMUnitTest tests[] = {
		T(test_draw_line_sets_the_exact_bresenham_pixels),
		T(test_draw_line_damage_is_its_bounding_box),
		T(test_draw_line_single_point_and_axis_aligned),
		T(test_draw_line_clipped_keeps_the_pixels_of_the_whole_line),
		T(test_draw_line_beyond_the_coordinate_range_is_refused),
		T(test_draw_circle_radius_3_is_the_midpoint_circle),
		T(test_draw_circle_pixels_lie_on_the_circle_and_clip),
		T(test_draw_box_outlines_and_fill_fills),
		T(test_draw_box_and_fill_off_the_screen_or_empty_are_refused),
		T(test_draw_polygon_is_its_closed_bresenham_edges),
		T(test_draw_fill_polygon_samples_pixel_centres),
		T(test_draw_flood_fill_fills_the_inside_of_a_circle_only),
		T(test_draw_flood_fill_edge_cases),
		T(test_draw_string_shows_font_bits_doubled_in_width),
		T(test_draw_string_scales_any_font_to_the_cell),
		T(test_draw_string_past_the_edge_is_refused_and_draws_nothing),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
