#include "noderig.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <string.h>

#include "cluster.h"
#include "link/pair.h"

void rig_start(struct rig *r, uint16_t id, unsigned nchild, const uint16_t *child_ids,
	       int timeout_ms)
{
	rig_start_limited(r, id, nchild, child_ids, timeout_ms, 0);
}

void rig_start_limited(struct rig *r, uint16_t id, unsigned nchild, const uint16_t *child_ids,
		       int timeout_ms, uint64_t mem_limit)
{
	struct vox_link_opts root = { .node = VOX_NODE_ROOT }, me = { .node = id };
	struct vox_node_cfg cfg = { .id = id, .child_timeout_ms = timeout_ms, .pin_cpu = -1,
				    .mem_limit = mem_limit };
	struct vox_link *ends[2];
	struct vox_msg_hello peer;
	struct vox_err err = { 0 };

	memset(r, 0, sizeof(*r));
	r->ms = 5000 * cluster_time_scale();
	r->nchild = nchild;
	assert_int_equal(vox_pair_new(&root, &me, ends), 0);
	r->parent = ends[0];
	cfg.up = ends[1];
	for (unsigned k = 0; k < nchild; k++) {
		struct vox_link_opts c = { .node = child_ids[k] };

		assert_int_equal(vox_pair_new(&me, &c, ends), 0);
		cfg.down[k] = ends[0];
		r->child[k] = ends[1];
	}
	r->node = vox_node_start(&cfg, &err);
	if (!r->node)
		fail_msg("node start: %s", err.msg);
	assert_int_equal(vox_link_hello(r->parent, VOX_ROLE_ROOT, r->ms, &peer, NULL), 0);
	assert_int_equal(peer.node, id);
	for (unsigned k = 0; k < nchild; k++) {
		assert_int_equal(vox_link_hello(r->child[k], VOX_ROLE_NODE, r->ms, &peer, NULL), 0);
		assert_int_equal(peer.node, id);
	}
}

void rig_expect(struct rig *r, struct vox_link *l, uint16_t type, struct vox_link_msg *raw,
		struct vox_msg *m)
{
	int rc = vox_link_recv_msg(l, raw, m, r->ms);

	if (rc)
		fail_msg("waiting for %s: %s", vox_msg_name(type), strerror(-rc));
	if (m->type != type)
		fail_msg("got %s, expected %s", vox_msg_name(m->type), vox_msg_name(type));
}

void rig_expect_text(struct rig *r, struct vox_link *l, const char *words, int src)
{
	struct vox_link_msg raw;
	struct vox_msg m;
	char text[VOX_TEXT_MAX + 1];

	rig_expect(r, l, VOX_MSG_MESSAGE, &raw, &m);
	memcpy(text, m.u.text.text, m.u.text.len);
	text[m.u.text.len] = '\0';
	if (!strstr(text, words))
		fail_msg("\"%s\" does not say \"%s\"", text, words);
	if (src >= 0)
		assert_int_equal(raw.src, src);
}

void rig_expect_done(struct rig *r, struct vox_link *l, uint32_t request, int status,
		     uint32_t nodes)
{
	struct vox_link_msg raw;
	struct vox_msg m;

	rig_expect(r, l, VOX_MSG_MERGE_DONE, &raw, &m);
	assert_int_equal(m.u.done.request, request);
	assert_int_equal(m.u.done.status, status);
	assert_int_equal(m.u.done.nodes, nodes);
}

void rig_send(struct rig *r, struct vox_link *l, uint16_t dst, const struct vox_msg *m)
{
	assert_int_equal(vox_link_send_msg(l, dst, m, r->ms), 0);
}

void rig_child_done(struct rig *r, unsigned k, uint32_t request, int status, uint32_t nodes)
{
	struct vox_msg m = { .type = VOX_MSG_MERGE_DONE };

	m.u.done = (struct vox_msg_done){ request, status, nodes };
	rig_send(r, r->child[k], VOX_NODE_ROOT, &m);
}

void rig_quit(struct rig *r)
{
	struct vox_msg q = { .type = VOX_MSG_QUIT };
	struct vox_link_msg raw;
	struct vox_msg m;

	rig_send(r, r->parent, VOX_NODE_BROADCAST, &q);
	for (unsigned k = 0; k < r->nchild; k++) {
		if (r->lost[k])
			continue;
		rig_expect(r, r->child[k], VOX_MSG_QUIT, &raw, &m);
		rig_send(r, r->child[k], VOX_NODE_ROOT, &q);
	}
	rig_expect(r, r->parent, VOX_MSG_QUIT, &raw, &m);
	assert_int_equal(vox_node_join(r->node, &r->final), 0);
	vox_link_free(r->parent);
	for (unsigned k = 0; k < r->nchild; k++)
		vox_link_free(r->child[k]);
}
