/*
 * node_internal.h - what the loops of one node instance (node.h) share:
 * private to node.c (lifecycle, routing, sending, child readers),
 * distributor.c, subprocessor.c and merger.c.
 *
 * Ownership between the loops: the distributor alone writes the setup's
 * slab and routing fields (the topology under route_lock, since the merger
 * routes too); the subprocessor alone touches the slab volume; the merger
 * alone touches the children's band images.  Everything read by more than
 * one thread without a lock is _Atomic.  Items cross between threads only
 * through the mailboxes, which own them while queued.
 */
#ifndef VOX_NODE_INTERNAL_H
#define VOX_NODE_INTERNAL_H

#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>
#include <time.h>

#include "common/geometry.h"
#include "common/topology.h"
#include "common/volume.h"
#include "histogram.h"
#include "link/frame.h"
#include "link/message.h"
#include "compose.h"
#include "mailbox.h"
#include "node.h"

_Static_assert(VOX_NODE_CHILDREN_MAX == VOX_TOPO_CHILDREN_MAX, "children per node");
_Static_assert(VOX_NODES_MAX == VOX_TOPO_NODES_MAX, "nodes per cluster");
_Static_assert(VOX_NODE_ROOT == VOX_TOPO_WIRE_ROOT, "the root's wire id");

#define NODE_WORK_QUEUED 64                 /* work items queued for the subprocessor */
#define NODE_JOBS_QUEUED NODE_WORK_QUEUED   /* every job comes with one work item */
#define NODE_OWN_QUEUED  4                  /* own results and messages not yet taken */
#define NODE_POLL_MS     200    /* how often blocked loops look at the stop flag */
#define MERGE_IDLE_MS    20     /* an idle merger's look at pass-through items */
#define HALO_QUEUED      8      /* halo slices a subprocessor holds before it takes them */

/*
 * Mailbox sources of the merger, each with its own bound: the jobs, own
 * results, one per child, and on a mesh the end of each exchange
 * (node_src_mesh).
 */
enum { SRC_JOBS = 0, SRC_OWN = 1, SRC_CHILD0 = 2 };

/* Threads, for their CPU clocks: the three loops, then one reader per child. */
enum { NODE_T_DIST, NODE_T_SUB, NODE_T_MERGE, NODE_T_READER0,
       NODE_THREADS = NODE_T_READER0 + VOX_NODE_CHILDREN_MAX };

/* ---- merger items: own results, and everything a child sends ----------- */

enum item_kind {
	ITEM_MSG,     /* an encoded message */
	ITEM_IMAGE,   /* own partial image */
	ITEM_HIST,    /* own histogram */
	ITEM_DONE,    /* own status for a merge.done */
	ITEM_QUIT,    /* the source has finished (own: subprocessor exited; child: echoed quit) */
	ITEM_LOST,    /* the child's link failed */
	ITEM_REGION,  /* own answer to a pe.region round */
};

struct item_msg {
	uint16_t type, src, dst;
	uint8_t *payload;             /* owned */
	size_t len;
};

struct item {
	enum item_kind kind;
	uint32_t request;
	union {
		struct item_msg msg;          /* ITEM_MSG */
		struct vox_image *img;        /* ITEM_IMAGE, owned */
		struct vox_histogram *hist;   /* ITEM_HIST, owned */
		int status;                   /* ITEM_DONE */
		int error;                    /* ITEM_LOST: the link's negative errno */
		struct vox_msg_region_sums region;   /* ITEM_REGION */
	} u;
};

/* ---- merger jobs: the reply to build, one per command that has one ----- */

enum job_kind { JOB_NONE, JOB_RENDER, JOB_HIST, JOB_DONE, JOB_QUIT, JOB_REGION };

struct job {
	enum job_kind kind;
	uint32_t request;
	struct vox_view view;         /* JOB_RENDER */
	bool mesh;                    /* JOB_RENDER: composite on the mesh (every node does) */
};

/* ---- subprocessor work -------------------------------------------------- */

enum work_kind { WORK_SETUP, WORK_LOAD, WORK_SEND, WORK_RELOAD, WORK_RESULT, WORK_RENDER,
		 WORK_HIST, WORK_FILTER, WORK_GREY, WORK_QUIT, WORK_REGION };

struct work_setup {
	uint32_t dx, dy, dz, z0, z1;  /* z0 == z1: setup failed, answer -EINVAL */
	uint16_t below, above;        /* the nodes holding slices z0-1 and z1 (0: none) */
};

struct work_slice {
	uint32_t z, dx, dy;
	uint8_t *data;                /* WORK_LOAD: dx*dy bytes, owned; WORK_SEND: NULL */
};

struct work_hist {
	struct vox_voi voi;
	uint8_t threshold;
};

/* pe.render (forward, no angles) or pe.render.method */
struct work_render {
	struct vox_render_params p;
	struct vox_render_method how;
};

struct work {
	enum work_kind kind;
	uint32_t request;
	union {
		struct work_setup setup;
		struct work_slice slice;            /* WORK_LOAD, WORK_SEND */
		struct work_render render;
		struct work_hist hist;
		struct vox_msg_filter *filter;      /* owned */
		struct vox_msg_grey *grey;          /* owned */
		struct vox_msg_region region;       /* WORK_REGION */
	} u;
};

/* ---- the instance ------------------------------------------------------- */

struct child {
	struct vox_link *link;
	uint16_t id;                  /* from its hello, before the loops start */
	atomic_bool lost;             /* set by the merger (or startup), read by all */
	pthread_t reader;
	bool reader_started;
	struct vox_image *img;        /* merger only: its bands, applied row by row */
	/* from the last setup, written by the distributor */
	int index;                    /* its topology index (under route_lock), -1: none */
	_Atomic uint32_t lo, hi;      /* slices its subtree holds */
	atomic_int timeout_ms;        /* silent this long while awaited: lost */
};

struct node_stats {
	atomic_uint bands_buffered_max;
	_Atomic uint64_t bands_sent;
	_Atomic uint64_t band_bytes_sent;
	_Atomic uint64_t halo_bytes_sent;
	_Atomic uint64_t mesh_bytes_sent;
	_Atomic uint64_t mesh_renders;
};

struct vox_node {
	uint16_t id;
	int child_timeout_ms;
	int pin_cpu;
	uint64_t mem_limit;           /* common/budget.h; 0: none */
	struct vox_busy *busy;        /* node/busy.h, borrowed; NULL: none */
	struct vox_link *up;
	struct child child[VOX_NODE_CHILDREN_MAX];
	unsigned nchild;

	/* the mesh (node.h): links to every node, its compositor, the merger's part image */
	struct vox_link **mesh;       /* mesh_n entries, ours NULL; NULL: no mesh */
	unsigned mesh_n;
	struct vox_compose *compose;  /* merger only */
	struct vox_image *mesh_img;   /* merger only */

	/* distributor only: the last setup */
	uint32_t dx, dy, dz, z0, z1;
	bool have_setup;

	/* routing: the last setup's topology (NULL before one), written by the distributor */
	pthread_mutex_t route_lock;
	struct vox_topo *topo;
	int self;                     /* our index in topo */

	/* subprocessor only */
	struct vox_volume *slab;
	uint32_t sub_z0, sub_dz;      /* the slab's first global slice, the volume's depth */
	uint16_t sub_below, sub_above;/* the halo neighbours' node ids, 0 at the volume's ends */
	struct item *halo_later[HALO_QUEUED]; /* halos of a later request than the one waiting */
	unsigned nhalo_later;
	bool spans_stale;
	uint8_t *region;              /* pe.region's labels: [halo below, slab, halo above]; NULL: none */

	struct vox_mailbox *work;     /* distributor -> subprocessor, source 0 */
	struct vox_mailbox *merge;    /* jobs, own results, child items -> merger */
	struct vox_mailbox *halo;     /* halo slices addressed to us -> subprocessor */

	pthread_t distributor, subprocessor, merger;
	bool started[3];
	clockid_t clk[NODE_THREADS];            /* valid while have_clk */
	atomic_bool have_clk[NODE_THREADS];
	_Atomic uint64_t cpu_ns_done[NODE_THREADS]; /* a thread's final CPU time, once it ended */
	atomic_int stop;              /* readers and the distributor stop polling */
	atomic_int slices_lost;       /* load slices dropped for want of memory since the last
					 reload: the next reload answers -ENOMEM (the load failed) */
	atomic_int result;            /* 0 after an orderly quit */
	struct node_stats st;
};

/* The merger's source that says a mesh exchange has ended (after the children's). */
static inline unsigned node_src_mesh(const struct vox_node *n)
{
	return SRC_CHILD0 + n->nchild;
}

/* ---- node.c: items, threads, sending, routing --------------------------- */

struct item *vox_node_item_new(enum item_kind kind, uint32_t request);
void vox_node_item_free(void *item);
struct work *vox_node_work_new(enum work_kind kind, uint32_t request);
void vox_node_work_free(void *work);

/* Called by each thread as it starts (@t: NODE_T_*): its CPU clock, its CPU pin. */
void vox_node_thread_start(struct vox_node *n, unsigned t);
/* Called by each thread as it ends (@t: NODE_T_*): keep its CPU time. */
void vox_node_thread_done(struct vox_node *n, unsigned t);

/* The busy LED (node/busy.h) on / off around @w, when @w renders or filters. */
void vox_node_busy(struct vox_node *n, const struct work *w, bool on);

/* Send @m upstream to the root.  0 or negative errno. */
int vox_node_send(struct vox_node *n, const struct vox_msg *m);
/* @m = a `message` from this node carrying @text (not copied). */
void vox_node_text(const struct vox_node *n, struct vox_msg *m, const char *text, size_t len);
/* A text message to the root, sent at once (merger or distributor). */
void vox_node_say(struct vox_node *n, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void vox_node_send_done(struct vox_node *n, uint32_t request, int status, uint32_t nodes);

/* Where an object for node @dst goes: a child index, or one of these. */
enum { ROUTE_UP = -1, ROUTE_HERE = -2 };
int vox_node_route(struct vox_node *n, uint16_t dst);
/* Hand a halo slice addressed to us to the subprocessor (a copy of @payload). */
void vox_node_deliver(struct vox_node *n, uint16_t type, uint16_t src, const uint8_t *payload,
		      size_t len);
/* Pass an encoded message on as it came: towards its dst when that is a node, else up. */
void vox_node_forward(struct vox_node *n, const struct item_msg *msg);

/*
 * Distributor: take the routing of setup @s (validated by topology.c).
 * Fills our slab and halo neighbours.  Returns 0, or -EINVAL having told
 * the root why (the routing stays as it was).
 */
int vox_node_setup_routes(struct vox_node *n, const struct vox_msg_setup *s,
			  struct work_setup *out);
/*
 * Merger: the child indices in slab order (lowest slices first); returns
 * their number.  A lost child that the last setup leaves out (the root
 * re-planned without its subtree) is not among them.
 */
unsigned vox_node_merge_order(struct vox_node *n, unsigned order[VOX_NODE_CHILDREN_MAX]);
/* True if child @k is lost and the last setup leaves it out: no reply waits for it. */
bool vox_node_child_gone(struct vox_node *n, unsigned k);

/* ---- the loops (thread mains; @arg is the struct vox_node) -------------- */

void *vox_node_distributor(void *arg);
void *vox_node_subprocessor(void *arg);
void *vox_node_merger(void *arg);
/* Reader of child @k: every object it sends, into the merger's mailbox. */
void vox_node_reader(struct vox_node *n, unsigned k);

#endif
