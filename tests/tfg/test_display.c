/*
 * test_display.c - the display object: LUT select and load (the screen
 * re-mapped at once), preset, damage, read-back, the png backend's file
 * through the active table, the backend spec and its errors.
 */
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "common/lut.h"
#include "common/png.h"
#include "support/fixture.h"
#include "tfg/backend.h"
#include "tfg/display.h"

static struct vox_display *png_screen(void **state, const char *name, uint32_t w, uint32_t h,
				      char *path)
{
	struct vox_err err = { 0 };
	char spec[PATH_LEN + 32];
	struct vox_display *d;

	fx_path(state, name, path);
	snprintf(spec, sizeof(spec), "png:%s,%ux%u", path, w, h);
	d = vox_display_open(spec, &err);
	assert_non_null(d);
	assert_string_equal(vox_display_backend_name(d), "png");
	return d;
}

static void fill_pattern(struct vox_display *d)
{
	uint8_t *m = vox_display_mem(d);
	uint32_t w = vox_display_width(d), h = vox_display_height(d);

	for (uint32_t i = 0; i < w * h; i++)
		m[i] = (uint8_t)(i * 31 + 7);
	vox_display_damage(d, 0, 0, w, h);
}

static struct vox_lut ramp_lut(void)
{
	struct vox_lut l;

	for (int i = 0; i < 256; i++) {
		l.r[i] = (uint8_t)(255 - i);
		l.g[i] = (uint8_t)(i * 3);
		l.b[i] = (uint8_t)(i ^ 0x33);
	}
	return l;
}

/* The PNG at @path is the memory @mem (w x h) shown through @l, RGB. */
static void expect_png(const char *path, const uint8_t *mem, uint32_t w, uint32_t h,
		       const struct vox_lut *l)
{
	struct vox_err err = { 0 };
	uint8_t *pix;
	uint32_t pw, ph;
	unsigned ch;

	assert_int_equal(vox_png_read(path, &pix, &pw, &ph, &ch, &err), 0);
	assert_int_equal(pw, w);
	assert_int_equal(ph, h);
	assert_int_equal(ch, 3);
	for (uint32_t i = 0; i < w * h; i++) {
		assert_int_equal(pix[3 * i], l->r[mem[i]]);
		assert_int_equal(pix[3 * i + 1], l->g[mem[i]]);
		assert_int_equal(pix[3 * i + 2], l->b[mem[i]]);
	}
	vox_free(pix);
}

/* A colour test picture: pixel i's channels all differ and none is grey. */
static void colour_picture(uint8_t *rgb, size_t n)
{
	for (size_t i = 0; i < n; i++) {
		rgb[3 * i] = (uint8_t)(i * 37 + 200);
		rgb[3 * i + 1] = (uint8_t)(i * 11 + 3);
		rgb[3 * i + 2] = (uint8_t)(i * 5 + 90);
	}
}

/*
 * The direct-colour layer: its rectangle is its own RGB in the PNG through
 * any table (its rows in bands), the rest of the screen the table's; the
 * memory under it holds the luma; a grey band ends it; a preset too.
 */
static void test_display_colour_layer_shows_its_rgb_through_every_lut(void **state)
{
	char path[PATH_LEN];
	struct vox_display *d = png_screen(state, "s.png", 23, 17, path);
	struct vox_rect r = { 5, 3, 9, 7 };
	struct vox_err err = { 0 };
	uint8_t rgb[9 * 7 * 3], copy[23 * 17], *pix;
	uint32_t pw, ph;
	unsigned ch;

	fill_pattern(d);
	colour_picture(rgb, 9 * 7);
	assert_int_equal(vox_display_put_rgb(d, r, 0, 4, rgb, &err), 0);        /* two bands */
	assert_int_equal(vox_display_put_rgb(d, r, 4, 3, rgb + 4 * 9 * 3, &err), 0);
	assert_int_equal(vox_display_rgb_rect(d).w, 9);
	for (unsigned n = 0; n < 4; n++) {
		assert_int_equal(vox_display_select_lut(d, n, &err), 0);
		assert_int_equal(vox_display_flush(d, &err), 0);
		assert_int_equal(vox_png_read(path, &pix, &pw, &ph, &ch, &err), 0);
		assert_int_equal(ch, 3);
		for (uint32_t y = 0; y < 17; y++)
			for (uint32_t x = 0; x < 23; x++) {
				const uint8_t *got = pix + 3 * ((size_t)y * 23 + x);
				uint8_t m = vox_display_cmem(d)[y * 23 + x];
				bool in = x >= 5 && x < 14 && y >= 3 && y < 10;
				const uint8_t *want = in ? rgb + 3 * ((y - 3) * 9 + (x - 5)) :
							   (const uint8_t[3]){ vox_display_lut(d, n)->r[m],
									       vox_display_lut(d, n)->g[m],
									       vox_display_lut(d, n)->b[m] };

				assert_memory_equal(got, want, 3);
				if (in)   /* the luma under it */
					assert_int_equal(m, (77 * want[0] + 150 * want[1] + 29 * want[2] + 128) >> 8);
			}
		vox_free(pix);
	}
	/* outside the screen, an empty band: refused, the layer kept */
	assert_int_equal(vox_display_put_rgb(d, (struct vox_rect){ 20, 3, 9, 7 }, 0, 7, rgb, &err),
			 -ERANGE);
	assert_int_equal(vox_display_put_rgb(d, r, 7, 1, rgb, &err), -ERANGE);
	assert_int_equal(vox_display_put_rgb(d, r, 0, 0, rgb, &err), -EINVAL);
	assert_int_equal(vox_display_rgb_rect(d).w, 9);
	/* ended: the whole screen through the table again */
	vox_display_drop_rgb(d);
	assert_int_equal(vox_display_rgb_rect(d).w, 0);
	memcpy(copy, vox_display_cmem(d), sizeof(copy));
	assert_int_equal(vox_display_flush(d, &err), 0);
	expect_png(path, copy, 23, 17, vox_display_lut(d, 3));
	assert_int_equal(vox_display_put_rgb(d, r, 0, 7, rgb, &err), 0);
	vox_display_preset(d, 9);
	assert_int_equal(vox_display_rgb_rect(d).w, 0);
	memcpy(copy, vox_display_cmem(d), sizeof(copy));
	assert_int_equal(vox_display_close(d, &err), 0);
	expect_png(path, copy, 23, 17, vox_lut_builtin(3));
}

static void test_display_starts_black_with_the_four_builtin_luts(void **state)
{
	char path[PATH_LEN];
	struct vox_display *d = png_screen(state, "s.png", 40, 30, path);
	struct vox_err err = { 0 };

	assert_int_equal(vox_display_width(d), 40);
	assert_int_equal(vox_display_height(d), 30);
	assert_int_equal(vox_display_active_lut(d), 0);
	for (unsigned n = 0; n < 4; n++)
		assert_memory_equal(vox_display_lut(d, n), vox_lut_builtin(n), sizeof(struct vox_lut));
	assert_null(vox_display_lut(d, 4));
	for (uint32_t i = 0; i < 40 * 30; i++)
		assert_int_equal(vox_display_cmem(d)[i], 0);
	assert_int_equal(fx_count_files(state), 0);       /* nothing written before a flush */
	assert_int_equal(vox_display_close(d, &err), 0);
	assert_int_equal(fx_count_files(state), 1);
}

static void test_display_png_is_the_screen_through_the_active_lut(void **state)
{
	char path[PATH_LEN];
	struct vox_display *d = png_screen(state, "s.png", 23, 17, path);
	struct vox_err err = { 0 };
	uint8_t copy[23 * 17];

	fill_pattern(d);
	memcpy(copy, vox_display_cmem(d), sizeof(copy));
	assert_int_equal(vox_display_select_lut(d, 2, &err), 0);
	assert_int_equal(vox_display_flush(d, &err), 0);
	expect_png(path, copy, 23, 17, vox_lut_builtin(2));
	assert_int_equal(vox_display_select_lut(d, 3, &err), 0);
	assert_int_equal(vox_display_close(d, &err), 0);   /* written again at close */
	expect_png(path, copy, 23, 17, vox_lut_builtin(3));
}

static void test_display_load_lut_replaces_a_table_and_shows_it_if_active(void **state)
{
	char path[PATH_LEN];
	struct vox_display *d = png_screen(state, "s.png", 16, 8, path);
	struct vox_err err = { 0 };
	struct vox_lut l = ramp_lut();
	uint8_t copy[16 * 8];

	fill_pattern(d);
	memcpy(copy, vox_display_cmem(d), sizeof(copy));
	assert_int_equal(vox_display_load_lut(d, 1, &l, &err), 0);
	assert_memory_equal(vox_display_lut(d, 1), &l, sizeof(l));
	assert_memory_equal(vox_display_lut(d, 0), vox_lut_builtin(0), sizeof(l));
	assert_int_equal(vox_display_active_lut(d), 0);
	assert_int_equal(vox_display_select_lut(d, 1, &err), 0);
	assert_int_equal(vox_display_close(d, &err), 0);
	expect_png(path, copy, 16, 8, &l);
}

static void test_display_lut_4_is_refused_and_nothing_changes(void **state)
{
	char path[PATH_LEN];
	struct vox_display *d = png_screen(state, "s.png", 8, 8, path);
	struct vox_err err = { 0 };
	struct vox_lut l = ramp_lut();

	assert_int_equal(vox_display_select_lut(d, 2, &err), 0);
	assert_int_equal(vox_display_select_lut(d, 4, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "LUT 4"));
	assert_non_null(strstr(err.msg, "0..3"));
	assert_int_equal(vox_display_active_lut(d), 2);
	assert_int_equal(vox_display_load_lut(d, 4, &l, &err), -EINVAL);
	assert_int_equal(vox_display_load_lut(d, 99, &l, &err), -EINVAL);
	for (unsigned n = 0; n < 4; n++)
		assert_memory_equal(vox_display_lut(d, n), vox_lut_builtin(n), sizeof(l));
	vox_display_close(d, &err);
}

static void test_display_preset_fills_everything_and_damages_the_screen(void **state)
{
	char path[PATH_LEN];
	struct vox_display *d = png_screen(state, "s.png", 9, 7, path);
	struct vox_err err = { 0 };
	struct vox_rect r;

	assert_int_equal(vox_display_present(d, &err), 0);
	vox_display_preset(d, 77);
	for (uint32_t i = 0; i < 9 * 7; i++)
		assert_int_equal(vox_display_cmem(d)[i], 77);
	r = vox_display_damaged(d);
	assert_true(r.x == 0 && r.y == 0 && r.w == 9 && r.h == 7);
	assert_int_equal(vox_display_present(d, &err), 0);
	assert_int_equal(vox_display_damaged(d).w, 0);
	vox_display_close(d, &err);
}

static void test_display_damage_is_the_union_clipped_to_the_screen(void **state)
{
	char path[PATH_LEN];
	struct vox_display *d = png_screen(state, "s.png", 100, 50, path);
	struct vox_err err = { 0 };
	struct vox_rect r;

	vox_display_damage(d, 10, 20, 5, 5);
	vox_display_damage(d, 30, 2, 4, 3);
	r = vox_display_damaged(d);
	assert_true(r.x == 10 && r.y == 2 && r.w == 24 && r.h == 23);
	vox_display_damage(d, 90, 45, 1000, UINT32_MAX);
	r = vox_display_damaged(d);
	assert_true(r.x == 10 && r.y == 2 && r.w == 90 && r.h == 48);
	vox_display_damage(d, 100, 0, 5, 5);     /* wholly outside: ignored */
	vox_display_damage(d, 0, 0, 0, 5);       /* empty: ignored */
	r = vox_display_damaged(d);
	assert_true(r.x == 10 && r.w == 90);
	vox_display_close(d, &err);
}

static void test_display_read_copies_a_rectangle_and_refuses_outside(void **state)
{
	char path[PATH_LEN];
	struct vox_display *d = png_screen(state, "s.png", 20, 10, path);
	struct vox_err err = { 0 };
	uint8_t out[6];

	fill_pattern(d);
	assert_int_equal(vox_display_read(d, 17, 8, 3, 2, out, &err), 0);
	for (int y = 0; y < 2; y++)
		for (int x = 0; x < 3; x++)
			assert_int_equal(out[y * 3 + x], vox_display_cmem(d)[(8 + y) * 20 + 17 + x]);
	assert_int_equal(vox_display_read(d, 18, 8, 3, 2, out, &err), -ERANGE);
	assert_non_null(strstr(err.msg, "20x10"));
	assert_int_equal(vox_display_read(d, 0, 0, 0, 2, out, &err), -EINVAL);
	assert_int_equal(vox_display_read(d, 0, 10, 1, 1, out, &err), -ERANGE);
	vox_display_close(d, &err);
}

static void test_display_png_write_failure_is_reported_at_flush_and_close(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 16];
	struct vox_err err = { 0 };
	struct vox_display *d;

	fx_path(state, "no-such-dir/s.png", path);
	snprintf(spec, sizeof(spec), "png:%s,8x8", path);
	d = vox_display_open(spec, &err);
	assert_non_null(d);
	assert_int_equal(vox_display_flush(d, &err), -ENOENT);
	assert_non_null(strstr(err.msg, "no-such-dir"));
	assert_int_equal(vox_display_close(d, &err), -ENOENT);
	assert_int_equal(fx_count_files(state), 0);
}

static void test_display_spec_parses_both_kinds(void **state)
{
	struct vox_backend_spec s;
	struct vox_err err = { 0 };

	(void)state;
	assert_int_equal(vox_backend_spec_parse("png:out.png", &s, &err), 0);
	assert_int_equal(s.kind, VOX_BACKEND_PNG);
	assert_string_equal(s.path, "out.png");
	assert_int_equal(s.w, 1280);
	assert_int_equal(s.h, 800);
	assert_int_equal(vox_backend_spec_parse("png:a,b.png,640x480", &s, &err), 0);
	assert_string_equal(s.path, "a,b.png");
	assert_int_equal(s.w, 640);
	assert_int_equal(s.h, 480);
	assert_int_equal(vox_backend_spec_parse("png:a,b.png", &s, &err), 0);
	assert_string_equal(s.path, "a,b.png");
	assert_int_equal(vox_backend_spec_parse("fbdev:/dev/fb0", &s, &err), 0);
	assert_int_equal(s.kind, VOX_BACKEND_FBDEV);
	assert_string_equal(s.path, "/dev/fb0");
	assert_int_equal(vox_backend_spec_parse("fbdev:/x,10x10", &s, &err), 0);
	assert_string_equal(s.path, "/x,10x10");      /* sizes belong to png only */
}

static void expect_spec_error(const char *spec, const char *words)
{
	struct vox_backend_spec s;
	struct vox_err err = { 0 };

	assert_int_equal(vox_backend_spec_parse(spec, &s, &err), -EINVAL);
	assert_non_null(strstr(err.msg, words));
	errno = 0;
	assert_null(vox_display_open(spec, &err));
	assert_int_equal(errno, EINVAL);
}

static void test_display_spec_errors_name_what_was_wrong(void **state)
{
	(void)state;
	expect_spec_error("x11:0", "expected fbdev:PATH or png:FILE[,WxH]");
	expect_spec_error("", "expected fbdev:PATH");
	expect_spec_error("png:", "no file name");
	expect_spec_error("png:,64x64", "no file name");
	expect_spec_error("fbdev:", "no device path");
	expect_spec_error("png:a.png,0x5", "size 0x5");
	expect_spec_error("png:a.png,9000x5", "size 9000x5");
}

static void test_display_open_allocation_failures_are_reported(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 16];
	struct vox_err err = { 0 };

	fx_path(state, "s.png", path);
	snprintf(spec, sizeof(spec), "png:%s,32x32", path);
	for (unsigned k = 1; k <= 4; k++) {
		struct vox_display *d;

		vox_alloc_fail_after(k);
		d = vox_display_open(spec, &err);
		vox_alloc_fail_after(0);
		if (d) {
			assert_true(k >= 4);
			vox_display_close(d, &err);
		} else {
			assert_int_equal(errno, ENOMEM);
		}
	}
}

int main(void)
{
#define T(f) cmocka_unit_test_setup_teardown(f, fx_setup, fx_teardown)
	const struct CMUnitTest tests[] = {
		T(test_display_starts_black_with_the_four_builtin_luts),
		T(test_display_colour_layer_shows_its_rgb_through_every_lut),
		T(test_display_png_is_the_screen_through_the_active_lut),
		T(test_display_load_lut_replaces_a_table_and_shows_it_if_active),
		T(test_display_lut_4_is_refused_and_nothing_changes),
		T(test_display_preset_fills_everything_and_damages_the_screen),
		T(test_display_damage_is_the_union_clipped_to_the_screen),
		T(test_display_read_copies_a_rectangle_and_refuses_outside),
		T(test_display_png_write_failure_is_reported_at_flush_and_close),
		cmocka_unit_test(test_display_spec_parses_both_kinds),
		cmocka_unit_test(test_display_spec_errors_name_what_was_wrong),
		T(test_display_open_allocation_failures_are_reported),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
