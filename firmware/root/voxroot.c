/* voxroot - the root controller: command lines, scripts and the menu console (docs/root.md). */
#include <stdio.h>

#include "common/front.h"
#include "root/root_cli.h"

static void voxroot_warn(void *arg, const char *text)
{
	(void)arg;
	fprintf(stderr, "voxroot: warning: %s\n", text);
}

int main(int argc, char **argv)
{
	struct vox_root_cli cli;
	struct vox_err err = { 0 };

	if (vox_root_cli_parse(argc, argv, &cli, &err))
		return vox_front_fail("voxroot", &err);
	if (vox_front_answered("voxroot", cli.common.help, cli.common.version, vox_root_cli_usage))
		return 0;
	/* SIGINT/SIGTERM/SIGHUP: a grab-volume stops between slices with the stage home, and the
	   session ends in order after the command that runs; a second one ends it at once */
	cli.stop = vox_front_stop_on_signals();
	cli.warn = voxroot_warn;
	return vox_front_exit("voxroot", vox_root_cli_run(&cli, stdout, &err), &err);
}
