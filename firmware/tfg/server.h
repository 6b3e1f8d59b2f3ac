/*
 * server.h - the display node's server loop: every tfg.* message of
 * docs/protocol.md answered on a display (display.h) over any link (tcp,
 * uart, in-board pair).
 *
 * A session starts with the root's hello, answered with the display's
 * (role display, node VOX_NODE_DISPLAY; a hello later on is answered
 * again), and ends with quit, which is echoed back after the screen has
 * been flushed (the png backend writes its file), or when the peer goes
 * away.  Within a session every
 * message gets what the protocol promises: tfg.send.slice a data.slice,
 * tfg.send.image a data.image, the drawing commands their effect on the
 * screen.  Input the display cannot carry out - an image line or a string
 * beyond the screen, an unknown LUT number, a payload that does not parse,
 * a type it does not know, a grab (no grab backend yet) - gets a
 * `message` back naming the command and what was wrong (sender "tfg"),
 * and the loop goes on with the next message.
 *
 * Threading: runs in the caller's thread; the display and the link are
 * the loop's while it runs.
 */
#ifndef VOX_TFG_SERVER_H
#define VOX_TFG_SERVER_H

#include <signal.h>
#include <stdint.h>

#include "common/error.h"
#include "link/link.h"
#include "tfg/display.h"
#include "tfg/grab.h"
#include "tfg/stage.h"
#include "common/gpio.h"


/* What a session did, for the program and the tests. */
struct vox_tfg_stats {
	uint32_t commands;   /* messages carried out */
	uint32_t refused;    /* messages answered with a `message` */
	uint32_t snapshots;  /* tfg.snapshot.grab carried out */
	uint64_t live;       /* frames shown by tfg.continuous.grab */
	uint32_t presses;    /* button presses (each a snapshot) */
	uint32_t moves;      /* stage moves carried out (homing included) */
};

/*
 * Serve one session on @l: messages until quit (returns 0), until the
 * peer goes (-ECONNRESET or the link's error), a root of another protocol
 * version says hello (told so in a `message`; -EPROTO), or *@stop is set
 * (looked at at least every second; NULL: never; -EINTR).  The screen is
 * flushed at quit and at every end.  @st (may be NULL) counts what was
 * done.  @l stays the caller's.
 */
int vox_tfg_serve(struct vox_display *d, struct vox_link *l, const volatile sig_atomic_t *stop,
		  struct vox_tfg_stats *st, struct vox_err *err);

/*
 * What a display grabs with (all may be NULL; all stay the caller's).
 * @grab: tfg.snapshot.grab N integrates N frames (vox_grab_integrate)
 * and places the slice as tfg.load.slice does, from where tfg.send.slice
 * returns it; tfg.continuous.grab shows frame after frame through the
 * active LUT until a message comes: tfg.stop.grab ends it, any other
 * message ends it and is then served.  Without one every grab is answered
 * "no grab backend on this display".  @stage: tfg.stage.move (arg: signed
 * steps) and tfg.stage.home move it (ignored without one); a session that
 * ends with the stage away from home - quit, the root gone, a signal -
 * homes it.  @busy is 1 while a grab runs.  @button: a debounced press
 * (debounce.h, @debounce_ns; 0: the default) grabs a snapshot of
 * @button_frames frames (0: 8), shown at once.
 */
struct vox_tfg_grabber {
	struct vox_grab *grab;
	struct vox_stage *stage;
	struct vox_gpio_line *busy;
	struct vox_gpio_line *button;
	uint32_t button_frames;
	uint64_t debounce_ns;
};

/* vox_tfg_serve with @gr (NULL: nothing to grab with). */
int vox_tfg_serve_grab(struct vox_display *d, const struct vox_tfg_grabber *gr,
		       struct vox_link *l, const volatile sig_atomic_t *stop,
		       struct vox_tfg_stats *st, struct vox_err *err);

#endif
