/* voxfilter - 3D image processing of a volume (see --help, README.md, docs/filters.md). */
#include <stdio.h>

#include "common/version.h"
#include "root/filter_cli.h"

int main(int argc, char **argv)
{
	struct vox_filter_cli cli;
	struct vox_err err = { 0 };

	if (vox_filter_cli_parse(argc, argv, &cli, &err)) {
		fprintf(stderr, "voxfilter: %s\n", err.msg);
		return 1;
	}
	if (cli.common.help) {
		fputs(vox_filter_cli_usage, stdout);
		return 0;
	}
	if (cli.common.version) {
		printf("voxfilter %s\n", VOX_VERSION);
		return 0;
	}
	if (vox_filter_cli_run(&cli, &err)) {
		fprintf(stderr, "voxfilter: %s\n", err.msg);
		return 1;
	}
	if (err.warn[0])
		fprintf(stderr, "voxfilter: warning: %s\n", err.warn);
	return 0;
}
