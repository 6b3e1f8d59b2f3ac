/*
 * subprocessor.c - a node's compute loop (node.h): owns the slab (source
 * and destination sets) and executes the distributor's work in order,
 * posting every result and message to the merger's own-results FIFO.
 *
 * Commands that answer merge.done post one ITEM_DONE each (sub_answers);
 * render and histogram post their result, or an ITEM_DONE with the error.
 */
#include "node_internal.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "common/alloc.h"
#include "common/budget.h"
#include "common/image.h"
#include "filter.h"
#include "render.h"

static void sub_post(struct vox_node *n, struct item *it)
{
	if (it && vox_mailbox_put(n->merge, SRC_OWN, it) < 0)
		vox_node_item_free(it);
}

/* Encode @m from us to @dst (VOX_NODE_ROOT: upstream) and queue it for the merger to pass on. */
static int sub_post_to(struct vox_node *n, const struct vox_msg *m, uint32_t request,
		       uint16_t dst)
{
	struct item *it = vox_node_item_new(ITEM_MSG, request);
	size_t len = vox_msg_size(m);

	if (!it)
		return -ENOMEM;
	it->u.msg = (struct item_msg){ m->type, n->id, dst, vox_malloc(len ? len : 1), len };
	if (!it->u.msg.payload || vox_msg_encode(m, it->u.msg.payload, len) < 0) {
		vox_node_item_free(it);
		return -ENOMEM;
	}
	sub_post(n, it);
	return 0;
}

static void sub_message(struct vox_node *n, const char *text)
{
	struct vox_msg m;

	vox_node_text(n, &m, text, strlen(text));
	sub_post_to(n, &m, 0, VOX_NODE_ROOT);
}

/* The message "@what: @why". */
static void sub_say(struct vox_node *n, const char *what, const char *why)
{
	char text[VOX_ERR_LEN + 32];

	snprintf(text, sizeof(text), "%s: %s", what, why);
	sub_message(n, text);
}

/* A failed result: the error said, then an ITEM_DONE with @status in place of @it's result. */
static void sub_fail(struct vox_node *n, struct item *it, int status, const char *what,
		     const char *why)
{
	uint32_t request = it->request;

	sub_say(n, what, why);
	vox_node_item_free(it);
	it = vox_node_item_new(ITEM_DONE, request);
	if (it)
		it->u.status = status;
	sub_post(n, it);
}

static int sub_setup(struct vox_node *n, const struct work_setup *w)
{
	struct vox_err err = { 0 };
	char what[64];

	/* z1 <= dz <= VOX_DIM_MAX (the codec's setup check), so z1 - z0 cannot wrap */
	snprintf(what, sizeof(what), "setup: a %ux%ux%u slab", w->dx, w->dy,
		 w->z1 > w->z0 ? w->z1 - w->z0 : 0);
	if (vox_budget_check(n->mem_limit, vox_budget_slab(w->dx, w->dy, w->z1 > w->z0 ?
							   w->z1 - w->z0 : 0), what, &err)) {
		vox_volume_free(n->slab);
		n->slab = NULL;
		sub_say(n, "setup", err.msg);
		return err.code;
	}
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

static void sub_load(struct vox_node *n, const struct work_slice *w)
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

static void sub_send(struct vox_node *n, uint32_t request, const struct work_slice *w)
{
	struct vox_msg m = { .type = VOX_MSG_DATA_SLICE };
	struct vox_volume *v = n->slab;

	if (!v || w->z < n->sub_z0 || w->z >= n->sub_z0 + v->dz) {
		sub_message(n, "send slice: not in this node's slab");
		return;
	}
	m.u.slice = (struct vox_msg_slice){ request, w->z, v->dx, v->dy,
					    v->dst + (size_t)(w->z - n->sub_z0) * v->dx * v->dy };
	sub_post_to(n, &m, request, VOX_NODE_ROOT);
}

/* Fill @it (its kind set) with the result of @w: 0, or negative errno with @err said. */
typedef int sub_result_fn(struct vox_node *n, const struct work *w, struct item *it,
			  struct vox_err *err);

/* Post the result item of @kind that @make fills, or an ITEM_DONE with its error. */
static void sub_result(struct vox_node *n, const struct work *w, enum item_kind kind,
		       const char *what, sub_result_fn *make)
{
	struct item *it = vox_node_item_new(kind, w->request);
	struct vox_err err = { 0 };
	int ret;

	if (!it)
		return;
	ret = make(n, w, it, &err);
	if (ret) {
		sub_fail(n, it, ret, what, err.msg);
		return;
	}
	sub_post(n, it);
}

static int sub_render(struct vox_node *n, const struct work *w, struct item *it,
		      struct vox_err *err)
{
	const struct vox_render_params *p = &w->u.render;
	char what[64];
	int rc;

	if (!n->slab || p->view.dz != n->sub_dz)
		return vox_err_set(err, -EINVAL, "render before setup, or for a volume of depth %u",
				   p->view.dz);
	snprintf(what, sizeof(what), "a %ux%u %s image", p->view.w, p->view.h,
		 vox_mode_name(p->mode) ? vox_mode_name(p->mode) : "?");
	rc = vox_budget_check(n->mem_limit, vox_budget_slab(n->slab->dx, n->slab->dy, n->slab->dz) +
					    vox_budget_image(p->view.w, p->view.h, p->mode,
							     1 + n->nchild),
			      what, err);
	if (rc)
		return rc;
	if (n->spans_stale) {
		vox_volume_dst_changed(n->slab);
		n->spans_stale = false;
	}
	it->u.img = vox_image_new(p->view.w, p->view.h, p->mode);
	if (!it->u.img)
		return -ENOMEM;
	return vox_render_slab(p, n->slab, n->sub_z0, n->sub_z0, n->sub_z0 + n->slab->dz, it->u.img,
			       err);
}

static int sub_histogram(struct vox_node *n, const struct work *w, struct item *it,
			 struct vox_err *err)
{
	it->u.hist = vox_calloc(1, sizeof(*it->u.hist));
	if (!it->u.hist)
		return vox_err_set(err, -ENOMEM, "out of memory");
	if (!n->slab)
		return vox_err_set(err, -EINVAL, "no setup yet");
	return vox_histogram_count(it->u.hist, n->slab->dst, n->slab->dx, n->slab->dy, n->sub_dz,
				   n->sub_z0, n->sub_z0 + n->slab->dz, &w->u.hist.voi,
				   w->u.hist.threshold, err);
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
		atomic_fetch_add(&n->st.halo_bytes_sent, sz);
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
		if (vox_msg_parse(it->u.msg.type, it->u.msg.payload, it->u.msg.len, &m, NULL) == 0 &&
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
		vox_node_item_free(it);
	}
	return 0;
}

/* The filter itself, on [halo below, own source, halo above] in @buf = slices [lo, hi). */
static int sub_filter_call(struct vox_node *n, const struct vox_msg_filter *f, const uint8_t *buf,
			   uint32_t lo, uint32_t hi, struct vox_err *err)
{
	struct vox_volume *v = n->slab;

	return vox_filter_slab_voi(&f->p, v->dx, v->dy, n->sub_dz, buf, lo, hi, n->sub_z0,
				   n->sub_z0 + v->dz, &f->voi, v->dst, err);
}

/*
 * pe.filter: send our edge slices to the neighbours, lay out [halo below,
 * own source, halo above] and filter our slab into the destination set.
 */
static int sub_filter(struct vox_node *n, uint32_t request, const struct vox_msg_filter *f)
{
	struct vox_volume *v = n->slab;
	struct vox_err err = { 0 };
	uint32_t lo, hi, z1, missing = 0;
	bool below, above;
	size_t sz;
	uint8_t *buf;
	int ret;

	if (!v) {
		sub_say(n, "filter", "no setup yet");
		return -EINVAL;
	}
	z1 = n->sub_z0 + v->dz;
	below = n->sub_z0 > 0;
	above = z1 < n->sub_dz;
	if (below && n->sub_below)
		sub_send_halo(n, request, n->sub_z0, n->sub_below);
	if (above && n->sub_above)
		sub_send_halo(n, request, z1 - 1, n->sub_above);
	lo = n->sub_z0 - (below ? VOX_FILTER_HALO : 0);
	hi = z1 + (above ? VOX_FILTER_HALO : 0);
	sz = (size_t)v->dx * v->dy;
	ret = vox_budget_check(n->mem_limit, vox_budget_slab(v->dx, v->dy, v->dz) +
					     vox_budget_filter(v->dx, v->dy, v->dz),
			       "filter: the slab's source copy with halos", &err);
	if (ret) {
		sub_say(n, "filter", err.msg);
		return ret;
	}
	buf = vox_malloc((hi - lo) * sz);
	if (!buf) {
		sub_message(n, "filter: out of memory");
		return -ENOMEM;
	}
	memcpy(buf + (n->sub_z0 - lo) * sz, v->src, v->dz * sz);
	ret = sub_take_halos(n, request, buf, lo, hi, below, above, &missing);
	if (ret)
		vox_err_set(&err, ret, "no halo slice %u from its node within %d ms", missing,
			    n->child_timeout_ms);
	else
		ret = sub_filter_call(n, f, buf, lo, hi, &err);
	vox_free(buf);
	vox_volume_dst_changed(v);
	n->spans_stale = false;
	if (ret)
		sub_say(n, "filter", err.msg);
	return ret;
}

/* pe.grey.transform: per voxel, so no halo. */
static int sub_grey(struct vox_node *n, const struct vox_msg_grey *g)
{
	struct vox_volume *v = n->slab;
	struct vox_err err = { 0 };
	int ret;

	if (!v) {
		sub_say(n, "grey transform", "no setup yet");
		return -EINVAL;
	}
	ret = vox_histogram_transform_slab(v->src, v->dst, v->dx, v->dy, n->sub_dz, n->sub_z0,
					   n->sub_z0 + v->dz, &g->voi, g->table, &err);
	vox_volume_dst_changed(v);
	n->spans_stale = false;
	if (ret)
		sub_say(n, "grey transform", err.msg);
	return ret;
}

static int sub_reload(struct vox_node *n, bool reload)
{
	if (!n->slab)
		return -EINVAL;
	if (reload) {
		vox_volume_reload_orig(n->slab);
		n->spans_stale = false;
	} else {
		vox_volume_result_as_orig(n->slab);
	}
	return 0;
}

/* Execute @w; true if it answers with a merge.done of status *@status. */
static bool sub_execute(struct vox_node *n, const struct work *w, int *status)
{
	switch (w->kind) {
	case WORK_SETUP:
		*status = sub_setup(n, &w->u.setup);
		return true;
	case WORK_LOAD:
		sub_load(n, &w->u.slice);
		return false;
	case WORK_SEND:
		sub_send(n, w->request, &w->u.slice);
		return false;
	case WORK_RELOAD:
	case WORK_RESULT:
		*status = sub_reload(n, w->kind == WORK_RELOAD);
		/* a load ends with a reload: slices it lost make it fail, never a silent hole */
		if (w->kind == WORK_RELOAD && atomic_exchange(&n->slices_lost, 0) && !*status) {
			sub_say(n, "load", "slices lost: out of memory");
			*status = -ENOMEM;
		}
		return true;
	case WORK_RENDER:
		sub_result(n, w, ITEM_IMAGE, "render", sub_render);
		return false;
	case WORK_HIST:
		sub_result(n, w, ITEM_HIST, "histogram", sub_histogram);
		return false;
	case WORK_FILTER:
		*status = sub_filter(n, w->request, w->u.filter);
		return true;
	case WORK_GREY:
		*status = sub_grey(n, w->u.grey);
		return true;
	case WORK_QUIT:
		break;
	}
	return false;
}

void *vox_node_subprocessor(void *arg)
{
	struct vox_node *n = arg;

	vox_node_thread_start(n, NODE_T_SUB);
	for (;;) {
		struct work *w;
		struct item *done;
		int status = 0;

		if (vox_mailbox_peek(n->work, 0, -1, (void **)&w) < 0)
			break;
		vox_mailbox_pop(n->work, 0);
		if (w->kind == WORK_QUIT) {
			vox_node_work_free(w);
			vox_node_thread_done(n, NODE_T_SUB);
			sub_post(n, vox_node_item_new(ITEM_QUIT, 0));
			return NULL;
		}
		if (sub_execute(n, w, &status)) {
			done = vox_node_item_new(ITEM_DONE, w->request);
			if (done)
				done->u.status = status;
			sub_post(n, done);
		}
		vox_node_work_free(w);
	}
	vox_node_thread_done(n, NODE_T_SUB);
	return NULL;
}
