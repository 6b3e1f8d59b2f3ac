/*
 * spawn.h - a cluster of board processes on this machine: one voxnode per
 * board of a description whose links are tcp or uart, started by the root
 * (voxrender --cluster BxC,tcp|uart, the tests), with the root's link to
 * the first node left for the controller.
 *
 * Boards start from the last to the first, so that each finds its children
 * listening: a board's ports are kernel-chosen when the description says
 * port 0 (voxnode reports them on a pipe, --port-fd: link/portreport.h),
 * and the next board's description carries them.  The description reaches
 * a board as an in-memory file (--config /proc/self/fd/N).  uart devices
 * written "-" are openpty pairs made here (link/hop.h), configured raw at
 * the hop's rate: the pty's two ends are inherited by the two processes of
 * the hop (voxnode --hop-fd NODE=FD), the root keeping the master of node
 * 0's.
 *
 * Board processes get their own process group (a Ctrl-C at the terminal
 * reaches the root only, which then quits the cluster in order) and die
 * with the root (PR_SET_PDEATHSIG: call vox_spawn_start from the thread
 * that will also stop the cluster).  Run under qemu-user, the program is
 * started as "PREFIX voxnode ..." (no binfmt handler there).
 *
 * Threading: one thread at a time per spawn.
 */
#ifndef VOX_SPAWN_H
#define VOX_SPAWN_H

#include <stdbool.h>
#include <stddef.h>
#include <sys/types.h>

#include "common/cluster.h"
#include "common/error.h"
#include "common/topology.h"
#include "link/link.h"

struct vox_spawn_cfg {
	const char *program;     /* voxnode; NULL: vox_spawn_program() */
	const char *prefix;      /* words run before it (qemu-user); NULL: $QEMU_RUN, "" none */
	int node_timeout_ms;     /* the nodes' child timeout (voxnode --timeout); 0: its default */
	int start_timeout_ms;    /* a board must be ready within this; 0: 10 s */
	int silence_ms;          /* every link's liveness bound (voxnode --silence); 0: default */
	bool pin;                /* voxnode --pin */
};

struct vox_spawn;

/*
 * Where voxnode is: $VOX_BIN/voxnode if VOX_BIN is set, else next to this
 * program (/proc/self/exe).  Returns 0 or -ENAMETOOLONG / -errno.
 */
int vox_spawn_program(char *buf, size_t len);

/*
 * Start a process per board of @c (every board's link tcp or uart) and
 * connect to the first node.  *@root receives the controller's end of that
 * link (caller owns it: pass it to vox_ctl_new).  On failure every process
 * started is killed and reaped; NULL with a message naming the board.
 */
struct vox_spawn *vox_spawn_start(const struct vox_cluster *c, const struct vox_spawn_cfg *cfg,
				  struct vox_link **root, struct vox_err *err);

/* The topology the cluster runs (for vox_ctl_setup). */
const struct vox_topo *vox_spawn_topo(const struct vox_spawn *s);

/* The description the boards run, with the ports they chose (borrowed, lives as @s). */
const struct vox_cluster *vox_spawn_cluster(const struct vox_spawn *s);

/* Process id of board @board's voxnode, or -1. */
pid_t vox_spawn_pid(const struct vox_spawn *s, int board);

/*
 * Wait up to @grace_ms for every board process to exit (send quit first,
 * or free the root link), then kill the rest, reap all and free @s.
 * @status, if non-NULL, receives each board's wait status (c->boards
 * entries).  Returns 0 if every board exited with status 0, else -EIO with
 * @err naming the first board that did not ("board 1 (pid 123): killed by
 * signal 9").
 */
int vox_spawn_stop(struct vox_spawn *s, int grace_ms, int *status, struct vox_err *err);

#endif
