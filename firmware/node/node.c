/*
 * node.c - a node instance's lifecycle (start, join, stats), the items and
 * work its loops pass around, sending upstream, routing by node id, and
 * the child readers.  The loops themselves: distributor.c, subprocessor.c,
 * merger.c (node_internal.h says what they share).
 *
 * Routing has one home: the topology the setup's table describes
 * (common/topology.c validates it once and answers every question: our
 * slab, our halo neighbours, which child's subtree holds a slice or a
 * node, the merge order, a child's subtree height).  The node keeps that
 * topology and maps topology indices to child links by the ids the
 * children gave in their hellos.
 */
#include "node_internal.h"

#include <errno.h>
#include <sched.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "common/image.h"
#include "node/busy.h"

/* CPU time so far of the thread whose CPU clock is @clk (0 if it has none). */
static uint64_t clock_ns(const struct vox_node *n, unsigned t)
{
	struct timespec ts;

	if (!atomic_load(&n->have_clk[t]) || clock_gettime(n->clk[t], &ts))
		return 0;
	return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

/*
 * Each thread publishes its own CPU clock as it starts and withdraws it as
 * it ends, so the two can never land out of order.
 */
void vox_node_thread_start(struct vox_node *n, unsigned t)
{
	cpu_set_t set;

	if (pthread_getcpuclockid(pthread_self(), &n->clk[t]) == 0)
		atomic_store(&n->have_clk[t], true);
	if (n->pin_cpu < 0)
		return;
	CPU_ZERO(&set);
	CPU_SET(n->pin_cpu, &set);
	sched_setaffinity(0, sizeof(set), &set); /* best effort: a CPU may be offline */
}

/* A finished thread's CPU clock goes away with it, so keep its total. */
void vox_node_thread_done(struct vox_node *n, unsigned t)
{
	struct timespec ts;

	if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) == 0)
		atomic_store(&n->cpu_ns_done[t],
			     (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec);
	atomic_store(&n->have_clk[t], false);
}


/* ---- items and work ----------------------------------------------------- */

/* A heap copy of the @size bytes at @proto (an item or work as first set), or NULL. */
static void *node_copy(const void *proto, size_t size)
{
	void *p = vox_malloc(size);

	if (p)
		memcpy(p, proto, size);
	return p;
}

struct item *vox_node_item_new(enum item_kind kind, uint32_t request)
{
	return node_copy(&(struct item){ .kind = kind, .request = request }, sizeof(struct item));
}

struct work *vox_node_work_new(enum work_kind kind, uint32_t request)
{
	return node_copy(&(struct work){ .kind = kind, .request = request }, sizeof(struct work));
}

void vox_node_item_free(void *p)
{
	struct item *it = p;

	if (!it)
		return;
	switch (it->kind) {
	case ITEM_MSG:
		vox_free(it->u.msg.payload);
		break;
	case ITEM_IMAGE:
		vox_image_free(it->u.img);
		break;
	case ITEM_HIST:
		vox_free(it->u.hist);
		break;
	case ITEM_DONE:
	case ITEM_QUIT:
	case ITEM_LOST:
	case ITEM_REGION:
		break;
	}
	vox_free(it);
}

void vox_node_busy(struct vox_node *n, const struct work *w, bool on)
{
	if (w->kind != WORK_RENDER && w->kind != WORK_FILTER)
		return;
	if (on)
		vox_busy_enter(n->busy);
	else
		vox_busy_leave(n->busy);
}

void vox_node_work_free(void *p)
{
	struct work *w = p;

	if (!w)
		return;
	if (w->kind == WORK_LOAD)
		vox_free(w->u.slice.data);
	else if (w->kind == WORK_FILTER)
		vox_free(w->u.filter);
	else if (w->kind == WORK_GREY)
		vox_free(w->u.grey);
	vox_free(w);
}

/* ---- sending upstream --------------------------------------------------- */

int vox_node_send(struct vox_node *n, const struct vox_msg *m)
{
	return vox_link_send_msg(n->up, VOX_NODE_ROOT, m, -1);
}

/* A `message` (the seed's tag) from this node: 8-byte sender id and text. */
void vox_node_text(const struct vox_node *n, struct vox_msg *m, const char *text, size_t len)
{
	memset(m, 0, sizeof(*m));
	m->type = VOX_MSG_MESSAGE;
	snprintf(m->u.text.sender, sizeof(m->u.text.sender), "node%u", n->id % 1000u);
	m->u.text.len = (uint16_t)(len < VOX_TEXT_MAX ? len : VOX_TEXT_MAX);
	m->u.text.text = text;
}

void vox_node_say(struct vox_node *n, const char *fmt, ...)
{
	struct vox_msg m;
	char text[VOX_TEXT_MAX];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(text, sizeof(text), fmt, ap);
	va_end(ap);
	vox_node_text(n, &m, text, strlen(text));
	vox_node_send(n, &m);
}

void vox_node_send_done(struct vox_node *n, uint32_t request, int status, uint32_t nodes)
{
	struct vox_msg m = { .type = VOX_MSG_MERGE_DONE };

	m.u.done = (struct vox_msg_done){ request, status, nodes };
	vox_node_send(n, &m);
}

/* ---- routing ------------------------------------------------------------ */

/* The child link of topology node @index, or -1. */
static int node_link_of(const struct vox_node *n, int index)
{
	for (unsigned k = 0; k < n->nchild; k++)
		if (n->child[k].index == index && index >= 0)
			return (int)k;
	return -1;
}

/*
 * The child whose subtree holds node @dst, ROUTE_HERE for us, or ROUTE_UP
 * (the root, broadcasts, nodes outside our subtree, and everything before
 * the first setup).
 */
int vox_node_route(struct vox_node *n, uint16_t dst)
{
	int k = ROUTE_UP;

	if (dst == n->id)
		return ROUTE_HERE;
	pthread_mutex_lock(&n->route_lock);
	if (n->topo) {
		int next = vox_topo_next_hop(n->topo, n->self, vox_topo_index(dst));

		if (next != VOX_TOPO_CONTROLLER && next != n->self)
			k = node_link_of(n, next);
	}
	pthread_mutex_unlock(&n->route_lock);
	return k >= 0 && !atomic_load(&n->child[k].lost) ? k : ROUTE_UP;
}

void vox_node_deliver(struct vox_node *n, uint16_t type, uint16_t src, const uint8_t *payload,
		      size_t len)
{
	struct item *it = vox_node_item_new(ITEM_MSG, 0);

	if (!it)
		return;
	it->u.msg = (struct item_msg){ type, src, n->id, vox_malloc(len ? len : 1), len };
	if (it->u.msg.payload)
		memcpy(it->u.msg.payload, payload, len);
	if (!it->u.msg.payload || vox_mailbox_put(n->halo, 0, it) < 0)
		vox_node_item_free(it);
}

void vox_node_forward(struct vox_node *n, const struct item_msg *msg)
{
	struct vox_link_msg out = { .type = msg->type, .src = msg->src, .dst = msg->dst,
				    .payload = msg->payload, .len = msg->len };
	int k = vox_node_route(n, msg->dst);

	if (k == ROUTE_HERE) {
		vox_node_deliver(n, msg->type, msg->src, msg->payload, msg->len);
		return;
	}
	if (k == ROUTE_UP) {
		if (out.dst == VOX_NODE_BROADCAST)
			out.dst = VOX_NODE_ROOT;
		vox_link_send(n->up, &out, -1);
		return;
	}
	vox_link_send(n->child[k].link, &out, -1);
}

/* The setup's table in topology.h's terms. */
static int node_topo_of(const struct vox_msg_setup *s, struct vox_topo *t, struct vox_err *err)
{
	struct vox_topo_entry e[VOX_TOPO_NODES_MAX];
	enum vox_topo_kind kind = s->topology == VOX_TOPO_TREE ? VOX_TOPO_KIND_TREE
							       : VOX_TOPO_KIND_PIPELINE;

	_Static_assert((int)VOX_TOPO_TREE == (int)VOX_TOPO_KIND_TREE, "topology wire byte");
	_Static_assert((int)VOX_TOPO_PIPELINE == (int)VOX_TOPO_KIND_PIPELINE, "topology wire byte");
	if (s->count > VOX_TOPO_NODES_MAX)
		return vox_err_set(err, -EINVAL, "setup: %u nodes", s->count);
	for (unsigned i = 0; i < s->count; i++)
		e[i] = (struct vox_topo_entry){ s->nodes[i].node, s->nodes[i].parent,
						s->nodes[i].z0, s->nodes[i].z1 };
	return vox_topo_from_setup(t, kind, e, s->count, s->dz, err);
}

/*
 * A child waits for its own children before it can answer, so it gets
 * (height + 1) timeouts: the parent of a silent node notices first and
 * says which node it was.
 */
static void node_child_routes(struct vox_node *n, const struct vox_topo *t, unsigned k)
{
	struct child *c = &n->child[k];
	int i = vox_topo_index(c->id);
	uint32_t lo = 0, hi = 0;
	int height = 0;

	if (i >= 0 && i < t->count) {
		vox_topo_slices(t, i, n->dz, 1, &lo, &hi);
		height = vox_topo_height(t, i);
	} else {
		i = -1;
	}
	c->index = i;
	atomic_store(&c->lo, lo);
	atomic_store(&c->hi, hi);
	atomic_store(&c->timeout_ms, n->child_timeout_ms * (height + 1));
}

int vox_node_setup_routes(struct vox_node *n, const struct vox_msg_setup *s,
			  struct work_setup *out)
{
	struct vox_topo *t = vox_malloc(sizeof(*t)), *old;
	struct vox_err err = { 0 };
	int self = vox_topo_index(n->id), below, above;

	memset(out, 0, sizeof(*out));
	if (!t) {
		vox_node_say(n, "setup: out of memory");
		return -ENOMEM;
	}
	if (node_topo_of(s, t, &err)) {
		vox_node_say(n, "%s", err.msg);
		vox_free(t);
		return -EINVAL;
	}
	if (self < 0 || self >= t->count) {
		vox_node_say(n, "setup names no node %u", n->id);
		vox_free(t);
		return -EINVAL;
	}
	n->dx = s->dx;
	n->dy = s->dy;
	n->dz = s->dz;
	vox_topo_slices(t, self, s->dz, 0, &n->z0, &n->z1);
	n->have_setup = true;
	vox_topo_neighbours(t, self, &below, &above);
	*out = (struct work_setup){ n->dx, n->dy, n->dz, n->z0, n->z1,
				    below < 0 ? 0 : vox_topo_wire_id(below),
				    above < 0 ? 0 : vox_topo_wire_id(above) };
	pthread_mutex_lock(&n->route_lock);
	old = n->topo;
	n->topo = t;
	n->self = self;
	for (unsigned k = 0; k < n->nchild; k++)
		node_child_routes(n, t, k);
	pthread_mutex_unlock(&n->route_lock);
	vox_free(old);
	return 0;
}

unsigned vox_node_merge_order(struct vox_node *n, unsigned order[VOX_NODE_CHILDREN_MAX])
{
	bool taken[VOX_NODE_CHILDREN_MAX] = { false };
	unsigned m = 0;
	int parts[3];

	pthread_mutex_lock(&n->route_lock);
	for (int p = 0, np = n->topo ? vox_topo_order(n->topo, n->self, parts) : 0; p < np; p++) {
		int k = parts[p] == n->self ? -1 : node_link_of(n, parts[p]);

		if (k >= 0 && !taken[k]) {
			taken[k] = true;
			order[m++] = (unsigned)k;
		}
	}
	/* children the table does not place come last, in link order; a lost one left out */
	for (unsigned k = 0; k < n->nchild; k++)
		if (!taken[k] && !(n->child[k].index < 0 && atomic_load(&n->child[k].lost)))
			order[m++] = k;
	pthread_mutex_unlock(&n->route_lock);
	return m;
}

bool vox_node_child_gone(struct vox_node *n, unsigned k)
{
	bool gone;

	pthread_mutex_lock(&n->route_lock);
	gone = n->topo && n->child[k].index < 0 && atomic_load(&n->child[k].lost);
	pthread_mutex_unlock(&n->route_lock);
	return gone;
}

/* ---- child readers ------------------------------------------------------ */

/* Queue @it from child @k; false (item freed) once the mailbox is closed. */
static bool reader_put(struct vox_node *n, unsigned k, struct item *it)
{
	if (vox_mailbox_put(n->merge, SRC_CHILD0 + k, it) < 0) {
		vox_node_item_free(it);
		return false;
	}
	return true;
}

/* One child's objects, copied into the merger's mailbox (which pushes back when full). */
void vox_node_reader(struct vox_node *n, unsigned k)
{
	struct child *c = &n->child[k];
	struct vox_link_msg raw;

	for (;;) {
		int rc = vox_link_recv(c->link, &raw, NODE_POLL_MS);
		struct item *it;

		if (rc == -ETIMEDOUT) {
			if (atomic_load(&n->stop))
				break;
			continue;
		}
		if (rc < 0) {
			it = vox_node_item_new(ITEM_LOST, 0);
			if (it) {
				it->u.error = rc;
				reader_put(n, k, it);
			}
			break;
		}
		if (raw.type == VOX_MSG_QUIT) {
			it = vox_node_item_new(ITEM_QUIT, 0);
			if (it)
				reader_put(n, k, it);
			break;
		}
		it = vox_node_item_new(ITEM_MSG, 0);
		if (!it)
			break;
		it->u.msg = (struct item_msg){ raw.type, raw.src, raw.dst,
					       vox_malloc(raw.len ? raw.len : 1), raw.len };
		if (!it->u.msg.payload) {
			vox_node_item_free(it);
			break;
		}
		memcpy(it->u.msg.payload, raw.payload, raw.len);
		if (!reader_put(n, k, it))
			break;
	}
}

struct reader_arg {
	struct vox_node *n;
	unsigned k;
};

static void *reader_main(void *arg)
{
	struct vox_node *n = ((struct reader_arg *)arg)->n;
	unsigned k = ((struct reader_arg *)arg)->k;

	vox_free(arg);
	vox_node_thread_start(n, NODE_T_READER0 + k);
	vox_node_reader(n, k);
	vox_node_thread_done(n, NODE_T_READER0 + k);
	return NULL;
}

/* ---- start and join ----------------------------------------------------- */

static void *startup_main(void *arg);

/* Free what vox_node_start made, links included. */
static void node_free(struct vox_node *n)
{
	vox_mailbox_free(n->work, vox_node_work_free);
	vox_mailbox_free(n->merge, NULL);
	vox_mailbox_free(n->halo, vox_node_item_free);
	for (unsigned i = 0; i < n->nhalo_later; i++)
		vox_node_item_free(n->halo_later[i]);
	vox_link_free(n->up);
	for (unsigned k = 0; k < n->nchild; k++) {
		vox_link_free(n->child[k].link);
		vox_image_free(n->child[k].img);
	}
	vox_volume_free(n->slab);
	vox_free(n->region);
	vox_compose_free(n->compose);
	vox_image_free(n->mesh_img);
	if (n->mesh)
		for (unsigned j = 0; j < n->mesh_n; j++)
			vox_link_free(n->mesh[j]);
	vox_free(n->mesh);
	vox_free(n->topo);
	pthread_mutex_destroy(&n->route_lock);
	vox_free(n);
}

/* Take the mesh of @cfg (its links even on failure): 0, or -errno with errno set. */
static int node_mesh(struct vox_node *n, const struct vox_node_cfg *cfg, struct vox_err *err)
{
	uint16_t peer[VOX_COMPOSE_MAX];
	int self = vox_topo_index(n->id);

	if (!cfg->mesh)
		return 0;
	n->mesh = vox_calloc(cfg->mesh_n ? cfg->mesh_n : 1, sizeof(*n->mesh));
	if (n->mesh) {
		memcpy(n->mesh, cfg->mesh, cfg->mesh_n * sizeof(*n->mesh));
		n->mesh_n = cfg->mesh_n;
	} else {
		for (unsigned j = 0; j < cfg->mesh_n; j++)
			vox_link_free(cfg->mesh[j]);
		errno = ENOMEM;
		return vox_err_set(err, -ENOMEM, "node %u: out of memory", n->id);
	}
	if (cfg->mesh_n > VOX_COMPOSE_MAX || self < 0 || (unsigned)self >= cfg->mesh_n) {
		errno = EINVAL;
		return vox_err_set(err, -EINVAL, "node %u: not a member of a mesh of %u", n->id,
				   cfg->mesh_n);
	}
	for (unsigned j = 0; j < n->mesh_n; j++)
		peer[j] = vox_topo_wire_id((int)j);
	/* a member waits for the slowest one's render, and then its piece */
	n->compose = vox_compose_new(n->mesh_n, (unsigned)self, n->mesh, peer,
				     2 * n->child_timeout_ms);
	if (!n->compose)
		return vox_err_set(err, -errno, "node %u: mesh of %u: %s", n->id, n->mesh_n,
				   strerror(errno));
	return 0;
}

struct vox_node *vox_node_start(const struct vox_node_cfg *cfg, struct vox_err *err)
{
	struct vox_node *n = vox_calloc(1, sizeof(*n));
	unsigned cap[SRC_CHILD0 + VOX_NODE_CHILDREN_MAX + 1] = { NODE_JOBS_QUEUED, NODE_OWN_QUEUED };
	unsigned work_cap = NODE_WORK_QUEUED, halo_cap = HALO_QUEUED;

	if (!n) {
		vox_link_free(cfg->up);
		for (unsigned k = 0; k < VOX_NODE_CHILDREN_MAX; k++)
			vox_link_free(cfg->down[k]);
		for (unsigned j = 0; cfg->mesh && j < cfg->mesh_n; j++)
			vox_link_free(cfg->mesh[j]);
		vox_err_set(err, -ENOMEM, "node %u: out of memory", cfg->id);
		errno = ENOMEM;
		return NULL;
	}
	n->id = cfg->id;
	n->up = cfg->up;
	n->pin_cpu = cfg->pin_cpu;
	n->mem_limit = cfg->mem_limit;
	n->busy = cfg->busy;
	n->child_timeout_ms = cfg->child_timeout_ms > 0 ? cfg->child_timeout_ms : 10000;
	pthread_mutex_init(&n->route_lock, NULL);
	for (unsigned k = 0; k < VOX_NODE_CHILDREN_MAX; k++) {
		struct child *c = &n->child[n->nchild];

		if (!cfg->down[k])
			continue;
		c->index = -1;
		atomic_init(&c->timeout_ms, n->child_timeout_ms);
		c->link = cfg->down[k];
		/* a child's bands: the streaming merge's back-pressure (merger.c) */
		cap[SRC_CHILD0 + n->nchild++] = VOX_NODE_BANDS_QUEUED;
	}
	if (node_mesh(n, cfg, err)) {
		node_free(n);
		return NULL;
	}
	n->work = vox_mailbox_new(1, &work_cap);
	cap[node_src_mesh(n)] = 1;   /* the exchange's end (merger.c) */
	n->merge = vox_mailbox_new(node_src_mesh(n) + (n->compose ? 1 : 0), cap);
	n->halo = vox_mailbox_new(1, &halo_cap);
	if (!n->up || !n->work || !n->merge || !n->halo ||
	    pthread_create(&n->distributor, NULL, startup_main, n)) {
		vox_err_set(err, -ENOMEM, "node %u: cannot start", n->id);
		node_free(n);
		errno = ENOMEM;
		return NULL;
	}
	n->started[0] = true;
	return n;
}

/* The other loops' threads; false if the subprocessor or merger cannot run. */
static bool node_start_loops(struct vox_node *n)
{
	for (unsigned k = 0; k < n->nchild; k++) {
		struct reader_arg *ra = vox_malloc(sizeof(*ra));

		if (!ra)
			continue;
		*ra = (struct reader_arg){ n, k };
		if (pthread_create(&n->child[k].reader, NULL, reader_main, ra) == 0)
			n->child[k].reader_started = true;
		else
			vox_free(ra);
	}
	n->started[1] = pthread_create(&n->subprocessor, NULL, vox_node_subprocessor, n) == 0;
	n->started[2] = pthread_create(&n->merger, NULL, vox_node_merger, n) == 0;
	return n->started[1] && n->started[2];
}

/*
 * The distributor's thread first answers the hello from upstream, then
 * says hello downstream (each hop has one end that speaks first, the
 * upstream one, so a chain of nodes started in any order cannot deadlock,
 * and a board waiting on a serial line sends nothing before its parent is
 * there to read it), starts the other loops, then becomes the distributor.
 */
static void *startup_main(void *arg)
{
	struct vox_node *n = arg;
	struct vox_msg_hello peer;

	vox_node_thread_start(n, NODE_T_DIST);
	if (vox_link_hello_answer(n->up, VOX_ROLE_NODE, -1, &peer, NULL)) {
		atomic_store(&n->result, -EPROTO);
		atomic_store(&n->stop, 1);
		return NULL;
	}
	for (unsigned k = 0; k < n->nchild; k++) {
		if (vox_link_hello(n->child[k].link, VOX_ROLE_NODE, -1, &peer, NULL)) {
			atomic_store(&n->child[k].lost, true);
			continue;
		}
		n->child[k].id = peer.node;
	}
	if (!node_start_loops(n)) {
		atomic_store(&n->result, -ENOMEM);
		atomic_store(&n->stop, 1);
		vox_mailbox_close(n->work);
		vox_mailbox_close(n->merge);
		vox_mailbox_close(n->halo);
		return NULL;
	}
	return vox_node_distributor(n);
}

void vox_node_stats(struct vox_node *n, struct vox_node_stats *st)
{
	uint64_t t[NODE_THREADS];

	for (unsigned i = 0; i < NODE_THREADS; i++) {
		uint64_t live = clock_ns(n, i);
		t[i] = live ? live : atomic_load(&n->cpu_ns_done[i]);
	}
	memset(st, 0, sizeof(*st));
	st->bands_buffered_max = atomic_load(&n->st.bands_buffered_max);
	st->bands_sent = atomic_load(&n->st.bands_sent);
	st->band_bytes_sent = atomic_load(&n->st.band_bytes_sent);
	st->halo_bytes_sent = atomic_load(&n->st.halo_bytes_sent);
	st->mesh_bytes_sent = atomic_load(&n->st.mesh_bytes_sent);
	st->mesh_renders = atomic_load(&n->st.mesh_renders);
	st->cpu_ns_link = t[NODE_T_DIST];
	st->cpu_ns_compute = t[NODE_T_SUB];
	st->cpu_ns_merge = t[NODE_T_MERGE];
	for (unsigned k = 0; k < VOX_NODE_CHILDREN_MAX; k++)
		st->cpu_ns_merge += t[NODE_T_READER0 + k];
}

/* Jobs left queued when the merger ended early (plain structs). */
static void node_drop_jobs(struct vox_node *n)
{
	struct job *j;

	while (vox_mailbox_peek(n->merge, SRC_JOBS, 0, (void **)&j) == 0) {
		vox_mailbox_pop(n->merge, SRC_JOBS);
		vox_free(j);
	}
}

int vox_node_join(struct vox_node *n, struct vox_node_stats *st)
{
	int ret;

	if (!n)
		return -EINVAL;
	pthread_join(n->distributor, NULL);
	if (n->started[1])
		pthread_join(n->subprocessor, NULL);
	if (n->started[2])
		pthread_join(n->merger, NULL);
	atomic_store(&n->stop, 1);
	vox_mailbox_close(n->merge);
	vox_mailbox_close(n->work);
	vox_mailbox_close(n->halo);
	for (unsigned k = 0; k < n->nchild; k++)
		if (n->child[k].reader_started)
			pthread_join(n->child[k].reader, NULL);
	if (st)
		vox_node_stats(n, st);
	if (st && n->up)
		vox_link_stats(n->up, &st->up);   /* its users are joined: the counters are still */
	ret = atomic_load(&n->result);
	node_drop_jobs(n);
	vox_mailbox_free(n->merge, vox_node_item_free);
	n->merge = NULL;
	node_free(n);
	return ret;
}
