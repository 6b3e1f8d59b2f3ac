/* voxnode - run one board of a cluster in the foreground (see --help and README.md). */
#include <stdio.h>

#include "common/front.h"
#include "node/board_cli.h"

static void voxnode_warn(void *arg, const char *text)
{
	(void)arg;
	fprintf(stderr, "voxnode: warning: %s\n", text);
}

static void voxnode_say(void *arg, const char *text)
{
	(void)arg;
	fprintf(stderr, "voxnode: %s\n", text);
}

int main(int argc, char **argv)
{
	struct vox_board_cli cli;
	struct vox_err err = { 0 };
	int rc;

	if (vox_board_cli_parse(argc, argv, &cli, &err))
		return vox_front_fail("voxnode", &err);
	if (vox_front_answered("voxnode", cli.help, cli.version, vox_board_cli_usage))
		return 0;
	cli.warn = voxnode_warn;
	cli.say = voxnode_say;
	/* --serve: SIGINT/SIGTERM end the service in order (after at most a second) */
	if (cli.serve)
		cli.stop = vox_front_stop_on_signals();
	rc = vox_board_cli_run(&cli, &err);
	if (cli.stats && cli.busy_set)
		printf("gpio busy: %llu toggles\n", (unsigned long long)cli.busy_toggles);
	else if (cli.stats)
		printf("gpio busy: off\n");
	return vox_front_exit("voxnode", rc, &err);
}
