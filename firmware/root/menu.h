/*
 * menu.h - the root console's menu state machine (the seed's, 6.2): top
 * menus reached by F2..F7 (or Left/Right between them), at most 10
 * entries of at most 30 characters each, Up/Down to move, a first letter
 * to select the next entry starting with it, Return to activate; any other
 * key beeps.  An entry either runs a command line of the root's command
 * language (docs/root.md) as it is, asks for a parameter first (a
 * parameter window, prompt.h, whose answer completes the command), or
 * enters an interactive state of the caller (rotate, z-cut, slice ...).
 *
 * The menu knows no command: it hands command lines to its caller, so
 * menus, scripts and the autopilot speak one language.  Drawing goes
 * through screen.h, so only what changed reaches the terminal.
 *
 * Threading: one thread at a time per menu.  No allocation.
 */
#ifndef VOX_MENU_H
#define VOX_MENU_H

#include <stdbool.h>

#include "root/keys.h"
#include "root/prompt.h"
#include "root/screen.h"

#define VOX_MENU_ENTRIES_MAX 10
#define VOX_MENU_LABEL_MAX   30
#define VOX_MENU_TOP_MAX     6        /* F2 .. F7 */

enum vox_menu_act {
	VOX_MENU_RUN,        /* run .command */
	VOX_MENU_ASK,        /* open a parameter window; .command is a format with one %s */
	VOX_MENU_STATE,      /* enter the caller's interactive state .state */
};

struct vox_menu_entry {
	const char *label;                /* at most VOX_MENU_LABEL_MAX characters */
	enum vox_menu_act act;
	const char *command;
	enum vox_prompt_kind ask;         /* VOX_MENU_ASK */
	const char *question;
	unsigned min, max;                /* VOX_MENU_ASK of an integer */
	int state;                        /* VOX_MENU_STATE */
	const char *unavailable;          /* non-NULL: greyed out, and why ("no grabber") */
};

struct vox_menu_def {
	const char *title;
	const struct vox_menu_entry *entries;
	unsigned n;
};

enum vox_menu_event_kind {
	VOX_MENU_NOTHING,     /* the key was taken; redraw */
	VOX_MENU_BEEP,        /* the key meant nothing here */
	VOX_MENU_COMMAND,     /* run .command */
	VOX_MENU_ENTER,       /* enter state .state */
	VOX_MENU_REFUSED,     /* an unavailable entry: .command holds why */
};

struct vox_menu_event {
	enum vox_menu_event_kind kind;
	int state;
	char command[VOX_PROMPT_MAX + 64];
};

struct vox_menu {
	const struct vox_menu_def *top;
	unsigned ntop;
	unsigned cur;                          /* the top menu shown */
	unsigned sel[VOX_MENU_TOP_MAX];        /* its highlighted entry, per menu */
	bool asking;
	const struct vox_menu_entry *asked;    /* the entry whose window is open */
	struct vox_prompt prompt;
};

/*
 * A menu over @ntop top menus (1..VOX_MENU_TOP_MAX; F2 is the first).
 * Returns 0, or -EINVAL when a menu has too many entries or a label is
 * too long (checked once here, so the drawing never clips a label).
 */
int vox_menu_init(struct vox_menu *m, const struct vox_menu_def *top, unsigned ntop);

/* One key; the event says what the caller does next. */
struct vox_menu_event vox_menu_key(struct vox_menu *m, const struct vox_key *key);

/* Jump to top menu @i (0 = F2's) as its F-key does. */
void vox_menu_show(struct vox_menu *m, unsigned i);

/* Draw the menu bar (row 0), the current menu and, if open, its parameter window. */
void vox_menu_draw(const struct vox_menu *m, struct vox_screen *s);

#endif
