/* voxnode - run one board of a cluster in the foreground (see --help and README.md). */
#include <getopt.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "common/cluster.h"
#include "common/version.h"
#include "node/board.h"

/* Nodes are named by their wire id (topology node i is node i + 1), as in every message. */
static const char usage[] =
	"usage: voxnode --config FILE --board N [options]\n"
	"  --config FILE     the cluster description (docs/cluster.md)\n"
	"  --board N         which of its boards this process runs\n"
	"  --pin             pin core k's node to CPU k\n"
	"  --timeout MS      a child node silent this long is lost (default 10000)\n"
	"  --port-fd FD      write 'port NODE PORT' for each listening node to FD, then 'ready',\n"
	"                    and close it (how the local launcher learns kernel-chosen ports)\n"
	"  --hop-fd NODE=FD  the uart hop above NODE is the inherited terminal FD (device '-')\n"
	"  --version, --help\n"
	"NODE is a wire id, as in every message: node i of docs/cluster.md is NODE i+1.\n"
	"Runs until the cluster's quit has come through (exit 0); exit 1 on bad input or a\n"
	"board that stopped without the quit.\n";

enum { OPT_CONFIG = 256, OPT_BOARD, OPT_PIN, OPT_TIMEOUT, OPT_PORT_FD, OPT_HOP_FD, OPT_VERSION,
       OPT_HELP };

static const struct option options[] = {
	{ "config", required_argument, NULL, OPT_CONFIG },
	{ "board", required_argument, NULL, OPT_BOARD },
	{ "pin", no_argument, NULL, OPT_PIN },
	{ "timeout", required_argument, NULL, OPT_TIMEOUT },
	{ "port-fd", required_argument, NULL, OPT_PORT_FD },
	{ "hop-fd", required_argument, NULL, OPT_HOP_FD },
	{ "version", no_argument, NULL, OPT_VERSION },
	{ "help", no_argument, NULL, OPT_HELP },
	{ NULL, 0, NULL, 0 },
};

/* A whole decimal number in [min, max] ending at @stop, or -1. */
static long number(const char *s, char stop, long min, long max, const char **end)
{
	char *e;
	long v;

	if (*s < '0' || *s > '9')
		return -1;
	errno = 0;
	v = strtol(s, &e, 10);
	if (errno || *e != stop || v < min || v > max)
		return -1;
	if (end)
		*end = e;
	return v;
}

static void report_ports(void *arg, int count, const int *node, const uint16_t *port)
{
	int *fd = arg;
	FILE *f;

	if (*fd < 0)
		return;
	f = fdopen(*fd, "w");
	if (!f)
		return;
	for (int i = 0; i < count; i++)
		fprintf(f, "port %d %u\n", node[i] + 1, port[i]);
	fputs("ready\n", f);
	fclose(f); /* EOF tells the launcher that every port is bound */
	*fd = -1;
}

int main(int argc, char **argv)
{
	struct vox_board_cfg cfg;
	struct vox_err err = { 0 };
	struct vox_cluster *c = NULL;
	struct vox_board *b;
	const char *config = NULL;
	long board = -1;
	int port_fd = -1, c_opt, hop_fd[VOX_TOPO_NODES_MAX];
	bool pin = false;
	long timeout = 0;

	for (int i = 0; i < VOX_TOPO_NODES_MAX; i++)
		hop_fd[i] = -1;
	opterr = 0;
	while ((c_opt = getopt_long(argc, argv, "h", options, NULL)) != -1) {
		const char *end;
		long node, fd;

		switch (c_opt) {
		case OPT_CONFIG:
			config = optarg;
			break;
		case OPT_BOARD:
			board = number(optarg, '\0', 0, VOX_CLUSTER_BOARDS_MAX - 1, NULL);
			if (board < 0)
				goto bad_value;
			break;
		case OPT_PIN:
			pin = true;
			break;
		case OPT_TIMEOUT:
			timeout = number(optarg, '\0', 1, INT_MAX, NULL);
			if (timeout < 0)
				goto bad_value;
			break;
		case OPT_PORT_FD:
			port_fd = (int)number(optarg, '\0', 0, INT_MAX, NULL);
			if (port_fd < 0)
				goto bad_value;
			break;
		case OPT_HOP_FD:
			node = number(optarg, '=', 1, VOX_TOPO_NODES_MAX, &end);
			fd = node < 0 ? -1 : number(end + 1, '\0', 0, INT_MAX, NULL);
			if (fd < 0) {
				fprintf(stderr, "voxnode: --hop-fd '%s': expected NODE=FD\n", optarg);
				return 1;
			}
			hop_fd[node - 1] = (int)fd;
			break;
		case OPT_VERSION:
			printf("voxnode %s\n", VOX_VERSION);
			return 0;
		case 'h':
		case OPT_HELP:
			fputs(usage, stdout);
			return 0;
		default:
			fprintf(stderr, "voxnode: unknown or incomplete option '%s' (see --help)\n",
				argv[optind - 1]);
			return 1;
		bad_value:
			fprintf(stderr, "voxnode: --%s '%s': bad value (see --help)\n",
				options[c_opt - OPT_CONFIG].name, optarg);
			return 1;
		}
	}
	if (optind < argc) {
		fprintf(stderr, "voxnode: unexpected argument '%s'\n", argv[optind]);
		return 1;
	}
	if (!config || board < 0) {
		fprintf(stderr, "voxnode: --config FILE and --board N are required (see --help)\n");
		return 1;
	}
	c = vox_cluster_load(config, &err);
	if (!c) {
		fprintf(stderr, "voxnode: %s\n", err.msg);
		return 1;
	}
	vox_board_cfg_init(&cfg, c, (int)board);
	cfg.node_timeout_ms = (int)timeout;
	cfg.connect_timeout_ms = timeout > 10000 ? (int)timeout : 0;
	cfg.pin = pin;
	memcpy(cfg.hop_fd, hop_fd, sizeof(hop_fd));
	cfg.on_ports = report_ports;
	cfg.on_ports_arg = &port_fd;
	b = vox_board_start(&cfg, &err);
	vox_cluster_free(c);
	for (int i = 0; i < VOX_TOPO_NODES_MAX; i++)
		if (hop_fd[i] >= 0)
			close(hop_fd[i]);
	if (port_fd >= 0)
		close(port_fd);
	if (!b) {
		fprintf(stderr, "voxnode: board %ld: %s\n", board, err.msg);
		return 1;
	}
	if (vox_board_join(b, NULL, &err)) {
		fprintf(stderr, "voxnode: board %ld: %s\n", board, err.msg);
		return 1;
	}
	return 0;
}
