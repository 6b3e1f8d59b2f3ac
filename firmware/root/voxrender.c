/* voxrender - render a volume to PNG (see --help and README.md). */
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "common/version.h"
#include "root/cli.h"

/* SIGINT/SIGTERM during a cluster run: finish the frame, quit the cluster, reap its boards. */
static volatile sig_atomic_t interrupted;

static void on_signal(int sig)
{
	(void)sig;
	interrupted = 1;
}

static void catch_interrupts(void)
{
	struct sigaction sa;

	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = on_signal;
	sigemptyset(&sa.sa_mask);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
}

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
	if (cli.cluster) {
		cli.interrupted = &interrupted;
		catch_interrupts();
	}
	if (vox_cli_run(&cli, stdout, &err)) {
		fprintf(stderr, "voxrender: %s\n", err.msg);
		if (err.warn[0])
			fprintf(stderr, "voxrender: warning: %s\n", err.warn);
		return 1;
	}
	if (err.warn[0])
		fprintf(stderr, "voxrender: warning: %s\n", err.warn);
	return 0;
}
