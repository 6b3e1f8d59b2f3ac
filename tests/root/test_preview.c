/*
 * test_preview.c - images as text: the colour index, the size of what is
 * drawn for any image and console, the pixels' colours and characters
 * where they belong, and bad sizes refused.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "root/preview.h"

static void test_preview_colour_is_the_nearest_xterm_index(void **state)
{
	(void)state;
	assert_int_equal(vox_preview_colour(0, 0, 0), 16);
	assert_int_equal(vox_preview_colour(255, 255, 255), 231);
	assert_int_equal(vox_preview_colour(255, 0, 0), 196);
	assert_int_equal(vox_preview_colour(0, 0, 255), 21);
	assert_int_equal(vox_preview_colour(128, 128, 128), 244);   /* grey ramp: 8 + 10 * 12 */
	assert_int_equal(vox_preview_colour(95, 135, 175), 16 + 36 * 1 + 6 * 2 + 3);
}

/* Lines of @text and the widest, in characters (ASCII) or cells (one U+2580 each). */
static void measure(const char *text, size_t len, unsigned *lines, unsigned *widest, bool ansi)
{
	unsigned w = 0;

	*lines = *widest = 0;
	for (size_t i = 0; i < len; i++) {
		if (text[i] == '\r') {
			assert_true(i + 1 < len && text[i + 1] == '\n');
			*widest = w > *widest ? w : *widest;
			w = 0;
			(*lines)++;
			i++;
		} else if (ansi ? (unsigned char)text[i] == 0xe2 : true) {
			w++;
		}
	}
	assert_int_equal(w, 0);   /* every line ended */
}

static void test_preview_fits_the_console_and_keeps_the_aspect(void **state)
{
	static const uint32_t sizes[][2] = { { 224, 224 }, { 1000, 10 }, { 3, 500 }, { 1, 1 },
					     { 80, 48 } };
	static const unsigned cons[][2] = { { 80, 24 }, { 40, 10 }, { 1, 1 }, { 132, 50 } };
	(void)state;
	for (size_t i = 0; i < sizeof(sizes) / sizeof(sizes[0]); i++) {
		uint32_t w = sizes[i][0], h = sizes[i][1];
		uint8_t *pix = calloc((size_t)w * h, 1);

		for (size_t c = 0; c < sizeof(cons) / sizeof(cons[0]); c++)
			for (int kind = 0; kind < 2; kind++) {
				unsigned lines, widest, s;
				size_t len;
				char *t = vox_preview(pix, w, h, vox_lut_builtin(2), cons[c][0],
						      cons[c][1], (enum vox_preview_kind)kind, &len);

				assert_non_null(t);
				measure(t, len, &lines, &widest, kind == VOX_PREVIEW_ANSI256);
				assert_true(lines >= 1 && lines <= cons[c][1]);
				assert_true(widest >= 1 && widest <= cons[c][0]);
				/* one scale for both axes (preview.c): cells = ceil(w/s) x ceil(h/2s) */
				s = (w + cons[c][0] - 1) / cons[c][0];
				if ((h + 2 * cons[c][1] - 1) / (2 * cons[c][1]) > s)
					s = (h + 2 * cons[c][1] - 1) / (2 * cons[c][1]);
				assert_int_equal((w + s - 1) / s, widest);
				assert_int_equal((h + 2 * s - 1) / (2 * s), lines);
				vox_free(t);
			}
		free(pix);
	}
}

static void test_preview_draws_pixels_where_they_are(void **state)
{
	/* 8x4: left half 0, right half 255; bottom-right quarter 128 */
	uint8_t pix[4][8];
	size_t len;
	char *t;

	(void)state;
	for (int y = 0; y < 4; y++)
		for (int x = 0; x < 8; x++)
			pix[y][x] = x < 4 ? 0 : y < 2 ? 255 : 128;
	t = vox_preview(&pix[0][0], 8, 4, vox_lut_builtin(0), 80, 24, VOX_PREVIEW_ASCII, &len);
	assert_non_null(t);
	assert_int_equal(len, 2 * (8 + 2));
	assert_memory_equal(t, "    @@@@\r\n    ++++\r\n", len);
	vox_free(t);
	t = vox_preview(&pix[0][0], 8, 4, vox_lut_builtin(0), 80, 24, VOX_PREVIEW_ANSI256, &len);
	assert_non_null(t);
	/* first line: black-on-black cells, then white above white */
	assert_non_null(strstr(t, "\x1b[38;5;16;48;5;16m\xe2\x96\x80"));
	assert_non_null(strstr(t, "\x1b[38;5;231;48;5;231m\xe2\x96\x80"));
	/* second line: 128 grey through the grey LUT */
	assert_non_null(strstr(t, "\x1b[38;5;244;48;5;244m\xe2\x96\x80"));
	vox_free(t);
	/* a console of 2 cells: 4x4 boxes averaged, (255 + 128) / 2 -> '#' */
	t = vox_preview(&pix[0][0], 8, 4, vox_lut_builtin(0), 2, 24, VOX_PREVIEW_ASCII, &len);
	assert_non_null(t);
	assert_memory_equal(t, " #\r\n", 4);
	vox_free(t);
}

static void test_preview_refuses_empty_sizes(void **state)
{
	uint8_t p = 0;
	size_t len;

	(void)state;
	assert_null(vox_preview(&p, 0, 1, vox_lut_builtin(0), 80, 24, VOX_PREVIEW_ASCII, &len));
	assert_int_equal(errno, EINVAL);
	assert_null(vox_preview(&p, 1, 1, vox_lut_builtin(0), 0, 24, VOX_PREVIEW_ASCII, &len));
	assert_null(vox_preview(NULL, 1, 1, vox_lut_builtin(0), 80, 24, VOX_PREVIEW_ASCII, &len));
	vox_alloc_fail_after(1);
	assert_null(vox_preview(&p, 1, 1, vox_lut_builtin(0), 80, 24, VOX_PREVIEW_ASCII, &len));
	vox_alloc_fail_after(0);
	assert_int_equal(errno, ENOMEM);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_preview_colour_is_the_nearest_xterm_index),
		cmocka_unit_test(test_preview_fits_the_console_and_keeps_the_aspect),
		cmocka_unit_test(test_preview_draws_pixels_where_they_are),
		cmocka_unit_test(test_preview_refuses_empty_sizes),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
