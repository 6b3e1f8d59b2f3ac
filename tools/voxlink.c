/* voxlink - send a frame, or show what crosses a link, for people (see --help and README.md). */
#include <signal.h>
#include <stdio.h>

#include "common/version.h"
#include "link/link_cli.h"

int main(int argc, char **argv)
{
	struct vox_link_cli cli;
	struct vox_err err = { 0 };

	signal(SIGPIPE, SIG_IGN);   /* belt and braces: the link already uses MSG_NOSIGNAL */
	if (argc < 2) {
		fputs(vox_link_cli_usage, stderr);
		return 1;
	}
	if (vox_link_cli_parse(argc, argv, &cli, &err)) {
		fprintf(stderr, "voxlink: %s\n", err.msg);
		return 1;
	}
	if (cli.help) {
		fputs(vox_link_cli_usage, stdout);
		return 0;
	}
	if (cli.version) {
		printf("voxlink %s (protocol %d)\n", VOX_VERSION, VOX_HELLO_VERSION);
		return 0;
	}
	if (vox_link_cli_run(&cli, stdout, &err)) {
		fprintf(stderr, "voxlink: %s\n", err.msg);
		return 1;
	}
	return 0;
}
