/*
 * screen.h - the root console's screen: a grid of character cells that
 * the menu draws into, and the VT100 bytes that bring the terminal from
 * what it shows to what was drawn.
 *
 * The seed's redraw modes map onto it: REDRAW is vox_screen_invalidate
 * (the next flush clears and draws everything), ADD and UPDATE are plain
 * drawing (the next flush sends only the cells that changed).  So moving
 * a menu's highlight costs two entry lines, not a screen, and a 9600-baud
 * console stays usable.  Output is 7-bit ASCII plus ECMA-48 sequences
 * every VT100 descendant knows: CUP, SGR (bold, underline, reverse), ED,
 * DECTCEM (cursor on/off).  Cells outside the grid are clipped; bytes
 * outside 0x20..0x7e are drawn as '?'.
 *
 * Threading: one thread at a time per screen.
 */
#ifndef VOX_SCREEN_H
#define VOX_SCREEN_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

enum {
	VOX_ATTR_BOLD = 1,
	VOX_ATTR_UNDERLINE = 2,
	VOX_ATTR_REVERSE = 4,
};

struct vox_screen;

/* A blank @rows x @cols screen (1..500 each); NULL with errno (EINVAL, ENOMEM). */
struct vox_screen *vox_screen_new(unsigned rows, unsigned cols);

/* NULL is a no-op. */
void vox_screen_free(struct vox_screen *s);

unsigned vox_screen_rows(const struct vox_screen *s);
unsigned vox_screen_cols(const struct vox_screen *s);

/* Blank every cell (what is drawn; the terminal changes at the next flush). */
void vox_screen_clear(struct vox_screen *s);

/* @text from (@row, @col) rightwards with @attr, clipped at the right edge; returns columns drawn. */
unsigned vox_screen_put(struct vox_screen *s, unsigned row, unsigned col, const char *text,
			uint8_t attr);

/* As vox_screen_put, then blanks with @attr up to @width columns in all (a menu entry's bar). */
void vox_screen_put_padded(struct vox_screen *s, unsigned row, unsigned col, const char *text,
			   unsigned width, uint8_t attr);

/* Blank the rectangle @h x @w at (@row, @col) with @attr. */
void vox_screen_fill(struct vox_screen *s, unsigned row, unsigned col, unsigned h, unsigned w,
		     uint8_t attr);

/* A frame of '+', '-', '|' around the rectangle @h x @w at (@row, @col), inside blanked. */
void vox_screen_box(struct vox_screen *s, unsigned row, unsigned col, unsigned h, unsigned w,
		    uint8_t attr);

/* The character and attribute drawn at a cell (for tests and the debug pane); ' ' outside. */
char vox_screen_char(const struct vox_screen *s, unsigned row, unsigned col, uint8_t *attr);

/* Where the cursor rests after a flush, and whether it shows (a text field's caret). */
void vox_screen_cursor(struct vox_screen *s, unsigned row, unsigned col, bool visible);

/* Forget what the terminal shows: the next flush clears it and draws every cell (REDRAW). */
void vox_screen_invalidate(struct vox_screen *s);

/*
 * The bytes that bring the terminal up to date, in a buffer owned by @s
 * (valid until the next call), their count in *@len; the terminal is then
 * taken to show what was drawn.  *@len is 0 when nothing changed.  NULL
 * with errno ENOMEM (the screen is then invalidated, so nothing is lost).
 */
const char *vox_screen_flush(struct vox_screen *s, size_t *len);

#endif
