/* voxrender - render a volume to PNG (see --help and README.md). */
#include <signal.h>
#include <stdio.h>
#include <string.h>

#include "common/version.h"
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
	int rc = 0;

	if (vox_render_cli_parse(argc, argv, &cli, &err)) {
		fprintf(stderr, "voxrender: %s\n", err.msg);
		return 1;
	}
	if (cli.common.help || cli.common.version) {
		if (cli.common.help)
			fputs(vox_render_cli_usage, stdout);
		else
			printf("voxrender %s\n", VOX_VERSION);
		return 0;
	}
	if (cli.common.cluster) {
		cli.interrupted = &interrupted;
		sigemptyset(&sa.sa_mask);
		sigaction(SIGINT, &sa, NULL);
		sigaction(SIGTERM, &sa, NULL);
	}
	if (vox_render_cli_run(&cli, stdout, &err)) {
		fprintf(stderr, "voxrender: %s\n", err.msg);
		rc = 1;
	}
	if (err.warn[0])
		fprintf(stderr, "voxrender: warning: %s\n", err.warn);
	return rc;
}
