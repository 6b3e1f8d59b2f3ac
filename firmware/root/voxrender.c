/* voxrender - render a volume to PNG (see --help and README.md). */
#include <signal.h>
#include <stdio.h>

#include "common/front.h"
#include "root/render_cli.h"

/* SIGINT/SIGTERM during a cluster run: finish the frame, quit the cluster, reap its boards. */
static volatile sig_atomic_t interrupted;

static void on_signal(int sig)
{
	(void)sig;
	interrupted = 1;
}

int main(int argc, char **argv)
{
	struct sigaction sa = { .sa_handler = on_signal };
	struct vox_render_cli cli;
	struct vox_err err = { 0 };

	if (vox_render_cli_parse(argc, argv, &cli, &err))
		return vox_front_fail("voxrender", &err);
	if (vox_front_answered("voxrender", cli.common.help, cli.common.version,
			       vox_render_cli_usage))
		return 0;
	if (cli.common.cluster) {
		cli.interrupted = &interrupted;
		sigemptyset(&sa.sa_mask);
		sigaction(SIGINT, &sa, NULL);
		sigaction(SIGTERM, &sa, NULL);
	}
	return vox_front_exit("voxrender", vox_render_cli_run(&cli, stdout, &err), &err);
}
