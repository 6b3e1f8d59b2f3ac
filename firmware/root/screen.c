/*
 * screen.c - cells drawn, cells shown, and the bytes between (screen.h).
 *
 * Two grids: back (what was drawn) and front (what the terminal shows).
 * A flush walks the rows and, for each cell that differs, gets the
 * terminal's cursor there as cheaply as it can: it is often there already
 * (the cell after the last one written); a short hop forward on the same
 * row rewrites the few cells in between when they need no attribute
 * change (fewer bytes than a CUP); otherwise a CUP.  The attribute is
 * sent only when it changes.  A write into the last column leaves the
 * terminal's cursor in its pending-wrap state, which terminals treat
 * differently, so the position is then taken as unknown.
 */
#include "screen.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "common/alloc.h"

#define UNKNOWN ((unsigned)-1)
#define HOP_MAX 4           /* rewrite at most this many unchanged cells instead of a CUP */

struct cell {
	char ch;
	uint8_t attr;
};

struct vox_screen {
	unsigned rows, cols;
	struct cell *back, *front;
	bool invalid;
	unsigned cur_row, cur_col;
	bool cur_visible;
	int shown_visible;          /* the terminal's cursor: 1 on, 0 off, -1 unknown */
	unsigned trow, tcol;        /* the terminal's cursor position, UNKNOWN if not known */
	uint8_t tattr;
	char *out;
	size_t len, cap;
	bool oom;
};

static const struct cell blank = { ' ', 0 };

struct vox_screen *vox_screen_new(unsigned rows, unsigned cols)
{
	struct vox_screen *s;

	if (rows < 1 || rows > 500 || cols < 1 || cols > 500) {
		errno = EINVAL;
		return NULL;
	}
	s = vox_calloc(1, sizeof(*s));
	if (!s)
		return NULL;
	s->rows = rows;
	s->cols = cols;
	s->back = vox_malloc((size_t)rows * cols * sizeof(struct cell));
	s->front = vox_malloc((size_t)rows * cols * sizeof(struct cell));
	if (!s->back || !s->front) {
		vox_screen_free(s);
		errno = ENOMEM;
		return NULL;
	}
	vox_screen_clear(s);
	vox_screen_invalidate(s);
	return s;
}

void vox_screen_free(struct vox_screen *s)
{
	if (!s)
		return;
	vox_free(s->back);
	vox_free(s->front);
	vox_free(s->out);
	vox_free(s);
}

unsigned vox_screen_rows(const struct vox_screen *s)
{
	return s->rows;
}

unsigned vox_screen_cols(const struct vox_screen *s)
{
	return s->cols;
}

void vox_screen_clear(struct vox_screen *s)
{
	for (size_t i = 0; i < (size_t)s->rows * s->cols; i++)
		s->back[i] = blank;
}

static struct cell *cell(struct vox_screen *s, unsigned row, unsigned col)
{
	return &s->back[(size_t)row * s->cols + col];
}

unsigned vox_screen_put(struct vox_screen *s, unsigned row, unsigned col, const char *text,
			uint8_t attr)
{
	unsigned n = 0;

	if (row >= s->rows)
		return 0;
	for (; text[n] && col + n < s->cols; n++) {
		unsigned char c = (unsigned char)text[n];
		*cell(s, row, col + n) = (struct cell){ c >= 0x20 && c < 0x7f ? (char)c : '?', attr };
	}
	return n;
}

void vox_screen_put_padded(struct vox_screen *s, unsigned row, unsigned col, const char *text,
			   unsigned width, uint8_t attr)
{
	unsigned n = vox_screen_put(s, row, col, text, attr);

	if (n < width)
		vox_screen_fill(s, row, col + n, 1, width - n, attr);
}

void vox_screen_fill(struct vox_screen *s, unsigned row, unsigned col, unsigned h, unsigned w,
		     uint8_t attr)
{
	for (unsigned r = row; r < row + h && r < s->rows; r++)
		for (unsigned c = col; c < col + w && c < s->cols; c++)
			*cell(s, r, c) = (struct cell){ ' ', attr };
}

void vox_screen_box(struct vox_screen *s, unsigned row, unsigned col, unsigned h, unsigned w,
		    uint8_t attr)
{
	if (h < 2 || w < 2)
		return;
	vox_screen_fill(s, row, col, h, w, attr);
	for (unsigned c = col; c < col + w && c < s->cols; c++) {
		char ch = c == col || c == col + w - 1 ? '+' : '-';
		if (row < s->rows)
			cell(s, row, c)->ch = ch;
		if (row + h - 1 < s->rows)
			cell(s, row + h - 1, c)->ch = ch;
	}
	for (unsigned r = row + 1; r < row + h - 1 && r < s->rows; r++) {
		if (col < s->cols)
			cell(s, r, col)->ch = '|';
		if (col + w - 1 < s->cols)
			cell(s, r, col + w - 1)->ch = '|';
	}
}

char vox_screen_char(const struct vox_screen *s, unsigned row, unsigned col, uint8_t *attr)
{
	const struct cell *c;

	if (row >= s->rows || col >= s->cols) {
		if (attr)
			*attr = 0;
		return ' ';
	}
	c = &s->back[(size_t)row * s->cols + col];
	if (attr)
		*attr = c->attr;
	return c->ch;
}

void vox_screen_cursor(struct vox_screen *s, unsigned row, unsigned col, bool visible)
{
	s->cur_row = row < s->rows ? row : s->rows - 1;
	s->cur_col = col < s->cols ? col : s->cols - 1;
	s->cur_visible = visible;
}

void vox_screen_invalidate(struct vox_screen *s)
{
	s->invalid = true;
}

/* ---- output ------------------------------------------------------------- */

static void emit(struct vox_screen *s, const char *bytes, size_t n)
{
	if (s->oom)
		return;
	if (s->len + n > s->cap) {
		size_t cap = s->cap ? s->cap : 1024;
		char *p;
		while (cap < s->len + n)
			cap *= 2;
		p = vox_realloc(s->out, cap);
		if (!p) {
			s->oom = true;
			return;
		}
		s->out = p;
		s->cap = cap;
	}
	memcpy(s->out + s->len, bytes, n);
	s->len += n;
}

static void emit_str(struct vox_screen *s, const char *str)
{
	emit(s, str, strlen(str));
}

static void emit_cup(struct vox_screen *s, unsigned row, unsigned col)
{
	char seq[24];

	snprintf(seq, sizeof(seq), "\x1b[%u;%uH", row + 1, col + 1);
	emit_str(s, seq);
	s->trow = row;
	s->tcol = col;
}

static void emit_attr(struct vox_screen *s, uint8_t attr)
{
	char seq[16] = "\x1b[0";

	if (attr == s->tattr)
		return;
	if (attr & VOX_ATTR_BOLD)
		strcat(seq, ";1");
	if (attr & VOX_ATTR_UNDERLINE)
		strcat(seq, ";4");
	if (attr & VOX_ATTR_REVERSE)
		strcat(seq, ";7");
	strcat(seq, "m");
	emit_str(s, seq);
	s->tattr = attr;
}

/* Write cell (@row, @col) of the back grid where the terminal's cursor is. */
static void emit_cell(struct vox_screen *s, unsigned row, unsigned col)
{
	size_t i = (size_t)row * s->cols + col;

	emit_attr(s, s->back[i].attr);
	emit(s, &s->back[i].ch, 1);
	s->front[i] = s->back[i];
	s->tcol = col + 1 < s->cols ? col + 1 : UNKNOWN;
	if (s->tcol == UNKNOWN)
		s->trow = UNKNOWN;
}

/* Get the terminal's cursor to (@row, @col), the cheapest way. */
static void move_to(struct vox_screen *s, unsigned row, unsigned col)
{
	if (s->trow == row && s->tcol == col)
		return;
	if (s->trow == row && s->tcol != UNKNOWN && col > s->tcol && col - s->tcol <= HOP_MAX) {
		unsigned c;
		for (c = s->tcol; c < col; c++)
			if (s->back[(size_t)row * s->cols + c].attr != s->tattr)
				break;
		if (c == col) {
			for (c = s->tcol; c < col; c++)
				emit_cell(s, row, c);
			return;
		}
	}
	emit_cup(s, row, col);
}

static bool same(const struct cell *a, const struct cell *b)
{
	return a->ch == b->ch && a->attr == b->attr;
}

const char *vox_screen_flush(struct vox_screen *s, size_t *len)
{
	s->len = 0;
	s->oom = false;
	if (s->invalid) {
		emit_str(s, "\x1b[0m\x1b[H\x1b[2J");
		for (size_t i = 0; i < (size_t)s->rows * s->cols; i++)
			s->front[i] = blank;
		s->tattr = 0;
		s->trow = s->tcol = 0;
		s->shown_visible = -1;
		s->invalid = false;
	}
	for (unsigned r = 0; r < s->rows; r++)
		for (unsigned c = 0; c < s->cols; c++) {
			size_t i = (size_t)r * s->cols + c;
			if (same(&s->back[i], &s->front[i]))
				continue;
			move_to(s, r, c);
			emit_cell(s, r, c);
		}
	if (s->cur_visible) {
		move_to(s, s->cur_row, s->cur_col);
		if (s->shown_visible != 1)
			emit_str(s, "\x1b[?25h");
		s->shown_visible = 1;
	} else if (s->shown_visible != 0) {
		emit_str(s, "\x1b[?25l");
		s->shown_visible = 0;
	}
	if (s->oom) {
		s->invalid = true;
		errno = ENOMEM;
		*len = 0;
		return NULL;
	}
	*len = s->len;
	return s->out ? s->out : "";
}
