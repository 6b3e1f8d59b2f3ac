/* voxnode - run one board of a cluster in the foreground (see --help and README.md). */
#include <signal.h>

#include "common/front.h"
#include "node/board_cli.h"

/* --serve: SIGINT/SIGTERM end the service (after at most a second of waiting). */
static volatile sig_atomic_t stop;

static void on_signal(int sig)
{
	(void)sig;
	stop = 1;
}

int main(int argc, char **argv)
{
	struct sigaction sa = { .sa_handler = on_signal };
	struct vox_board_cli cli;
	struct vox_err err = { 0 };

	if (vox_board_cli_parse(argc, argv, &cli, &err))
		return vox_front_fail("voxnode", &err);
	if (vox_front_answered("voxnode", cli.help, cli.version, vox_board_cli_usage))
		return 0;
	if (cli.serve) {
		cli.stop = &stop;
		sigemptyset(&sa.sa_mask);
		sigaction(SIGINT, &sa, NULL);
		sigaction(SIGTERM, &sa, NULL);
	}
	return vox_front_exit("voxnode", vox_board_cli_run(&cli, &err), &err);
}
