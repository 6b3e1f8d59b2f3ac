/*
 * tfg_cli.h - voxtfg's command line: a display (display.h) on a backend,
 * served to one root after another (server.h) over TCP or a serial line.
 *
 *   voxtfg --listen [HOST:]PORT | --tty DEV [--baud B] [--rtscts] | --config FILE
 *          --backend fbdev:PATH|png:FILE[,WxH] [--once] [--port-fd FD]
 *          [--grab synth[:...]|files:DIR|libcamera[:ID][,WxH]] [--gpio gpiod|test] [--stats]
 *
 * --listen accepts roots on HOST:PORT (PORT 0: the kernel's, reported on
 * --port-fd as "port 65534 PORT" then "ready", link/portreport.h); --tty
 * opens the device again for each session; --config takes the cluster
 * file's display statement (docs/cluster.md) instead.  A session ends
 * with the root's quit (echoed, the screen flushed: the png written) or
 * when the root goes away; then the next root may come, while the screen
 * keeps what it showed.  A root that connects while another is served is
 * told so in a `message` and closed.  --grab opens a grab source (grab.h)
 * for tfg.snapshot.grab and tfg.continuous.grab; one that cannot be opened
 * (no camera) is reported on @out, "grab: WHY; serving without a grabber",
 * and the display serves on, answering grabs "no grab backend".  With
 * --config, the file's gpio and stage statements (docs/grabber.md) give
 * the busy LED, the button and the z-stage, on libgpiod or (--gpio test)
 * the test backend; a line that cannot be had is an error at start.
 * --stats writes the sessions' counters and each line's toggles to @out
 * at the end ("stats: ...", "gpio ROLE: N toggles").  --once ends after the first
 * session; SIGINT/SIGTERM end the service after at most a second.
 *
 * Kept out of main() so tests can parse and run it in-process.  Errors
 * come back in @err for main(); the one line written is where it listens.
 */
#ifndef VOX_TFG_CLI_H
#define VOX_TFG_CLI_H

#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "common/error.h"

struct vox_tfg_cli {
	const char *listen;         /* --listen [HOST:]PORT */
	const char *tty;            /* --tty DEV */
	uint32_t baud;              /* --baud B (default 115200) */
	bool rtscts;                /* --rtscts */
	const char *config;         /* --config FILE: its display statement */
	const char *backend;        /* --backend SPEC (backend.h) */
	const char *grab;           /* --grab SPEC (grab.h); NULL: no grabber */
	const char *gpio;           /* --gpio gpiod|test: the GPIO backend (default gpiod) */
	bool stats;                 /* --stats: counters on @out at the end */
	const char *gpio_info;      /* --gpio-info CHIP: print its lines (libgpiod) and exit */
	bool once;                  /* --once: one session, then exit */
	int port_fd;                /* --port-fd FD; -1: none */
	/* set by main() on SIGINT/SIGTERM: end the service */
	const volatile sig_atomic_t *stop;
	bool help, version;
};

/* Usage text for --help. */
extern const char vox_tfg_cli_usage[];

/* Parse argv into @cli (defaults first).  Returns 0 or -EINVAL with a message. */
int vox_tfg_cli_parse(int argc, char **argv, struct vox_tfg_cli *cli, struct vox_err *err);

/*
 * Open the display, then serve sessions until stopped (or one, --once).
 * Listening, it writes "listening on PORT" to @out (may be NULL), as
 * voxlink does.  @sessions, if not NULL, counts the sessions served.
 * Returns 0, or a negative errno with a message (the backend, the address
 * or device, a --once session that ended without quit).
 */
int vox_tfg_cli_run(struct vox_tfg_cli *cli, FILE *out, unsigned *sessions, struct vox_err *err);

#endif
