/*
 * menus.h - the root console's menu tables (the seed's, 6.2): MAIN,
 * RENDER, OPTIONS, COLOR, GRABBER and OBJECT on F2..F7, each entry a
 * command of the root's language (docs/root.md), a parameter window whose
 * answer completes one, or one of the console's interactive states.
 *
 * Entries that have no command yet are greyed out with the reason (the
 * grabber's).  The tables are constant; vox_menu_init
 * accepts them (at most 10 entries of 30 characters each).
 */
#ifndef VOX_MENUS_H
#define VOX_MENUS_H

#include "root/menu.h"

/* The console's interactive states (struct vox_menu_entry.state). */
enum vox_console_state {
	VOX_STATE_NONE,
	VOX_STATE_ROTATE,     /* arrows turn by the step and re-render */
	VOX_STATE_ZCUT,       /* Up/Down move the z-cut and re-render */
	VOX_STATE_SLICE,      /* Up/Down move a one-slice VOI and re-render */
	VOX_STATE_SHELL,      /* the console suspended for $SHELL */
	VOX_STATE_LUT,        /* LUT edit: an entry, a channel, its value */
	VOX_STATE_HISTOGRAM,  /* not a state: `histogram`, then its bars in a window */
};

/*
 * The autopilot's demo script (F9): command lines run one after another,
 * their count in *@n.  Static storage.
 */
const char *const *vox_autopilot(unsigned *n);

/* The top menus in F-key order (F2 first); their count in *@n. */
const struct vox_menu_def *vox_menus(unsigned *n);

#endif
