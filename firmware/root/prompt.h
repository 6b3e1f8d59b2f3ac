/*
 * prompt.h - the root console's parameter windows (the seed's get
 * filename, string, integer in [min,max] and boolean): a framed window
 * with a question, a one-line editor and the last error.
 *
 * Keys edit (printable bytes insert, Backspace and Delete remove, Left,
 * Right, Home, End move); Return checks the answer and either accepts it
 * or shows why not and stays open; Esc cancels.  A yes/no window takes
 * y, n, Return (the default) and Esc.  Checks:
 *   file to read   exists, is not a directory, can be opened for reading
 *   file to write  not a directory; its folder exists and is writable; an
 *                  existing file must be writable
 *   integer        decimal in [min, max] (common/args.c's rule and words)
 *   string         any text, at most VOX_PROMPT_MAX - 1 bytes
 *
 * Threading: one thread at a time per prompt.  No allocation.
 */
#ifndef VOX_PROMPT_H
#define VOX_PROMPT_H

#include <stdbool.h>
#include <stdint.h>

#include "root/keys.h"
#include "root/screen.h"

#define VOX_PROMPT_MAX 256

enum vox_prompt_kind {
	VOX_PROMPT_FILE_READ,
	VOX_PROMPT_FILE_WRITE,
	VOX_PROMPT_STRING,
	VOX_PROMPT_INT,
	VOX_PROMPT_BOOL,
};

enum vox_prompt_state { VOX_PROMPT_OPEN, VOX_PROMPT_DONE, VOX_PROMPT_CANCELLED };

struct vox_prompt {
	enum vox_prompt_kind kind;
	char question[64];
	char text[VOX_PROMPT_MAX];   /* the answer so far; the accepted answer when done */
	unsigned len, caret;
	uint32_t min, max;           /* VOX_PROMPT_INT */
	uint32_t value;              /* VOX_PROMPT_INT, VOX_PROMPT_BOOL (1 yes): when done */
	char error[80];              /* why the last Return was refused, "" if none */
	enum vox_prompt_state state;
};

/*
 * Open @p as a @kind window asking @question, the editor holding @initial
 * (NULL: empty; a yes/no window: "y" or "n", its default).
 */
void vox_prompt_open(struct vox_prompt *p, enum vox_prompt_kind kind, const char *question,
		     const char *initial);

/* As vox_prompt_open for an integer in [@min, @max]. */
void vox_prompt_open_int(struct vox_prompt *p, const char *question, uint32_t min, uint32_t max,
			 uint32_t initial);

/* One key.  Returns true if the key meant something (false: the caller beeps). */
bool vox_prompt_key(struct vox_prompt *p, const struct vox_key *key);

/* Draw the window centred on @s, with the caret as the screen's cursor. */
void vox_prompt_draw(const struct vox_prompt *p, struct vox_screen *s);

#endif
