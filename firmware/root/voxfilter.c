/* voxfilter - 3D image processing of a volume (see --help, README.md, docs/filters.md). */
#include <stdio.h>

#include "common/front.h"
#include "root/filter_cli.h"

int main(int argc, char **argv)
{
	struct vox_filter_cli cli;
	struct vox_err err = { 0 };

	if (vox_filter_cli_parse(argc, argv, &cli, &err))
		return vox_front_fail("voxfilter", &err);
	if (vox_front_answered("voxfilter", cli.common.help, cli.common.version,
			       vox_filter_cli_usage))
		return 0;
	cli.note = stderr;  /* the load's account: window, resampling, orientation */
	vox_front_clean_on_signals();
	/* SIGINT/SIGTERM/SIGHUP during a cluster run: finish the operation, quit the cluster */
	if (cli.common.cluster)
		cli.interrupted = vox_front_stop_on_signals();
	return vox_front_exit("voxfilter", vox_filter_cli_run(&cli, &err), &err);
}
