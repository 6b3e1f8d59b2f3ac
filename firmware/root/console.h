/*
 * console.h - voxroot's interactive console: the seed's menu state
 * machine (menus.h) on a VT100/ANSI terminal or serial line (term.h),
 * driving a root controller (root.h) with the same command lines scripts
 * use (docs/root.md, "The menu console").
 *
 * The loop reads keys (keys.h, with the ESC timeout), feeds the menu, and
 * runs the command lines it produces with vox_root_run.  A key that means
 * nothing beeps ("\a").  A failed command opens an error window (the root
 * keeps its state); a node's own message opens a message window naming
 * the sender; any key closes a window.  A status area shows the settings,
 * '#' toggles a debug pane (with the root's link counters), '@' (outside a
 * parameter window) quits as the MAIN menu's Quit does, with the `quit`
 * command.  F9 runs the autopilot's demo (menus.h) a step at a time, keys
 * read between steps; F10 stops it.  A long command's progress
 * (vox_root_on_progress) is drawn and flushed while it runs, throttled.  Only the cells that
 * changed are sent (screen.h); Ctrl-L sends the whole screen again; the
 * screen follows the terminal's size.
 *
 * The console installs its message and progress callbacks on @r
 * (vox_root_on_message, vox_root_on_progress) for the time of the call
 * and removes them on return.
 */
#ifndef VOX_CONSOLE_H
#define VOX_CONSOLE_H

#include "common/error.h"
#include "root/root.h"
#include "root/term.h"

/*
 * Run the console on @t (raw mode, the caller's) until `quit`.  Returns 0
 * after `quit` (vox_root_quitting), or a negative errno with @err naming
 * what failed: -ECONNRESET when the line hung up, -ENOMEM, a terminal
 * error.  The terminal is left cleared with the cursor shown; the caller
 * closes @t (which restores its settings).
 */
int vox_console_run(struct vox_root *r, struct vox_term *t, struct vox_err *err);

/*
 * voxroot's menu session: open @tty (NULL: the controlling terminal) at
 * @baud (0: keep the line's rate) in raw mode (vox_term_open), run the
 * console on it, close it (its settings restored).  Returns as
 * vox_console_run, or vox_term_open's error.
 */
int vox_console_session(struct vox_root *r, const char *tty, uint32_t baud, struct vox_err *err);

#endif
