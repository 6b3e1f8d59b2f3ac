/* voxrender - render a volume to PNG (see --help and README.md). */
#include <stdio.h>

#include "common/version.h"
#include "root/cli.h"

int main(int argc, char **argv)
{
	struct vox_cli cli;
	struct vox_err err = { 0 };

	if (vox_cli_parse(argc, argv, &cli, &err)) {
		fprintf(stderr, "voxrender: %s\n", err.msg);
		return 1;
	}
	if (cli.help) {
		fputs(vox_cli_usage, stdout);
		return 0;
	}
	if (cli.version) {
		printf("voxrender %s\n", VOX_VERSION);
		return 0;
	}
	if (vox_cli_run(&cli, stdout, &err)) {
		fprintf(stderr, "voxrender: %s\n", err.msg);
		return 1;
	}
	if (err.warn[0])
		fprintf(stderr, "voxrender: warning: %s\n", err.warn);
	return 0;
}
