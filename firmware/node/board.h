/*
 * board.h - one board of a cluster description in this process: its node
 * instances (one per core), the in-board pairs between its cores, and its
 * hops to other boards (docs/cluster.md).
 *
 * For each of its nodes whose parent is on another board (or is the root
 * controller) the board holds the downstream end of its board's upstream
 * hop:
 *   tcp   core k listens on HOST:PORT+k.  PORT 0: the kernel picks the port
 *         of the first listening core and the others take the ports at
 *         their offsets from it (tried again elsewhere if one is taken), so
 *         PORT+k still holds and one port describes the board.  The ports
 *         are reported before any connection is awaited.
 *   uart  DEVICE, opened and configured raw at BAUD; a device "-" (the
 *         local launcher's pty) is the inherited descriptor @hop_fd[node].
 *   pair  the descriptor @hop_fd[node]: one end of a socketpair whose other
 *         end a board of this same process holds (root/launch.c).
 * For each child on another board it holds the upstream end: tcp, a
 * connection to that board's HOST:PORT+k (retried with back-off, for a
 * board that is still starting); uart, the PEER device (or @hop_fd[child]);
 * pair, @hop_fd[child].  link/hop.h makes every one of them.
 *
 * With a key, each hop from upstream is authenticated before it is taken
 * (link/auth.h): a tcp listener keeps accepting until a connection proves
 * it holds the key, and drops every other one without a word (a port
 * scan, a stranger, a wrong key, a replayed handshake), a little slower
 * after each (vox_auth_limit); a uart line is authenticated once.  Hops to
 * children are authenticated as their upstream end.
 *
 * The order is the one that lets boards started leaf-first come up without
 * a timeout: bind and report, accept the hop(s) from upstream, connect to
 * the children, then start the instances (whose hellos are answered at
 * once, since everything above is already running).
 *
 * A cluster with a mesh (docs/cluster.md) links every node to every other
 * before the instances start, once the hops above are made: in-board pairs
 * between the board's cores; each core k also listens on HOST:PORT+C+k
 * (C the board's cores; bound with the hop's own listeners, so PORT 0
 * keeps the offsets) and takes one link from every node of the lower
 * boards, authenticated as a hop from upstream and named by its hello;
 * then each of its nodes connects to every core of the higher boards, in
 * board order.  A pair cluster's mesh comes from the launcher (@mesh).
 *
 * Threading: vox_board_start() and vox_board_join() from one thread
 * (vox_board_stats() from any).
 */
#ifndef VOX_BOARD_H
#define VOX_BOARD_H

#include <stdbool.h>
#include <stdint.h>

#include "common/cluster.h"
#include "common/error.h"
#include "common/topology.h"
#include "link/auth.h"
#include "node/node.h"

/* The listening ports chosen, one per listening node (topology ids, 0-based). */
typedef void (*vox_board_ports_fn)(void *arg, int count, const int *node, const uint16_t *port);

struct vox_board_cfg {
	const struct vox_cluster *cluster;   /* read during vox_board_start only */
	int board;                           /* which board this process runs */
	int node_timeout_ms;                 /* the nodes' child timeout; 0: node.h's default */
	int accept_timeout_ms;               /* wait for the upstream end; < 0: for ever */
	int silence_ms;                      /* every link's liveness bound (link.h,
						link/heartbeat.h); 0: its default */
	int connect_timeout_ms;              /* connecting to a child board, retries included;
						0: 10 s */
	bool pin;                            /* pin core k's instance to CPU k (mod online CPUs) */
	uint64_t mem_limit;                  /* each instance's memory budget in bytes (node.h);
						0: vox_budget_default(cores) */
	const struct vox_auth_key *key;      /* the cluster key (link/auth.h): every hop but
						in-board pairs is authenticated; NULL: none
						(insecure).  Borrowed for vox_board_start */
	int hop_fd[VOX_TOPO_NODES_MAX];      /* >= 0: this board's end of the launcher's hop
						above node i (vox_hop_fds: a uart device "-" or a
						pair); the caller keeps it (duplicated) */
	int listen_fd[VOX_TOPO_NODES_MAX];   /* per core: >= 0 its listener from vox_board_listen
						(borrowed, left open: serving one root after
						another); -1: the board listens itself */
	struct vox_busy *busy;               /* the board's busy LED (node/busy.h), lit while
						any of its nodes renders or filters; borrowed;
						NULL: none */
	struct vox_link **mesh;              /* a cluster with a mesh over pairs (one
						process): the launcher's links of the whole
						mesh, vox_mesh_links_local's layout; the board
						takes (and NULLs) its nodes' rows.  NULL: tcp
						boards make the mesh themselves */
	vox_board_ports_fn on_ports;         /* called once, before accepting; may be NULL */
	void *on_ports_arg;
};

struct vox_board;

/* Defaults: no timeouts given, no pinning, every hop_fd and listen_fd -1. */
void vox_board_cfg_init(struct vox_board_cfg *cfg, const struct vox_cluster *c, int board);

/* Which end of the hop above node @id (topology id) a board holds. */
enum vox_board_end {
	VOX_BOARD_END_NONE,   /* neither, or the hop is an in-board pair (the board's own) */
	VOX_BOARD_END_DOWN,   /* the node's: it runs here, its parent elsewhere or the root */
	VOX_BOARD_END_UP,     /* its parent's: the parent runs here, the node elsewhere */
};

/* Which end of the hop above node @id board @board holds (@t: vox_cluster_topo of @c). */
enum vox_board_end vox_board_hop_end(const struct vox_cluster *c, const struct vox_topo *t,
				     int board, int id);

/*
 * Make the board's links and start its instances.  Blocks until every hop
 * is made (accept and connect above).  The board works on duplicates of
 * the hop_fd descriptors it uses: close yours after the call, so that a
 * hang-up reaches the peer when the board lets go.  Returns NULL
 * with errno and a message naming the node and hop (the board is the
 * caller's to name).
 */
struct vox_board *vox_board_start(const struct vox_board_cfg *cfg, struct vox_err *err);

/*
 * For a board that serves one root after another (voxnode --serve): bind
 * the listeners of its tcp upstream hop once, one per core whose parent is
 * elsewhere, into @lfd (per core, -1 for the others; the caller closes
 * them), and report the ports (cfg->on_ports).  Pass them as
 * cfg->listen_fd to each vox_board_start.  Returns 0, -EINVAL (not a tcp
 * board) or -errno, with a message.
 */
int vox_board_listen(const struct vox_board_cfg *cfg, int *lfd, struct vox_err *err);

/* Each instance's counters so far (the board's cores entries), while it runs. */
void vox_board_stats(struct vox_board *b, struct vox_node_stats *st);

/*
 * Wait for every instance to stop (after the cluster's quit, or when an
 * upstream link is gone) and free the board.  Returns 0 if every instance
 * quit in order, else the first error, with @err naming its node.  @st, if
 * non-NULL, receives each instance's counters (the board's cores entries).
 */
int vox_board_join(struct vox_board *b, struct vox_node_stats *st, struct vox_err *err);

#endif
