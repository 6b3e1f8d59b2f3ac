/*
 * controller.c - request/reply over the cluster (controller.h).
 *
 * Each command carries a fresh request id; replies with another id (late
 * answers to a command that already failed) are dropped.  A failed node
 * shows up as a merge.done with a negative status for the current request,
 * preceded by its parent's merge.lost, whose text ("lost node 2 (slices
 * [4,12)): stopped answering") becomes the error.
 */
#include "controller.h"

#include <stdio.h>
#include <string.h>

#include "common/alloc.h"
#include "common/budget.h"
#include "common/slab.h"
#include "link/frame.h"
#include "node/shearwarp.h"

struct vox_ctl {
	struct vox_link *link;
	uint32_t request;
	uint32_t nodes, dx, dy, dz;
	int node_timeout_ms;
	unsigned height;            /* of the topology, for the reply bound */
	vox_ctl_message_fn on_message;
	void *on_message_arg;
	char lost[VOX_ERR_LEN];     /* the last "lost node" report */
	struct vox_msg_lost lost_node;  /* its node (lost_node.node 0: none since the setup) */
	vox_ctl_name_fn on_name;
	void *on_name_arg;
	uint64_t mem_limit;         /* node 1's budget from its hello (bytes; 0: none stated) */
	uint64_t slab_bytes;        /* the setup's largest slab (common/budget.h) */
	unsigned copies;            /* images a render holds at a node: 1 + most children */
	uint64_t slices_sent;       /* pe.load.slice messages, every load */
};

struct vox_ctl *vox_ctl_new(struct vox_link *link, int node_timeout_ms, struct vox_err *err)
{
	struct vox_ctl *c;
	struct vox_msg_hello peer;

	if (!link) {
		vox_err_set(err, -EINVAL, "controller: no link");
		return NULL;
	}
	c = vox_calloc(1, sizeof(*c));
	if (!c) {
		vox_link_free(link);
		vox_err_set(err, -ENOMEM, "controller: out of memory");
		return NULL;
	}
	c->link = link;
	c->node_timeout_ms = node_timeout_ms > 0 ? node_timeout_ms : 10000;
	if (vox_link_hello(link, VOX_ROLE_ROOT, c->node_timeout_ms, &peer, err)) {
		vox_ctl_free(c);
		return NULL;
	}
	c->mem_limit = (uint64_t)peer.mem_mib * VOX_BUDGET_MIB;
	return c;
}

void vox_ctl_free(struct vox_ctl *c)
{
	if (!c)
		return;
	vox_link_free(c->link);
	vox_free(c);
}

void vox_ctl_on_message(struct vox_ctl *c, vox_ctl_message_fn fn, void *arg)
{
	c->on_message = fn;
	c->on_message_arg = arg;
}

void vox_ctl_on_name(struct vox_ctl *c, vox_ctl_name_fn fn, void *arg)
{
	c->on_name = fn;
	c->on_name_arg = arg;
}

void vox_ctl_message_cb(const struct vox_ctl *c, vox_ctl_message_fn *fn, void **arg)
{
	*fn = c->on_message;
	*arg = c->on_message_arg;
}

bool vox_ctl_lost(const struct vox_ctl *c, struct vox_msg_lost *out)
{
	if (!c->lost_node.node)
		return false;
	*out = c->lost_node;
	return true;
}

static int ctl_reply_ms(const struct vox_ctl *c)
{
	return c->node_timeout_ms * (int)(c->height + 2);
}

static int ctl_send(struct vox_ctl *c, const struct vox_msg *m, struct vox_err *err)
{
	int rc = vox_link_send_msg(c->link, VOX_NODE_BROADCAST, m, ctl_reply_ms(c));

	if (rc)
		return vox_err_set(err, rc, "cannot send %s to the cluster: %s",
				   vox_msg_name(m->type), strerror(-rc));
	return 0;
}

static void ctl_message(struct vox_ctl *c, uint16_t src, const struct vox_msg_text *t)
{
	char sender[9], text[VOX_TEXT_MAX + 1];

	memcpy(sender, t->sender, 8);
	sender[8] = '\0';
	memcpy(text, t->text, t->len);
	text[t->len] = '\0';
	if (c->on_message)
		c->on_message(c->on_message_arg, src, sender, text);
}

/* Why a node was lost, for people: merge.lost's error, into @buf. */
static const char *lost_reason(const struct vox_ctl *c, int error, char *buf, size_t size)
{
	switch (error) {
	case -ETIMEDOUT: return "stopped answering";
	case -ECANCELED: return "quit before answering";
	case -ESHUTDOWN: return "gone during quit";
	case -EHOSTDOWN:   /* link.idle's bound (docs/protocol.md) */
		snprintf(buf, size, "silent for %d ms (no heartbeat)", vox_link_silence_ms(c->link));
		return buf;
	default: return strerror(-error);
	}
}

/* "lost node N (slices [z0,z1)) on board B at ADDR: why" into c->lost, kept as the last loss. */
static void ctl_lost_text(struct vox_ctl *c, const struct vox_msg_lost *l)
{
	char where[96] = "", why[64];

	if (c->on_name)
		c->on_name(c->on_name_arg, l->node, where, sizeof(where));
	snprintf(c->lost, sizeof(c->lost), "lost node %u (slices [%u,%u))%s%s: %s", l->node, l->z0,
		 l->z1, where[0] ? " on " : "", where, lost_reason(c, l->error, why, sizeof(why)));
	c->lost_node = *l;
}

/* merge.lost from node @src: the error text of the request it fails, and a message. */
static void ctl_lost(struct vox_ctl *c, uint16_t src, const struct vox_msg_lost *l)
{
	char sender[9];

	ctl_lost_text(c, l);
	snprintf(sender, sizeof(sender), "node%u", src % 1000u);
	if (c->on_message)
		c->on_message(c->on_message_arg, src, sender, c->lost);
}

/* Messages nodes send on their own; false for anything else. */
static bool ctl_unasked(struct vox_ctl *c, const struct vox_link_msg *raw,
			const struct vox_msg *m)
{
	if (m->type == VOX_MSG_MESSAGE)
		ctl_message(c, raw->src, &m->u.text);
	else if (m->type == VOX_MSG_MERGE_LOST)
		ctl_lost(c, raw->src, &m->u.lost);
	else
		return false;
	return true;
}

/*
 * The next reply to request @c->request: messages go to the callback,
 * other requests' replies are dropped.  A merge.done with an error status
 * becomes the return value, with the lost-node text if there is one.
 */
static int ctl_next(struct vox_ctl *c, struct vox_msg *m, struct vox_err *err)
{
	struct vox_link_msg raw;
	uint32_t req;

	for (;;) {
		int rc = vox_link_recv_msg(c->link, &raw, m, ctl_reply_ms(c));

		if (rc == -ETIMEDOUT)
			return vox_err_set(err, rc, "the cluster did not answer within %d ms%s%s",
					   ctl_reply_ms(c), c->lost[0] ? ": " : "", c->lost);
		/* the root's own child is node 1, whose subtree holds every slice */
		if (rc && c->dz) {
			ctl_lost_text(c, &(struct vox_msg_lost){ 1, 0, c->dz, rc });
			return vox_err_set(err, rc, "%s (the root's link)", c->lost);
		}
		if (rc)
			return vox_err_set(err, rc, "link to the cluster failed: %s", strerror(-rc));
		if (ctl_unasked(c, &raw, m))
			continue;
		if (!vox_msg_reply_request(m, &req) || req != c->request)
			continue;
		if (m->type == VOX_MSG_MERGE_DONE && m->u.done.status < 0)
			return vox_err_set(err, m->u.done.status, "%s",
					   c->lost[0] ? c->lost : "a node failed the request");
		return 0;
	}
}

/* Send @m and take its reply into @m. */
static int ctl_ask(struct vox_ctl *c, struct vox_msg *m, struct vox_err *err)
{
	int rc = ctl_send(c, m, err);

	return rc ? rc : ctl_next(c, m, err);
}

/* Send a command with a merge.done reply and check that every node answered. */
static int ctl_command_done(struct vox_ctl *c, struct vox_msg *m, struct vox_err *err)
{
	int rc = ctl_ask(c, m, err);

	if (rc)
		return rc;
	if (m->type != VOX_MSG_MERGE_DONE)
		return vox_err_set(err, -EPROTO, "expected merge.done, got %s", vox_msg_name(m->type));
	if (m->u.done.nodes != c->nodes)
		return vox_err_set(err, -EPROTO, "only %u of %u nodes answered", m->u.done.nodes,
				   c->nodes);
	return 0;
}

int vox_ctl_setup(struct vox_ctl *c, uint32_t dx, uint32_t dy, uint32_t dz,
		  const struct vox_topo *topo, struct vox_err *err)
{
	struct vox_msg *m;
	int rc;

	if (topo->count < 1 || (uint32_t)topo->count > dz)
		return vox_err_set(err, -EINVAL, "%d nodes for %u slices: need 1..%u nodes",
				   topo->count, dz, dz);
	m = vox_calloc(1, sizeof(*m));
	if (!m)
		return vox_err_set(err, -ENOMEM, "out of memory");
	m->type = VOX_MSG_SETUP;
	m->u.setup.request = ++c->request;
	m->u.setup.dx = dx;
	m->u.setup.dy = dy;
	m->u.setup.dz = dz;
	m->u.setup.topology = topo->kind == VOX_TOPO_KIND_TREE ? VOX_TOPO_TREE : VOX_TOPO_PIPELINE;
	m->u.setup.count = (uint16_t)topo->count;
	c->slab_bytes = 0;
	c->copies = 1;
	for (int i = 0; i < topo->count; i++) {
		const struct vox_topo_node *t = &topo->node[i];
		struct vox_msg_node *e = &m->u.setup.nodes[i];
		uint64_t b;

		e->node = vox_topo_wire_id(i);
		e->parent = vox_topo_wire_id(t->parent);
		vox_slab_bounds(dz, (uint32_t)topo->count, t->slab, &e->z0, &e->z1);
		b = vox_budget_slab(dx, dy, e->z1 - e->z0);
		c->slab_bytes = b > c->slab_bytes ? b : c->slab_bytes;
		if (1u + (unsigned)t->nchild > c->copies)
			c->copies = 1u + (unsigned)t->nchild;
	}
	/* the nodes refuse it too: saying so here keeps a bad setup off the wire */
	rc = vox_budget_check(c->mem_limit, c->slab_bytes, "setup: the largest slab", err);
	if (rc) {
		vox_free(m);
		return rc;
	}
	c->nodes = (uint32_t)topo->count;
	c->lost_node.node = 0;
	c->dx = dx;
	c->dy = dy;
	c->dz = dz;
	c->height = (unsigned)topo->depth;
	rc = ctl_command_done(c, m, err);
	vox_free(m);
	return rc;
}

static int ctl_simple(struct vox_ctl *c, uint16_t type, struct vox_err *err)
{
	struct vox_msg m = { .type = type };

	m.u.request.request = ++c->request;
	return ctl_command_done(c, &m, err);
}

int vox_ctl_reload_orig(struct vox_ctl *c, struct vox_err *err)
{
	return ctl_simple(c, VOX_MSG_PE_RELOAD_ORIG, err);
}

int vox_ctl_result_as_orig(struct vox_ctl *c, struct vox_err *err)
{
	return ctl_simple(c, VOX_MSG_PE_RESULT_AS_ORIG, err);
}

int vox_ctl_load(struct vox_ctl *c, const struct vox_volume *vol,
		 const struct vox_progress *progress, struct vox_err *err)
{
	return vox_ctl_load_only(c, vol, NULL, progress, err);
}

uint64_t vox_ctl_slices_sent(const struct vox_ctl *c)
{
	return c->slices_sent;
}

int vox_ctl_load_only(struct vox_ctl *c, const struct vox_volume *vol, const bool *need,
		      const struct vox_progress *progress, struct vox_err *err)
{
	if (vol->dx != c->dx || vol->dy != c->dy || vol->dz != c->dz)
		return vox_err_set(err, -EINVAL, "volume %ux%ux%u, cluster set up for %ux%ux%u",
				   vol->dx, vol->dy, vol->dz, c->dx, c->dy, c->dz);
	for (uint32_t z = 0; z < vol->dz; z++) {
		struct vox_msg m = { .type = VOX_MSG_PE_LOAD_SLICE };
		int rc;

		if (need && !need[z])
			continue;
		m.u.slice = (struct vox_msg_slice){ c->request, z, vol->dx, vol->dy,
						    vox_volume_dst_at(vol, 0, 0, z) };
		rc = ctl_send(c, &m, err);
		if (rc)
			return rc;
		c->slices_sent++;
		vox_progress_say(progress, "load", z + 1, vol->dz);
	}
	/* slices have no reply; a command that does waits until they are all in */
	return ctl_simple(c, VOX_MSG_PE_RELOAD_ORIG, err);
}

/* One band of a render's answer (merge.spans, or v1's merge.image) into @out; *@rows counts them. */
static int ctl_band(const struct vox_msg *m, struct vox_image *out, uint32_t *rows,
		    struct vox_err *err)
{
	struct vox_image_patch patch;
	int rc;

	if (m->type == VOX_MSG_MERGE_SPANS) {
		vox_msg_spans_patch(&m->u.spans, &patch);
		rc = vox_image_patch_apply(out, &patch, err);
		*rows += rc ? 0 : m->u.spans.nrows;
		return rc ? -EPROTO : 0;
	}
	if (m->type != VOX_MSG_MERGE_IMAGE)
		return vox_err_set(err, -EPROTO, "render: expected merge.spans, got %s",
				   vox_msg_name(m->type));
	rc = vox_msg_image_apply(&m->u.image, out, err);
	*rows += rc ? 0 : m->u.image.nrows;
	return rc;
}

int vox_ctl_render(struct vox_ctl *c, const struct vox_render_params *p, struct vox_image *out,
		   struct vox_err *err)
{
	return vox_ctl_render_method(c, p, NULL, out, err);
}

/*
 * Send the render and take its bands into @img, which must be @w x @h in
 * p->mode (the picture, or shear-warp's intermediate image).
 */
static int ctl_render_into(struct vox_ctl *c, const struct vox_render_params *p,
			   const struct vox_render_method *how, uint32_t w, uint32_t h,
			   struct vox_image *img, struct vox_err *err)
{
	struct vox_msg m = { .type = VOX_MSG_PE_RENDER };
	uint32_t rows = 0;
	char what[64];
	int rc;

	/* before anything else: the caller may not have made (or be able to make) the image */
	snprintf(what, sizeof(what), "render: a %ux%u %s image", w, h,
		 vox_mode_name(p->mode) ? vox_mode_name(p->mode) : "?");
	rc = vox_budget_check(c->mem_limit, c->slab_bytes +
				      vox_budget_image(w, h, p->mode, c->copies),
			      what, err);
	if (rc)
		return rc;
	if (img->w != w || img->h != h || img->mode != p->mode)
		return vox_err_set(err, -EINVAL, "render: image does not match the request");
	if (p->eye) {
		/* perspective (and stereo's offset eye) travel only in pe.render.eye */
		m.type = VOX_MSG_PE_RENDER_EYE;
		m.u.render_method = (struct vox_msg_render_method){
			{ ++c->request, *p },
			how ? *how : (struct vox_render_method){ VOX_METHOD_FORWARD, 0, { 0, 0, 0 } }
		};
	} else if (how && how->method != VOX_METHOD_FORWARD) {
		m.type = VOX_MSG_PE_RENDER_METHOD;
		m.u.render_method = (struct vox_msg_render_method){ { ++c->request, *p }, *how };
	} else {
		m.u.render = (struct vox_msg_render){ ++c->request, *p };
	}
	rc = ctl_send(c, &m, err);
	if (rc)
		return rc;
	vox_image_clear(img, 0, 0);
	while (rows < img->h) {
		rc = ctl_next(c, &m, err);
		if (rc)
			return rc;
		rc = ctl_band(&m, img, &rows, err);
		if (rc)
			return rc;
	}
	if (img->z0 != 0 || img->z1 != c->dz)
		return vox_err_set(err, -EPROTO, "render: the image covers slices [%u,%u) of %u",
				   img->z0, img->z1, c->dz);
	return 0;
}

int vox_ctl_render_method(struct vox_ctl *c, const struct vox_render_params *p,
			  const struct vox_render_method *how, struct vox_image *out,
			  struct vox_err *err)
{
	struct vox_sw_plan plan;
	struct vox_image *inter;
	int rc;

	if (!how || how->method != VOX_METHOD_SHEARWARP)
		return ctl_render_into(c, p, how, p->view.w, p->view.h, out, err);
	if (out->w != p->view.w || out->h != p->view.h || out->mode != p->mode)
		return vox_err_set(err, -EINVAL, "render: image does not match the request");
	/* shear-warp: the nodes' sheared slabs merge into one intermediate image, warped here once */
	rc = vox_shearwarp_plan(p, how->rot, &plan, err);
	if (rc)
		return rc;
	inter = vox_image_new(plan.iw, plan.ih, p->mode);
	if (!inter)
		return vox_err_set(err, -ENOMEM, "render: out of memory for a %ux%u intermediate image",
				   plan.iw, plan.ih);
	rc = ctl_render_into(c, p, how, plan.iw, plan.ih, inter, err);
	if (!rc)
		rc = vox_shearwarp_warp(p, &plan, inter, out, err);
	vox_image_free(inter);
	return rc;
}

int vox_ctl_histogram(struct vox_ctl *c, const struct vox_voi *voi, uint8_t threshold,
		      uint64_t bins[256], struct vox_err *err)
{
	struct vox_msg m = { .type = VOX_MSG_PE_HISTOGRAM };
	int rc;

	m.u.histreq = (struct vox_msg_histreq){ ++c->request, *voi, threshold };
	rc = ctl_ask(c, &m, err);
	if (rc)
		return rc;
	if (m.type != VOX_MSG_MERGE_HISTOGRAM)
		return vox_err_set(err, -EPROTO, "histogram: got %s", vox_msg_name(m.type));
	memcpy(bins, m.u.histogram.bins, sizeof(m.u.histogram.bins));
	return 0;
}

int vox_ctl_filter(struct vox_ctl *c, const struct vox_filter_params *p,
		   const struct vox_voi *voi, struct vox_err *err)
{
	struct vox_msg m = { .type = VOX_MSG_PE_FILTER };
	int rc = vox_filter_check(p, err);

	if (rc)
		return rc;
	m.u.filter = (struct vox_msg_filter){ ++c->request, *p, *voi };
	if (vox_msg_size(&m) == 0)
		return vox_err_set(err, -EINVAL, "filter %s: a kernel weight does not fit the wire (16 bits)",
				   vox_filter_name(p->op));
	return ctl_command_done(c, &m, err);
}

int vox_ctl_grey(struct vox_ctl *c, const struct vox_voi *voi, const uint8_t table[256],
		 struct vox_err *err)
{
	struct vox_msg m = { .type = VOX_MSG_PE_GREY_TRANSFORM };

	m.u.grey.request = ++c->request;
	m.u.grey.voi = *voi;
	memcpy(m.u.grey.table, table, sizeof(m.u.grey.table));
	return ctl_command_done(c, &m, err);
}

int vox_ctl_send_slice(struct vox_ctl *c, uint32_t z, uint8_t *out, struct vox_err *err)
{
	struct vox_msg m = { .type = VOX_MSG_PE_SEND_SLICE };
	int rc;

	if (z >= c->dz)
		return vox_err_set(err, -EINVAL, "slice %u: the volume has %u", z, c->dz);
	m.u.request = (struct vox_msg_request){ ++c->request, z };
	rc = ctl_ask(c, &m, err);
	if (rc)
		return rc;
	if (m.type != VOX_MSG_DATA_SLICE || m.u.slice.z != z || m.u.slice.dx != c->dx ||
	    m.u.slice.dy != c->dy)
		return vox_err_set(err, -EPROTO, "send slice %u: unexpected reply %s", z,
				   vox_msg_name(m.type));
	memcpy(out, m.u.slice.data, (size_t)c->dx * c->dy);
	return 0;
}

/* ---- region growing (v2) ------------------------------------------------ */

/*
 * One pe.region round: its merge.region into *@out, and with
 * VOX_REGION_LABELS the label slices before it into @label.
 */
static int ctl_region_round(struct vox_ctl *c, const struct vox_region_params *p, uint32_t round,
			    uint8_t flags, uint8_t *label, struct vox_msg_region_sums *out,
			    struct vox_err *err)
{
	const size_t sz = (size_t)c->dx * c->dy;
	struct vox_msg m = { .type = VOX_MSG_PE_REGION };
	uint32_t slices = 0;
	int rc;

	m.u.region = (struct vox_msg_region){ ++c->request, round, *p, flags };
	rc = ctl_ask(c, &m, err);
	while (!rc && m.type == VOX_MSG_DATA_SLICE) {
		if (!(flags & VOX_REGION_LABELS) || m.u.slice.z >= c->dz || m.u.slice.dx != c->dx ||
		    m.u.slice.dy != c->dy)
			return vox_err_set(err, -EPROTO, "region: unexpected label slice %u",
					   m.u.slice.z);
		if (label)
			memcpy(label + m.u.slice.z * sz, m.u.slice.data, sz);
		slices++;
		rc = ctl_next(c, &m, err);
	}
	if (rc)
		return rc;
	if (m.type != VOX_MSG_MERGE_REGION)
		return vox_err_set(err, -EPROTO, "region: got %s", vox_msg_name(m.type));
	if (m.u.region_sums.nodes != c->nodes)
		return vox_err_set(err, -EPROTO, "region: only %u of %u nodes answered",
				   m.u.region_sums.nodes, c->nodes);
	if ((flags & VOX_REGION_LABELS) && slices != c->dz)
		return vox_err_set(err, -EPROTO, "region: %u of %u label slices came", slices, c->dz);
	*out = m.u.region_sums;
	return 0;
}

int vox_ctl_region(struct vox_ctl *c, const struct vox_region_params *p, uint8_t *label,
		   struct vox_measure_sums *s, uint32_t *rounds, struct vox_err *err)
{
	struct vox_msg_region_sums r = { 0 };
	uint32_t round = 0;
	int rc = vox_region_check(p, c->dx, c->dy, c->dz, err);

	/* until a round labels nothing anywhere: then every border is settled */
	do
		rc = rc ? rc : ctl_region_round(c, p, round++, 0, NULL, &r, err);
	while (!rc && r.added > 0);
	if (!rc)
		rc = ctl_region_round(c, p, round++, VOX_REGION_MEASURE | VOX_REGION_LABELS, label,
				      &r, err);
	if (!rc && r.added)
		rc = vox_err_set(err, -EPROTO, "region: the measuring round still grew %llu voxels",
				 (unsigned long long)r.added);
	if (rc)
		return rc;
	*s = r.s;
	*rounds = round;
	return 0;
}

int vox_ctl_quit(struct vox_ctl *c, struct vox_err *err)
{
	struct vox_msg m = { .type = VOX_MSG_QUIT };
	struct vox_link_msg raw;
	int rc = ctl_send(c, &m, err);

	while (!rc) {
		rc = vox_link_recv_msg(c->link, &raw, &m, ctl_reply_ms(c));
		if (rc)
			return vox_err_set(err, rc, "quit: no echo from the cluster: %s",
					   strerror(-rc));
		if (!ctl_unasked(c, &raw, &m) && m.type == VOX_MSG_QUIT)
			return 0;
	}
	return rc;
}

void vox_ctl_link_stats(const struct vox_ctl *c, struct vox_link_stats *st)
{
	vox_link_stats(c->link, st);
}
