/*
 * merger.c - a node's upstream writer (node.h): composites, passes on,
 * reports lost children.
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
 * slab order (the topology's merge order) and sends the band up before it
 * waits for the next one.  A child's reader blocks when its FIFO holds
 * VOX_NODE_BANDS_QUEUED items, so no merger ever holds more than that many
 * bands of a child, and a deeper pipeline adds one band of latency per
 * level, not one image.  A band travels as a merge.spans (v2): only each
 * row's covered interval, composited straight from the received payload
 * into the running image, so a merger's work and bytes follow what its
 * subtree covers, not the image size (a v1 merge.image is still taken).
 *
 * Messages and slice data pass on untouched whenever they reach the head
 * of a FIFO: upstream, or, for a halo slice addressed to a node (pe.filter,
 * docs/filters.md), towards that node by id: to our own subprocessor's
 * halo inbox, down the child whose subtree holds it, or up.  A halo can
 * sit at the head of any FIFO while the merger waits for another, so every
 * wait of the merger keeps passing items on from all sources (merge_peek);
 * without that, two neighbours' filters could wait on each other's halo.
 * On a mesh (node.h) a render skips all of this: every node composites
 * its part of the image from every node's piece, by direct send, and
 * node 1 gathers the parts and sends the image up (merge_mesh); the
 * children send nothing for it.
 *
 * A child whose link fails, or that stays silent longer than its timeout
 * while a result is awaited, is lost: the merger tells the root which node
 * and slices (a merge.lost), answers the current and every later job
 * with a failed merge.done, and carries on with the rest.
 */
#include "node_internal.h"

#include <errno.h>
#include <pthread.h>
#include <string.h>

#include "common/alloc.h"
#include "common/image.h"
#include "compose.h"

static bool item_passes(const struct item *it)
{
	return it->kind == ITEM_MSG &&
	       (it->u.msg.type == VOX_MSG_MESSAGE || it->u.msg.type == VOX_MSG_MERGE_LOST ||
		it->u.msg.type == VOX_MSG_DATA_SLICE || it->u.msg.type == VOX_MSG_DATA_IMAGE);
}

/* An own result's status: ITEM_DONE carries one, the others succeeded. */
static int item_status(const struct item *it)
{
	return it->kind == ITEM_DONE ? it->u.status : 0;
}

static void merge_lose(struct vox_node *n, unsigned k, int error);

/*
 * Forward every pass-through item at the head of any source but the jobs.
 * A child's loss at the head (its link failed, or went silent past the
 * heartbeat bound, link/heartbeat.h) is reported at once, busy or idle.
 */
static void merge_pass(struct vox_node *n)
{
	for (unsigned s = SRC_OWN; s < SRC_CHILD0 + n->nchild; s++) {
		struct item *it;

		while (vox_mailbox_peek(n->merge, s, 0, (void **)&it) == 0 &&
		       (item_passes(it) || (s >= SRC_CHILD0 && it->kind == ITEM_LOST))) {
			if (it->kind == ITEM_LOST)
				merge_lose(n, s - SRC_CHILD0, it->u.error);
			else
				vox_node_forward(n, &it->u.msg);
			vox_mailbox_pop(n->merge, s);
			vox_node_item_free(it);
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
		if (src >= SRC_CHILD0 && src < SRC_CHILD0 + n->nchild &&
		    atomic_load(&n->child[src - SRC_CHILD0].lost))
			return -ECONNRESET;   /* merge_pass took its loss */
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

/*
 * Tell the root (a typed merge.lost, protocol v2) that child @k and the
 * slices of its subtree are lost, and why (a negative errno).
 */
static void merge_lose(struct vox_node *n, unsigned k, int error)
{
	struct child *c = &n->child[k];
	struct vox_msg m = { .type = VOX_MSG_MERGE_LOST };

	if (atomic_exchange(&c->lost, true))
		return;
	m.u.lost = (struct vox_msg_lost){ c->id, atomic_load(&c->lo), atomic_load(&c->hi), error };
	vox_node_send(n, &m);
}

/* Request id of a child's result item, or false if it is not a result. */
static bool item_request(const struct item *it, uint32_t *request, struct vox_msg *m)
{
	return it->kind == ITEM_MSG &&
	       vox_msg_parse(it->u.msg.type, it->u.msg.payload, it->u.msg.len, m, NULL) == 0 &&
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

	while (!atomic_load(&c->lost)) {
		struct item *it;
		uint32_t req;
		int rc = merge_peek(n, src, atomic_load(&c->timeout_ms), &it);

		if (rc == -ETIMEDOUT) {
			merge_lose(n, k, -ETIMEDOUT);
			break;
		}
		if (rc < 0)
			break;
		if (it->kind == ITEM_LOST) {
			merge_lose(n, k, it->u.error);
			break;
		}
		if (item_passes(it)) {
			vox_node_forward(n, &it->u.msg);
		} else if (item_request(it, &req, m) && req == request) {
			return it;
		} else if (it->kind == ITEM_QUIT) {
			merge_lose(n, k, -ECANCELED);
			break;
		}
		/* forwarded, stale or unexpected: drop and look at the next */
		vox_mailbox_pop(n->merge, src);
		vox_node_item_free(it);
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
			vox_node_forward(n, &it->u.msg);
		} else if (it->kind != ITEM_MSG && it->kind != ITEM_QUIT && it->request == request) {
			return it;
		} else if (it->kind == ITEM_QUIT) {
			return NULL;
		}
		vox_mailbox_pop(n->merge, SRC_OWN);
		vox_node_item_free(it);
	}
}

static void merge_drop_head(struct vox_node *n, unsigned src)
{
	struct item *it;

	if (vox_mailbox_peek(n->merge, src, 0, (void **)&it) == 0) {
		vox_mailbox_pop(n->merge, src);
		vox_node_item_free(it);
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

static bool is_band(const struct vox_msg *m)
{
	return m->type == VOX_MSG_MERGE_SPANS || m->type == VOX_MSG_MERGE_IMAGE;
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
		if (!is_band(&m))
			break;
		left--;
	}
}

/* Child @c's band image for a v1 merge.image, sized and moded like @img.  0 or -ENOMEM. */
static int merge_child_image(struct child *c, const struct vox_image *img)
{
	if (c->img && (c->img->w != img->w || c->img->h != img->h || c->img->mode != img->mode)) {
		vox_image_free(c->img);
		c->img = NULL;
	}
	if (!c->img)
		c->img = vox_image_new(img->w, img->h, img->mode);
	return c->img ? 0 : -ENOMEM;
}

/*
 * Band message @m composited into @img: a merge.spans straight from the
 * received payload; a v1 merge.image (whole planes) through the child's
 * band image.
 */
static int merge_band_msg(struct child *c, const struct vox_msg *m, const struct job *j,
			  struct vox_image *img, uint32_t row0, uint32_t nrows)
{
	struct vox_image_patch patch;
	int rc;

	if (m->type == VOX_MSG_MERGE_SPANS) {
		if (m->u.spans.row0 != row0 || m->u.spans.nrows != nrows)
			return -EPROTO;
		vox_msg_spans_patch(&m->u.spans, &patch);
		return vox_image_combine_patch(img, &patch, &j->view, NULL);
	}
	if (m->u.image.row0 != row0 || m->u.image.nrows != nrows)
		return -EPROTO;
	rc = merge_child_image(c, img);
	if (!rc)
		rc = vox_msg_image_apply(&m->u.image, c->img, NULL);
	if (!rc)
		rc = vox_image_combine_rows(img, c->img, &j->view, row0, nrows, NULL);
	return rc;
}

/*
 * Child @k's band [row0, row0 + nrows) of job @j, composited into @img;
 * *@taken counts the child's answers taken (UINT32_MAX once its answer is
 * over: it failed the job with a merge.done).  Returns 0 or the status to
 * fail the job with.
 */
static int merge_band(struct vox_node *n, const struct job *j, unsigned k, struct vox_image *img,
		      uint32_t row0, uint32_t nrows, uint32_t *taken)
{
	struct child *c = &n->child[k];
	struct vox_msg m;
	struct item *it = merge_take_child(n, k, j->request, &m);
	int rc;

	if (!it)
		return -ECONNRESET;
	(*taken)++;
	if (!is_band(&m)) {
		rc = m.type == VOX_MSG_MERGE_DONE && m.u.done.status ? m.u.done.status : -EPROTO;
		merge_drop_head(n, SRC_CHILD0 + k);
		*taken = UINT32_MAX;
		return rc;
	}
	rc = merge_band_msg(c, &m, j, img, row0, nrows);
	merge_drop_head(n, SRC_CHILD0 + k);
	if (rc)
		vox_node_say(n, "band %u..%u from node %u does not fit", row0, row0 + nrows, c->id);
	return rc;
}

static void merge_high_water(struct vox_node *n)
{
	for (unsigned k = 0; k < n->nchild; k++) {
		unsigned hw = vox_mailbox_high_water(n->merge, SRC_CHILD0 + k);
		unsigned seen = atomic_load(&n->st.bands_buffered_max);

		while (hw > seen && !atomic_compare_exchange_weak(&n->st.bands_buffered_max, &seen, hw))
			;
	}
}

/*
 * The render job @j with our own image @own: band by band, each child's
 * band composited in slab order, then sent up.  Returns 0, or the status
 * of the failed merge.done; @taken counts each child's bands taken
 * (UINT32_MAX: its answer is over).
 */
static int merge_bands(struct vox_node *n, const struct job *j, struct vox_image *img,
		       uint8_t *spans, uint32_t taken[VOX_NODE_CHILDREN_MAX])
{
	const uint32_t h = j->view.h, own_z0 = img->z0, own_z1 = img->z1;
	const uint32_t rows = band_rows(j->view.w, h, img->mode);
	unsigned order[VOX_NODE_CHILDREN_MAX], nk = vox_node_merge_order(n, order);
	struct vox_msg m;

	for (uint32_t row0 = 0; row0 < h; row0 += rows) {
		uint32_t nrows = row0 + rows <= h ? rows : h - row0;

		img->z0 = own_z0;
		img->z1 = own_z1;
		for (unsigned o = 0; o < nk; o++) {
			int rc = merge_band(n, j, order[o], img, row0, nrows, &taken[order[o]]);

			if (rc)
				return rc;
		}
		merge_high_water(n);
		/* runs need w <= 65535 (VOX_IMAGE_MAX is below): else the whole band, v1 */
		if (vox_msg_spans_from(&m, j->request, img, &j->view, row0, nrows, spans))
			vox_msg_image_from(&m, j->request, img, &j->view, row0, nrows);
		if (vox_node_send(n, &m) == 0) {
			atomic_fetch_add(&n->st.bands_sent, 1);
			atomic_fetch_add(&n->st.band_bytes_sent, vox_msg_size(&m));
		}
	}
	return 0;
}

/* The image the mesh composites into, sized and moded like @own; NULL without memory. */
static struct vox_image *mesh_image(struct vox_node *n, const struct vox_image *own)
{
	struct vox_image *img = n->mesh_img;

	if (img && (img->w != own->w || img->h != own->h || img->mode != own->mode)) {
		vox_image_free(img);
		img = NULL;
	}
	if (!img)
		img = vox_image_new(own->w, own->h, own->mode);
	n->mesh_img = img;
	return img;
}

/* One exchange on its own thread, so that the merger keeps routing meanwhile. */
struct mesh_run {
	struct vox_node *n;
	const struct job *j;
	const struct vox_image *own;
	struct vox_image *img;
	int rc;
	struct vox_err err;
};

static void *mesh_main(void *arg)
{
	struct mesh_run *r = arg;
	struct vox_node *n = r->n;
	struct item *end;

	r->rc = vox_compose_run(n->compose, r->j->request, &r->j->view, r->own, r->img, &r->err);
	atomic_fetch_add(&n->st.mesh_bytes_sent, vox_compose_bytes_sent(n->compose));
	if (r->rc) {
		/* the others need our part or pieces: they fail now, not at their timeout */
		vox_compose_fail(n->compose, r->j->request, r->rc);
	} else {
		r->rc = vox_compose_gather(n->compose, r->j->request, &r->j->view, r->img, &r->err);
		atomic_fetch_add(&n->st.mesh_bytes_sent, vox_compose_bytes_sent(n->compose));
	}
	end = vox_node_item_new(ITEM_DONE, r->j->request);
	if (!end || vox_mailbox_put(n->merge, node_src_mesh(n), end) < 0)
		vox_node_item_free(end);
	return NULL;
}

/*
 * The render job @j on the mesh (compose.h): our part composited from
 * every node's piece, the parts gathered at node 1 (topology node 0),
 * which sends the whole image up band by band as merge_bands does.  The
 * children send nothing for it.  The exchange runs on a thread of its
 * own while the merger keeps passing items on (merge_peek): a shading
 * render's halo slices travel the tree through the mergers, and a node
 * still rendering may wait for one.  Returns 0, or the status to fail the
 * job with; a node other than node 1 fails it silently (its parent waits
 * for nothing, and node 1 fails it too, told by vox_compose_fail).
 */
static int merge_mesh(struct vox_node *n, const struct job *j, const struct vox_image *own,
		      uint8_t *spans)
{
	struct mesh_run r = { .n = n, .j = j, .own = own, .img = mesh_image(n, own) };
	const uint32_t rows = band_rows(j->view.w, j->view.h, own->mode);
	struct item *end;
	struct vox_msg m;
	pthread_t t;

	if (!r.img)
		return -ENOMEM;
	if (pthread_create(&t, NULL, mesh_main, &r)) {
		vox_compose_fail(n->compose, j->request, -EAGAIN);
		return -EAGAIN;
	}
	/* an error here is a closed mailbox: the exchange still ends by its timeouts */
	if (merge_peek(n, node_src_mesh(n), -1, &end) == 0) {
		vox_mailbox_pop(n->merge, node_src_mesh(n));
		vox_node_item_free(end);
	}
	pthread_join(t, NULL);
	if (r.rc) {
		if (vox_topo_index(n->id) == 0)
			vox_node_say(n, "%s", r.err.msg);
		return r.rc;
	}
	atomic_fetch_add(&n->st.mesh_renders, 1);
	if (vox_topo_index(n->id) != 0)
		return 0;
	for (uint32_t row0 = 0; row0 < j->view.h; row0 += rows) {
		uint32_t nrows = row0 + rows <= j->view.h ? rows : j->view.h - row0;

		if (vox_msg_spans_from(&m, j->request, r.img, &j->view, row0, nrows, spans))
			vox_msg_image_from(&m, j->request, r.img, &j->view, row0, nrows);
		if (vox_node_send(n, &m) == 0) {
			atomic_fetch_add(&n->st.bands_sent, 1);
			atomic_fetch_add(&n->st.band_bytes_sent, vox_msg_size(&m));
		}
	}
	return 0;
}

static void merge_render(struct vox_node *n, const struct job *j)
{
	struct item *own = merge_take_own(n, j->request);
	const uint32_t w = j->view.w, h = j->view.h;
	uint32_t nbands, taken[VOX_NODE_CHILDREN_MAX] = { 0 };
	uint8_t *spans;
	enum vox_mode mode = own && own->kind == ITEM_IMAGE ? own->u.img->mode : VOX_MODE_VIEW;
	bool spans_ok = false, own_ok;
	int status;

	if (!own || own->kind != ITEM_IMAGE) {
		status = own && item_status(own) ? item_status(own) : -EPIPE;
		goto fail;
	}
	spans = vox_malloc(vox_msg_spans_room(w, band_rows(w, h, mode)));
	spans_ok = spans != NULL;
	if (!spans)
		status = -ENOMEM;
	else if (j->mesh)
		status = merge_mesh(n, j, own->u.img, spans);
	else
		status = merge_bands(n, j, own->u.img, spans, taken);
	vox_free(spans);
	if (!status) {
		merge_drop_head(n, SRC_OWN);
		return;
	}
fail:
	own_ok = own && own->kind == ITEM_IMAGE;
	if (own)
		merge_drop_head(n, SRC_OWN);
	if (j->mesh) {
		status = status ? status : -EIO;
		/* only node 1 answers a render on the mesh (merge_mesh) */
		if (!own_ok || !spans_ok) {
			vox_compose_fail(n->compose, j->request, status);
			if (vox_topo_index(n->id) != 0)
				vox_node_say(n, "render %u: %s", j->request, strerror(-status));
		}
		if (vox_topo_index(n->id) == 0)
			vox_node_send_done(n, j->request, status, 0);
		return;
	}
	nbands = (h + band_rows(w, h, mode) - 1) / band_rows(w, h, mode);
	for (unsigned k = 0; k < n->nchild; k++)
		if (!atomic_load(&n->child[k].lost) && taken[k] != UINT32_MAX)
			merge_drain(n, k, j->request, nbands - taken[k]);
	vox_node_send_done(n, j->request, status ? status : -EIO, 0);
}

/* Fold child reply @m into @acc; *@status keeps the first error. */
typedef void merge_fold_fn(const struct vox_msg *m, void *acc, int *status);

/*
 * Each child's reply to @request, folded into @acc by @fold; a child that
 * sent none is -ECONNRESET.  Returns @status, or the first error after it.
 */
static int merge_fold_children(struct vox_node *n, uint32_t request, int status,
			       merge_fold_fn *fold, void *acc)
{
	struct vox_msg m;

	for (unsigned k = 0; k < n->nchild; k++) {
		if (vox_node_child_gone(n, k))
			continue;   /* re-planned without it (its loss was said) */
		if (!merge_take_child(n, k, request, &m)) {
			status = status ? status : -ECONNRESET;
			continue;
		}
		fold(&m, acc, &status);
		merge_drop_head(n, SRC_CHILD0 + k);
	}
	return status;
}

static void fold_histogram(const struct vox_msg *m, void *acc, int *status)
{
	struct vox_msg_histogram *out = acc;

	if (m->type == VOX_MSG_MERGE_HISTOGRAM) {
		for (unsigned b = 0; b < VOX_HIST_BINS; b++)
			out->bins[b] += m->u.histogram.bins[b];
	} else if (!*status) {
		*status = m->type == VOX_MSG_MERGE_DONE && m->u.done.status ? m->u.done.status
									   : -EPROTO;
	}
}

static void fold_done(const struct vox_msg *m, void *acc, int *status)
{
	uint32_t *nodes = acc;

	if (m->type == VOX_MSG_MERGE_DONE) {
		*nodes += m->u.done.nodes;
		if (!*status)
			*status = m->u.done.status;
	} else if (!*status) {
		*status = -EPROTO;
	}
}

static void merge_histogram(struct vox_node *n, const struct job *j)
{
	struct item *own = merge_take_own(n, j->request);
	struct vox_msg out = { .type = VOX_MSG_MERGE_HISTOGRAM };
	int status = 0;

	if (!own || own->kind != ITEM_HIST)
		status = own ? item_status(own) : -EPIPE;
	else
		memcpy(out.u.histogram.bins, own->u.hist->bin, sizeof(out.u.histogram.bins));
	if (own)
		merge_drop_head(n, SRC_OWN);
	status = merge_fold_children(n, j->request, status, fold_histogram, &out.u.histogram);
	if (status) {
		vox_node_send_done(n, j->request, status, 0);
		return;
	}
	out.u.histogram.request = j->request;
	vox_node_send(n, &out);
}

static void merge_done(struct vox_node *n, const struct job *j)
{
	struct item *own = merge_take_own(n, j->request);
	int status = own ? item_status(own) : -EPIPE;
	uint32_t nodes = own && !item_status(own) ? 1 : 0;

	if (own)
		merge_drop_head(n, SRC_OWN);
	status = merge_fold_children(n, j->request, status, fold_done, &nodes);
	vox_node_send_done(n, j->request, status, nodes);
}

/* ---- region growing (v2): merge.region, summed over the subtree -------- */

static void fold_region(const struct vox_msg *m, void *acc, int *status)
{
	struct vox_msg_region_sums *out = acc;

	if (m->type == VOX_MSG_MERGE_REGION) {
		out->nodes += m->u.region_sums.nodes;
		out->added += m->u.region_sums.added;
		vox_measure_sums_add(&out->s, &m->u.region_sums.s);
	} else if (!*status) {
		*status = m->type == VOX_MSG_MERGE_DONE && m->u.done.status ? m->u.done.status
									   : -EPROTO;
	}
}

static void merge_region(struct vox_node *n, const struct job *j)
{
	struct item *own = merge_take_own(n, j->request);
	struct vox_msg out = { .type = VOX_MSG_MERGE_REGION };
	int status = 0;

	if (!own || own->kind != ITEM_REGION)
		status = own ? item_status(own) : -EPIPE;
	else
		out.u.region_sums = own->u.region;
	if (own)
		merge_drop_head(n, SRC_OWN);
	status = merge_fold_children(n, j->request, status, fold_region, &out.u.region_sums);
	if (status) {
		vox_node_send_done(n, j->request, status, 0);
		return;
	}
	out.u.region_sums.request = j->request;
	vox_node_send(n, &out);
}

/* Pass on what @src holds until its quit (or, for a child, its loss or @timeout_ms of silence). */
static void merge_until_quit(struct vox_node *n, unsigned src, int timeout_ms)
{
	struct item *it;

	while (vox_mailbox_peek(n->merge, src, timeout_ms, (void **)&it) == 0) {
		bool quit = it->kind == ITEM_QUIT, lost = it->kind == ITEM_LOST;

		if (item_passes(it))
			vox_node_forward(n, &it->u.msg);
		vox_mailbox_pop(n->merge, src);
		vox_node_item_free(it);
		if (lost)
			merge_lose(n, src - SRC_CHILD0, -ESHUTDOWN);
		if (quit || lost)
			break;
	}
}

/* Quit: the subprocessor has stopped and every live child has echoed quit. */
static void merge_quit(struct vox_node *n)
{
	struct vox_msg q = { .type = VOX_MSG_QUIT };

	merge_until_quit(n, SRC_OWN, -1);
	for (unsigned k = 0; k < n->nchild; k++)
		if (!atomic_load(&n->child[k].lost))
			merge_until_quit(n, SRC_CHILD0 + k, atomic_load(&n->child[k].timeout_ms));
	q.u.request = (struct vox_msg_request){ 0, n->id };
	vox_node_send(n, &q);
}

/* The reply each job kind builds (JOB_QUIT ends the loop; JOB_NONE builds none). */
static void (*const merge_jobs[])(struct vox_node *n, const struct job *j) = {
	[JOB_RENDER] = merge_render,
	[JOB_HIST] = merge_histogram,
	[JOB_DONE] = merge_done,
	[JOB_REGION] = merge_region,
};
#define MERGE_JOBS (sizeof(merge_jobs) / sizeof(merge_jobs[0]))

void *vox_node_merger(void *arg)
{
	struct vox_node *n = arg;
	bool quit = false;

	vox_node_thread_start(n, NODE_T_MERGE);
	while (!quit) {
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
		if (j->kind == JOB_QUIT) {
			merge_quit(n);
			quit = true;
		} else if ((size_t)j->kind < MERGE_JOBS && merge_jobs[j->kind]) {
			merge_jobs[j->kind](n, j);
		}
		vox_free(j);
	}
	atomic_store(&n->stop, 1);
	vox_node_thread_done(n, NODE_T_MERGE);
	return NULL;
}
