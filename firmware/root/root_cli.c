#include "root_cli.h"

#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include <sys/ioctl.h>
#include <unistd.h>

#include "common/alloc.h"
#include "link/uart.h"
#include "console.h"
#include "preview.h"
#include "root.h"

const char vox_root_cli_usage[] =
	"usage: voxroot [options]     the root controller (docs/root.md); without -c or --script,\n"
	"                             the menu console on this terminal or --tty DEV\n"
	"  -c 'CMD; CMD; ...'    run one command line, then exit\n"
	"  --script FILE         run a script file, then exit\n"
	"  --tty DEV             the menu console on a serial device (default: this terminal)\n"
	"  --baud B              its rate (e.g. 115200; default: keep the line's)\n"
	"  --preview ansi|ascii  after -c or --script: the last image as text on this terminal\n"
	"  --record FILE         write the session's commands as a script that replays it\n"
	"  --display SPEC        show every render, slice, histogram and LUT on a display:\n"
	"                        tcp:HOST:PORT | uart:DEV[,BAUD][,rtscts] (a voxtfg), or png:FILE[,WxH] |\n"
	"                        fbdev:/dev/fb0 (a display in this process; docs/display.md)\n"
	"  --cluster SPEC        work on a cluster: BxC[,tcp|uart|pair][,pipeline|tree][,mesh]\n"
	"  --cluster-file FILE   work on the running boards a cluster file names (docs/cluster.md)\n"
	"  --nodes N             the same as --cluster 1xN,pair,pipeline\n"
	"  --version, --help\n"
	"Commands: load SPEC, save-object SPEC, render [MODE [X,Y,Z]], save FILE.png, mode, rot,\n"
	"threshold, zcut, voi, lut, filter OP[,OP], histogram FILE, ... quit (docs/root.md).\n";

enum { OPT_SCRIPT = 1, OPT_TTY, OPT_BAUD, OPT_PREVIEW, OPT_RECORD, OPT_DISPLAY };

static const struct option rootcli_options[] = {
	{ "script", required_argument, NULL, OPT_SCRIPT },
	{ "tty", required_argument, NULL, OPT_TTY },
	{ "baud", required_argument, NULL, OPT_BAUD },
	{ "preview", required_argument, NULL, OPT_PREVIEW },
	{ "record", required_argument, NULL, OPT_RECORD },
	{ "display", required_argument, NULL, OPT_DISPLAY },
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
	case OPT_RECORD:
		cli->record = arg;
		return 0;
	case OPT_DISPLAY:
		cli->display = arg;
		return 0;
	case OPT_PREVIEW:
		if (!strcmp(arg, "ansi") || !strcmp(arg, "ascii")) {
			cli->preview = arg[1] == 'n' ? VOX_PREVIEW_ANSI256 : VOX_PREVIEW_ASCII;
			return 0;
		}
		return vox_err_set(err, -EINVAL, "--preview '%s': ansi or ascii", arg);
	default:
		return -ENOENT;
	}
}

int vox_root_cli_parse(int argc, char **argv, struct vox_root_cli *cli, struct vox_err *err)
{
	int ret;

	memset(cli, 0, sizeof(*cli));
	cli->preview = -1;
	ret = vox_arg_parse(argc, argv, "c:h", rootcli_options, rootcli_option, cli, &cli->common,
			    err);
	if (ret || cli->common.help || cli->common.version)
		return ret;
	if (optind < argc)
		return vox_err_set(err, -EINVAL, "unexpected argument '%s'", argv[optind]);
	if (cli->line && cli->script)
		return vox_err_set(err, -EINVAL, "-c and --script: one or the other");
	if ((cli->line || cli->script) && cli->tty)
		return vox_err_set(err, -EINVAL, "--tty/--baud: for the menu console, not with -c or --script");
	if (cli->baud && !cli->tty)
		return vox_err_set(err, -EINVAL, "--baud: needs --tty DEV");
	return 0;
}

/* The last image as text on @out, sized to its terminal. */
static int rootcli_preview(const struct vox_root *r, int kind, FILE *out, struct vox_err *err)
{
	struct winsize ws;
	unsigned cols = 80, rows = 24;
	uint32_t w, h;
	const uint8_t *pix = vox_root_image(r, &w, &h);
	size_t len;
	char *text;

	if (!pix)
		return vox_err_set(err, -ENOENT, "--preview: no image rendered");
	if (ioctl(fileno(out), TIOCGWINSZ, &ws) == 0 && ws.ws_col && ws.ws_row) {
		cols = ws.ws_col;
		rows = ws.ws_row > 1 ? ws.ws_row - 1u : 1u;
	}
	text = vox_preview(pix, w, h, vox_root_lut(r), cols, rows, (enum vox_preview_kind)kind,
			   &len);
	if (!text)
		return vox_err_set(err, -errno, "--preview: %s", strerror(errno));
	fwrite(text, 1, len, out);
	vox_free(text);
	return 0;
}

/* Run the command @cmd with @spec as its one argument, quoted as a word of the language. */
static int rootcli_command(struct vox_root *r, const char *cmd, const char *spec,
			   struct vox_err *err)
{
	char line[2 * VOX_ROOT_SPEC_MAX + 16];
	size_t n = (size_t)snprintf(line, sizeof(line), "%s \"", cmd);

	for (const char *p = spec; *p && n + 4 < sizeof(line); p++) {
		if (*p == '"' || *p == '\\')
			line[n++] = '\\';
		line[n++] = *p;
	}
	line[n++] = '"';
	line[n] = '\0';
	return vox_root_run(r, line, err);
}

/* A command's results (region, distance): one line each on @arg, the output stream. */
static void rootcli_result(void *arg, const char *line)
{
	fprintf(arg, "%s\n", line);
	fflush(arg);
}

int vox_root_cli_run(const struct vox_root_cli *cli, FILE *out, struct vox_err *err)
{
	struct vox_root *r = vox_root_new();
	struct vox_err e = { 0 };
	int ret = 0, rc;

	if (!r)
		return vox_err_set(err, -ENOMEM, "out of memory");
	vox_root_abort_flag(r, cli->stop);
	vox_root_on_warning(r, cli->warn, cli->warn_arg);
	vox_root_on_result(r, rootcli_result, out);
	if (cli->record)
		ret = vox_root_record(r, cli->record, err);
	if (ret == 0 && cli->display)
		ret = rootcli_command(r, "display", cli->display, err);
	if (ret == 0 && cli->common.cluster)
		ret = rootcli_command(r, "cluster", cli->common.cluster, err);
	if (ret == 0 && cli->line)
		ret = vox_root_run(r, cli->line, err);
	else if (ret == 0 && cli->script)
		ret = vox_root_run_file(r, cli->script, err);
	else if (ret == 0)
		ret = vox_console_session(r, cli->tty, cli->baud, err);
	if (ret == 0 && cli->preview >= 0)
		ret = rootcli_preview(r, cli->preview, out, err);
	rc = vox_root_stop(r, &e);
	if (rc && ret == 0)
		ret = vox_err_set(err, rc, "cluster: %s", e.msg);
	if (e.warn[0])
		vox_err_warn(err, "%.400s", e.warn);
	vox_root_free(r);
	return ret;
}
