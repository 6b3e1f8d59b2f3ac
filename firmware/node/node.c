/*
 * node.c - the three loops of a node instance (node.h).
 *
 * Order is the invariant that keeps this simple.  The distributor handles
 * commands one by one in the order they arrive and, for each command that
 * has a reply, appends a job to the merger's job list; the subprocessor
 * executes its work in the same order; each child answers its commands in
 * the same order.  So the merger can take jobs one at a time and, for each,
 * the next result of its own subprocessor and of each child: the heads of
 * their FIFOs.  A result carrying an older request id (the reply of a job
 * this node already gave up on) is dropped.
 *
 * Streaming merge: the subprocessor renders its whole slab image (that work
 * cannot be split), then the merger walks it in bands of rows.  For each
 * band it takes the matching band from every child, composites the rows in
 * slab order and sends the band up before it waits for the next one.  A
 * child's reader blocks when its FIFO holds VOX_NODE_BANDS_QUEUED items, so
 * no merger ever holds more than that many bands of a child, and a deeper
 * pipeline adds one band of latency per level, not one image.
 *
 * Messages and slice data pass on untouched whenever they reach the head
 * of a FIFO: upstream, or, for a halo slice addressed to a node (pe.filter,
 * docs/filters.md), towards that node by id: to our own subprocessor's
 * halo inbox, down the child whose subtree holds it, or up.  A halo can
 * sit at the head of any FIFO while the merger waits for another, so every
 * wait of the merger keeps passing items on from all sources (merge_peek);
 * without that, two neighbours' filters could wait on each other's halo.
 * A child whose link fails, or that stays silent longer
 * than child_timeout_ms while a result is awaited, is lost: the merger
 * tells the root which node and slices, answers the current and every
 * later job with a failed merge.done, and carries on with the rest.
 */
#include "node.h"

#include <pthread.h>
#include <stdarg.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common/alloc.h"
#include "common/image.h"
#include "common/volume.h"
#include "filter.h"
#include "histogram.h"
#include "link/frame.h"
#include "mailbox.h"
#include "render.h"

#define NODE_WORK_QUEUED      64     /* work items queued for the subprocessor */
#define NODE_POLL_MS          200    /* how often blocked loops look at the stop flag */
#define MERGE_IDLE_MS         20     /* an idle merger's look at pass-through items */
#define HALO_QUEUED           8      /* halo slices a subprocessor holds before it takes them */

/* Mailbox sources of the merger. */
enum { SRC_JOBS = 0, SRC_OWN = 1, SRC_CHILD0 = 2 };

enum item_kind {
	ITEM_MSG,     /* an encoded message: payload owned */
	ITEM_IMAGE,   /* own partial image */
	ITEM_HIST,    /* own histogram */
	ITEM_DONE,    /* own status for a merge.done */
	ITEM_QUIT,    /* the source has finished (own: subprocessor exited; child: echoed quit) */
	ITEM_LOST,    /* the child's link failed */
};

struct item {
	enum item_kind kind;
	uint16_t type, src, dst;     /* ITEM_MSG */
	uint32_t request;
	int status;
	uint8_t *payload;
	size_t len;
	struct vox_image *img;
	struct vox_histogram hist;
};

enum job_kind { JOB_RENDER, JOB_HIST, JOB_DONE, JOB_QUIT };

struct job {
	enum job_kind kind;
	uint32_t request;
	struct vox_view view;        /* JOB_RENDER */
};

enum work_kind { WORK_SETUP, WORK_LOAD, WORK_SEND, WORK_RELOAD, WORK_RESULT, WORK_RENDER,
		 WORK_HIST, WORK_FILTER, WORK_GREY, WORK_QUIT };

struct work {
	enum work_kind kind;
	uint32_t request, z;
	uint32_t dx, dy, dz, z0, z1;  /* setup */
	struct vox_render_params p;
	struct vox_voi voi;
	uint8_t threshold;
	uint16_t below, above;        /* setup: the nodes holding slices z0-1 and z1 (0: none) */
	struct vox_msg_filter filter; /* WORK_FILTER (request as above) */
	uint8_t table[256];           /* WORK_GREY */
	uint8_t *data;                /* WORK_LOAD: dx*dy bytes, owned */
};

struct child {
	struct vox_link *link;
	uint16_t id;                  /* from its hello */
	uint32_t lo, hi;              /* slices its subtree holds (after setup) */
	bool holds[VOX_NODES_MAX + 1];/* node ids in its subtree, for routing (after setup) */
	int timeout_ms;               /* silent this long while awaited: lost */
	bool lost;
	pthread_t reader;
	bool reader_started;
	struct vox_image *img;        /* its bands, applied row by row */
};

struct vox_node {
	uint16_t id;
	int child_timeout_ms;
	int pin_cpu;
	struct vox_link *up;
	struct child child[VOX_NODE_CHILDREN_MAX];
	unsigned nchild;

	/* set by setup (subprocessor for the volume, distributor for routing) */
	uint32_t dx, dy, dz, z0, z1;
	bool have_setup;
	struct vox_volume *slab;      /* subprocessor only, as are the next three */
	uint32_t sub_z0, sub_dz;      /* the slab's first global slice, the volume's depth */
	uint16_t sub_below, sub_above;/* the halo neighbours' node ids, 0 at the volume's ends */
	bool spans_stale;

	struct vox_mailbox *work;     /* distributor -> subprocessor, source 0 */
	struct vox_mailbox *merge;    /* jobs, own results, child items -> merger */
	struct vox_mailbox *halo;     /* halo slices addressed to us -> subprocessor */

	pthread_t distributor, subprocessor, merger;
	bool started[3];
	clockid_t clk[3 + VOX_NODE_CHILDREN_MAX];   /* CPU clocks: the three loops, the readers */
	bool have_clk[3 + VOX_NODE_CHILDREN_MAX];
	uint64_t cpu_ns_done[3 + VOX_NODE_CHILDREN_MAX]; /* a thread's final CPU time, once it ended */
	volatile int stop;            /* readers stop polling */
	int result;                   /* 0 after an orderly quit */
	struct vox_node_stats st;
};

/* CPU time so far of the thread whose CPU clock is @clk (0 if it has none). */
static uint64_t clock_ns(bool have, clockid_t clk)
{
	struct timespec ts;

	if (!have || clock_gettime(clk, &ts))
		return 0;
	return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

static void node_pin(struct vox_node *n)
{
	cpu_set_t set;

	if (n->pin_cpu < 0)
		return;
	CPU_ZERO(&set);
	CPU_SET(n->pin_cpu, &set);
	sched_setaffinity(0, sizeof(set), &set); /* best effort: a CPU may be offline */
}

/*
 * Called by each thread as it ends: a finished thread's CPU clock goes
 * away with it, so keep its total.  Index: 0 distributor, 1 subprocessor,
 * 2 merger, 3 + k reader of child k.
 */
static void node_thread_done(struct vox_node *n, unsigned t)
{
	struct timespec ts;

	if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) == 0)
		n->cpu_ns_done[t] = (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
	n->have_clk[t] = false;
}

static void item_free(void *p)
{
	struct item *it = p;

	if (!it)
		return;
	vox_free(it->payload);
	vox_image_free(it->img);
	vox_free(it);
}

static void work_free(void *p)
{
	struct work *w = p;

	if (!w)
		return;
	vox_free(w->data);
	vox_free(w);
}

static struct item *item_new(enum item_kind kind, uint32_t request)
{
	struct item *it = vox_calloc(1, sizeof(*it));

	if (it) {
		it->kind = kind;
		it->request = request;
	}
	return it;
}

/* ---- sending upstream --------------------------------------------------- */

static int node_send(struct vox_node *n, const struct vox_msg *m)
{
	return vox_link_send_msg(n->up, VOX_NODE_ROOT, m, -1);
}

/* A `message` (the seed's tag) from this node: 8-byte sender id and text. */
static void node_text(const struct vox_node *n, struct vox_msg *m, const char *text, size_t len)
{
	memset(m, 0, sizeof(*m));
	m->type = VOX_MSG_MESSAGE;
	snprintf(m->u.text.sender, sizeof(m->u.text.sender), "node%u", n->id % 1000u);
	m->u.text.len = (uint16_t)(len < VOX_TEXT_MAX ? len : VOX_TEXT_MAX);
	m->u.text.text = text;
}

/* A text message to the root, sent by the merger or distributor directly. */
static void node_say(struct vox_node *n, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));

static void node_say(struct vox_node *n, const char *fmt, ...)
{
	struct vox_msg m;
	char text[VOX_TEXT_MAX];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(text, sizeof(text), fmt, ap);
	va_end(ap);
	node_text(n, &m, text, strlen(text));
	node_send(n, &m);
}

static void node_send_done(struct vox_node *n, uint32_t request, int status, uint32_t nodes)
{
	struct vox_msg m = { .type = VOX_MSG_MERGE_DONE };

	m.u.done = (struct vox_msg_done){ request, status, nodes };
	node_send(n, &m);
}

/* Where an object for node @dst goes. */
enum { ROUTE_UP = -1, ROUTE_HERE = -2 };

/*
 * The child whose subtree holds node @dst, ROUTE_HERE for us, or ROUTE_UP
 * (the root, broadcasts and nodes outside our subtree).  The subtree sets
 * are written by the distributor at setup, before any command that routes.
 */
static int node_route(const struct vox_node *n, uint16_t dst)
{
	if (dst == n->id)
		return ROUTE_HERE;
	if (dst == VOX_NODE_ROOT || dst == VOX_NODE_BROADCAST || dst > VOX_NODES_MAX)
		return ROUTE_UP;
	for (unsigned k = 0; k < n->nchild; k++)
		if (n->child[k].holds[dst] && !n->child[k].lost)
			return (int)k;
	return ROUTE_UP;
}

/* Hand a halo slice addressed to us to the subprocessor (a copy of @payload). */
static void node_deliver(struct vox_node *n, uint16_t type, uint16_t src, const uint8_t *payload,
			 size_t len)
{
	struct item *it = vox_calloc(1, sizeof(*it));

	if (!it)
		return;
	it->kind = ITEM_MSG;
	it->type = type;
	it->src = src;
	it->dst = n->id;
	it->len = len;
	it->payload = vox_malloc(len ? len : 1);
	if (it->payload)
		memcpy(it->payload, payload, len);
	if (!it->payload || vox_mailbox_put(n->halo, 0, it) < 0)
		item_free(it);
}

/*
 * Pass an encoded message on as it came, keeping its originator: towards
 * its dst when that is a node (halo slices), else upstream.
 */
static void node_forward(struct vox_node *n, const struct item *it)
{
	struct vox_link_msg out = { .type = it->type, .src = it->src, .dst = it->dst,
				    .payload = it->payload, .len = it->len };
	int k = node_route(n, it->dst);

	if (k == ROUTE_HERE) {
		node_deliver(n, it->type, it->src, it->payload, it->len);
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

/* ---- the subprocessor -------------------------------------------------- */

static void sub_post(struct vox_node *n, struct item *it)
{
	if (!it || vox_mailbox_put(n->merge, SRC_OWN, it) < 0)
		item_free(it);
}

/* Encode @m from us to @dst and queue it for the merger to pass on. */
static int sub_post_to(struct vox_node *n, const struct vox_msg *m, uint32_t request,
		       uint16_t dst)
{
	struct item *it = item_new(ITEM_MSG, request);

	if (!it)
		return -ENOMEM;
	it->type = m->type;
	it->src = n->id;
	it->dst = dst;
	it->len = vox_msg_size(m);
	it->payload = vox_malloc(it->len ? it->len : 1);
	if (!it->payload || vox_msg_encode(m, it->payload, it->len) < 0) {
		item_free(it);
		return -ENOMEM;
	}
	sub_post(n, it);
	return 0;
}

/* Encode @m from us and queue it for the merger to pass upstream. */
static void sub_post_msg(struct vox_node *n, const struct vox_msg *m, uint32_t request)
{
	struct item *it = item_new(ITEM_MSG, request);

	if (!it)
		return;
	it->type = m->type;
	it->src = n->id;
	it->len = vox_msg_size(m);
	it->payload = vox_malloc(it->len ? it->len : 1);
	if (!it->payload || vox_msg_encode(m, it->payload, it->len) < 0) {
		item_free(it);
		return;
	}
	sub_post(n, it);
}

static void sub_message(struct vox_node *n, const char *text)
{
	struct vox_msg m;

	node_text(n, &m, text, strlen(text));
	sub_post_msg(n, &m, 0);
}

static int sub_setup(struct vox_node *n, const struct work *w)
{
	vox_volume_free(n->slab);
	n->slab = w->z1 > w->z0 ? vox_volume_new(w->dx, w->dy, w->z1 - w->z0) : NULL;
	if (!n->slab)
		return w->z1 > w->z0 ? -errno : -EINVAL;
	n->sub_z0 = w->z0;
	n->sub_dz = w->dz;
	n->sub_below = w->below;
	n->sub_above = w->above;
	n->spans_stale = false;
	return 0;
}

static void sub_load(struct vox_node *n, const struct work *w)
{
	struct vox_volume *v = n->slab;
	char text[128];
	size_t sz;

	if (!v || w->z < n->sub_z0 || w->z >= n->sub_z0 + v->dz || w->dx != v->dx ||
	    w->dy != v->dy) {
		snprintf(text, sizeof(text), "load slice %u (%ux%u): not in this node's slab",
			 w->z, w->dx, w->dy);
		sub_message(n, text);
		return;
	}
	sz = (size_t)v->dx * v->dy;
	memcpy(v->src + (w->z - n->sub_z0) * sz, w->data, sz);
	memcpy(v->dst + (w->z - n->sub_z0) * sz, w->data, sz);
	n->spans_stale = true;
}

static void sub_send(struct vox_node *n, const struct work *w)
{
	struct vox_msg m = { .type = VOX_MSG_DATA_SLICE };
	struct vox_volume *v = n->slab;

	if (!v || w->z < n->sub_z0 || w->z >= n->sub_z0 + v->dz) {
		sub_message(n, "send slice: not in this node's slab");
		return;
	}
	m.u.slice = (struct vox_msg_slice){ w->request, w->z, v->dx, v->dy,
					    v->dst + (size_t)(w->z - n->sub_z0) * v->dx * v->dy };
	sub_post_msg(n, &m, w->request);
}

static void sub_render(struct vox_node *n, const struct work *w)
{
	struct item *it = item_new(ITEM_IMAGE, w->request);
	struct vox_err err = { 0 };
	int ret = -EINVAL;

	if (!it)
		return;
	if (n->slab && w->p.view.dz == n->sub_dz) {
		if (n->spans_stale) {
			vox_volume_dst_changed(n->slab);
			n->spans_stale = false;
		}
		it->img = vox_image_new(w->p.view.w, w->p.view.h, w->p.mode);
		ret = it->img ? vox_render_slab(&w->p, n->slab, n->sub_z0, n->sub_z0,
						n->sub_z0 + n->slab->dz, it->img, &err)
			      : -ENOMEM;
	} else {
		vox_err_set(&err, -EINVAL, "render before setup, or for a volume of depth %u",
			    w->p.view.dz);
	}
	if (ret) {
		char text[VOX_ERR_LEN + 32];
		snprintf(text, sizeof(text), "render: %s", err.msg);
		sub_message(n, text);
		vox_image_free(it->img);
		it->img = NULL;
		it->kind = ITEM_DONE;
		it->status = ret;
	}
	sub_post(n, it);
}

static void sub_histogram(struct vox_node *n, const struct work *w)
{
	struct item *it = item_new(ITEM_HIST, w->request);
	struct vox_err err = { 0 };
	int ret = -EINVAL;

	if (!it)
		return;
	if (n->slab)
		ret = vox_histogram_count(&it->hist, n->slab->dst, n->slab->dx, n->slab->dy,
					  n->sub_dz, n->sub_z0, n->sub_z0 + n->slab->dz, &w->voi,
					  w->threshold, &err);
	if (ret) {
		char text[VOX_ERR_LEN + 32];
		snprintf(text, sizeof(text), "histogram: %s", n->slab ? err.msg : "no setup yet");
		sub_message(n, text);
		it->kind = ITEM_DONE;
		it->status = ret;
	}
	sub_post(n, it);
}

/* Send global slice @z of our source set to node @dst as a halo slice. */
static void sub_send_halo(struct vox_node *n, uint32_t request, uint32_t z, uint16_t dst)
{
	struct vox_msg m = { .type = VOX_MSG_DATA_SLICE };
	struct vox_volume *v = n->slab;
	size_t sz = (size_t)v->dx * v->dy;

	m.u.slice = (struct vox_msg_slice){ request, z, v->dx, v->dy,
					    v->src + (size_t)(z - n->sub_z0) * sz };
	if (sub_post_to(n, &m, request, dst) == 0)
		n->st.halo_bytes_sent += sz;
}

/*
 * Take the halo slices of @request from the inbox into @buf, which holds
 * global slices [lo, hi): slice lo if @below, slice hi-1 if @above.
 * Halos of older requests are dropped.  Returns 0 or -ETIMEDOUT (@missing
 * says which slice is missing).
 */
static int sub_take_halos(struct vox_node *n, uint32_t request, uint8_t *buf, uint32_t lo,
			  uint32_t hi, bool below, bool above, uint32_t *missing)
{
	struct vox_volume *v = n->slab;
	size_t sz = (size_t)v->dx * v->dy;
	struct timespec t0, t;

	clock_gettime(CLOCK_MONOTONIC, &t0);
	while (below || above) {
		struct item *it;
		struct vox_msg m;
		long ms;

		clock_gettime(CLOCK_MONOTONIC, &t);
		ms = (t.tv_sec - t0.tv_sec) * 1000 + (t.tv_nsec - t0.tv_nsec) / 1000000;
		if (ms >= n->child_timeout_ms ||
		    vox_mailbox_peek(n->halo, 0, n->child_timeout_ms - (int)ms, (void **)&it) < 0) {
			*missing = below ? lo : hi - 1;
			return -ETIMEDOUT;
		}
		if (vox_msg_parse(it->type, it->payload, it->len, &m, NULL) == 0 &&
		    m.type == VOX_MSG_DATA_SLICE && m.u.slice.request == request &&
		    m.u.slice.dx == v->dx && m.u.slice.dy == v->dy) {
			if (below && m.u.slice.z == lo) {
				memcpy(buf, m.u.slice.data, sz);
				below = false;
			} else if (above && m.u.slice.z == hi - 1) {
				memcpy(buf + (size_t)(hi - 1 - lo) * sz, m.u.slice.data, sz);
				above = false;
			}
		}
		vox_mailbox_pop(n->halo, 0);
		item_free(it);
	}
	return 0;
}

/*
 * pe.filter: send our edge slices to the neighbours, lay out [halo below,
 * own source, halo above] and filter our slab into the destination set.
 */
static int sub_filter(struct vox_node *n, const struct work *w)
{
	const struct vox_msg_filter *f = &w->filter;
	struct vox_volume *v = n->slab;
	struct vox_err err = { 0 };
	char text[VOX_ERR_LEN + 32];
	uint32_t lo, hi, z1, missing = 0;
	bool below, above;
	size_t sz;
	uint8_t *buf;
	int ret;

	if (!v) {
		sub_message(n, "filter: no setup yet");
		return -EINVAL;
	}
	z1 = n->sub_z0 + v->dz;
	below = n->sub_z0 > 0;
	above = z1 < n->sub_dz;
	if (below && n->sub_below)
		sub_send_halo(n, w->request, n->sub_z0, n->sub_below);
	if (above && n->sub_above)
		sub_send_halo(n, w->request, z1 - 1, n->sub_above);
	lo = n->sub_z0 - (below ? VOX_FILTER_HALO : 0);
	hi = z1 + (above ? VOX_FILTER_HALO : 0);
	sz = (size_t)v->dx * v->dy;
	buf = vox_malloc((hi - lo) * sz);
	if (!buf) {
		sub_message(n, "filter: out of memory");
		return -ENOMEM;
	}
	memcpy(buf + (n->sub_z0 - lo) * sz, v->src, v->dz * sz);
	ret = sub_take_halos(n, w->request, buf, lo, hi, below, above, &missing);
	if (ret)
		vox_err_set(&err, ret, "no halo slice %u from its node within %d ms", missing,
			    n->child_timeout_ms);
	else
		ret = vox_filter_slab_voi(&f->p, v->dx, v->dy, n->sub_dz, buf, lo, hi, n->sub_z0, z1,
					  &w->voi, v->dst, &err);
	vox_free(buf);
	vox_volume_dst_changed(v);
	n->spans_stale = false;
	if (ret) {
		snprintf(text, sizeof(text), "filter: %s", err.msg);
		sub_message(n, text);
	}
	return ret;
}

/* pe.grey.transform: per voxel, so no halo. */
static int sub_grey(struct vox_node *n, const struct work *w)
{
	struct vox_volume *v = n->slab;
	struct vox_err err = { 0 };
	char text[VOX_ERR_LEN + 32];
	int ret;

	if (!v) {
		sub_message(n, "grey transform: no setup yet");
		return -EINVAL;
	}
	ret = vox_histogram_transform_slab(v->src, v->dst, v->dx, v->dy, n->sub_dz, n->sub_z0,
					   n->sub_z0 + v->dz, &w->voi, w->table, &err);
	vox_volume_dst_changed(v);
	n->spans_stale = false;
	if (ret) {
		snprintf(text, sizeof(text), "grey transform: %s", err.msg);
		sub_message(n, text);
	}
	return ret;
}

static void *subprocessor_main(void *arg)
{
	struct vox_node *n = arg;

	node_pin(n);
	for (;;) {
		struct work *w;
		struct item *done;
		int status = 0;

		if (vox_mailbox_peek(n->work, 0, -1, (void **)&w) < 0)
			break;
		vox_mailbox_pop(n->work, 0);
		switch (w->kind) {
		case WORK_SETUP:
			status = sub_setup(n, w);
			break;
		case WORK_LOAD:
			sub_load(n, w);
			break;
		case WORK_SEND:
			sub_send(n, w);
			break;
		case WORK_RELOAD:
		case WORK_RESULT:
			if (!n->slab) {
				status = -EINVAL;
			} else if (w->kind == WORK_RELOAD) {
				vox_volume_reload_orig(n->slab);
				n->spans_stale = false;
			} else {
				vox_volume_result_as_orig(n->slab);
			}
			break;
		case WORK_RENDER:
			sub_render(n, w);
			break;
		case WORK_HIST:
			sub_histogram(n, w);
			break;
		case WORK_FILTER:
			status = sub_filter(n, w);
			break;
		case WORK_GREY:
			status = sub_grey(n, w);
			break;
		case WORK_QUIT:
			work_free(w);
			node_thread_done(n, 1);
			sub_post(n, item_new(ITEM_QUIT, 0));
			return NULL;
		}
		if (w->kind == WORK_SETUP || w->kind == WORK_RELOAD || w->kind == WORK_RESULT ||
		    w->kind == WORK_FILTER || w->kind == WORK_GREY) {
			done = item_new(ITEM_DONE, w->request);
			if (done)
				done->status = status;
			sub_post(n, done);
		}
		work_free(w);
	}
	node_thread_done(n, 1);
	return NULL;
}

/* ---- the distributor --------------------------------------------------- */

static int dist_work(struct vox_node *n, struct work *w)
{
	if (vox_mailbox_put(n->work, 0, w) < 0) {
		work_free(w);
		return -EPIPE;
	}
	return 0;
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
	if (vox_mailbox_put(n->merge, SRC_JOBS, j) < 0)
		vox_free(j);
}

/* Forward the object as received to every child (commands travel down unchanged). */
static void dist_forward_all(struct vox_node *n, const struct vox_link_msg *raw)
{
	for (unsigned k = 0; k < n->nchild; k++) {
		struct vox_link_msg out = *raw;
		if (!n->child[k].lost)
			vox_link_send(n->child[k].link, &out, -1);
	}
}

/* The child whose subtree holds slice @z, or -1. */
static int dist_child_for(const struct vox_node *n, uint32_t z)
{
	for (unsigned k = 0; k < n->nchild; k++)
		if (z >= n->child[k].lo && z < n->child[k].hi)
			return (int)k;
	return -1;
}

static int setup_find(const struct vox_msg_setup *s, uint16_t id)
{
	for (unsigned i = 0; i < s->count; i++)
		if (s->nodes[i].node == id)
			return (int)i;
	return -1;
}

/* True if node @i of the table has @ancestor on its chain of parents (or is it). */
static bool setup_below(const struct vox_msg_setup *s, int i, uint16_t ancestor)
{
	for (unsigned hops = 0; i >= 0 && hops <= s->count; hops++) {
		if (s->nodes[i].node == ancestor)
			return true;
		if (s->nodes[i].parent == VOX_NODE_ROOT)
			return false;
		i = setup_find(s, s->nodes[i].parent);
	}
	return false;
}

/* Hops from node @i up to @ancestor (which must be on its chain). */
static unsigned setup_depth_below(const struct vox_msg_setup *s, int i, uint16_t ancestor)
{
	unsigned hops = 0;

	while (i >= 0 && s->nodes[i].node != ancestor && hops <= s->count) {
		i = setup_find(s, s->nodes[i].parent);
		hops++;
	}
	return hops;
}

/* The node of the table holding slice @z, 0 if none. */
static uint16_t setup_holder(const struct vox_msg_setup *s, uint32_t z)
{
	for (unsigned i = 0; i < s->count; i++)
		if (z >= s->nodes[i].z0 && z < s->nodes[i].z1)
			return s->nodes[i].node;
	return 0;
}

/*
 * Learn our slab, our halo neighbours, and each child's subtree (its slice
 * range and its node ids) from the setup's node table.
 */
static int dist_setup(struct vox_node *n, const struct vox_msg_setup *s, uint16_t *below,
		      uint16_t *above)
{
	int self = setup_find(s, n->id);

	*below = *above = 0;
	if (self < 0)
		return -ENOENT;
	n->dx = s->dx;
	n->dy = s->dy;
	n->dz = s->dz;
	n->z0 = s->nodes[self].z0;
	n->z1 = s->nodes[self].z1;
	n->have_setup = true;
	if (n->z0 > 0)
		*below = setup_holder(s, n->z0 - 1);
	if (n->z1 < n->dz)
		*above = setup_holder(s, n->z1);
	for (unsigned k = 0; k < n->nchild; k++) {
		struct child *c = &n->child[k];
		unsigned height = 0;

		c->lo = UINT32_MAX;
		c->hi = 0;
		memset(c->holds, 0, sizeof(c->holds));
		for (unsigned i = 0; i < s->count; i++) {
			if (!setup_below(s, (int)i, c->id))
				continue;
			if (s->nodes[i].node <= VOX_NODES_MAX)
				c->holds[s->nodes[i].node] = true;
			c->lo = s->nodes[i].z0 < c->lo ? s->nodes[i].z0 : c->lo;
			c->hi = s->nodes[i].z1 > c->hi ? s->nodes[i].z1 : c->hi;
			unsigned d = setup_depth_below(s, (int)i, c->id);
			height = d > height ? d : height;
		}
		if (c->lo >= c->hi)
			c->lo = c->hi = 0;
		/*
		 * A child waits for its own children before it can answer, so it
		 * gets (height + 1) timeouts: the parent of a silent node notices
		 * first and says which node it was.
		 */
		c->timeout_ms = n->child_timeout_ms * (int)(height + 1);
	}
	return 0;
}

static struct work *work_new(enum work_kind kind, uint32_t request)
{
	struct work *w = vox_calloc(1, sizeof(*w));

	if (w) {
		w->kind = kind;
		w->request = request;
	}
	return w;
}

/* Handle one command from upstream; returns 1 after quit. */
static int dist_command(struct vox_node *n, const struct vox_link_msg *raw,
			const struct vox_msg *m)
{
	struct work *w;
	int k;

	switch (m->type) {
	case VOX_MSG_SETUP: {
		uint16_t below, above;
		int ret = dist_setup(n, &m->u.setup, &below, &above);
		dist_forward_all(n, raw);
		w = work_new(WORK_SETUP, m->u.setup.request);
		if (!w)
			return 0;
		w->dx = n->dx;
		w->dy = n->dy;
		w->dz = n->dz;
		w->z0 = n->z0;
		w->z1 = n->z1;
		w->below = below;
		w->above = above;
		if (ret) {
			node_say(n, "setup names no node %u", n->id);
			w->z0 = w->z1 = 0; /* the subprocessor answers -EINVAL */
		}
		dist_job(n, JOB_DONE, m->u.setup.request, NULL);
		dist_work(n, w);
		return 0;
	}
	case VOX_MSG_PE_LOAD_SLICE:
	case VOX_MSG_PE_SEND_SLICE: {
		uint32_t z = m->type == VOX_MSG_PE_LOAD_SLICE ? m->u.slice.z : m->u.request.arg;
		if (n->have_setup && (z < n->z0 || z >= n->z1)) {
			k = dist_child_for(n, z);
			if (k < 0 || n->child[k].lost) {
				node_say(n, "slice %u: no node below holds it", z);
				return 0;
			}
			struct vox_link_msg out = *raw;
			vox_link_send(n->child[k].link, &out, -1);
			return 0;
		}
		if (m->type == VOX_MSG_PE_SEND_SLICE) {
			w = work_new(WORK_SEND, m->u.request.request);
			if (w)
				w->z = z;
			dist_work(n, w);
			return 0;
		}
		w = work_new(WORK_LOAD, m->u.slice.request);
		if (!w)
			return 0;
		w->z = z;
		w->dx = m->u.slice.dx;
		w->dy = m->u.slice.dy;
		w->data = vox_malloc((size_t)w->dx * w->dy);
		if (!w->data) {
			work_free(w);
			node_say(n, "load slice %u: out of memory", z);
			return 0;
		}
		memcpy(w->data, m->u.slice.data, (size_t)w->dx * w->dy);
		dist_work(n, w);
		return 0;
	}
	case VOX_MSG_PE_RELOAD_ORIG:
	case VOX_MSG_PE_RESULT_AS_ORIG:
		dist_forward_all(n, raw);
		dist_job(n, JOB_DONE, m->u.request.request, NULL);
		dist_work(n, work_new(m->type == VOX_MSG_PE_RELOAD_ORIG ? WORK_RELOAD : WORK_RESULT,
				      m->u.request.request));
		return 0;
	case VOX_MSG_PE_RENDER:
		dist_forward_all(n, raw);
		w = work_new(WORK_RENDER, m->u.render.request);
		if (!w)
			return 0;
		w->p = m->u.render.p;
		dist_job(n, JOB_RENDER, w->request, &w->p.view);
		dist_work(n, w);
		return 0;
	case VOX_MSG_PE_HISTOGRAM:
		dist_forward_all(n, raw);
		w = work_new(WORK_HIST, m->u.histreq.request);
		if (!w)
			return 0;
		w->voi = m->u.histreq.voi;
		w->threshold = m->u.histreq.threshold;
		dist_job(n, JOB_HIST, w->request, NULL);
		dist_work(n, w);
		return 0;
	case VOX_MSG_PE_FILTER:
	case VOX_MSG_PE_GREY_TRANSFORM: {
		bool filter = m->type == VOX_MSG_PE_FILTER;
		uint32_t request = filter ? m->u.filter.request : m->u.grey.request;

		dist_forward_all(n, raw);
		w = work_new(filter ? WORK_FILTER : WORK_GREY, request);
		if (w && filter) {
			w->filter = m->u.filter;
			w->voi = m->u.filter.voi;
		} else if (w) {
			w->voi = m->u.grey.voi;
			memcpy(w->table, m->u.grey.table, sizeof(w->table));
		}
		dist_job(n, JOB_DONE, request, NULL);
		dist_work(n, w);
		return 0;
	}
	case VOX_MSG_QUIT:
		dist_forward_all(n, raw);
		dist_job(n, JOB_QUIT, 0, NULL);
		dist_work(n, work_new(WORK_QUIT, 0));
		return 1;
	default:
		node_say(n, "unexpected %s from upstream, ignored", vox_msg_name(m->type));
		return 0;
	}
}

/* An object from upstream for another node (a halo slice): on down its subtree. */
static void dist_route(struct vox_node *n, const struct vox_link_msg *raw)
{
	int k = node_route(n, raw->dst);

	if (k >= 0) {
		vox_link_forward(n->child[k].link, raw, -1);
		return;
	}
	node_say(n, "%s for node %u: not in this subtree, dropped", vox_msg_name(raw->type),
		 raw->dst);
}

static void *distributor_main(void *arg)
{
	struct vox_node *n = arg;
	struct vox_link_msg raw;
	struct vox_msg m;

	node_pin(n);
	for (;;) {
		int rc = vox_link_recv_msg(n->up, &raw, &m, NODE_POLL_MS);

		if (rc == -ETIMEDOUT) {
			if (n->stop)
				break;
			continue;
		}
		if (rc < 0) {
			/* the root or our parent is gone: stop the subtree as if it said quit */
			struct vox_msg q = { .type = VOX_MSG_QUIT };
			for (unsigned k = 0; k < n->nchild; k++)
				if (!n->child[k].lost)
					vox_link_send_msg(n->child[k].link, VOX_NODE_BROADCAST, &q, 1000);
			n->result = rc;
			dist_job(n, JOB_QUIT, 0, NULL);
			dist_work(n, work_new(WORK_QUIT, 0));
			break;
		}
		if (raw.dst != VOX_NODE_BROADCAST && raw.dst != n->id) {
			dist_route(n, &raw);
			continue;
		}
		if (m.type == VOX_MSG_DATA_SLICE) {
			/* a halo slice from the neighbour above us, addressed to us */
			node_deliver(n, raw.type, raw.src, raw.payload, raw.len);
			continue;
		}
		if (dist_command(n, &raw, &m))
			break;
	}
	node_thread_done(n, 0);
	return NULL;
}

/* ---- child readers ------------------------------------------------------ */

struct reader_arg {
	struct vox_node *n;
	unsigned k;
};

static void *reader_main(void *arg)
{
	struct vox_node *n = ((struct reader_arg *)arg)->n;
	unsigned k = ((struct reader_arg *)arg)->k;
	struct child *c = &n->child[k];
	struct vox_link_msg raw;

	vox_free(arg);
	node_pin(n);
	for (;;) {
		int rc = vox_link_recv(c->link, &raw, NODE_POLL_MS);
		struct item *it;

		if (rc == -ETIMEDOUT) {
			if (n->stop)
				break;
			continue;
		}
		if (rc < 0) {
			it = item_new(ITEM_LOST, 0);
			if (it)
				it->status = rc;
			if (!it || vox_mailbox_put(n->merge, SRC_CHILD0 + k, it) < 0)
				item_free(it);
			break;
		}
		it = item_new(raw.type == VOX_MSG_QUIT ? ITEM_QUIT : ITEM_MSG, 0);
		if (!it)
			break;
		it->type = raw.type;
		it->src = raw.src;
		it->dst = raw.dst;
		it->len = raw.len;
		it->payload = vox_malloc(raw.len ? raw.len : 1);
		if (!it->payload) {
			item_free(it);
			break;
		}
		memcpy(it->payload, raw.payload, raw.len);
		if (vox_mailbox_put(n->merge, SRC_CHILD0 + k, it) < 0) {
			item_free(it);
			break;
		}
		if (raw.type == VOX_MSG_QUIT)
			break;
	}
	node_thread_done(n, 3 + k);
	return NULL;
}

/* ---- the merger --------------------------------------------------------- */

static bool item_passes(const struct item *it)
{
	return it->kind == ITEM_MSG &&
	       (it->type == VOX_MSG_MESSAGE || it->type == VOX_MSG_MERGE_LOST ||
		it->type == VOX_MSG_DATA_SLICE || it->type == VOX_MSG_DATA_IMAGE);
}

/* Forward every pass-through item at the head of any source but the jobs. */
static void merge_pass(struct vox_node *n)
{
	for (unsigned s = SRC_OWN; s < SRC_CHILD0 + n->nchild; s++) {
		struct item *it;
		while (vox_mailbox_peek(n->merge, s, 0, (void **)&it) == 0 && item_passes(it)) {
			node_forward(n, it);
			vox_mailbox_pop(n->merge, s);
			item_free(it);
		}
	}
}

/*
 * Wait up to @timeout_ms for an item at @src, or at any other source that
 * is empty now or has something to pass on at its head.  Sources whose
 * head waits for a later job are left out, so an idle merger does not spin.
 */
static void merge_wait(struct vox_node *n, unsigned src, int timeout_ms)
{
	unsigned mask = 1u << src;
	struct item *it;

	for (unsigned s = SRC_OWN; s < SRC_CHILD0 + n->nchild; s++)
		if (vox_mailbox_peek(n->merge, s, 0, (void **)&it) == -ETIMEDOUT || item_passes(it))
			mask |= 1u << s;
	vox_mailbox_wait_any(n->merge, mask, timeout_ms);
}

/*
 * Peek at the head of @src like vox_mailbox_peek, but keep passing items
 * on from every other source meanwhile: a halo slice that another node's
 * result waits for may sit at the head of any FIFO, so no wait of the
 * merger may stop routing.
 */
static int merge_peek(struct vox_node *n, unsigned src, int timeout_ms, struct item **it)
{
	struct timespec t0, t;

	clock_gettime(CLOCK_MONOTONIC, &t0);
	for (;;) {
		long ms = 0;
		int rc = vox_mailbox_peek(n->merge, src, 0, (void **)it);

		if (rc != -ETIMEDOUT)
			return rc;
		merge_pass(n);
		if (timeout_ms >= 0) {
			clock_gettime(CLOCK_MONOTONIC, &t);
			ms = (t.tv_sec - t0.tv_sec) * 1000 + (t.tv_nsec - t0.tv_nsec) / 1000000;
			if (ms >= timeout_ms)
				return -ETIMEDOUT;
		}
		merge_wait(n, src, timeout_ms < 0 || timeout_ms - ms > MERGE_IDLE_MS
					   ? MERGE_IDLE_MS : (int)(timeout_ms - ms));
	}
}

static void merge_lose(struct vox_node *n, unsigned k, int error)
{
	struct child *c = &n->child[k];
	struct vox_msg m = { .type = VOX_MSG_MERGE_LOST };

	if (c->lost)
		return;
	c->lost = true;
	m.u.lost = (struct vox_msg_lost){ c->id, c->lo, c->hi, error };
	node_send(n, &m);
}

/* Request id of a child's result item, or false if it is not a result. */
static bool item_request(const struct item *it, uint32_t *request, struct vox_msg *m)
{
	return it->kind == ITEM_MSG && vox_msg_parse(it->type, it->payload, it->len, m, NULL) == 0 &&
	       vox_msg_reply_request(m, request);
}

/*
 * The next result for @request from child @k: pass-through items are
 * forwarded, older results dropped.  Returns the item (still queued: pop
 * it after use) with @m parsed, or NULL if the child is lost.
 */
static struct item *merge_take_child(struct vox_node *n, unsigned k, uint32_t request,
				     struct vox_msg *m)
{
	struct child *c = &n->child[k];
	unsigned src = SRC_CHILD0 + k;

	while (!c->lost) {
		struct item *it;
		uint32_t req;
		int rc = merge_peek(n, src, c->timeout_ms, &it);

		if (rc == -ETIMEDOUT) {
			merge_lose(n, k, -ETIMEDOUT);
			break;
		}
		if (rc < 0)
			break;
		if (it->kind == ITEM_LOST) {
			merge_lose(n, k, it->status);
			break;
		}
		if (item_passes(it)) {
			node_forward(n, it);
		} else if (item_request(it, &req, m) && req == request) {
			return it;
		} else if (it->kind == ITEM_QUIT) {
			merge_lose(n, k, -ECANCELED);
			break;
		}
		/* forwarded, stale or unexpected: drop and look at the next */
		vox_mailbox_pop(n->merge, src);
		item_free(it);
	}
	return NULL;
}

/* Our own result for @request (the subprocessor answers every job in order). */
static struct item *merge_take_own(struct vox_node *n, uint32_t request)
{
	for (;;) {
		struct item *it;

		if (merge_peek(n, SRC_OWN, -1, &it) < 0)
			return NULL;
		if (item_passes(it)) {
			node_forward(n, it);
		} else if (it->kind != ITEM_MSG && it->kind != ITEM_QUIT && it->request == request) {
			return it;
		} else if (it->kind == ITEM_QUIT) {
			return NULL;
		}
		vox_mailbox_pop(n->merge, SRC_OWN);
		item_free(it);
	}
}

static void merge_drop_head(struct vox_node *n, unsigned src)
{
	struct item *it;

	if (vox_mailbox_peek(n->merge, src, 0, (void **)&it) == 0) {
		vox_mailbox_pop(n->merge, src);
		item_free(it);
	}
}

/* Rows per band: the same on every node, so each knows how many bands to expect. */
static uint32_t band_rows(uint32_t w, uint32_t h, enum vox_mode mode)
{
	size_t rows = VOX_NODE_BAND_BYTES / ((size_t)w * vox_image_pixel_bytes(mode));

	if (rows == 0)
		rows = 1;
	return rows > h ? h : (uint32_t)rows;
}

/*
 * After a failed render, take what child @k still sends for @request:
 * @left bands, or one merge.done if it failed too.
 */
static void merge_drain(struct vox_node *n, unsigned k, uint32_t request, uint32_t left)
{
	struct vox_msg m;

	while (left > 0 && merge_take_child(n, k, request, &m)) {
		merge_drop_head(n, SRC_CHILD0 + k);
		if (m.type != VOX_MSG_MERGE_IMAGE)
			break;
		left--;
	}
}

static void merge_render(struct vox_node *n, const struct job *j)
{
	struct item *own = merge_take_own(n, j->request);
	const uint32_t w = j->view.w, h = j->view.h;
	uint32_t rows, nbands, taken[VOX_NODE_CHILDREN_MAX] = { 0 };
	uint32_t own_z0 = 0, own_z1 = 0;
	struct vox_image *img = NULL;
	struct vox_msg m;
	int status = 0;
	enum vox_mode mode = own && own->img ? own->img->mode : VOX_MODE_VIEW;

	if (!own || own->kind != ITEM_IMAGE) {
		status = own && own->status ? own->status : -EPIPE;
		goto fail;
	}
	img = own->img;
	own_z0 = img->z0;
	own_z1 = img->z1;
	for (unsigned k = 0; k < n->nchild; k++) {
		struct child *c = &n->child[k];
		if (c->img && (c->img->w != w || c->img->h != h || c->img->mode != mode)) {
			vox_image_free(c->img);
			c->img = NULL;
		}
		if (!c->img)
			c->img = vox_image_new(w, h, mode);
		if (!c->img) {
			status = -ENOMEM;
			goto fail;
		}
	}
	rows = band_rows(w, h, mode);
	for (uint32_t row0 = 0; row0 < h; row0 += rows) {
		uint32_t nrows = row0 + rows <= h ? rows : h - row0;

		img->z0 = own_z0;
		img->z1 = own_z1;
		for (unsigned k = 0; k < n->nchild; k++) {
			struct child *c = &n->child[k];
			struct item *it = merge_take_child(n, k, j->request, &m);
			int rc;

			if (!it) {
				status = -ECONNRESET;
				goto fail;
			}
			taken[k]++;
			if (m.type != VOX_MSG_MERGE_IMAGE) {
				/* the child failed this job: its merge.done is its whole answer */
				status = m.type == VOX_MSG_MERGE_DONE && m.u.done.status
						 ? m.u.done.status : -EPROTO;
				merge_drop_head(n, SRC_CHILD0 + k);
				taken[k] = UINT32_MAX;
				goto fail;
			}
			rc = m.u.image.row0 == row0 && m.u.image.nrows == nrows
				     ? vox_msg_image_apply(&m.u.image, c->img, NULL) : -EPROTO;
			if (!rc)
				rc = vox_image_combine_rows(img, c->img, &j->view, row0, nrows, NULL);
			merge_drop_head(n, SRC_CHILD0 + k);
			if (rc) {
				node_say(n, "band %u..%u from node %u does not fit", row0,
					 row0 + nrows, c->id);
				status = rc;
				goto fail;
			}
		}
		for (unsigned k = 0; k < n->nchild; k++) {
			unsigned hw = vox_mailbox_high_water(n->merge, SRC_CHILD0 + k);
			if (hw > n->st.bands_buffered_max)
				n->st.bands_buffered_max = hw;
		}
		vox_msg_image_from(&m, j->request, img, &j->view, row0, nrows);
		if (node_send(n, &m) == 0)
			n->st.bands_sent++;
	}
	merge_drop_head(n, SRC_OWN);
	return;

fail:
	if (own)
		merge_drop_head(n, SRC_OWN);
	nbands = (h + band_rows(w, h, mode) - 1) / band_rows(w, h, mode);
	for (unsigned k = 0; k < n->nchild; k++)
		if (!n->child[k].lost && taken[k] != UINT32_MAX)
			merge_drain(n, k, j->request, nbands - taken[k]);
	node_send_done(n, j->request, status ? status : -EIO, 0);
}

static void merge_histogram(struct vox_node *n, const struct job *j)
{
	struct item *own = merge_take_own(n, j->request);
	struct vox_msg m, out = { .type = VOX_MSG_MERGE_HISTOGRAM };
	int status = 0;

	if (!own || own->kind != ITEM_HIST) {
		status = own ? own->status : -EPIPE;
	} else {
		memcpy(out.u.histogram.bins, own->hist.bin, sizeof(out.u.histogram.bins));
	}
	if (own)
		merge_drop_head(n, SRC_OWN);
	for (unsigned k = 0; k < n->nchild; k++) {
		struct item *it = merge_take_child(n, k, j->request, &m);
		if (!it) {
			status = status ? status : -ECONNRESET;
			continue;
		}
		if (m.type == VOX_MSG_MERGE_HISTOGRAM) {
			for (unsigned b = 0; b < VOX_HIST_BINS; b++)
				out.u.histogram.bins[b] += m.u.histogram.bins[b];
		} else if (!status) {
			status = m.type == VOX_MSG_MERGE_DONE && m.u.done.status ? m.u.done.status
										 : -EPROTO;
		}
		merge_drop_head(n, SRC_CHILD0 + k);
	}
	if (status) {
		node_send_done(n, j->request, status, 0);
		return;
	}
	out.u.histogram.request = j->request;
	node_send(n, &out);
}

static void merge_done(struct vox_node *n, const struct job *j)
{
	struct item *own = merge_take_own(n, j->request);
	int status = own ? own->status : -EPIPE;
	uint32_t nodes = own && !own->status ? 1 : 0;
	struct vox_msg m;

	if (own)
		merge_drop_head(n, SRC_OWN);
	for (unsigned k = 0; k < n->nchild; k++) {
		struct item *it = merge_take_child(n, k, j->request, &m);
		if (!it) {
			status = status ? status : -ECONNRESET;
			continue;
		}
		if (m.type == VOX_MSG_MERGE_DONE) {
			nodes += m.u.done.nodes;
			if (!status)
				status = m.u.done.status;
		} else if (!status) {
			status = -EPROTO;
		}
		merge_drop_head(n, SRC_CHILD0 + k);
	}
	node_send_done(n, j->request, status, nodes);
}

/* Quit: the subprocessor has stopped and every live child has echoed quit. */
static void merge_quit(struct vox_node *n)
{
	struct item *it;

	while (vox_mailbox_peek(n->merge, SRC_OWN, -1, (void **)&it) == 0) {
		bool quit = it->kind == ITEM_QUIT;
		if (item_passes(it))
			node_forward(n, it);
		vox_mailbox_pop(n->merge, SRC_OWN);
		item_free(it);
		if (quit)
			break;
	}
	for (unsigned k = 0; k < n->nchild; k++) {
		struct child *c = &n->child[k];
		while (!c->lost &&
		       vox_mailbox_peek(n->merge, SRC_CHILD0 + k, c->timeout_ms, (void **)&it) == 0) {
			bool quit = it->kind == ITEM_QUIT, lost = it->kind == ITEM_LOST;
			if (item_passes(it))
				node_forward(n, it);
			vox_mailbox_pop(n->merge, SRC_CHILD0 + k);
			item_free(it);
			if (lost)
				merge_lose(n, k, -ESHUTDOWN);
			if (quit || lost)
				break;
		}
	}
	struct vox_msg q = { .type = VOX_MSG_QUIT };
	q.u.request = (struct vox_msg_request){ 0, n->id };
	node_send(n, &q);
}

static void *merger_main(void *arg)
{
	struct vox_node *n = arg;

	node_pin(n);
	for (;;) {
		struct job *j;
		int rc;

		/* between jobs, messages and slice data still pass as they come */
		merge_pass(n);
		rc = vox_mailbox_peek(n->merge, SRC_JOBS, 0, (void **)&j);
		if (rc == -ETIMEDOUT) {
			merge_wait(n, SRC_JOBS, MERGE_IDLE_MS);
			continue;
		}
		if (rc < 0)
			break;
		vox_mailbox_pop(n->merge, SRC_JOBS);
		switch (j->kind) {
		case JOB_RENDER:
			merge_render(n, j);
			break;
		case JOB_HIST:
			merge_histogram(n, j);
			break;
		case JOB_DONE:
			merge_done(n, j);
			break;
		case JOB_QUIT:
			merge_quit(n);
			vox_free(j);
			goto out;
		}
		vox_free(j);
	}
out:
	n->stop = 1;
	node_thread_done(n, 2);
	return NULL;
}

/* ---- start and join ----------------------------------------------------- */

static void *startup_main(void *arg);

struct vox_node *vox_node_start(const struct vox_node_cfg *cfg, struct vox_err *err)
{
	struct vox_node *n = vox_calloc(1, sizeof(*n));
	unsigned k;

	if (!n) {
		vox_link_free(cfg->up);
		for (k = 0; k < VOX_NODE_CHILDREN_MAX; k++)
			vox_link_free(cfg->down[k]);
		vox_err_set(err, -ENOMEM, "node %u: out of memory", cfg->id);
		errno = ENOMEM;
		return NULL;
	}
	n->id = cfg->id;
	n->up = cfg->up;
	n->pin_cpu = cfg->pin_cpu;
	n->child_timeout_ms = cfg->child_timeout_ms > 0 ? cfg->child_timeout_ms : 10000;
	for (k = 0; k < VOX_NODE_CHILDREN_MAX; k++) {
		if (!cfg->down[k])
			continue;
		n->child[n->nchild].timeout_ms = n->child_timeout_ms;
		n->child[n->nchild++].link = cfg->down[k];
	}
	n->work = vox_mailbox_new(1, NODE_WORK_QUEUED);
	n->merge = vox_mailbox_new(SRC_CHILD0 + n->nchild, VOX_NODE_BANDS_QUEUED);
	n->halo = vox_mailbox_new(1, HALO_QUEUED);
	if (!n->up || !n->work || !n->merge || !n->halo ||
	    pthread_create(&n->distributor, NULL, startup_main, n)) {
		vox_err_set(err, -ENOMEM, "node %u: cannot start", n->id);
		vox_mailbox_free(n->work, NULL);
		vox_mailbox_free(n->merge, NULL);
		vox_mailbox_free(n->halo, NULL);
		vox_link_free(n->up);
		for (k = 0; k < n->nchild; k++)
			vox_link_free(n->child[k].link);
		vox_free(n);
		errno = ENOMEM;
		return NULL;
	}
	n->started[0] = true;
	return n;
}

/*
 * The distributor's thread first says hello upstream, then downstream (in
 * that order, so a chain of nodes started in any order cannot deadlock:
 * every hello is sent before its answer is awaited), starts the other
 * loops, then becomes the distributor.
 */
static void *startup_main(void *arg)
{
	struct vox_node *n = arg;
	struct vox_msg_hello peer;
	unsigned k;

	n->have_clk[0] = !pthread_getcpuclockid(pthread_self(), &n->clk[0]);
	if (vox_link_hello(n->up, VOX_ROLE_NODE, -1, &peer, NULL)) {
		n->result = -EPROTO;
		n->stop = 1;
		return NULL;
	}
	for (k = 0; k < n->nchild; k++) {
		if (vox_link_hello(n->child[k].link, VOX_ROLE_NODE, -1, &peer, NULL)) {
			n->child[k].lost = true;
			continue;
		}
		n->child[k].id = peer.node;
	}
	for (k = 0; k < n->nchild; k++) {
		struct reader_arg *ra = vox_malloc(sizeof(*ra));
		if (!ra)
			continue;
		*ra = (struct reader_arg){ n, k };
		if (pthread_create(&n->child[k].reader, NULL, reader_main, ra) == 0) {
			n->child[k].reader_started = true;
			n->have_clk[3 + k] = !pthread_getcpuclockid(n->child[k].reader, &n->clk[3 + k]);
		} else {
			vox_free(ra);
		}
	}
	if (pthread_create(&n->subprocessor, NULL, subprocessor_main, n) == 0) {
		n->started[1] = true;
		n->have_clk[1] = !pthread_getcpuclockid(n->subprocessor, &n->clk[1]);
	}
	if (pthread_create(&n->merger, NULL, merger_main, n) == 0) {
		n->started[2] = true;
		n->have_clk[2] = !pthread_getcpuclockid(n->merger, &n->clk[2]);
	}
	if (!n->started[1] || !n->started[2]) {
		n->result = -ENOMEM;
		n->stop = 1;
		vox_mailbox_close(n->work);
		vox_mailbox_close(n->merge);
		vox_mailbox_close(n->halo);
		return NULL;
	}
	return distributor_main(n);
}

void vox_node_stats(struct vox_node *n, struct vox_node_stats *st)
{
	uint64_t t[3 + VOX_NODE_CHILDREN_MAX];

	for (unsigned i = 0; i < 3 + VOX_NODE_CHILDREN_MAX; i++) {
		uint64_t live = clock_ns(n->have_clk[i], n->clk[i]);
		t[i] = live ? live : n->cpu_ns_done[i];
	}
	*st = n->st;
	st->cpu_ns_link = t[0];
	st->cpu_ns_compute = t[1];
	st->cpu_ns_merge = t[2] + t[3] + t[4];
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
	n->stop = 1;
	vox_mailbox_close(n->merge);
	vox_mailbox_close(n->work);
	vox_mailbox_close(n->halo);
	for (unsigned k = 0; k < n->nchild; k++)
		if (n->child[k].reader_started)
			pthread_join(n->child[k].reader, NULL);
	if (st)
		vox_node_stats(n, st);
	ret = n->result;
	{
		struct job *j;
		while (vox_mailbox_peek(n->merge, SRC_JOBS, 0, (void **)&j) == 0) {
			vox_mailbox_pop(n->merge, SRC_JOBS);
			vox_free(j);
		}
	}
	vox_mailbox_free(n->work, work_free);
	vox_mailbox_free(n->merge, item_free);
	vox_mailbox_free(n->halo, item_free);
	vox_link_free(n->up);
	for (unsigned k = 0; k < n->nchild; k++) {
		vox_link_free(n->child[k].link);
		vox_image_free(n->child[k].img);
	}
	vox_volume_free(n->slab);
	vox_free(n);
	return ret;
}
