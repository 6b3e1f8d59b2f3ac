#include "root_cli.h"

#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include "link/uart.h"
#include "root.h"

const char vox_root_cli_usage[] =
	"usage: voxroot [options]     the root controller (docs/root.md)\n"
	"  -c 'CMD; CMD; ...'    run one command line, then exit\n"
	"  --script FILE         run a script file, then exit\n"
	"  --tty DEV             the menu console on a serial device (default: this terminal)\n"
	"  --baud B              its rate (e.g. 115200; default: keep the line's)\n"
	"  --cluster SPEC        work on a cluster: BxC[,tcp|uart|pair][,pipeline|tree]\n"
	"  --nodes N             the same as --cluster 1xN,pair,pipeline\n"
	"  --version, --help\n"
	"Commands: load SPEC, save-object SPEC, render [MODE [X,Y,Z]], save FILE.png, mode, rot,\n"
	"threshold, zcut, voi, lut, filter OP[,OP], histogram FILE, ... quit (docs/root.md).\n";

enum { OPT_SCRIPT = 1, OPT_TTY, OPT_BAUD };

static const struct option rootcli_options[] = {
	{ "script", required_argument, NULL, OPT_SCRIPT },
	{ "tty", required_argument, NULL, OPT_TTY },
	{ "baud", required_argument, NULL, OPT_BAUD },
	VOX_ARG_COMMON_OPTIONS,
	{ NULL, 0, NULL, 0 },
};

static int rootcli_option(int c, const char *arg, void *ctx, struct vox_err *err)
{
	struct vox_root_cli *cli = ctx;

	switch (c) {
	case 'c':
		cli->line = arg;
		return 0;
	case OPT_SCRIPT:
		cli->script = arg;
		return 0;
	case OPT_TTY:
		cli->tty = arg;
		return 0;
	case OPT_BAUD:
		if (vox_arg_uint("baud", arg, 50, 4000000, &cli->baud, err))
			return -EINVAL;
		return vox_uart_baud_ok(cli->baud)
			       ? 0 : vox_err_set(err, -EINVAL, "--baud %s: not a termios rate", arg);
	default:
		return -ENOENT;
	}
}

int vox_root_cli_parse(int argc, char **argv, struct vox_root_cli *cli, struct vox_err *err)
{
	int ret;

	memset(cli, 0, sizeof(*cli));
	ret = vox_arg_parse(argc, argv, "c:h", rootcli_options, rootcli_option, cli, &cli->common,
			    err);
	if (ret || cli->common.help || cli->common.version)
		return ret;
	if (optind < argc)
		return vox_err_set(err, -EINVAL, "unexpected argument '%s'", argv[optind]);
	if (cli->line && cli->script)
		return vox_err_set(err, -EINVAL, "-c and --script: one or the other");
	if ((cli->line || cli->script) && (cli->tty || cli->baud))
		return vox_err_set(err, -EINVAL, "--tty/--baud: for the menu console, not with -c or --script");
	if (cli->baud && !cli->tty)
		return vox_err_set(err, -EINVAL, "--baud: needs --tty DEV");
	if (!cli->line && !cli->script)
		return vox_err_set(err, -EINVAL,
				   "no -c LINE or --script FILE (the menu console comes with issue 10's console)");
	return 0;
}

int vox_root_cli_run(const struct vox_root_cli *cli, struct vox_err *err)
{
	struct vox_root *r = vox_root_new();
	struct vox_err e = { 0 };
	int ret = 0, rc;

	if (!r)
		return vox_err_set(err, -ENOMEM, "out of memory");
	if (cli->common.cluster) {
		char line[96];

		snprintf(line, sizeof(line), "cluster \"%s\"", cli->common.cluster);
		ret = vox_root_run(r, line, err);
	}
	if (ret == 0 && cli->line)
		ret = vox_root_run(r, cli->line, err);
	else if (ret == 0 && cli->script)
		ret = vox_root_run_file(r, cli->script, err);
	rc = vox_root_stop(r, &e);
	if (rc && ret == 0)
		ret = vox_err_set(err, rc, "cluster: %s", e.msg);
	vox_root_free(r);
	return ret;
}
