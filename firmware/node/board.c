/*
 * board.c - one board's node instances and links (board.h).
 *
 * Node ids are board-major, and both topologies give a child a larger id
 * than its parent, so a board's nodes with off-board parents are reached
 * from lower-numbered boards and its off-board children live on
 * higher-numbered ones: boards started from the last to the first always
 * find their children listening.
 *
 * Messages name nodes by their wire id (topology node i is node i + 1), as
 * the root's messages do.
 */
#include "board.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/budget.h"
#include "link/fdio.h"
#include "link/hop.h"
#include "link/pair.h"
#include "link/tcp.h"

struct vox_board {
	int first, cores;
	struct vox_node *node[VOX_TOPO_NODES_MAX];
};

/* Everything vox_board_start builds before the instances own it. */
struct board_build {
	const struct vox_board_cfg *cfg;
	const struct vox_cluster *c;
	const struct vox_cluster_board *bd;
	struct vox_topo topo;
	struct vox_link *up[VOX_TOPO_NODES_MAX];          /* per core: towards its parent */
	struct vox_link *down[VOX_TOPO_NODES_MAX][VOX_NODE_CHILDREN_MAX];
	int lfd[VOX_TOPO_NODES_MAX];                      /* per core: tcp listener or -1 */
	uint16_t port[VOX_TOPO_NODES_MAX];
	int fd[VOX_TOPO_NODES_MAX];                       /* per node: hop_fd not yet used */
	struct vox_link **mesh;                           /* mesh: [core * nodes + j] (node.h) */
	int mesh_lfd[VOX_TOPO_NODES_MAX];                 /* per core: its mesh listener or -1 */
	int link_ms;
	uint64_t mem_limit;                               /* per instance, bytes */
};

void vox_board_cfg_init(struct vox_board_cfg *cfg, const struct vox_cluster *c, int board)
{
	memset(cfg, 0, sizeof(*cfg));
	cfg->cluster = c;
	cfg->board = board;
	cfg->accept_timeout_ms = -1;
	for (int i = 0; i < VOX_TOPO_NODES_MAX; i++)
		cfg->hop_fd[i] = cfg->listen_fd[i] = -1;
}

/* The board's upstream hop as its listeners bind it: at `bind B ADDR` if the cluster says. */
static struct vox_cluster_hop board_bound_hop(const struct vox_cluster_board *bd)
{
	struct vox_cluster_hop h = bd->up;

	if (bd->bind[0])
		snprintf(h.host, sizeof(h.host), "%s", bd->bind);
	return h;
}

/* The cores of board @bd whose parent is elsewhere (or is the root): into @core, their count. */
static int up_cores(const struct vox_cluster_board *bd, const struct vox_topo *t, int *core)
{
	int n = 0;

	for (int k = 0; k < bd->cores; k++) {
		int parent = t->node[bd->first + k].parent;
		if (parent < bd->first || parent >= bd->first + bd->cores)
			core[n++] = k;
	}
	return n;
}

int vox_board_listen(const struct vox_board_cfg *cfg, int *lfd, struct vox_err *err)
{
	const struct vox_cluster *c = cfg->cluster;
	int core[VOX_TOPO_NODES_MAX], node[VOX_TOPO_NODES_MAX], l[VOX_TOPO_NODES_MAX], n, rc;
	uint16_t port[VOX_TOPO_NODES_MAX];
	struct vox_topo t;

	for (int k = 0; k < VOX_TOPO_NODES_MAX; k++)
		lfd[k] = -1;
	if (!c || cfg->board < 0 || cfg->board >= c->boards || vox_cluster_topo(c, &t))
		return vox_err_set(err, -EINVAL, "no such board, or a bad cluster description");
	if (c->board[cfg->board].up.kind != VOX_HOP_TCP)
		return vox_err_set(err, -EINVAL, "board %d's link is not tcp: nothing to listen on",
				   cfg->board);
	n = up_cores(&c->board[cfg->board], &t, core);
	struct vox_cluster_hop h = board_bound_hop(&c->board[cfg->board]);
	rc = vox_hop_listen(&h, c->board[cfg->board].first, core, n, l, port, err);
	if (rc)
		return rc;
	for (int j = 0; j < n; j++) {
		lfd[core[j]] = l[j];
		node[j] = c->board[cfg->board].first + core[j];
	}
	if (cfg->on_ports)
		cfg->on_ports(cfg->on_ports_arg, n, node, port);
	return 0;
}

static bool on_board(const struct board_build *bb, int id)
{
	return id >= bb->bd->first && id < bb->bd->first + bb->bd->cores;
}

static struct vox_link_opts link_opts(const struct board_build *bb, int id)
{
	uint64_t mib = bb->mem_limit / VOX_BUDGET_MIB;

	return (struct vox_link_opts){ .node = vox_topo_wire_id(id), .timeout_ms = bb->link_ms,
				       .key = bb->cfg->key, .silence_ms = bb->cfg->silence_ms,
				       .mem_mib = mib > VOX_BUDGET_MIB_MAX ? VOX_BUDGET_MIB_MAX
									   : (uint32_t)mib };
}

/*
 * A duplicate of the launcher's descriptor of the hop above node @id in
 * *@fd (the caller keeps its own), or -1 if none was given.  Each is used
 * once.  Returns 0 or -errno.
 */
static int board_fd(struct board_build *bb, int id, int *fd, struct vox_err *err)
{
	*fd = -1;
	if (bb->fd[id] < 0)
		return 0;
	*fd = fcntl(bb->fd[id], F_DUPFD_CLOEXEC, 0);
	bb->fd[id] = -1;
	if (*fd < 0)
		return vox_err_set(err, -errno, "node %d: hop descriptor: %s",
				   vox_topo_wire_id(id), strerror(errno));
	return 0;
}

static void board_sleep_ms(int ms)
{
	struct timespec ts = { ms / 1000, (long)(ms % 1000) * 1000000 };

	while (nanosleep(&ts, &ts) < 0 && errno == EINTR)
		;
}

/*
 * Accept on @lfd until a connection proves it holds the key (without a
 * key: the first one).  The others are closed unanswered, each failure
 * delaying the next handshake a little (vox_auth_limit).  NULL with @e
 * set when @timeout_ms (< 0: for ever) passes or accept fails.
 */
static struct vox_link *board_accept(const struct board_build *bb, int lfd,
				     const struct vox_link_opts *o, int timeout_ms,
				     struct vox_err *e)
{
	int64_t deadline = vox_now_ms() + timeout_ms;
	struct vox_auth_limit lim = { 0 };

	for (;;) {
		int left = timeout_ms < 0 ? -1 : vox_left_ms(deadline);
		struct vox_link *l = vox_tcp_accept(lfd, o, left, e);

		if (!l || !bb->cfg->key ||
		    vox_auth_handshake(l, bb->cfg->key, VOX_AUTH_DOWN, VOX_AUTH_ACCEPT_MS, NULL) == 0)
			return l;
		vox_link_free(l);   /* silence: the peer hears nothing */
		int wait = vox_auth_limit_note(&lim, true);
		if (timeout_ms >= 0 && wait > vox_left_ms(deadline))
			wait = vox_left_ms(deadline);
		board_sleep_ms(wait);
	}
}

/*
 * The handshake of a uart line from upstream, once the ports are reported
 * (the parent's board may start after this one: it waits as accept does).
 */
static int board_line_auth(struct board_build *bb, int k, struct vox_err *err)
{
	int ms = bb->cfg->accept_timeout_ms >= 0 ? bb->cfg->accept_timeout_ms : 24 * 3600 * 1000;
	struct vox_err e = { 0 };
	int rc;

	if (!bb->cfg->key || bb->bd->up.kind != VOX_HOP_UART)
		return 0;
	rc = vox_auth_handshake(bb->up[k], bb->cfg->key, VOX_AUTH_DOWN, ms, &e);
	if (rc)
		return vox_err_set(err, rc, "node %d: %s", vox_topo_wire_id(bb->bd->first + k),
				   e.msg);
	return 0;
}

/*
 * The mesh's tcp listeners (one per core, at HOST:PORT+cores+k, where the
 * lower-numbered nodes of other boards connect): appended to the @n cores
 * of @core as pseudo-cores cores+k, bound with the hop's own listeners so
 * that a kernel-chosen PORT keeps every offset.  Returns how many.
 */
static int mesh_listen_cores(const struct board_build *bb, int *core, int n)
{
	int cores = bb->bd->cores;

	if (!bb->c->mesh || bb->cfg->mesh || bb->bd->first == 0 || 2 * cores > VOX_TOPO_NODES_MAX)
		return 0;
	for (int k = 0; k < cores; k++)
		core[n + k] = cores + k;
	return cores;
}

/* Serving: the mesh listeners at the offsets from the caller's listener of core @core0. */
static int mesh_listen_serving(struct board_build *bb, const struct vox_cluster_hop *bound,
			       int core0, struct vox_err *err)
{
	struct vox_cluster_hop h = *bound;
	int core[VOX_TOPO_NODES_MAX], lfd[VOX_TOPO_NODES_MAX], n = mesh_listen_cores(bb, core, 0);
	uint16_t port[VOX_TOPO_NODES_MAX];
	struct sockaddr_storage ss;
	socklen_t len = sizeof(ss);
	int rc;

	if (n == 0)
		return 0;
	if (getsockname(bb->cfg->listen_fd[core0], (struct sockaddr *)&ss, &len))
		return vox_err_set(err, -errno, "board %d: its listener: %s", bb->cfg->board,
				   strerror(errno));
	h.port = (uint16_t)(ntohs(ss.ss_family == AF_INET6
					  ? ((struct sockaddr_in6 *)&ss)->sin6_port
					  : ((struct sockaddr_in *)&ss)->sin_port) - core0);
	rc = vox_hop_listen(&h, bb->bd->first, core, n, lfd, port, err);
	for (int j = 0; j < n && !rc; j++)
		bb->mesh_lfd[j] = lfd[j];
	return rc;
}

/* The downstream ends of the hops from upstream (other boards or the root). */
static int board_uplinks(struct board_build *bb, struct vox_err *err)
{
	const struct vox_cluster_hop *h = &bb->bd->up;
	int core[VOX_TOPO_NODES_MAX] = { 0 }, node[VOX_TOPO_NODES_MAX] = { 0 };
	int lfd[VOX_TOPO_NODES_MAX];
	uint16_t port[VOX_TOPO_NODES_MAX] = { 0 };
	int n = up_cores(bb->bd, &bb->topo, core), rc;
	bool serving = n > 0 && bb->cfg->listen_fd[core[0]] >= 0;

	if (h->kind != VOX_HOP_TCP) {
		for (int j = 0; j < n; j++) {
			int id = bb->bd->first + core[j], fd;
			struct vox_link_opts o = link_opts(bb, id);
			struct vox_err e = { 0 };

			rc = board_fd(bb, id, &fd, err);
			if (rc)
				return rc;
			bb->up[core[j]] = vox_hop_down(h, fd, &o, &e);
			if (!bb->up[core[j]])
				return vox_err_set(err, e.code ? e.code : -EIO, "node %d: %s",
						   vox_topo_wire_id(id), e.msg);
		}
		if (bb->cfg->on_ports)
			bb->cfg->on_ports(bb->cfg->on_ports_arg, 0, node, port);
		for (int j = 0; j < n; j++) {
			rc = board_line_auth(bb, core[j], err);
			if (rc)
				return rc;
		}
		return 0;
	}
	/* serving (vox_board_listen): the listeners are the caller's and stay open */
	struct vox_cluster_hop bound = board_bound_hop(bb->bd);
	int nmesh = mesh_listen_cores(bb, core, n);
	rc = serving ? mesh_listen_serving(bb, &bound, core[0], err)
		     : vox_hop_listen(&bound, bb->bd->first, core, n + nmesh, lfd, port, err);
	if (rc)
		return rc;
	for (int j = 0; j < nmesh && !serving; j++)
		bb->mesh_lfd[j] = lfd[n + j];
	for (int j = 0; j < n && !serving; j++) {
		node[j] = bb->bd->first + core[j];
		bb->lfd[core[j]] = lfd[j];
		bb->port[core[j]] = port[j];
	}
	if (bb->cfg->on_ports && !serving)
		bb->cfg->on_ports(bb->cfg->on_ports_arg, n, node, port);
	for (int j = 0; j < n; j++) {
		int k = core[j], id = bb->bd->first + k;
		struct vox_link_opts o = link_opts(bb, id);
		struct vox_err e = { 0 };

		bb->up[k] = board_accept(bb, serving ? bb->cfg->listen_fd[k] : bb->lfd[k], &o,
					 bb->cfg->accept_timeout_ms, &e);
		if (!serving)
			close(bb->lfd[k]);
		bb->lfd[k] = -1;
		if (!bb->up[k])
			return vox_err_set(err, e.code ? e.code : -EIO, "node %d: port %u: %s",
					   vox_topo_wire_id(id), bb->port[k], e.msg);
	}
	return 0;
}

/* The upstream end of the hop down to node @ch, a child of @id on another board. */
static struct vox_link *board_child(struct board_build *bb, int id, int ch, struct vox_err *err)
{
	struct vox_link_opts o = link_opts(bb, id);
	struct vox_err e = { 0 };
	struct vox_link *l;
	int cb, ck, fd;

	if (vox_cluster_locate(bb->c, ch, &cb, &ck)) {
		vox_err_set(err, -EINVAL, "node %d: child %d is on no board", vox_topo_wire_id(id),
			    vox_topo_wire_id(ch));
		return NULL;
	}
	if (board_fd(bb, ch, &fd, err))
		return NULL;
	l = vox_hop_up(&bb->c->board[cb].up, ck, fd, &o, bb->cfg->connect_timeout_ms, &e);
	if (!l)
		vox_err_set(err, e.code ? e.code : -EIO, "node %d: child node %d on board %d: %s",
			    vox_topo_wire_id(id), vox_topo_wire_id(ch), cb, e.msg);
	return l;
}

/* In-board pairs first (no waiting), then the off-board children. */
static int board_downlinks(struct board_build *bb, bool off_board, struct vox_err *err)
{
	for (int k = 0; k < bb->bd->cores; k++) {
		int id = bb->bd->first + k;
		const struct vox_topo_node *t = &bb->topo.node[id];

		for (int j = 0; j < t->nchild; j++) {
			int ch = t->child[j];

			if (on_board(bb, ch) == off_board)
				continue;
			if (off_board) {
				bb->down[k][j] = board_child(bb, id, ch, err);
				if (!bb->down[k][j])
					return err && err->code ? err->code : -EIO;
				continue;
			}
			struct vox_link_opts a = link_opts(bb, id), b = link_opts(bb, ch);
			struct vox_link *ends[2];
			int rc = vox_pair_new(&a, &b, ends);
			if (rc)
				return vox_err_set(err, rc, "node %d: cannot make a pair to node %d",
						   vox_topo_wire_id(id), vox_topo_wire_id(ch));
			bb->down[k][j] = ends[0];
			bb->up[ch - bb->bd->first] = ends[1];
		}
	}
	return 0;
}

/* ---- the mesh (docs/cluster.md): every node linked to every other ------- */

/* Mesh links carry no heartbeats: nothing reads them between renders. */
static struct vox_link_opts mesh_opts(const struct board_build *bb, int id)
{
	struct vox_link_opts o = link_opts(bb, id);

	o.silence_ms = -1;
	return o;
}

static struct vox_link **mesh_at(struct board_build *bb, int k, int j)
{
	return &bb->mesh[(size_t)k * (size_t)bb->c->nodes + (size_t)j];
}

/* The launcher's mesh (pair clusters, vox_mesh_links_local): our nodes' rows. */
static void mesh_take(struct board_build *bb)
{
	int n = bb->c->nodes;

	for (int k = 0; k < bb->bd->cores; k++)
		for (int j = 0; j < n; j++) {
			*mesh_at(bb, k, j) = bb->cfg->mesh[(size_t)(bb->bd->first + k) * n + j];
			bb->cfg->mesh[(size_t)(bb->bd->first + k) * n + j] = NULL;
		}
}

/* In-board pairs between our cores. */
static int mesh_pairs(struct board_build *bb, struct vox_err *err)
{
	for (int k = 0; k < bb->bd->cores; k++)
		for (int q = k + 1; q < bb->bd->cores; q++) {
			int a = bb->bd->first + k, b = bb->bd->first + q;
			struct vox_link_opts oa = mesh_opts(bb, a), ob = mesh_opts(bb, b);
			struct vox_link *ends[2];
			int rc = vox_pair_new(&oa, &ob, ends);

			if (rc)
				return vox_err_set(err, rc, "node %d: cannot make a mesh pair to node %d",
						   vox_topo_wire_id(a), vox_topo_wire_id(b));
			*mesh_at(bb, k, b) = ends[0];
			*mesh_at(bb, q, a) = ends[1];
		}
	return 0;
}

/*
 * Every lower-numbered node of the other boards connects to each of our
 * cores' mesh listeners, authenticates as any hop from upstream does
 * (board_accept: a stranger is dropped unanswered) and says hello, which
 * names it.
 */
static int mesh_accept(struct board_build *bb, struct vox_err *err)
{
	for (int k = 0; k < bb->bd->cores && bb->mesh_lfd[k] >= 0; k++) {
		int id = bb->bd->first + k;
		struct vox_link_opts o = mesh_opts(bb, id);

		for (int got = 0; got < bb->bd->first; got++) {
			struct vox_err e = { 0 };
			struct vox_msg_hello peer;
			struct vox_link *l = board_accept(bb, bb->mesh_lfd[k], &o,
							  bb->cfg->accept_timeout_ms, &e);
			int from;

			if (!l)
				return vox_err_set(err, e.code ? e.code : -EIO,
						   "node %d: mesh listener: %s", vox_topo_wire_id(id),
						   e.msg);
			if (vox_link_hello_answer(l, VOX_ROLE_NODE, -1, &peer, &e)) {
				vox_link_free(l);
				return vox_err_set(err, e.code ? e.code : -EPROTO,
						   "node %d: mesh link: %s", vox_topo_wire_id(id), e.msg);
			}
			from = vox_topo_index(peer.node);
			if (from < 0 || from >= bb->bd->first || *mesh_at(bb, k, from)) {
				vox_link_free(l);
				return vox_err_set(err, -EPROTO, "node %d: mesh link from node %u, "
						   "which is not a lower board's or came twice",
						   vox_topo_wire_id(id), peer.node);
			}
			*mesh_at(bb, k, from) = l;
		}
		close(bb->mesh_lfd[k]);
		bb->mesh_lfd[k] = -1;
	}
	return 0;
}

/* Each of our nodes to every node of the higher-numbered boards, board by board. */
static int mesh_connect(struct board_build *bb, struct vox_err *err)
{
	for (int cb = bb->cfg->board + 1; cb < bb->c->boards; cb++) {
		const struct vox_cluster_board *to = &bb->c->board[cb];

		for (int q = 0; q < to->cores; q++)
			for (int k = 0; k < bb->bd->cores; k++) {
				int id = bb->bd->first + k, j = to->first + q;
				struct vox_link_opts o = mesh_opts(bb, id);
				struct vox_err e = { 0 };
				struct vox_msg_hello peer;
				struct vox_link *l = vox_hop_up(&to->up, to->cores + q, -1, &o,
								bb->cfg->connect_timeout_ms, &e);

				if (l && vox_link_hello(l, VOX_ROLE_NODE, -1, &peer, &e)) {
					vox_link_free(l);
					l = NULL;
				}
				if (!l)
					return vox_err_set(err, e.code ? e.code : -EIO,
							   "node %d: mesh link to node %d on board %d: %s",
							   vox_topo_wire_id(id), vox_topo_wire_id(j), cb,
							   e.msg);
				*mesh_at(bb, k, j) = l;
			}
	}
	return 0;
}

/*
 * The mesh of a cluster that has one, once the topology's hops are made
 * (so the tree's wiring never waits on the mesh): the launcher's links,
 * or in-board pairs, then the links from the lower boards accepted, then
 * those to the higher boards made.  A board that finishes accepting has
 * every lower board done with it, so boards started in any order come up.
 */
static int board_mesh(struct board_build *bb, struct vox_err *err)
{
	if (!bb->c->mesh)
		return 0;
	bb->mesh = vox_calloc((size_t)bb->bd->cores * (size_t)bb->c->nodes, sizeof(*bb->mesh));
	if (!bb->mesh)
		return vox_err_set(err, -ENOMEM, "out of memory for the mesh");
	if (bb->cfg->mesh) {
		mesh_take(bb);
		return 0;
	}
	if (bb->bd->up.kind != VOX_HOP_TCP)
		return vox_err_set(err, -EINVAL, "a mesh over %s links is the launcher's to make",
				   bb->bd->up.kind == VOX_HOP_UART ? "uart" : "pair");
	if (bb->bd->first > 0 && bb->mesh_lfd[0] < 0)
		return vox_err_set(err, -EINVAL, "a mesh of boards of %d cores: at most %d",
				   bb->bd->cores, VOX_TOPO_NODES_MAX / 2);
	int rc = mesh_pairs(bb, err);
	if (!rc)
		rc = mesh_accept(bb, err);
	return rc ? rc : mesh_connect(bb, err);
}

static void board_build_free(struct board_build *bb)
{
	for (int k = 0; k < VOX_TOPO_NODES_MAX; k++) {
		vox_link_free(bb->up[k]);
		for (int j = 0; j < VOX_NODE_CHILDREN_MAX; j++)
			vox_link_free(bb->down[k][j]);
		if (bb->lfd[k] >= 0)
			close(bb->lfd[k]);
		if (bb->mesh_lfd[k] >= 0)
			close(bb->mesh_lfd[k]);
	}
	if (bb->mesh)
		for (size_t i = 0; i < (size_t)bb->bd->cores * (size_t)bb->c->nodes; i++)
			vox_link_free(bb->mesh[i]);
	vox_free(bb->mesh);
	vox_free(bb);
}

enum vox_board_end vox_board_hop_end(const struct vox_cluster *c, const struct vox_topo *t,
				     int board, int id)
{
	int b, k, pb = -1, parent;

	if (id < 0 || id >= t->count || vox_cluster_locate(c, id, &b, &k))
		return VOX_BOARD_END_NONE;
	parent = t->node[id].parent;
	if (parent >= 0 && vox_cluster_locate(c, parent, &pb, &k))
		return VOX_BOARD_END_NONE;
	if (b == pb)
		return VOX_BOARD_END_NONE; /* an in-board pair, the board's own */
	if (b == board)
		return VOX_BOARD_END_DOWN;
	return pb == board ? VOX_BOARD_END_UP : VOX_BOARD_END_NONE;
}

/* The hop descriptors this board uses (dup'ed when used: the caller keeps its own). */
static void board_take_fds(struct board_build *bb)
{
	for (int id = 0; id < bb->topo.count; id++)
		if (vox_board_hop_end(bb->c, &bb->topo, bb->cfg->board, id) != VOX_BOARD_END_NONE)
			bb->fd[id] = bb->cfg->hop_fd[id];
}

struct vox_board *vox_board_start(const struct vox_board_cfg *cfg, struct vox_err *err)
{
	const struct vox_cluster *c = cfg->cluster;
	struct board_build *bb;
	struct vox_board *b;
	long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
	int k;

	if (!c || cfg->board < 0 || cfg->board >= c->boards) {
		vox_err_set(err, -EINVAL, "no such board (the cluster has boards 0..%d)",
			    c ? c->boards - 1 : -1);
		goto err_out;
	}
	bb = vox_calloc(1, sizeof(*bb));
	b = vox_calloc(1, sizeof(*b));
	if (!bb || !b) {
		vox_free(bb);
		vox_free(b);
		vox_err_set(err, -ENOMEM, "out of memory");
		goto err_out;
	}
	bb->cfg = cfg;
	bb->c = c;
	bb->bd = &c->board[cfg->board];
	bb->link_ms = cfg->node_timeout_ms > 5000 ? cfg->node_timeout_ms : 0;
	bb->mem_limit = cfg->mem_limit ? cfg->mem_limit : vox_budget_default(bb->bd->cores);
	for (k = 0; k < VOX_TOPO_NODES_MAX; k++)
		bb->lfd[k] = bb->fd[k] = bb->mesh_lfd[k] = -1;
	if (vox_cluster_topo(c, &bb->topo)) {
		vox_err_set(err, -EINVAL, "bad cluster description");
		goto err_build;
	}
	board_take_fds(bb);
	if (board_downlinks(bb, false, err) || board_uplinks(bb, err) ||
	    board_downlinks(bb, true, err) || board_mesh(bb, err))
		goto err_build;

	b->first = bb->bd->first;
	b->cores = bb->bd->cores;
	for (k = 0; k < b->cores; k++) {
		struct vox_node_cfg nc = { .id = vox_topo_wire_id(b->first + k), .up = bb->up[k],
					   .child_timeout_ms = cfg->node_timeout_ms,
					   .mem_limit = bb->mem_limit, .busy = cfg->busy,
					   .pin_cpu = cfg->pin ? (int)(k % (ncpu > 0 ? ncpu : 1)) : -1 };

		for (int j = 0; j < VOX_NODE_CHILDREN_MAX; j++) {
			nc.down[j] = bb->down[k][j];
			bb->down[k][j] = NULL;
		}
		if (bb->mesh) {
			nc.mesh = mesh_at(bb, k, 0);
			nc.mesh_n = (unsigned)c->nodes;
		}
		bb->up[k] = NULL;
		b->node[k] = vox_node_start(&nc, err);
		for (int j = 0; bb->mesh && j < c->nodes; j++)
			*mesh_at(bb, k, j) = NULL;   /* the instance's now, even on failure */
		if (!b->node[k])
			goto err_nodes;
	}
	board_build_free(bb);
	return b;

err_nodes:
	/*
	 * Only ENOMEM gets here.  The links not handed over close first; the
	 * instances started so far then stop when a hello or their upstream
	 * fails (one whose upstream is another board's stops when that goes).
	 */
	board_build_free(bb);
	for (int j = 0; j < k; j++)
		vox_node_join(b->node[j], NULL);
	vox_free(b);
	errno = err && err->code ? -err->code : ENOMEM;
	return NULL;
err_build:
	board_build_free(bb);
	vox_free(b);
err_out:
	errno = err && err->code ? -err->code : EINVAL;
	return NULL;
}

void vox_board_stats(struct vox_board *b, struct vox_node_stats *st)
{
	for (int k = 0; k < b->cores; k++)
		vox_node_stats(b->node[k], &st[k]);
}

int vox_board_join(struct vox_board *b, struct vox_node_stats *st, struct vox_err *err)
{
	int ret = 0;

	if (!b)
		return -EINVAL;
	for (int k = 0; k < b->cores; k++) {
		int rc = vox_node_join(b->node[k], st ? &st[k] : NULL);
		if (rc && !ret)
			ret = vox_err_set(err, rc, "node %d: stopped without the cluster's quit: %s",
					  b->first + k + 1, strerror(-rc));
	}
	vox_free(b);
	return ret;
}
