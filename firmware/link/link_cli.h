/*
 * link_cli.h - voxlink's command line: send a frame, or show what crosses
 * a link, for people.
 *
 *   voxlink send   LINK [--src N] [--dst N] [--compress] MESSAGE [ARGS]
 *   voxlink dump   LINK [--count N] [--timeout S]
 *   voxlink decode FILE [--stuffed]
 *
 * LINK as linkspec.h.  MESSAGE: hello, quit, message TEXT, or raw TYPE
 * HEX (TYPE a message name such as pe.render or a number tag<<8|type,
 * decimal or 0x hexadecimal; HEX the payload).
 *
 * Kept out of main() so that the program stays thin.  vox_link_cli_run()
 * writes what it shows to @out ("listening on PORT" first for --listen);
 * errors come back in @err for main().
 */
#ifndef VOX_LINK_CLI_H
#define VOX_LINK_CLI_H

#include <stdbool.h>
#include <stdio.h>

#include "common/error.h"
#include "linkspec.h"

struct vox_link_cli {
	const char *cmd;            /* send, dump, decode, keygen */
	struct vox_linkspec link;
	uint32_t src, dst;          /* --src (default the root), --dst (default broadcast) */
	bool compress, stuffed;
	long count;                 /* --count; -1: until the peer hangs up */
	double timeout_s;           /* --timeout, default 5 */
	char **args;                /* the words after the options */
	int nargs;
	bool help, version;         /* --help / -h, --version in place of the command */
};

/* Usage text for --help. */
extern const char vox_link_cli_usage[];

/* Parse argv (argv[1] the command) into @cli.  Returns 0 or -EINVAL with a message. */
int vox_link_cli_parse(int argc, char **argv, struct vox_link_cli *cli, struct vox_err *err);

/* Run the command.  Returns 0 or a negative errno with a message. */
int vox_link_cli_run(const struct vox_link_cli *cli, FILE *out, struct vox_err *err);

#endif
