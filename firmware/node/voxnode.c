/* voxnode - run one board of a cluster in the foreground (see --help and README.md). */
#include <stdio.h>

#include "common/version.h"
#include "node/board_cli.h"

int main(int argc, char **argv)
{
	struct vox_board_cli cli;
	struct vox_err err = { 0 };

	if (vox_board_cli_parse(argc, argv, &cli, &err)) {
		fprintf(stderr, "voxnode: %s\n", err.msg);
		return 1;
	}
	if (cli.help) {
		fputs(vox_board_cli_usage, stdout);
		return 0;
	}
	if (cli.version) {
		printf("voxnode %s\n", VOX_VERSION);
		return 0;
	}
	if (vox_board_cli_run(&cli, &err)) {
		fprintf(stderr, "voxnode: %s\n", err.msg);
		return 1;
	}
	return 0;
}
