#include "launch.h"

#include <pty.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "common/alloc.h"
#include "link/frame.h"
#include "link/pair.h"
#include "link/tcp.h"
#include "link/uart.h"

struct vox_launch {
	struct vox_topo topo;
	int count;
	struct vox_node *node[VOX_TOPO_NODES_MAX];
};

/* Both ends of one hop: [0] upstream (parent or root, id @up_id), [1] the node's. */
static int launch_hop(const struct vox_cluster_hop *hop, uint16_t up_id, uint16_t id,
		      struct vox_link *end[2], struct vox_err *err)
{
	struct vox_link_opts up = { .node = up_id }, down = { .node = id };

	end[0] = end[1] = NULL;
	switch (hop->kind) {
	case VOX_HOP_PAIR:
		if (vox_pair_new(&up, &down, end))
			return vox_err_set(err, -errno, "node %u: cannot make a pair link", id);
		return 0;
	case VOX_HOP_TCP: {
		uint16_t port;
		int lfd = vox_tcp_listen("127.0.0.1", 0, &port, err);

		if (lfd < 0)
			return lfd;
		end[0] = vox_tcp_connect("127.0.0.1", port, &up, NULL, 5000, err);
		if (end[0])
			end[1] = vox_tcp_accept(lfd, &down, 5000, err);
		close(lfd);
		if (!end[0] || !end[1]) {
			vox_link_free(end[0]);
			end[0] = NULL;
			return err && err->code ? err->code : -EIO;
		}
		return 0;
	}
	case VOX_HOP_UART: {
		struct vox_uart_cfg cfg = { .baud = hop->baud, .rtscts = false };
		int master, slave;

		if (openpty(&master, &slave, NULL, NULL, NULL) < 0)
			return vox_err_set(err, -errno, "node %u: openpty: %s", id, strerror(errno));
		if (vox_uart_configure(master, &cfg, err) || vox_uart_configure(slave, &cfg, err)) {
			close(master);
			close(slave);
			return err && err->code ? err->code : -EIO;
		}
		end[0] = vox_uart_link(master, &up);
		end[1] = vox_uart_link(slave, &down);
		if (!end[0] || !end[1]) {
			vox_link_free(end[0]);
			vox_link_free(end[1]);
			end[0] = end[1] = NULL;
			return vox_err_set(err, -ENOMEM, "node %u: cannot make a uart link", id);
		}
		return 0;
	}
	}
	return vox_err_set(err, -EINVAL, "node %u: unknown link kind", id);
}

struct vox_launch *vox_launch_start(const struct vox_cluster *c, int node_timeout_ms,
				    struct vox_link **root, struct vox_err *err)
{
	struct vox_link *up_end[VOX_TOPO_NODES_MAX] = { 0 }, *own_end[VOX_TOPO_NODES_MAX] = { 0 };
	struct vox_launch *l = vox_calloc(1, sizeof(*l));
	int i;

	*root = NULL;
	if (!l) {
		vox_err_set(err, -ENOMEM, "out of memory for the cluster");
		return NULL;
	}
	if (vox_cluster_topo(c, &l->topo)) {
		vox_err_set(err, -EINVAL, "bad cluster description");
		goto err_free;
	}
	l->count = l->topo.count;
	for (i = 0; i < l->count; i++) {
		struct vox_cluster_hop hop;
		struct vox_link *end[2];
		int parent = l->topo.node[i].parent;

		if (vox_cluster_uplink(c, &l->topo, i, &hop) ||
		    launch_hop(&hop, vox_topo_wire_id(parent), vox_topo_wire_id(i), end, err))
			goto err_links;
		up_end[i] = end[0];
		own_end[i] = end[1];
	}
	for (i = 0; i < l->count; i++) {
		const struct vox_topo_node *t = &l->topo.node[i];
		struct vox_node_cfg cfg = { .id = vox_topo_wire_id(i), .up = own_end[i],
					    .child_timeout_ms = node_timeout_ms, .pin_cpu = -1 };

		for (int k = 0; k < t->nchild; k++) {
			cfg.down[k] = up_end[t->child[k]];
			up_end[t->child[k]] = NULL;
		}
		own_end[i] = NULL;
		l->node[i] = vox_node_start(&cfg, err);
		if (!l->node[i])
			goto err_nodes;
	}
	*root = up_end[0];
	return l;

err_nodes:
	/* nodes started so far stop when their upstream goes away */
	vox_link_free(up_end[0]);
	up_end[0] = NULL;
	for (int j = 0; j < i; j++)
		vox_node_join(l->node[j], NULL);
	i = l->count;
err_links:
	for (int j = 0; j < l->count; j++) {
		vox_link_free(up_end[j]);
		vox_link_free(own_end[j]);
	}
err_free:
	vox_free(l);
	return NULL;
}

const struct vox_topo *vox_launch_topo(const struct vox_launch *l)
{
	return &l->topo;
}

void vox_launch_stats(struct vox_launch *l, struct vox_node_stats *st)
{
	for (int i = 0; i < l->count; i++)
		vox_node_stats(l->node[i], &st[i]);
}

int vox_launch_join(struct vox_launch *l, struct vox_node_stats *st)
{
	int ret = 0;

	if (!l)
		return -EINVAL;
	for (int i = 0; i < l->count; i++) {
		int rc = vox_node_join(l->node[i], st ? &st[i] : NULL);
		if (rc && !ret)
			ret = rc;
	}
	vox_free(l);
	return ret;
}
