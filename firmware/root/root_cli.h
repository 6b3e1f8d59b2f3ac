/*
 * root_cli.h - voxroot's command line: parse, then run the batch part
 * (-c LINE, --script FILE) or the menu console (console.h) on this
 * terminal or a serial device.
 *
 * Kept out of main() so tests can parse and run sessions in-process.
 * Nothing is printed here: errors and warnings come back in @err.
 */
#ifndef VOX_ROOT_CLI_H
#define VOX_ROOT_CLI_H

#include <stdint.h>
#include <signal.h>
#include <stdio.h>

#include "common/args.h"
#include "common/error.h"

struct vox_root_cli {
	const char *line;          /* -c: one command line */
	const char *script;        /* --script FILE */
	const char *tty;           /* --tty DEV: the console on a serial device */
	uint32_t baud;             /* --baud B (0: keep the line's rate) */
	int preview;               /* --preview ansi|ascii: enum vox_preview_kind, -1 none */
	const char *record;        /* --record FILE: the session as a script that replays it */
	const char *display;       /* --display SPEC: where results are shown (display.h) */
	struct vox_arg_common common;  /* --cluster/--nodes (where work runs first), --help, --version */
	/* set by main() (vox_front_stop_on_signals): a signal aborts a grab-volume, stops the
	   line, script or console, and the session ends in order (root.h); NULL: not looked at */
	const volatile sig_atomic_t *stop;
	/* set by main(): a cluster's warning at each start (an insecure cluster file), said at
	   once (root.h vox_root_on_warning); NULL: it comes back in @err */
	void (*warn)(void *arg, const char *text);
	void *warn_arg;
};

/* Usage text for --help. */
extern const char vox_root_cli_usage[];

/* Parse argv into @cli (defaults first).  Returns 0 or -EINVAL with a message. */
int vox_root_cli_parse(int argc, char **argv, struct vox_root_cli *cli, struct vox_err *err);

/*
 * Run the session: the display of --display first (`display SPEC`), the
 * cluster of --cluster/--nodes (`cluster SPEC`), then -c's line or the
 * script, or the menu console.  Ends with `quit` (a
 * cluster quits in order).  With --preview, the last image is drawn as
 * text on @out (sized to @out's terminal, else 80x24).  Returns 0 or a
 * negative errno with a message (a script's names its file and line).
 */
int vox_root_cli_run(const struct vox_root_cli *cli, FILE *out, struct vox_err *err);

#endif
