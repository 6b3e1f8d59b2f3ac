/*
 * test_screen.c - the console screen's redraw.  What a flush sends is
 * played into a small VT100 model written here, independent of screen.c
 * (CUP, SGR, ED, DECTCEM, autowrap with the pending-wrap state), and the
 * model must show what was drawn, after any sequence of drawing, while
 * sending little: nothing when nothing changed, two entry lines when a
 * menu highlight moves.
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
#include "root/screen.h"

#define ROWS 24
#define COLS 80

/* ---- a VT100 model --------------------------------------------------------- */

struct vt {
	char ch[ROWS][COLS];
	uint8_t attr[ROWS][COLS];
	unsigned row, col;
	bool wrap_pending;
	uint8_t sgr;
	bool cursor_on;
};

static void vt_init(struct vt *t)
{
	memset(t, 0, sizeof(*t));
	memset(t->ch, ' ', sizeof(t->ch));
	t->cursor_on = true;
}

static void vt_csi(struct vt *t, const char *params, char final)
{
	unsigned p[8] = { 0 }, np = 0;
	bool priv = params[0] == '?';

	for (const char *q = params + priv; *q && np < 8; q++) {
		if (*q == ';')
			np++;
		else
			p[np] = p[np] * 10 + (unsigned)(*q - '0');
	}
	np++;
	switch (final) {
	case 'H':
		t->row = (p[0] ? p[0] : 1) - 1;
		t->col = (np > 1 && p[1] ? p[1] : 1) - 1;
		assert_true(t->row < ROWS && t->col < COLS);
		t->wrap_pending = false;
		break;
	case 'J':
		assert_int_equal(p[0], 2);
		memset(t->ch, ' ', sizeof(t->ch));
		memset(t->attr, 0, sizeof(t->attr));
		break;
	case 'm':
		for (unsigned i = 0; i < np; i++) {
			if (p[i] == 0)
				t->sgr = 0;
			else if (p[i] == 1)
				t->sgr |= VOX_ATTR_BOLD;
			else if (p[i] == 4)
				t->sgr |= VOX_ATTR_UNDERLINE;
			else if (p[i] == 7)
				t->sgr |= VOX_ATTR_REVERSE;
			else
				fail_msg("SGR %u", p[i]);
		}
		break;
	case 'h':
	case 'l':
		assert_true(priv && p[0] == 25);
		t->cursor_on = final == 'h';
		break;
	default:
		fail_msg("unexpected CSI final '%c'", final);
	}
}

static void vt_play(struct vt *t, const char *b, size_t n)
{
	for (size_t i = 0; i < n; i++) {
		if (b[i] == 0x1b) {
			char params[16];
			size_t k = 0;
			assert_true(i + 1 < n && b[i + 1] == '[');
			for (i += 2; i < n && ((b[i] >= '0' && b[i] <= '9') || b[i] == ';' || b[i] == '?');
			     i++)
				params[k++] = b[i];
			params[k] = '\0';
			assert_true(i < n);
			vt_csi(t, params, b[i]);
			continue;
		}
		assert_true(b[i] >= 0x20 && b[i] < 0x7f);
		if (t->wrap_pending) {
			/* a character after the last column wraps (and at the bottom would scroll) */
			assert_true(t->row + 1 < ROWS);
			t->row++;
			t->col = 0;
			t->wrap_pending = false;
		}
		t->ch[t->row][t->col] = b[i];
		t->attr[t->row][t->col] = t->sgr;
		if (t->col + 1 < COLS)
			t->col++;
		else
			t->wrap_pending = true;
	}
}

/* Flush @s into @t; returns the byte count; the model must then show what was drawn. */
static size_t sync_and_check(struct vox_screen *s, struct vt *t)
{
	size_t len;
	const char *b = vox_screen_flush(s, &len);

	assert_non_null(b);
	vt_play(t, b, len);
	for (unsigned r = 0; r < ROWS; r++)
		for (unsigned c = 0; c < COLS; c++) {
			uint8_t attr;
			char ch = vox_screen_char(s, r, c, &attr);
			if (t->ch[r][c] != ch || t->attr[r][c] != attr)
				fail_msg("cell %u,%u: terminal '%c'/%u, drawn '%c'/%u", r, c,
					 t->ch[r][c], t->attr[r][c], ch, attr);
		}
	return len;
}

/* ---- tests ------------------------------------------------------------------ */

static void test_screen_first_flush_draws_and_an_unchanged_screen_sends_nothing(void **state)
{
	struct vox_screen *s = vox_screen_new(ROWS, COLS);
	struct vt t;

	(void)state;
	assert_non_null(s);
	vt_init(&t);
	vox_screen_put(s, 0, 0, "MAIN", VOX_ATTR_BOLD);
	vox_screen_put(s, 2, 4, "Load Object", VOX_ATTR_REVERSE);
	vox_screen_put(s, 23, 70, "bottom right", 0);  /* clipped at the edge: 10 columns */
	assert_true(sync_and_check(s, &t) > 0);
	assert_int_equal(vox_screen_char(s, 23, 79, NULL), 'g');
	assert_int_equal(sync_and_check(s, &t), 0);
	/* drawing the same again is no change either */
	vox_screen_put(s, 2, 4, "Load Object", VOX_ATTR_REVERSE);
	assert_int_equal(sync_and_check(s, &t), 0);
	vox_screen_free(s);
}

static void test_screen_moving_a_menu_highlight_sends_two_lines(void **state)
{
	static const char *const entries[10] = {
		"Load Object", "Save Object", "Load Image", "Save Result", "Shell",
		"Quit", "Render", "Options", "Color", "Grabber",
	};
	struct vox_screen *s = vox_screen_new(ROWS, COLS);
	struct vt t;
	size_t len;

	(void)state;
	vt_init(&t);
	vox_screen_box(s, 1, 2, 12, 32, 0);
	for (unsigned i = 0; i < 10; i++)
		vox_screen_put_padded(s, 2 + i, 3, entries[i], 30, i == 0 ? VOX_ATTR_REVERSE : 0);
	sync_and_check(s, &t);
	for (unsigned i = 0; i < 9; i++) {
		vox_screen_put_padded(s, 2 + i, 3, entries[i], 30, 0);
		vox_screen_put_padded(s, 3 + i, 3, entries[i + 1], 30, VOX_ATTR_REVERSE);
		len = sync_and_check(s, &t);
		/* two 30-column bars, two CUPs, two attribute changes */
		assert_true(len >= 60);
		assert_true(len <= 90);
	}
	vox_screen_free(s);
}

static void test_screen_a_one_cell_change_costs_a_few_bytes(void **state)
{
	struct vox_screen *s = vox_screen_new(ROWS, COLS);
	struct vt t;

	(void)state;
	vt_init(&t);
	vox_screen_put(s, 5, 10, "angle 30", 0);
	sync_and_check(s, &t);
	vox_screen_put(s, 5, 16, "45", 0);
	assert_true(sync_and_check(s, &t) <= 10);   /* CUP "\e[6;17H" and two characters */
	/* a neighbour two cells on: rewritten in between rather than a second CUP */
	vox_screen_put(s, 5, 10, "b", 0);
	vox_screen_put(s, 5, 13, "l", 0);
	assert_true(sync_and_check(s, &t) <= 12);
	vox_screen_free(s);
}

static void test_screen_random_drawing_always_ends_as_drawn(void **state)
{
	struct vox_screen *s = vox_screen_new(ROWS, COLS);
	unsigned seed = 12345;
	struct vt t;

	(void)state;
	vt_init(&t);
	for (int round = 0; round < 300; round++) {
		int ops = 1 + rand_r(&seed) % 6;
		for (int k = 0; k < ops; k++) {
			unsigned r = (unsigned)rand_r(&seed) % (ROWS + 2);
			unsigned c = (unsigned)rand_r(&seed) % (COLS + 4);
			uint8_t attr = (uint8_t)(rand_r(&seed) % 8);
			char text[40];
			int n = rand_r(&seed) % 39;
			for (int i = 0; i < n; i++)
				text[i] = (char)(0x20 + rand_r(&seed) % 0x60);  /* 0x7f too: drawn as '?' */
			text[n] = '\0';
			switch (rand_r(&seed) % 5) {
			case 0: vox_screen_put(s, r, c, text, attr); break;
			case 1: vox_screen_put_padded(s, r, c, text, 35, attr); break;
			case 2: vox_screen_fill(s, r, c, 3, 7, attr); break;
			case 3: vox_screen_box(s, r, c, 4, 12, attr); break;
			default:
				if (rand_r(&seed) % 10 == 0)
					vox_screen_invalidate(s);
				else if (rand_r(&seed) % 10 == 0)
					vox_screen_clear(s);
			}
		}
		vox_screen_cursor(s, (unsigned)rand_r(&seed) % ROWS, (unsigned)rand_r(&seed) % COLS,
				  rand_r(&seed) % 2);
		sync_and_check(s, &t);
	}
	vox_screen_free(s);
}

static void test_screen_invalidate_redraws_everything_and_cursor_shows_once(void **state)
{
	struct vox_screen *s = vox_screen_new(ROWS, COLS);
	struct vt t;
	size_t len;
	const char *b;

	(void)state;
	vt_init(&t);
	vox_screen_put(s, 3, 3, "x\x01y\xff", 0);
	assert_int_equal(vox_screen_char(s, 3, 4, NULL), '?');
	assert_int_equal(vox_screen_char(s, 3, 6, NULL), '?');
	vox_screen_cursor(s, 10, 20, true);
	sync_and_check(s, &t);
	assert_true(t.cursor_on);
	assert_int_equal(t.row, 10);
	assert_int_equal(t.col, 20);
	assert_int_equal(sync_and_check(s, &t), 0);
	vox_screen_cursor(s, 10, 20, false);
	b = vox_screen_flush(s, &len);
	assert_int_equal(len, 6);
	assert_memory_equal(b, "\x1b[?25l", 6);
	/* the terminal was reset behind our back: REDRAW */
	vt_init(&t);
	vox_screen_invalidate(s);
	assert_true(sync_and_check(s, &t) > 0);
	assert_false(t.cursor_on);
	vox_screen_free(s);
}

static void test_screen_out_of_memory_loses_nothing(void **state)
{
	struct vox_screen *s = vox_screen_new(ROWS, COLS);
	struct vt t;
	size_t len;

	(void)state;
	vt_init(&t);
	assert_null(vox_screen_new(0, 80));
	assert_null(vox_screen_new(24, 501));
	vox_screen_put(s, 0, 0, "first", 0);
	vox_alloc_fail_after(1);
	assert_null(vox_screen_flush(s, &len));
	vox_alloc_fail_after(0);
	assert_int_equal(errno, ENOMEM);
	/* the next flush redraws all of it */
	assert_true(sync_and_check(s, &t) > 0);
	vox_screen_free(s);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_screen_first_flush_draws_and_an_unchanged_screen_sends_nothing),
		cmocka_unit_test(test_screen_moving_a_menu_highlight_sends_two_lines),
		cmocka_unit_test(test_screen_a_one_cell_change_costs_a_few_bytes),
		cmocka_unit_test(test_screen_random_drawing_always_ends_as_drawn),
		cmocka_unit_test(test_screen_invalidate_redraws_everything_and_cursor_shows_once),
		cmocka_unit_test(test_screen_out_of_memory_loses_nothing),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
