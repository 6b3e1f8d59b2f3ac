/*
 * board_cli.h - voxnode's command line: parse it, then run one board of a
 * cluster (board.h) in the foreground until it stops.
 *
 * Kept out of main() so that the program stays a thin main and tests can
 * parse in-process.  Nothing is printed here: errors come back in @err
 * for main() ("voxnode: " and the message).
 */
#ifndef VOX_BOARD_CLI_H
#define VOX_BOARD_CLI_H

#include <signal.h>
#include <stdbool.h>
#include <stdint.h>

#include "common/error.h"
#include "common/topology.h"

struct vox_gpio;

struct vox_board_cli {
	const char *config;                 /* --config FILE (docs/cluster.md) */
	int board;                          /* --board N; -1: not given */
	bool pin;                           /* --pin */
	int timeout_ms;                     /* --timeout MS; 0: node.h's default */
	int silence_ms;                     /* --silence MS; 0: link.h's default */
	uint32_t mem_mib;                   /* --mem-limit MIB; 0: the cluster file's memory, else
					       the board's default share */
	bool insecure;                      /* --insecure: no authentication (a lab cluster) */
	/* set by main(): how a warning reaches the user at once (NULL: not at all) */
	void (*warn)(void *arg, const char *text);
	void *warn_arg;
	int port_fd;                        /* --port-fd FD; -1: none */
	int hop_fd[VOX_TOPO_NODES_MAX];     /* --hop-fd NODE=FD, at node NODE - 1; else -1 */
	bool serve;                         /* --serve: one root session after another (serve.h) */
	bool stats;                         /* --stats: each node's link counters when it ends
					       (through say), and main() prints the busy
					       counters below */
	/* set by main(): where --stats lines go (NULL: nowhere) */
	void (*say)(void *arg, const char *text);
	/* set by main() on SIGINT/SIGTERM: with --serve, stop serving and return 0 */
	const volatile sig_atomic_t *stop;
	const char *gpio;                   /* --gpio gpiod|test: the busy line's backend; NULL
					       gpiod.  Without a `gpio board B busy` statement
					       no gpio is opened at all */
	struct vox_gpio *gpio_use;          /* set by a test: this gpio (borrowed), not --gpio's */
	/* out, after vox_board_cli_run: the busy line's changes (busy_set: one was configured) */
	bool busy_set;
	uint64_t busy_toggles;
	bool help, version;
};

/* Usage text for --help. */
extern const char vox_board_cli_usage[];

/*
 * Parse argv into @cli (defaults first).  Returns 0, or -EINVAL with a
 * message naming the bad option or value.  Re-entrant (resets getopt).
 */
int vox_board_cli_parse(int argc, char **argv, struct vox_board_cli *cli, struct vox_err *err);

/*
 * Load the description, start the board (its ports reported on --port-fd,
 * link/portreport.h), close the descriptors handed over in @cli once the
 * board holds its own, and wait until the board stops.  Returns 0 after
 * the cluster's quit came through, else a negative errno with a message
 * ("board 2: ...", or naming the file).
 */
int vox_board_cli_run(struct vox_board_cli *cli, struct vox_err *err);


#endif
