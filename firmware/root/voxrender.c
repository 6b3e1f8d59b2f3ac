/* voxrender - render a volume to PNG (see --help and README.md). */
#include <stdio.h>

#include "common/front.h"
#include "root/render_cli.h"

int main(int argc, char **argv)
{
	struct vox_render_cli cli;
	struct vox_err err = { 0 };

	if (vox_render_cli_parse(argc, argv, &cli, &err))
		return vox_front_fail("voxrender", &err);
	if (vox_front_answered("voxrender", cli.common.help, cli.common.version,
			       vox_render_cli_usage))
		return 0;
	cli.note = stderr;  /* the load's account: window, resampling, orientation */
	vox_front_clean_on_signals();
	/* SIGINT/SIGTERM/SIGHUP during a cluster run: finish the frame, quit the cluster, reap its boards */
	if (cli.common.cluster)
		cli.interrupted = vox_front_stop_on_signals();
	return vox_front_exit("voxrender", vox_render_cli_run(&cli, stdout, &err), &err);
}
