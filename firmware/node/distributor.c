/*
 * distributor.c - a node's upstream loop (node.h).
 *
 * Commands are handled one by one in arrival order.  What each message
 * type means to a node is one row of dist_cmds: whether it travels on down
 * to every child, which reply the merger builds for it (so the list of
 * what answers merge.done is written once, here), what work it gives the
 * subprocessor and how that work is read from the message.  Slice commands
 * (pe.load.slice, pe.send.slice) instead go to the one node holding the
 * slice: ours stay here, others go down the child whose subtree holds them
 * (node.c's topology answers which).
 *
 * The job is queued before the work, so the merger always knows what to
 * expect before the subprocessor can answer.
 */
#include "node_internal.h"

#include <errno.h>
#include <string.h>

#include "common/alloc.h"
#include "method.h"

struct dist_cmd {
	uint16_t type;
	bool forward;            /* on to every live child, as received */
	enum job_kind job;       /* the merger's reply; JOB_NONE: none */
	enum work_kind work;
	/* Fill @w (kind set) from @m, its request included: 0 or negative errno (said). */
	int (*build)(struct vox_node *n, const struct vox_msg *m, struct work *w);
	/* Slice commands: the global slice @m names (routed by it, never forwarded). */
	uint32_t (*slice)(const struct vox_msg *m);
};

static int build_setup(struct vox_node *n, const struct vox_msg *m, struct work *w)
{
	w->request = m->u.setup.request;
	/* on failure the work says z0 == z1 and the subprocessor answers -EINVAL */
	vox_node_setup_routes(n, &m->u.setup, &w->u.setup);
	return 0;
}

static uint32_t slice_load(const struct vox_msg *m)
{
	return m->u.slice.z;
}

static uint32_t slice_send(const struct vox_msg *m)
{
	return m->u.request.arg;
}

static int build_load(struct vox_node *n, const struct vox_msg *m, struct work *w)
{
	const struct vox_msg_slice *s = &m->u.slice;
	size_t sz = (size_t)s->dx * s->dy;

	w->request = s->request;
	w->u.slice = (struct work_slice){ s->z, s->dx, s->dy, vox_malloc(sz ? sz : 1) };
	if (!w->u.slice.data) {
		vox_node_say(n, "load slice %u: out of memory", s->z);
		return -ENOMEM;
	}
	memcpy(w->u.slice.data, s->data, sz);
	return 0;
}

static int build_send(struct vox_node *n, const struct vox_msg *m, struct work *w)
{
	(void)n;
	w->request = m->u.request.request;
	w->u.slice.z = m->u.request.arg;
	return 0;
}

static int build_request(struct vox_node *n, const struct vox_msg *m, struct work *w)
{
	(void)n;
	w->request = m->type == VOX_MSG_QUIT ? 0 : m->u.request.request;
	return 0;
}

static int build_render(struct vox_node *n, const struct vox_msg *m, struct work *w)
{
	(void)n;
	if (m->type == VOX_MSG_PE_RENDER_METHOD || m->type == VOX_MSG_PE_RENDER_EYE) {
		w->request = m->u.render_method.r.request;
		w->u.render = (struct work_render){ m->u.render_method.r.p, m->u.render_method.how };
		return 0;
	}
	w->request = m->u.render.request;
	w->u.render = (struct work_render){ m->u.render.p, { VOX_METHOD_FORWARD, 0, { 0, 0, 0 } } };
	return 0;
}

static int build_hist(struct vox_node *n, const struct vox_msg *m, struct work *w)
{
	(void)n;
	w->request = m->u.histreq.request;
	w->u.hist = (struct work_hist){ m->u.histreq.voi, m->u.histreq.threshold };
	return 0;
}

/* A heap copy of @size bytes at @src for the work, or NULL having said "@what: out of memory". */
static void *dist_copy(struct vox_node *n, const void *src, size_t size, const char *what)
{
	void *p = vox_malloc(size);

	if (p)
		memcpy(p, src, size);
	else
		vox_node_say(n, "%s: out of memory", what);
	return p;
}

static int build_filter(struct vox_node *n, const struct vox_msg *m, struct work *w)
{
	w->request = m->u.filter.request;
	w->u.filter = dist_copy(n, &m->u.filter, sizeof(m->u.filter), "filter");
	return w->u.filter ? 0 : -ENOMEM;
}

static int build_grey(struct vox_node *n, const struct vox_msg *m, struct work *w)
{
	w->request = m->u.grey.request;
	w->u.grey = dist_copy(n, &m->u.grey, sizeof(m->u.grey), "grey transform");
	return w->u.grey ? 0 : -ENOMEM;
}

static int build_region(struct vox_node *n, const struct vox_msg *m, struct work *w)
{
	(void)n;
	w->request = m->u.region.request;
	w->u.region = m->u.region;
	return 0;
}

static const struct dist_cmd dist_cmds[] = {
	{ VOX_MSG_SETUP,            true,  JOB_DONE,   WORK_SETUP,  build_setup,   NULL },
	{ VOX_MSG_PE_LOAD_SLICE,    false, JOB_NONE,   WORK_LOAD,   build_load,    slice_load },
	{ VOX_MSG_PE_SEND_SLICE,    false, JOB_NONE,   WORK_SEND,   build_send,    slice_send },
	{ VOX_MSG_PE_RELOAD_ORIG,   true,  JOB_DONE,   WORK_RELOAD, build_request, NULL },
	{ VOX_MSG_PE_RESULT_AS_ORIG, true, JOB_DONE,   WORK_RESULT, build_request, NULL },
	{ VOX_MSG_PE_RENDER,        true,  JOB_RENDER, WORK_RENDER, build_render,  NULL },
	{ VOX_MSG_PE_RENDER_METHOD, true,  JOB_RENDER, WORK_RENDER, build_render,  NULL },
	{ VOX_MSG_PE_RENDER_EYE,    true,  JOB_RENDER, WORK_RENDER, build_render,  NULL },
	{ VOX_MSG_PE_HISTOGRAM,     true,  JOB_HIST,   WORK_HIST,   build_hist,    NULL },
	{ VOX_MSG_PE_FILTER,        true,  JOB_DONE,   WORK_FILTER, build_filter,  NULL },
	{ VOX_MSG_PE_GREY_TRANSFORM, true, JOB_DONE,   WORK_GREY,   build_grey,    NULL },
	{ VOX_MSG_QUIT,             true,  JOB_QUIT,   WORK_QUIT,   build_request, NULL },
	/* region growing (v2) */
	{ VOX_MSG_PE_REGION,        true,  JOB_REGION, WORK_REGION, build_region,  NULL },
};

static const struct dist_cmd *dist_find(uint16_t type)
{
	for (size_t i = 0; i < sizeof(dist_cmds) / sizeof(dist_cmds[0]); i++)
		if (dist_cmds[i].type == type)
			return &dist_cmds[i];
	return NULL;
}

static void dist_work(struct vox_node *n, struct work *w)
{
	if (w && vox_mailbox_put(n->work, 0, w) < 0)
		vox_node_work_free(w);
}

static void dist_job(struct vox_node *n, enum job_kind kind, uint32_t request,
		     const struct vox_view *view)
{
	struct job *j = vox_calloc(1, sizeof(*j));

	if (!j)
		return;
	j->kind = kind;
	j->request = request;
	if (view)
		j->view = *view;
	/*
	 * Every node takes the same setup, so all of them or none composite
	 * this render on the mesh: the whole cluster's setup (a re-plan to
	 * fewer nodes keeps the topology's merge).  The distributor writes
	 * the topology, so it reads it without the lock.
	 */
	j->mesh = kind == JOB_RENDER && n->compose && n->topo &&
		  (unsigned)n->topo->count == n->mesh_n;
	if (vox_mailbox_put(n->merge, SRC_JOBS, j) < 0)
		vox_free(j);
}

/* Forward the object as received to every child (commands travel down unchanged). */
static void dist_forward_all(struct vox_node *n, const struct vox_link_msg *raw)
{
	for (unsigned k = 0; k < n->nchild; k++) {
		struct vox_link_msg out = *raw;

		if (!atomic_load(&n->child[k].lost))
			vox_link_send(n->child[k].link, &out, -1);
	}
}

/*
 * A slice command for slice @z: true if it was not ours (sent down the
 * child whose subtree holds it, or reported as held by nobody below).
 */
static bool dist_route_slice(struct vox_node *n, const struct vox_link_msg *raw, uint32_t z)
{
	int next, k = -1;

	if (!n->have_setup || (z >= n->z0 && z < n->z1))
		return false;
	/* the distributor writes the topology, so it reads it without the lock */
	if (vox_topo_route(n->topo, n->self, n->dz, z, &next) == 0)
		for (unsigned c = 0; c < n->nchild; c++)
			if (n->child[c].index == next)
				k = (int)c;
	if (k < 0 || atomic_load(&n->child[k].lost)) {
		vox_node_say(n, "slice %u: no node below holds it", z);
		return true;
	}
	struct vox_link_msg out = *raw;
	vox_link_send(n->child[k].link, &out, -1);
	return true;
}

/* Handle one command from upstream; returns 1 after quit. */
static int dist_command(struct vox_node *n, const struct vox_link_msg *raw,
			const struct vox_msg *m)
{
	const struct dist_cmd *c = dist_find(m->type);
	struct work *w;

	if (!c) {
		vox_node_say(n, "unexpected %s from upstream, ignored", vox_msg_name(m->type));
		return 0;
	}
	if (c->slice && dist_route_slice(n, raw, c->slice(m)))
		return 0;
	if (c->forward)
		dist_forward_all(n, raw);
	w = vox_node_work_new(c->work, 0);
	if (!w || c->build(n, m, w)) {
		if (!w)
			vox_node_say(n, "%s: out of memory", vox_msg_name(m->type));
		if (m->type == VOX_MSG_PE_LOAD_SLICE)
			atomic_fetch_add(&n->slices_lost, 1);   /* the load's reload says so */
		vox_node_work_free(w);
		return 0;
	}
	if (c->job == JOB_RENDER) {
		/* the image the nodes merge: the view's, or shear-warp's intermediate one */
		struct vox_view view = w->u.render.p.view;

		vox_method_image_size(&w->u.render.p, &w->u.render.how, &view.w, &view.h, NULL);
		dist_job(n, c->job, w->request, &view);
	} else if (c->job != JOB_NONE) {
		dist_job(n, c->job, w->request, NULL);
	}
	dist_work(n, w);
	return c->work == WORK_QUIT;
}

/* An object from upstream for another node (a halo slice): on down its subtree. */
static void dist_route(struct vox_node *n, const struct vox_link_msg *raw)
{
	int k = vox_node_route(n, raw->dst);

	if (k >= 0) {
		vox_link_forward(n->child[k].link, raw, -1);
		return;
	}
	vox_node_say(n, "%s for node %u: not in this subtree, dropped", vox_msg_name(raw->type),
		     raw->dst);
}

/* The root or our parent is gone: stop the subtree as if it said quit. */
static void dist_upstream_lost(struct vox_node *n, int rc)
{
	struct vox_msg q = { .type = VOX_MSG_QUIT };

	for (unsigned k = 0; k < n->nchild; k++)
		if (!atomic_load(&n->child[k].lost))
			vox_link_send_msg(n->child[k].link, VOX_NODE_BROADCAST, &q, 1000);
	atomic_store(&n->result, rc);
	dist_job(n, JOB_QUIT, 0, NULL);
	dist_work(n, vox_node_work_new(WORK_QUIT, 0));
}

void *vox_node_distributor(void *arg)
{
	struct vox_node *n = arg;
	struct vox_link_msg raw;
	struct vox_msg m;

	for (;;) {
		int rc = vox_link_recv_msg(n->up, &raw, &m, NODE_POLL_MS);

		if (rc == -ETIMEDOUT) {
			if (atomic_load(&n->stop))
				break;
			continue;
		}
		if (rc < 0) {
			dist_upstream_lost(n, rc);
			break;
		}
		if (raw.dst != VOX_NODE_BROADCAST && raw.dst != n->id) {
			dist_route(n, &raw);
			continue;
		}
		if (m.type == VOX_MSG_DATA_SLICE) {
			/* a halo slice from the neighbour above us, addressed to us */
			vox_node_deliver(n, raw.type, raw.src, raw.payload, raw.len);
			continue;
		}
		if (dist_command(n, &raw, &m))
			break;
	}
	vox_node_thread_done(n, NODE_T_DIST);
	return NULL;
}
