/*
 * launch.c - every board of a cluster on a thread of this process (launch.h).
 *
 * vox_board_start() blocks until its hops are made: a tcp board in accept
 * until its parent's board (or the root) connects.  So each board starts
 * on its own thread, and the launcher waits only until it has reported its
 * ports (after binding, before accepting); the threads are joined once the
 * root's link is made and every accept can complete.  The launcher keeps
 * its hop descriptors until then, since a board duplicates the ones it
 * uses while it starts.
 *
 * If a board cannot start, the boards already started may wait in accept
 * for a parent that never comes: the launcher connects to every port they
 * reported, authenticates and hangs up at once, which lets them finish
 * starting; their nodes then stop as their hellos fail.
 *
 * The boards' hops are authenticated as a real cluster's are (tcp and
 * uart; pairs are this process): with the description's key file, or else
 * a random key made here that never leaves this process's memory.  A
 * mesh over pairs is made here too (vox_mesh_links_local); tcp boards
 * make their own mesh as voxnode's do.
 */
#include "launch.h"

#include <pthread.h>
#include <string.h>
#include <unistd.h>

#include "common/alloc.h"
#include "link/auth.h"
#include "link/hop.h"
#include "link/tcp.h"
#include "node/board.h"
#include "node/mesh.h"

#define LAUNCH_ACCEPT_MS  60000   /* a backstop: every accept completes long before */
#define LAUNCH_CONNECT_MS 10000

struct launch_board {
	pthread_mutex_t *lock;
	pthread_cond_t *cond;
	struct vox_cluster c;        /* this board's copy of the description */
	struct vox_board_cfg cfg;
	struct vox_board *board;
	struct vox_err err;
	pthread_t thread;
	bool running;                /* thread created, not joined */
	bool reported, done;         /* under *lock */
	int nports;
	uint16_t port[VOX_TOPO_NODES_MAX];
};

struct vox_launch {
	struct vox_cluster c;        /* with the ports the boards chose */
	struct vox_topo topo;
	pthread_mutex_t lock;
	pthread_cond_t cond;
	int fd[VOX_TOPO_NODES_MAX][2];  /* launcher's descriptors of the hop above node i */
	struct launch_board *board;  /* c.boards entries */
	struct vox_auth_key key;     /* the cluster's key */
	const struct vox_auth_key *use;  /* &key, or NULL (insecure) */
	struct vox_link **mesh;      /* a pair cluster's mesh (nodes^2 links), or NULL */
};

static void launch_on_ports(void *arg, int count, const int *node, const uint16_t *port)
{
	struct launch_board *lb = arg;

	(void)node;
	pthread_mutex_lock(lb->lock);
	lb->nports = count;
	memcpy(lb->port, port, sizeof(port[0]) * (size_t)count);
	lb->reported = true;
	pthread_cond_broadcast(lb->cond);
	pthread_mutex_unlock(lb->lock);
}

static void *launch_board_main(void *arg)
{
	struct launch_board *lb = arg;
	struct vox_board *b = vox_board_start(&lb->cfg, &lb->err);

	pthread_mutex_lock(lb->lock);
	lb->board = b;
	lb->done = true;
	pthread_cond_broadcast(lb->cond);
	pthread_mutex_unlock(lb->lock);
	return NULL;
}

/* The descriptors of every hop the description leaves to the launcher. */
static int launch_fds(struct vox_launch *l, struct vox_err *err)
{
	for (int id = 0; id < l->topo.count; id++) {
		struct vox_err e = { 0 };
		int b, k;

		if (vox_cluster_locate(&l->c, id, &b, &k) ||
		    vox_board_hop_end(&l->c, &l->topo, b, id) != VOX_BOARD_END_DOWN ||
		    !vox_hop_is_launchers(&l->c.board[b].up))
			continue;
		if (vox_hop_fds(&l->c.board[b].up, l->fd[id], &e))
			return vox_err_set(err, e.code, "node %d: %s", vox_topo_wire_id(id), e.msg);
	}
	return 0;
}

/* The key: the description's file, a random one, or none for an insecure description. */
static int launch_key(struct vox_launch *l, struct vox_err *err)
{
	l->use = NULL;
	if (l->c.insecure)
		return 0;
	if (l->c.key[0]) {
		int rc = vox_auth_key_load(l->c.key, &l->key, err);
		if (rc)
			return rc;
	} else if (vox_auth_key_random(&l->key)) {
		return vox_err_set(err, -EIO, "cluster key: libsodium could not start");
	}
	l->use = &l->key;
	return 0;
}

/* Start board @b on its thread; wait until it has reported its ports. */
static int launch_board(struct vox_launch *l, int b, int node_timeout_ms, struct vox_err *err)
{
	struct launch_board *lb = &l->board[b];
	int rc;

	lb->lock = &l->lock;
	lb->cond = &l->cond;
	lb->c = l->c;
	vox_board_cfg_init(&lb->cfg, &lb->c, b);
	lb->cfg.node_timeout_ms = node_timeout_ms;
	lb->cfg.accept_timeout_ms = LAUNCH_ACCEPT_MS;
	lb->cfg.connect_timeout_ms = LAUNCH_CONNECT_MS;
	lb->cfg.on_ports = launch_on_ports;
	lb->cfg.on_ports_arg = lb;
	lb->cfg.key = l->use;
	lb->cfg.mem_limit = (uint64_t)l->c.memory_mib << 20;   /* 0: the board's default share */
	lb->cfg.mesh = l->mesh;
	for (int id = 0; id < l->topo.count; id++) {
		enum vox_board_end end = vox_board_hop_end(&l->c, &l->topo, b, id);
		if (end != VOX_BOARD_END_NONE)
			lb->cfg.hop_fd[id] = l->fd[id][end == VOX_BOARD_END_UP ? 0 : 1];
	}
	rc = pthread_create(&lb->thread, NULL, launch_board_main, lb);
	if (rc)
		return vox_err_set(err, -rc, "board %d: cannot start its thread: %s", b, strerror(rc));
	lb->running = true;
	pthread_mutex_lock(&l->lock);
	while (!lb->reported && !lb->done)
		pthread_cond_wait(&l->cond, &l->lock);
	pthread_mutex_unlock(&l->lock);
	if (!lb->reported) {
		pthread_join(lb->thread, NULL);
		lb->running = false;
		return vox_err_set(err, lb->err.code ? lb->err.code : -EIO, "board %d: %s", b,
				   lb->err.msg);
	}
	if (lb->nports > 0)
		l->c.board[b].up.port = lb->port[0];
	return 0;
}

/* Hang up on every port a board listens on (see the top of the file). */
static void launch_release(struct vox_launch *l)
{
	for (int b = 0; b < l->c.boards; b++)
		for (int j = 0; j < l->board[b].nports; j++) {
			struct vox_link_opts o = { .node = VOX_NODE_ROOT };
			struct vox_link *k = vox_tcp_connect(l->c.board[b].up.host, l->board[b].port[j],
							     &o, NULL, 1000, NULL);
			/* a board takes only a parent that holds the key */
			if (k && l->use)
				vox_auth_handshake(k, l->use, VOX_AUTH_UP, 1000, NULL);
			vox_link_free(k);
		}
}

/* Join the start threads, close the launcher's descriptors; 0 if every board started. */
static int launch_settle(struct vox_launch *l, struct vox_err *err)
{
	int ret = 0;

	for (int b = l->c.boards - 1; b >= 0; b--) {
		struct launch_board *lb = &l->board[b];

		if (lb->running)
			pthread_join(lb->thread, NULL);
		lb->running = false;
		if (lb->reported && !lb->board && !ret)
			ret = vox_err_set(err, lb->err.code ? lb->err.code : -EIO, "board %d: %s", b,
					  lb->err.msg);
	}
	for (int id = 0; id < VOX_TOPO_NODES_MAX; id++)
		for (int e = 0; e < 2; e++) {
			if (l->fd[id][e] >= 0)
				close(l->fd[id][e]);
			l->fd[id][e] = -1;
		}
	return ret;
}

/*
 * A mesh over pairs is this process's to make (tcp boards make theirs,
 * node/board.h): every node's links, handed to the boards, which take
 * their rows.
 */
static int launch_mesh(struct vox_launch *l, struct vox_err *err)
{
	uint16_t ids[VOX_TOPO_NODES_MAX];
	size_t n = (size_t)l->c.nodes;

	if (!l->c.mesh || l->c.board[0].up.kind != VOX_HOP_PAIR)
		return 0;
	l->mesh = vox_calloc(n * n, sizeof(*l->mesh));
	if (!l->mesh)
		return vox_err_set(err, -ENOMEM, "out of memory for the mesh");
	for (size_t i = 0; i < n; i++)
		ids[i] = vox_topo_wire_id((int)i);
	return vox_mesh_links_local((unsigned)n, ids, false, NULL, 0, l->mesh, err);
}

static void launch_free(struct vox_launch *l)
{
	if (l->mesh)
		vox_mesh_links_free((unsigned)l->c.nodes, l->mesh);
	vox_free(l->mesh);
	pthread_cond_destroy(&l->cond);
	pthread_mutex_destroy(&l->lock);
	vox_free(l->board);
	vox_free(l);
}

struct vox_launch *vox_launch_start(const struct vox_cluster *c, int node_timeout_ms,
				    struct vox_link **root, struct vox_err *err)
{
	struct vox_link_opts o = { .node = VOX_NODE_ROOT };
	struct vox_launch *l = vox_calloc(1, sizeof(*l));
	int b;

	*root = NULL;
	if (!l || !(l->board = vox_calloc((size_t)c->boards, sizeof(*l->board)))) {
		vox_free(l);
		vox_err_set(err, -ENOMEM, "out of memory for the cluster");
		return NULL;
	}
	pthread_mutex_init(&l->lock, NULL);
	pthread_cond_init(&l->cond, NULL);
	memset(l->fd, -1, sizeof(l->fd));
	l->c = *c;
	if (vox_cluster_topo(&l->c, &l->topo)) {
		vox_err_set(err, -EINVAL, "bad cluster description");
		goto err_free;
	}
	if (launch_key(l, err) || launch_fds(l, err) || launch_mesh(l, err))
		goto err_boards;
	o.key = l->use;
	for (b = c->boards - 1; b >= 0; b--)
		if (launch_board(l, b, node_timeout_ms, err))
			goto err_boards;
	*root = vox_hop_up(&l->c.board[0].up, 0, l->fd[0][0], &o, LAUNCH_CONNECT_MS, err);
	l->fd[0][0] = -1; /* the root's end: the link owns it, even on failure */
	if (!*root)
		goto err_boards;
	if (launch_settle(l, err)) {
		vox_link_free(*root);
		*root = NULL;
		goto err_join;
	}
	return l;

err_boards:
	launch_release(l);
	launch_settle(l, NULL);
err_join:
	/* the nodes started stop as their upstream goes; their errors say only that */
	for (b = 0; b < l->c.boards; b++)
		vox_board_join(l->board[b].board, NULL, NULL);
err_free:
	launch_settle(l, NULL);
	launch_free(l);
	return NULL;
}

const struct vox_topo *vox_launch_topo(const struct vox_launch *l)
{
	return &l->topo;
}

const struct vox_cluster *vox_launch_cluster(const struct vox_launch *l)
{
	return &l->c;
}

void vox_launch_stats(struct vox_launch *l, struct vox_node_stats *st)
{
	for (int b = 0; b < l->c.boards; b++)
		vox_board_stats(l->board[b].board, &st[l->c.board[b].first]);
}

int vox_launch_join(struct vox_launch *l, struct vox_node_stats *st)
{
	int ret = 0;

	if (!l)
		return -EINVAL;
	for (int b = 0; b < l->c.boards; b++) {
		int rc = vox_board_join(l->board[b].board, st ? &st[l->c.board[b].first] : NULL,
					NULL);
		if (rc && !ret)
			ret = rc;
	}
	launch_free(l);
	return ret;
}
