/*
 * cluster.h - the cluster description shared by the root and the nodes
 * (docs/cluster.md): which boards there are, how many cores (nodes) each
 * runs, how each board's upstream hop is reached, and the topology.
 *
 * Nodes are numbered board-major: board b's core k is node first + k, where
 * first is the sum of the cores of boards 0..b-1.  The topology over those
 * node ids is topology.h's.  A node whose parent runs on the same board
 * talks to it over an in-board pair; a node whose parent is on another
 * board (or is the root controller) uses its board's upstream hop.
 *
 * The file format, one statement per line, '#' to the end of a line a
 * comment:
 *     topology pipeline|tree                       (optional, default pipeline)
 *     mesh                                         (optional: the render composite by
 *                                                   direct send between all nodes; tcp or
 *                                                   pair boards only)
 *     board B cores C link tcp HOST:PORT           ([v6addr]:PORT too)
 *     board B cores C link uart DEVICE BAUD from PEER_DEVICE [rtscts]
 *     board B cores C link pair
 *     display link tcp HOST:PORT                   (optional, at most once)
 *     display link uart DEVICE BAUD from PEER_DEVICE [rtscts]
 * Boards 0..B-1 each exactly once, in any order.  A board's link says how
 * its nodes whose parent is off the board (or is the root controller) are
 * reached: tcp, core k listens on HOST:PORT+k and the upstream end
 * connects; uart, one cable from PEER_DEVICE upstream to DEVICE here (so
 * exactly one such node); pair, a socketpair (the upstream runs in the same
 * process).  A uart device written "-" is chosen by the local launcher (a
 * pty), as is a tcp port 0.  The display (voxtfg) is reached like a board
 * from the root controller: tcp, it listens on HOST:PORT and the root
 * connects; uart, DEVICE at the display, PEER_DEVICE at the root.  No
 * launcher starts a display, so its port and devices must be named.
 *
 * Who may connect, and what a node may use (docs/cluster.md, docs/reliability.md):
 *     key PATH          the cluster key file (link/auth.h: 64 hex digits, mode 0600)
 *     insecure          no authentication: a lab cluster (every program warns)
 *     bind B ADDR       board B's listeners bind ADDR, not its link's HOST
 *     memory MIB        each node's memory budget (voxnode --mem-limit wins)
 * each at most once (bind once per board).
 * Constructors return NULL and set errno (EINVAL, ENOMEM, or the errno of
 * a failed open/read); with @err they also say why, naming the file and
 * line ("cluster.conf:3: ...").  The caller frees the result with
 * vox_cluster_free().  A description is plain data: share it read-only.
 */
#ifndef VOX_CLUSTER_H
#define VOX_CLUSTER_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "error.h"
#include "topology.h"

#define VOX_CLUSTER_BOARDS_MAX VOX_TOPO_NODES_MAX
#define VOX_CLUSTER_LINE_MAX   256          /* bytes of a line, newline excluded */
#define VOX_CLUSTER_FILE_MAX   (64u << 10)  /* bytes of a whole file */
#define VOX_CLUSTER_NAME_MAX   64           /* host name or device path, NUL included */
#define VOX_CLUSTER_PATH_MAX   200          /* the key file's path, NUL included */
#define VOX_CLUSTER_MEMORY_MAX 0xffffffu    /* memory MIB (what hello can say) */
#define VOX_CLUSTER_BAUD_MAX   4000000u
#define VOX_CLUSTER_BAUD_DEFAULT 3000000u  /* the shorthand's uart rate (a Pi's PL011) */

enum vox_hop_kind {
	VOX_HOP_TCP = 0,
	VOX_HOP_UART = 1,
	VOX_HOP_PAIR = 2,
};

/* How one hop is reached, seen from its downstream end. */
struct vox_cluster_hop {
	enum vox_hop_kind kind;
	char host[VOX_CLUSTER_NAME_MAX];    /* tcp: where the board listens (no brackets) */
	uint16_t port;                      /* tcp: core 0's port (core k: port + k); 0 = launcher's */
	char device[VOX_CLUSTER_NAME_MAX];  /* uart: this board's end; "" = launcher's pty */
	char peer[VOX_CLUSTER_NAME_MAX];    /* uart: the upstream's end; "" = launcher's pty */
	uint32_t baud;                      /* uart: 1..VOX_CLUSTER_BAUD_MAX */
	bool rtscts;                        /* uart: hardware flow control */
};

/* GPIO lines of the grabber and the nodes (docs/grabber.md); every one off unless given. */
struct vox_cluster_gpio {
	bool set;                      /* given in the file */
	char chip[VOX_CLUSTER_NAME_MAX];
	uint32_t line;                 /* offset on the chip, < 1024 */
	bool active_low;               /* "active-low" after the line */
};

struct vox_cluster_board {
	int cores;                  /* nodes on this board, >= 1 */
	int first;                  /* id of its core 0 */
	struct vox_cluster_hop up;  /* its upstream hop(s) */
	char bind[VOX_CLUSTER_NAME_MAX];  /* bind B ADDR: where its tcp listeners bind; "" HOST */
	struct vox_cluster_gpio busy;     /* gpio board B busy CHIP LINE: lit while a node of
					     the board renders or filters (voxnode) */
};

/* The display's lines (voxtfg --config), by role. */
enum vox_cluster_gpio_role {
	VOX_CLUSTER_GPIO_BUSY,     /* gpio busy CHIP LINE: lit while rendering or grabbing */
	VOX_CLUSTER_GPIO_BUTTON,   /* gpio button CHIP LINE: a press grabs a snapshot */
	VOX_CLUSTER_GPIO_STEP,     /* gpio step CHIP LINE: the z-stage driver's step input */
	VOX_CLUSTER_GPIO_DIR,      /* gpio dir CHIP LINE: its direction input */
	VOX_CLUSTER_GPIO_ROLES
};

struct vox_cluster {
	enum vox_topo_kind topology;
	bool mesh;                  /* mesh: renders composite by direct send (node/compose.h),
				       every node linked to every other; the rest keeps the
				       topology's wiring */
	bool has_display;           /* a display statement was given */
	struct vox_cluster_hop display;  /* how the root reaches the display (tcp or uart) */
	int boards;                 /* 1..VOX_CLUSTER_BOARDS_MAX */
	int nodes;                  /* sum of cores, 1..VOX_TOPO_NODES_MAX */
	struct vox_cluster_board board[VOX_CLUSTER_BOARDS_MAX];
	char key[VOX_CLUSTER_PATH_MAX];   /* key PATH; "" none */
	bool insecure;                    /* insecure: links not authenticated */
	uint32_t memory_mib;              /* memory MIB; 0: the board's default */
	struct vox_cluster_gpio gpio[VOX_CLUSTER_GPIO_ROLES];
	uint32_t stage_pulse_us;          /* stage pulse US settle MS; 0: the defaults */
	uint32_t stage_settle_ms;
};

/* "busy", "button", "step", "dir". */
const char *vox_cluster_gpio_name(enum vox_cluster_gpio_role r);

/*
 * Parse @len bytes of @text (a whole file; NUL bytes are rejected), naming
 * it @name in messages.  Longer than VOX_CLUSTER_FILE_MAX: EINVAL before
 * anything is allocated.
 */
struct vox_cluster *vox_cluster_parse(const char *text, size_t len, const char *name,
				      struct vox_err *err);

/* Read and parse the file @path (its size checked before it is read). */
struct vox_cluster *vox_cluster_load(const char *path, struct vox_err *err);

/*
 * The voxrender shorthand "BxC[,tcp|uart|pair][,pipeline|tree][,mesh]": B boards
 * of C cores, every board's upstream hop (board 0's from the root
 * controller included) of the given kind, default tcp and pipeline, and
 * with mesh the render composite by direct send (not with uart); the
 * options in any order, each at most once.  Addresses are left to the
 * local launcher: tcp 127.0.0.1 port 0, uart devices "" at
 * VOX_CLUSTER_BAUD_DEFAULT.
 */
struct vox_cluster *vox_cluster_shorthand(const char *spec, struct vox_err *err);

/*
 * Whether @c may have a mesh: 0 if it has none or every board's link is
 * tcp (or every one pair), else -EINVAL with *@board the first board that
 * refuses it and @why (@n bytes) the reason (a uart cable carries one hop).
 */
int vox_cluster_mesh_check(const struct vox_cluster *c, int *board, char *why, size_t n);

/* Free @c; NULL is a no-op. */
void vox_cluster_free(struct vox_cluster *c);

/*
 * Write @c in the file format into @buf (at most @size bytes, NUL
 * terminated when size > 0), as snprintf: returns the length the whole
 * text needs, excluding the NUL; the text is complete only if that is
 * below @size.  Parsing the text gives back an equal description.
 */
size_t vox_cluster_format(const struct vox_cluster *c, char *buf, size_t size);

/* Board and core of node @id.  Returns 0 or -EINVAL (no such node). */
int vox_cluster_locate(const struct vox_cluster *c, int id, int *board, int *core);

/* The topology of @c's nodes.  Returns 0 or -EINVAL. */
int vox_cluster_topo(const struct vox_cluster *c, struct vox_topo *t);

/*
 * The hop from node @id up to its parent in @t (built by
 * vox_cluster_topo): an in-board pair when the parent runs on the same
 * board, else the node's board's upstream hop.  Returns 0 or -EINVAL.
 */
int vox_cluster_uplink(const struct vox_cluster *c, const struct vox_topo *t, int id,
		       struct vox_cluster_hop *hop);

/* True if the two descriptions say the same (unused fields ignored). */
bool vox_cluster_equal(const struct vox_cluster *a, const struct vox_cluster *b);

#endif
