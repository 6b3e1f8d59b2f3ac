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
#include "common/measure.h"
#include "common/region.h"
#include "bricks.h"
#include "filter.h"
#include "method.h"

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
	struct vox_volume *old = n->slab, *v = w->z1 > w->z0 ?
					 vox_volume_new(w->dx, w->dy, w->z1 - w->z0) : NULL;
	uint32_t k0 = w->z0 > n->sub_z0 ? w->z0 : n->sub_z0, k1 = w->z1;
	int rc = v ? 0 : w->z1 > w->z0 ? -errno : -EINVAL;

	/*
	 * The slices the new slab shares with the old one of the same volume
	 * shape are kept (a re-plan after a loss sends only the moved ones:
	 * root/session.c); any setup's load overwrites them otherwise.  Both
	 * slabs are held for the copy: a node without room for both is refused
	 * once, its old slab freed, and the next setup starts empty.
	 */
	vox_free(n->region);
	n->region = NULL;
	if (old && k1 > n->sub_z0 + old->dz)
		k1 = n->sub_z0 + old->dz;
	if (v && old && old->dx == w->dx && old->dy == w->dy && n->sub_dz == w->dz && k0 < k1) {
		size_t sz = (size_t)w->dx * w->dy, len = (size_t)(k1 - k0) * sz;

		memcpy(v->src + (k0 - w->z0) * sz, old->src + (k0 - n->sub_z0) * sz, len);
		memcpy(v->dst + (k0 - w->z0) * sz, old->dst + (k0 - n->sub_z0) * sz, len);
	} else if (!v && old && rc == -ENOMEM) {
		sub_say(n, "setup", "out of memory for the new slab beside the old: set up again");
	}
	vox_volume_free(old);
	n->slab = v;
	if (rc)
		return rc;
	n->sub_z0 = w->z0;
	n->sub_dz = w->dz;
	n->sub_below = w->below;
	n->sub_above = w->above;
	n->spans_stale = true;   /* kept slices need their summary made again */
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

/* Send global slice @z of @set (our source or destination set) to node @dst as a halo slice. */
static void sub_send_halo(struct vox_node *n, uint32_t request, const uint8_t *set, uint32_t z,
			  uint16_t dst)
{
	struct vox_msg m = { .type = VOX_MSG_DATA_SLICE };
	struct vox_volume *v = n->slab;
	size_t sz = (size_t)v->dx * v->dy;

	m.u.slice = (struct vox_msg_slice){ request, z, v->dx, v->dy,
					    set + (size_t)(z - n->sub_z0) * sz };
	if (sub_post_to(n, &m, request, dst) == 0)
		atomic_fetch_add(&n->st.halo_bytes_sent, sz);
}

/* Where the halos of one request go: @buf holds global slices [lo, hi). */
struct halo_want {
	uint32_t request, lo, hi;
	uint8_t *buf;
	bool below, above;       /* slice lo, slice hi-1 still missing */
};

/*
 * Take halo item @it for @h if it is one of its slices; true if @it is a
 * later request's (a neighbour already on the next command), to be kept
 * for it.  Anything else is an old or stray halo, to be dropped.
 */
static bool sub_halo_take(struct vox_node *n, struct halo_want *h, const struct item *it)
{
	const struct vox_volume *v = n->slab;
	size_t sz = (size_t)v->dx * v->dy;
	struct vox_msg m;

	if (vox_msg_parse(it->u.msg.type, it->u.msg.payload, it->u.msg.len, &m, NULL) ||
	    m.type != VOX_MSG_DATA_SLICE || m.u.slice.dx != v->dx || m.u.slice.dy != v->dy)
		return false;
	if ((int32_t)(m.u.slice.request - h->request) > 0)
		return true;
	if (m.u.slice.request != h->request)
		return false;
	if (h->below && m.u.slice.z == h->lo) {
		memcpy(h->buf, m.u.slice.data, sz);
		h->below = false;
	} else if (h->above && m.u.slice.z == h->hi - 1) {
		memcpy(h->buf + (size_t)(h->hi - 1 - h->lo) * sz, m.u.slice.data, sz);
		h->above = false;
	}
	return false;
}

/* The halos kept from before: those of @h taken, the later ones kept, the rest dropped. */
static void sub_halo_kept(struct vox_node *n, struct halo_want *h)
{
	unsigned keep = 0;

	for (unsigned i = 0; i < n->nhalo_later; i++) {
		struct item *it = n->halo_later[i];

		if (sub_halo_take(n, h, it))
			n->halo_later[keep++] = it;
		else
			vox_node_item_free(it);
	}
	n->nhalo_later = keep;
}

/*
 * Take the halo slices of @h->request (the kept ones first, then from the
 * inbox) into @h->buf: slice lo if @h->below, slice hi-1 if @h->above.
 * Halos of older requests are dropped, those of later ones kept for them.
 * Returns 0 or -ETIMEDOUT (@missing says which slice is missing).
 */
static int sub_take_halos(struct vox_node *n, struct halo_want *h, uint32_t *missing)
{
	struct timespec t0, t;

	sub_halo_kept(n, h);
	clock_gettime(CLOCK_MONOTONIC, &t0);
	while (h->below || h->above) {
		struct item *it;
		long ms;

		clock_gettime(CLOCK_MONOTONIC, &t);
		ms = (t.tv_sec - t0.tv_sec) * 1000 + (t.tv_nsec - t0.tv_nsec) / 1000000;
		if (ms >= n->child_timeout_ms ||
		    vox_mailbox_peek(n->halo, 0, n->child_timeout_ms - (int)ms, (void **)&it) < 0) {
			*missing = h->below ? h->lo : h->hi - 1;
			return -ETIMEDOUT;
		}
		vox_mailbox_pop(n->halo, 0);
		if (sub_halo_take(n, h, it) && n->nhalo_later < HALO_QUEUED)
			n->halo_later[n->nhalo_later++] = it;
		else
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
		sub_send_halo(n, request, v->src, n->sub_z0, n->sub_below);
	if (above && n->sub_above)
		sub_send_halo(n, request, v->src, z1 - 1, n->sub_above);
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
	struct halo_want h = { request, lo, hi, buf, below, above };
	ret = sub_take_halos(n, &h, &missing);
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

/*
 * What a render reads: the slab's destination set, and for a method that
 * samples past the slab (vox_method_needs_halo) the render halo too.
 */
struct sub_slices {
	struct vox_volume vol;   /* .dst and the sizes only (a copy with halos, or the slab's) */
	uint32_t zbase;          /* its first global slice */
	uint8_t *buf;            /* owned: the copy with halos, NULL without */
	struct vox_rowspan *span;/* owned: the copy's row summaries (forward lit), NULL without */
};

/*
 * The render halo: our destination set's edge slices go to the neighbours
 * and theirs come in (routed like the filter's, docs/protocol.md), so that
 * @s holds global slices [z0-1, z1+1) clipped to the volume, z0..z1 the
 * slab.  Returns 0 or a negative errno with @err set.
 */
static int sub_render_halo(struct vox_node *n, uint32_t request, struct sub_slices *s,
			   struct vox_err *err)
{
	struct vox_volume *v = n->slab;
	uint32_t z1 = n->sub_z0 + v->dz, lo, hi, missing = 0;
	bool below = n->sub_z0 > 0, above = z1 < n->sub_dz;
	size_t sz = (size_t)v->dx * v->dy;
	int ret;

	if (below && n->sub_below)
		sub_send_halo(n, request, v->dst, n->sub_z0, n->sub_below);
	if (above && n->sub_above)
		sub_send_halo(n, request, v->dst, z1 - 1, n->sub_above);
	lo = n->sub_z0 - (below ? 1 : 0);
	hi = z1 + (above ? 1 : 0);
	ret = vox_budget_check(n->mem_limit, vox_budget_slab(v->dx, v->dy, v->dz) +
					     vox_budget_filter(v->dx, v->dy, v->dz),
			       "render: the slab's copy with halos", err);
	if (ret)
		return ret;
	s->buf = vox_malloc((hi - lo) * sz);
	if (!s->buf)
		return vox_err_set(err, -ENOMEM, "out of memory for the slab's copy with halos");
	memcpy(s->buf + (n->sub_z0 - lo) * sz, v->dst, v->dz * sz);
	struct halo_want h = { request, lo, hi, s->buf, below, above };
	ret = sub_take_halos(n, &h, &missing);
	if (ret)
		return vox_err_set(err, ret, "no halo slice %u from its node within %d ms", missing,
				   n->child_timeout_ms);
	s->vol = (struct vox_volume){ .dx = v->dx, .dy = v->dy, .dz = hi - lo, .dst = s->buf };
	s->zbase = lo;
	return 0;
}

/* The forward renderer walks row summaries: the halo copy's own (forward lit). */
static int sub_render_spans(struct sub_slices *s, struct vox_err *err)
{
	s->span = vox_calloc((size_t)s->vol.dy * s->vol.dz, sizeof(*s->span));
	if (!s->span)
		return vox_err_set(err, -ENOMEM, "out of memory for the halo copy's row summaries");
	s->vol.span = s->span;
	vox_volume_dst_changed(&s->vol);
	return 0;
}

static int sub_render_call(struct vox_node *n, const struct work_render *r,
			   const struct sub_slices *s, struct vox_image *img, struct vox_err *err)
{
	struct vox_bricks *bricks = NULL;
	int ret;

	if (r->p.skip_empty && (r->how.method == VOX_METHOD_RAYCAST ||
				r->how.method == VOX_METHOD_RAYCAST_LINEAR)) {
		bricks = vox_bricks_new(&s->vol);
		if (!bricks)
			return vox_err_set(err, -ENOMEM, "out of memory for a brick grid");
	}
	ret = vox_method_slab(&r->p, &r->how, &s->vol, s->zbase, n->sub_z0,
			      n->sub_z0 + n->slab->dz, bricks, img, err);
	vox_bricks_free(bricks);
	return ret;
}

static int sub_render(struct vox_node *n, const struct work *w, struct item *it,
		      struct vox_err *err)
{
	const struct work_render *r = &w->u.render;
	const struct vox_render_params *p = &r->p;
	struct sub_slices s = { .buf = NULL };
	uint32_t iw, ih;
	char what[64];
	int rc;

	if (!n->slab || p->view.dz != n->sub_dz)
		return vox_err_set(err, -EINVAL, "render before setup, or for a volume of depth %u",
				   p->view.dz);
	rc = vox_method_image_size(p, &r->how, &iw, &ih, err);
	if (rc)
		return rc;
	snprintf(what, sizeof(what), "a %ux%u %s image", iw, ih,
		 vox_mode_name(p->mode) ? vox_mode_name(p->mode) : "?");
	rc = vox_budget_check(n->mem_limit, vox_budget_slab(n->slab->dx, n->slab->dy, n->slab->dz) +
					    vox_budget_image(iw, ih, p->mode, 1 + n->nchild),
			      what, err);
	if (rc)
		return rc;
	if (n->spans_stale) {
		vox_volume_dst_changed(n->slab);
		n->spans_stale = false;
	}
	/* lit: the gradient at a forward hit reads one slice past the slab (node/shading.h) */
	if (vox_method_needs_halo(r->how.method) || p->mode == VOX_MODE_LIT) {
		rc = sub_render_halo(n, w->request, &s, err);
		if (!rc && !vox_method_needs_halo(r->how.method))
			rc = sub_render_spans(&s, err);
	} else {
		s.vol = *n->slab;
		s.zbase = n->sub_z0;
	}
	it->u.img = rc ? NULL : vox_image_new(iw, ih, p->mode);
	if (!rc && !it->u.img)
		rc = vox_err_set(err, -ENOMEM, "out of memory for the image");
	if (!rc)
		rc = sub_render_call(n, r, &s, it->u.img, err);
	vox_free(s.buf);
	vox_free(s.span);
	return rc;
}

/* ---- region growing (v2, pe.region) ------------------------------------ */

/*
 * One round of pe.region (docs/protocol.md "pe.region"): our border slices
 * of labels go to the neighbours, theirs come in as the halo slices of
 * n->region = [halo below, slab labels, halo above], and the region grows
 * in the slab from the seed (round 0) and from the halos.  The labels stay
 * between rounds; a setup or a new round 0 starts them again.  The
 * measurement reads the halos, so every voxel's 26 neighbours are the
 * ones one process would see.
 */
static int sub_region(struct vox_node *n, const struct work *w, struct item *it,
		      struct vox_err *err)
{
	const struct vox_msg_region *r = &w->u.region;
	struct vox_volume *v = n->slab;
	struct vox_region_params p = r->p;
	uint32_t z1, nz, missing = 0;
	bool below, above, seed_here;
	size_t sz;
	int ret;

	if (!v)
		return vox_err_set(err, -EINVAL, "no setup yet");
	/* the wire's values against our volume before any voxel is read */
	ret = vox_region_check(&r->p, v->dx, v->dy, n->sub_dz, err);
	if (ret)
		return ret;
	nz = v->dz;
	z1 = n->sub_z0 + nz;
	sz = (size_t)v->dx * v->dy;
	if (r->round == 0 || !n->region) {
		ret = vox_budget_check(n->mem_limit, vox_budget_slab(v->dx, v->dy, nz) +
						     (uint64_t)(nz + 2) * sz, "region: the slab's labels",
				       err);
		if (ret)
			return ret;
		vox_free(n->region);
		n->region = vox_calloc(nz + 2, sz);
		if (!n->region)
			return vox_err_set(err, -ENOMEM, "out of memory for the slab's labels");
	}
	below = n->sub_z0 > 0;
	above = z1 < n->sub_dz;
	if (below && n->sub_below)
		sub_send_halo(n, w->request, n->region + sz, n->sub_z0, n->sub_below);
	if (above && n->sub_above)
		sub_send_halo(n, w->request, n->region + sz, z1 - 1, n->sub_above);
	/* the buffer holds global slices [z0 - 1, z1 + 1); at the first slab z0 - 1 wraps,
	 * and only differences of lo are taken there (below is false) */
	struct halo_want h = { w->request, n->sub_z0 - 1, z1 + 1, n->region, below, above };
	ret = sub_take_halos(n, &h, &missing);
	if (ret)
		return vox_err_set(err, ret, "no halo slice %u from its node within %d ms", missing,
				   n->child_timeout_ms);
	/* the VOI and the seed in slab coordinates */
	seed_here = r->round == 0 && p.seed[2] >= n->sub_z0 && p.seed[2] < z1;
	if (seed_here)
		p.seed[2] -= n->sub_z0;
	p.voi.z0 = p.voi.z0 > n->sub_z0 ? p.voi.z0 - n->sub_z0 : 0;
	p.voi.z1 = p.voi.z1 > n->sub_z0 ? p.voi.z1 - n->sub_z0 : 0;
	it->u.region = (struct vox_msg_region_sums){ .request = w->request, .nodes = 1 };
	vox_measure_sums_init(&it->u.region.s);
	ret = vox_region_grow_slab(v->dst, n->region + sz, v->dx, v->dy, nz, &p, seed_here,
				   below ? n->region : NULL, above ? n->region + (nz + 1) * sz : NULL,
				   &it->u.region.added, err);
	if (ret)
		return ret;
	if (r->flags & VOX_REGION_MEASURE)
		vox_measure_slab(n->region, v->dx, v->dy, nz + 2, 1, nz + 1, n->sub_z0,
				 &it->u.region.s);
	for (uint32_t z = 0; (r->flags & VOX_REGION_LABELS) && z < nz; z++) {
		struct vox_msg m = { .type = VOX_MSG_DATA_SLICE };

		m.u.slice = (struct vox_msg_slice){ w->request, n->sub_z0 + z, v->dx, v->dy,
						    n->region + (z + 1) * sz };
		ret = sub_post_to(n, &m, w->request, VOX_NODE_ROOT);
		if (ret)
			return vox_err_set(err, ret, "out of memory for the label slices");
	}
	return 0;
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
	case WORK_REGION:
		sub_result(n, w, ITEM_REGION, "region", sub_region);
		return false;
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
		vox_node_busy(n, w, true);
		if (sub_execute(n, w, &status)) {
			done = vox_node_item_new(ITEM_DONE, w->request);
			if (done)
				done->u.status = status;
			sub_post(n, done);
		}
		vox_node_busy(n, w, false);
		vox_node_work_free(w);
	}
	vox_node_thread_done(n, NODE_T_SUB);
	return NULL;
}
