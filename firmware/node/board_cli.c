/*
 * board_cli.c - voxnode's command line (board_cli.h).
 */
#include "board_cli.h"

#include <getopt.h>
#include <limits.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/args.h"
#include "common/budget.h"
#include "common/cluster.h"
#include "common/gpio.h"
#include "link/auth.h"
#include "link/portreport.h"
#include "node/board.h"
#include "node/busy.h"
#include "node/serve.h"

#define BOARD_CLI_REPORT_MS 5000

/* Nodes are named by their wire id (topology node i is node i + 1), as in every message. */
const char vox_board_cli_usage[] =
	"usage: voxnode --config FILE --board N [options]\n"
	"  --config FILE     the cluster description (docs/cluster.md)\n"
	"  --board N         which of its boards this process runs\n"
	"  --pin             pin core k's node to CPU k\n"
	"  --timeout MS      a child node silent this long is lost (default 10000)\n"
	"  --silence MS      a peer that sends nothing, not even a heartbeat, for this long is\n"
	"                    lost, on every link (default 3000; docs/protocol.md, link.idle)\n"
	"  --insecure        a lab cluster: links are not authenticated (anyone who reaches\n"
	"                    its ports can command it); warned on every start.  Without it\n"
	"                    the cluster file must name the key: key FILE (docs/cluster.md)\n"
	"  --mem-limit MIB   each node's memory budget: a setup, render or filter that would\n"
	"                    need more is refused, naming it (default: half the board's RAM\n"
	"                    shared by its cores)\n"
	"  --port-fd FD      write 'port NODE PORT' for each listening node to FD, then 'ready',\n"
	"                    and close it (how the local launcher learns kernel-chosen ports)\n"
	"  --hop-fd NODE=FD  the uart hop above NODE is the inherited terminal FD (device '-')\n"
	"  --serve           a long-running board: serve one root session after another (a root\n"
	"                    that quits, disconnects or dies leaves it ready for the next; a\n"
	"                    second root while one is active is refused); SIGTERM stops it\n"
	"  --gpio gpiod|test the backend of the board's busy line (`gpio board N busy` in the\n"
	"                    cluster file; default gpiod; test: no hardware).  Without that\n"
	"                    statement no gpio is touched\n"
	"  --stats           when the board ends, each node's link to its parent on stderr\n"
	"                    (frames, errors caught, retransmissions, the UART's error\n"
	"                    counters), then on stdout 'gpio busy: N toggles' (or 'off')\n"
	"  --version, --help\n"
	"NODE is a wire id, as in every message: node i of docs/cluster.md is NODE i+1.\n"
	"Runs until the cluster's quit has come through (exit 0); exit 1 on bad input or a\n"
	"board that stopped without the quit.\n";

enum { OPT_CONFIG = 256, OPT_BOARD, OPT_PIN, OPT_TIMEOUT, OPT_PORT_FD, OPT_HOP_FD, OPT_SERVE,
       OPT_MEM_LIMIT, OPT_INSECURE, OPT_GPIO, OPT_STATS, OPT_SILENCE, OPT_VERSION,
       OPT_HELP };

static const struct option options[] = {
	{ "config", required_argument, NULL, OPT_CONFIG },
	{ "board", required_argument, NULL, OPT_BOARD },
	{ "pin", no_argument, NULL, OPT_PIN },
	{ "timeout", required_argument, NULL, OPT_TIMEOUT },
	{ "silence", required_argument, NULL, OPT_SILENCE },
	{ "port-fd", required_argument, NULL, OPT_PORT_FD },
	{ "hop-fd", required_argument, NULL, OPT_HOP_FD },
	{ "serve", no_argument, NULL, OPT_SERVE },
	{ "mem-limit", required_argument, NULL, OPT_MEM_LIMIT },
	{ "insecure", no_argument, NULL, OPT_INSECURE },
	{ "gpio", required_argument, NULL, OPT_GPIO },
	{ "stats", no_argument, NULL, OPT_STATS },
	{ "version", no_argument, NULL, OPT_VERSION },
	{ "help", no_argument, NULL, OPT_HELP },
	{ NULL, 0, NULL, 0 },
};

/* --hop-fd NODE=FD */
static int parse_hop_fd(const char *arg, struct vox_board_cli *cli, struct vox_err *err)
{
	char node[16];
	const char *eq = strchr(arg, '=');
	uint32_t id, fd;

	if (!eq || eq - arg >= (long)sizeof(node) ||
	    (snprintf(node, sizeof(node), "%.*s", (int)(eq - arg), arg),
	     vox_arg_uint("hop-fd", node, 1, VOX_TOPO_NODES_MAX, &id, NULL)) ||
	    vox_arg_uint("hop-fd", eq + 1, 0, INT_MAX, &fd, NULL))
		return vox_err_set(err, -EINVAL, "--hop-fd '%s': expected NODE=FD", arg);
	cli->hop_fd[id - 1] = (int)fd;
	return 0;
}

static int parse_option(int opt, const char *arg, struct vox_board_cli *cli, struct vox_err *err)
{
	uint32_t v;
	int rc = 0;

	switch (opt) {
	case OPT_CONFIG:
		cli->config = arg;
		break;
	case OPT_BOARD:
		rc = vox_arg_uint("board", arg, 0, VOX_CLUSTER_BOARDS_MAX - 1, &v, err);
		cli->board = rc ? -1 : (int)v;
		break;
	case OPT_PIN:
		cli->pin = true;
		break;
	case OPT_TIMEOUT:
		rc = vox_arg_uint("timeout", arg, 1, INT_MAX, &v, err);
		cli->timeout_ms = rc ? 0 : (int)v;
		break;
	case OPT_SILENCE:
		rc = vox_arg_uint("silence", arg, 1, INT_MAX, &v, err);
		cli->silence_ms = rc ? 0 : (int)v;
		break;
	case OPT_PORT_FD:
		rc = vox_arg_uint("port-fd", arg, 0, INT_MAX, &v, err);
		cli->port_fd = rc ? -1 : (int)v;
		break;
	case OPT_SERVE:
		cli->serve = true;
		break;
	case OPT_INSECURE:
		cli->insecure = true;
		break;
	case OPT_STATS:
		cli->stats = true;
		break;
	case OPT_MEM_LIMIT:
		rc = vox_arg_uint("mem-limit", arg, 1, VOX_BUDGET_MIB_MAX, &v, err);
		cli->mem_mib = rc ? 0 : v;
		break;
	case OPT_HOP_FD:
		rc = parse_hop_fd(arg, cli, err);
		break;
	case OPT_GPIO:
		if (strcmp(arg, "gpiod") && strcmp(arg, "test"))
			rc = vox_err_set(err, -EINVAL, "--gpio %s: gpiod or test", arg);
		cli->gpio = arg;
		break;
	case OPT_VERSION:
		cli->version = true;
		break;
	case 'h':
	case OPT_HELP:
		cli->help = true;
		break;
	}
	return rc;
}

int vox_board_cli_parse(int argc, char **argv, struct vox_board_cli *cli, struct vox_err *err)
{
	int opt;

	memset(cli, 0, sizeof(*cli));
	cli->board = -1;
	cli->port_fd = -1;
	for (int i = 0; i < VOX_TOPO_NODES_MAX; i++)
		cli->hop_fd[i] = -1;
	opterr = 0;
	optind = 0;
	while ((opt = getopt_long(argc, argv, "h", options, NULL)) != -1) {
		if (opt == '?' || opt == ':')
			return vox_err_set(err, -EINVAL, "unknown or incomplete option '%s' (see --help)",
					   argv[optind - 1]);
		if (parse_option(opt, optarg, cli, err))
			return -EINVAL;
	}
	if (cli->help || cli->version)
		return 0;
	if (optind < argc)
		return vox_err_set(err, -EINVAL, "unexpected argument '%s'", argv[optind]);
	if (!cli->config || cli->board < 0)
		return vox_err_set(err, -EINVAL,
				   "--config FILE and --board N are required (see --help)");
	return 0;
}

/* The board's listening ports, reported once to the launcher (when there is one). */
static void report_ports(void *arg, int count, const int *node, const uint16_t *port)
{
	struct vox_port_report r = { .count = count };
	int *fd = arg;

	if (*fd < 0)
		return;
	for (int i = 0; i < count; i++) {
		r.node[i] = (uint16_t)(node[i] + 1);
		r.port[i] = port[i];
	}
	vox_portreport_write(*fd, &r, BOARD_CLI_REPORT_MS);
	close(*fd); /* the end of file tells the launcher that every port is bound */
	*fd = -1;
}

static void close_fds(struct vox_board_cli *cli)
{
	for (int i = 0; i < VOX_TOPO_NODES_MAX; i++)
		if (cli->hop_fd[i] >= 0) {
			close(cli->hop_fd[i]);
			cli->hop_fd[i] = -1;
		}
	if (cli->port_fd >= 0)
		close(cli->port_fd);
	cli->port_fd = -1;
}

/*
 * The key the board's links are authenticated with, into *@use: the
 * cluster file's, or none in a lab cluster (--insecure or the file's
 * insecure), said at once.  No key and no insecure: refused.
 */
static int bcli_key(const struct vox_board_cli *cli, const struct vox_cluster *c,
		    struct vox_auth_key *key, const struct vox_auth_key **use, struct vox_err *err)
{
	char text[160];
	int rc;

	*use = NULL;
	if (cli->insecure || c->insecure) {
		snprintf(text, sizeof(text), "board %d: insecure (%s): its links are not "
			 "authenticated; anyone who reaches its ports can command it", cli->board,
			 cli->insecure ? "--insecure" : "the cluster file says so");
		if (cli->warn)
			cli->warn(cli->warn_arg, text);
		return 0;
	}
	if (!c->key[0])
		return vox_err_set(err, -EACCES, "%s: no cluster key: add 'key FILE' to it "
				   "(docs/cluster.md), or run a lab cluster with --insecure",
				   cli->config);
	rc = vox_auth_key_load(c->key, key, err);
	if (rc == 0)
		*use = key;
	return rc;
}

/* --stats: one line per node of the board, its link to its parent (link.h's text). */
static void bcli_say_stats(const struct vox_board_cli *cli, const struct vox_node_stats *st,
			   int cores, int first)
{
	char kind[32], text[512];

	for (int k = 0; st && cli->say && k < cores; k++) {
		snprintf(kind, sizeof(kind), "node %d: up link", first + k + 1);
		vox_link_stats_text(kind, &st[k].up, text, sizeof(text));
		cli->say(cli->warn_arg, text);
	}
}

/* The board's busy LED, when the cluster file names one. */
struct bcli_busy {
	struct vox_gpio *own;          /* --gpio's (freed at the end); NULL with cli->gpio_use */
	struct vox_gpio_line *line;
	struct vox_busy *busy;
};

/* Request the line of `gpio board B busy` (none given: nothing, no gpio opened). */
static int busy_open(const struct vox_board_cli *cli, const struct vox_cluster_gpio *cg,
		     struct bcli_busy *bb, struct vox_err *err)
{
	struct vox_gpio_where w = { .offset = cg->line, .active_low = cg->active_low };
	struct vox_gpio *g = cli->gpio_use;
	struct vox_err e = { 0 };

	memset(bb, 0, sizeof(*bb));
	if (!cg->set)
		return 0;
	snprintf(w.chip, sizeof(w.chip), "%s", cg->chip);
	if (!g)
		g = bb->own = cli->gpio && !strcmp(cli->gpio, "test") ? vox_gpio_test()
								     : vox_gpio_gpiod();
	if (!g)
		return vox_err_set(err, -ENOMEM, "board %d: no memory for gpio", cli->board);
	bb->line = vox_gpio_request(g, &w, "voxproc-busy", 0, &e);
	if (bb->line)
		bb->busy = vox_busy_new(bb->line);
	if (bb->busy)
		return 0;
	if (!bb->line)
		vox_err_set(err, e.code ? e.code : -EIO, "board %d: busy line: %s", cli->board, e.msg);
	else
		vox_err_set(err, -ENOMEM, "board %d: no memory for the busy line", cli->board);
	vox_gpio_release(bb->line);
	vox_gpio_free(bb->own);
	return err && err->code ? err->code : -EIO;
}

/* Its counter into @cli, its first write error (when @rc is 0), and let it go. */
static int busy_close(struct vox_board_cli *cli, struct bcli_busy *bb, int rc,
		      struct vox_err *err)
{
	struct vox_err e = { 0 };

	if (bb->line) {
		cli->busy_set = true;
		cli->busy_toggles = vox_gpio_toggles(bb->line);
	}
	if (rc == 0 && vox_busy_error(bb->busy, &e))
		rc = vox_err_set(err, e.code, "board %d: busy line: %s", cli->board, e.msg);
	vox_busy_free(bb->busy);
	vox_gpio_release(bb->line);
	vox_gpio_free(bb->own);
	return rc;
}

/* Serve, or run the board once, with @cfg. */
static int bcli_board(struct vox_board_cli *cli, struct vox_board_cfg *cfg, struct vox_cluster *c,
		      struct vox_err *err)
{
	struct vox_node_stats *st;
	struct vox_err e = { 0 };
	struct vox_board *b;
	int rc, cores, first;

	if (cli->serve) {
		static const volatile sig_atomic_t never;

		rc = vox_serve(cfg, cli->stop ? cli->stop : &never, NULL, &e);
		vox_cluster_free(c);
		close_fds(cli);
		return rc ? vox_err_set(err, rc, "board %d: %s", cli->board, e.msg) : 0;
	}
	cores = c->board[cli->board].cores;
	first = c->board[cli->board].first;
	b = vox_board_start(cfg, &e);
	vox_cluster_free(c);
	close_fds(cli);
	if (!b)
		return vox_err_set(err, e.code ? e.code : -EIO, "board %d: %s", cli->board, e.msg);
	st = cli->stats ? vox_calloc((size_t)cores, sizeof(*st)) : NULL;
	rc = vox_board_join(b, st, &e);
	bcli_say_stats(cli, st, cores, first);
	vox_free(st);
	if (rc)
		return vox_err_set(err, rc, "board %d: %s", cli->board, e.msg);
	return 0;
}

int vox_board_cli_run(struct vox_board_cli *cli, struct vox_err *err)
{
	struct vox_auth_key key;
	struct vox_board_cfg cfg;
	struct bcli_busy bb;
	struct vox_cluster *c = vox_cluster_load(cli->config, err);
	int rc;

	if (!c) {
		close_fds(cli);
		return err && err->code ? err->code : -EINVAL;
	}
	vox_board_cfg_init(&cfg, c, cli->board);
	rc = cli->board >= c->boards ? vox_err_set(err, -EINVAL, "board %d: no such board (the "
						 "cluster has boards 0..%d)", cli->board,
						 c->boards - 1)
				     : bcli_key(cli, c, &key, &cfg.key, err);
	if (rc == 0)
		rc = busy_open(cli, &c->board[cli->board].busy, &bb, err);
	if (rc) {
		vox_cluster_free(c);
		close_fds(cli);
		return rc;
	}
	cfg.node_timeout_ms = cli->timeout_ms;
	cfg.silence_ms = cli->silence_ms;
	cfg.connect_timeout_ms = cli->timeout_ms > 10000 ? cli->timeout_ms : 0;
	cfg.pin = cli->pin;
	cfg.mem_limit = (uint64_t)(cli->mem_mib ? cli->mem_mib : c->memory_mib) * VOX_BUDGET_MIB;
	memcpy(cfg.hop_fd, cli->hop_fd, sizeof(cfg.hop_fd));
	cfg.on_ports = report_ports;
	cfg.on_ports_arg = &cli->port_fd;
	cfg.busy = bb.busy;
	return busy_close(cli, &bb, bcli_board(cli, &cfg, c, err), err);
}
