/* voxtfg - the display node: a screen served to the root (see --help and docs/display.md). */
#include <stdio.h>

#include "common/front.h"
#include "tfg/tfg_cli.h"

int main(int argc, char **argv)
{
	struct vox_tfg_cli cli;
	struct vox_err err = { 0 };

	if (vox_tfg_cli_parse(argc, argv, &cli, &err))
		return vox_front_fail("voxtfg", &err);
	if (vox_front_answered("voxtfg", cli.help, cli.version, vox_tfg_cli_usage))
		return 0;
	cli.stop = vox_front_stop_on_signals();
	return vox_front_exit("voxtfg", vox_tfg_cli_run(&cli, stdout, NULL, &err), &err);
}
