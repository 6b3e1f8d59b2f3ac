/* voxroot - the root controller: command lines, scripts and the menu console (docs/root.md). */
#include <stdio.h>

#include "common/version.h"
#include "root/root_cli.h"

int main(int argc, char **argv)
{
	struct vox_root_cli cli;
	struct vox_err err = { 0 };

	if (vox_root_cli_parse(argc, argv, &cli, &err)) {
		fprintf(stderr, "voxroot: %s\n", err.msg);
		return 1;
	}
	if (cli.common.help) {
		fputs(vox_root_cli_usage, stdout);
		return 0;
	}
	if (cli.common.version) {
		printf("voxroot %s\n", VOX_VERSION);
		return 0;
	}
	if (vox_root_cli_run(&cli, stdout, &err)) {
		fprintf(stderr, "voxroot: %s\n", err.msg);
		return 1;
	}
	if (err.warn[0])
		fprintf(stderr, "voxroot: warning: %s\n", err.warn);
	return 0;
}
