/*
 * Tests for firmware/node/distributor.c: one node started over pair links
 * with the test as its parent and as its fake children, so every object
 * the distributor sends down (or answers up) is seen as it left.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "link/frame.h"
#include "link/message.h"
#include "link/pair.h"
#include "node/node.h"
#include "support/cluster.h"

#define DZ 8u
#define DX 6u
#define DY 5u

struct rig {
	struct vox_node *node;
	struct vox_link *parent;                      /* our end of the node's upstream */
	struct vox_link *child[VOX_NODE_CHILDREN_MAX];/* our ends of its downstream links */
	unsigned nchild;
	int ms;                                       /* the longest any wait here may take */
};

/* Start node @id with children announcing @child_ids, and say hello on every link. */
static void rig_start(struct rig *r, uint16_t id, unsigned nchild, const uint16_t *child_ids)
{
	struct vox_link_opts root = { .node = VOX_NODE_ROOT }, me = { .node = id };
	struct vox_node_cfg cfg = { .id = id, .child_timeout_ms = 2000, .pin_cpu = -1 };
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

/* The next message on @l, which must be of @type. */
static void expect(struct rig *r, struct vox_link *l, uint16_t type, struct vox_link_msg *raw,
		   struct vox_msg *m)
{
	int rc = vox_link_recv_msg(l, raw, m, r->ms);

	if (rc)
		fail_msg("waiting for %s: %s", vox_msg_name(type), strerror(-rc));
	if (m->type != type)
		fail_msg("got %s, expected %s", vox_msg_name(m->type), vox_msg_name(type));
}

/* The next message on @l is a text saying @words. */
static void expect_text(struct rig *r, struct vox_link *l, const char *words)
{
	struct vox_link_msg raw;
	struct vox_msg m;
	char text[VOX_TEXT_MAX + 1];

	expect(r, l, VOX_MSG_MESSAGE, &raw, &m);
	memcpy(text, m.u.text.text, m.u.text.len);
	text[m.u.text.len] = '\0';
	if (!strstr(text, words))
		fail_msg("\"%s\" does not say \"%s\"", text, words);
}

static void expect_done(struct rig *r, struct vox_link *l, uint32_t request, int status,
			uint32_t nodes)
{
	struct vox_link_msg raw;
	struct vox_msg m;

	expect(r, l, VOX_MSG_MERGE_DONE, &raw, &m);
	assert_int_equal(m.u.done.request, request);
	assert_int_equal(m.u.done.status, status);
	assert_int_equal(m.u.done.nodes, nodes);
}

/* Nothing arrives on @l for a while. */
static void expect_nothing(struct vox_link *l)
{
	struct vox_link_msg raw;

	assert_int_equal(vox_link_recv(l, &raw, 200), -ETIMEDOUT);
}

static void send_msg(struct rig *r, struct vox_link *l, uint16_t dst, const struct vox_msg *m)
{
	assert_int_equal(vox_link_send_msg(l, dst, m, r->ms), 0);
}

/*
 * Setup for @count nodes in a pipeline 1 -> 2 -> ... over DZ slices;
 * @edit (may be NULL) breaks the table first.
 */
static void send_setup(struct rig *r, uint32_t request, unsigned count,
		       void (*edit)(struct vox_msg_setup *s))
{
	struct vox_msg *m = calloc(1, sizeof(*m));

	assert_non_null(m);
	m->type = VOX_MSG_SETUP;
	m->u.setup = (struct vox_msg_setup){ .request = request, .dx = DX, .dy = DY, .dz = DZ,
					     .topology = VOX_TOPO_PIPELINE,
					     .count = (uint16_t)count };
	for (unsigned i = 0; i < count; i++)
		m->u.setup.nodes[i] = (struct vox_msg_node){ (uint16_t)(i + 1), (uint16_t)i,
							     i * DZ / count, (i + 1) * DZ / count };
	if (edit)
		edit(&m->u.setup);
	send_msg(r, r->parent, VOX_NODE_BROADCAST, m);
	free(m);
}

/* A fake child's answer: merge.done for @request. */
static void child_done(struct rig *r, unsigned k, uint32_t request, int status, uint32_t nodes)
{
	struct vox_msg m = { .type = VOX_MSG_MERGE_DONE };

	m.u.done = (struct vox_msg_done){ request, status, nodes };
	send_msg(r, r->child[k], VOX_NODE_ROOT, &m);
}

/* Quit: every fake child sees it and echoes it, the node echoes it up and ends cleanly. */
static void rig_quit(struct rig *r)
{
	struct vox_msg q = { .type = VOX_MSG_QUIT };
	struct vox_link_msg raw;
	struct vox_msg m;

	send_msg(r, r->parent, VOX_NODE_BROADCAST, &q);
	for (unsigned k = 0; k < r->nchild; k++) {
		expect(r, r->child[k], VOX_MSG_QUIT, &raw, &m);
		send_msg(r, r->child[k], VOX_NODE_ROOT, &q);
	}
	expect(r, r->parent, VOX_MSG_QUIT, &raw, &m);
	assert_int_equal(vox_node_join(r->node, NULL), 0);
	vox_link_free(r->parent);
	for (unsigned k = 0; k < r->nchild; k++)
		vox_link_free(r->child[k]);
}

static void send_load(struct rig *r, uint32_t request, uint32_t z, uint8_t fill)
{
	uint8_t data[DX * DY];
	struct vox_msg m = { .type = VOX_MSG_PE_LOAD_SLICE };

	memset(data, fill, sizeof(data));
	m.u.slice = (struct vox_msg_slice){ request, z, DX, DY, data };
	send_msg(r, r->parent, VOX_NODE_BROADCAST, &m);
}

static void send_request(struct rig *r, uint16_t type, uint32_t request, uint32_t arg)
{
	struct vox_msg m = { .type = type };

	m.u.request = (struct vox_msg_request){ request, arg };
	send_msg(r, r->parent, VOX_NODE_BROADCAST, &m);
}

static void test_distributor_forwards_setup_and_answers_for_its_subtree(void **state)
{
	const uint16_t ids[] = { 2 };
	struct vox_link_msg raw;
	struct vox_msg m;
	struct rig r;

	(void)state;
	rig_start(&r, 1, 1, ids);
	send_setup(&r, 7, 2, NULL);
	expect(&r, r.child[0], VOX_MSG_SETUP, &raw, &m);
	assert_int_equal(m.u.setup.request, 7);
	assert_int_equal(m.u.setup.count, 2);
	child_done(&r, 0, 7, 0, 1);
	expect_done(&r, r.parent, 7, 0, 2);
	rig_quit(&r);
}

static void test_distributor_keeps_its_slices_and_routes_the_others_down(void **state)
{
	const uint16_t ids[] = { 2 };
	struct vox_link_msg raw;
	struct vox_msg m;
	struct rig r;

	(void)state;
	rig_start(&r, 1, 1, ids);
	send_setup(&r, 1, 2, NULL);   /* node 1: [0,4), node 2: [4,8) */
	expect(&r, r.child[0], VOX_MSG_SETUP, &raw, &m);
	child_done(&r, 0, 1, 0, 1);
	expect_done(&r, r.parent, 1, 0, 2);

	send_load(&r, 2, 5, 0x55);
	expect(&r, r.child[0], VOX_MSG_PE_LOAD_SLICE, &raw, &m);
	assert_int_equal(m.u.slice.z, 5);
	assert_int_equal(m.u.slice.data[0], 0x55);
	send_load(&r, 3, 1, 0x11);     /* ours: the child never sees it */
	send_request(&r, VOX_MSG_PE_SEND_SLICE, 4, 1);
	expect(&r, r.parent, VOX_MSG_DATA_SLICE, &raw, &m);
	assert_int_equal(m.u.slice.request, 4);
	assert_int_equal(m.u.slice.z, 1);
	assert_int_equal(raw.src, 1);
	for (unsigned i = 0; i < DX * DY; i++)
		assert_int_equal(m.u.slice.data[i], 0x11);
	send_request(&r, VOX_MSG_PE_SEND_SLICE, 5, 6);
	expect(&r, r.child[0], VOX_MSG_PE_SEND_SLICE, &raw, &m);
	assert_int_equal(m.u.request.arg, 6);
	expect_nothing(r.child[0]);
	rig_quit(&r);
}

static void test_distributor_forwards_commands_to_every_child(void **state)
{
	const uint16_t ids[] = { 2, 3 };
	const uint16_t types[] = { VOX_MSG_PE_RELOAD_ORIG, VOX_MSG_PE_RESULT_AS_ORIG };
	struct vox_link_msg raw;
	struct vox_msg m;
	struct rig r;

	(void)state;
	rig_start(&r, 1, 2, ids);
	for (size_t t = 0; t < 2; t++) {
		send_request(&r, types[t], 10 + (uint32_t)t, 0);
		for (unsigned k = 0; k < 2; k++) {
			expect(&r, r.child[k], types[t], &raw, &m);
			assert_int_equal(m.u.request.request, 10 + t);
			child_done(&r, k, 10 + (uint32_t)t, 0, 1);
		}
		/* before any setup our own part fails, the children's count */
		expect_done(&r, r.parent, 10 + (uint32_t)t, -EINVAL, 2);
	}
	rig_quit(&r);
}

static void test_distributor_answers_an_unknown_message_with_a_text(void **state)
{
	struct vox_msg m = { .type = VOX_MSG_MERGE_DONE };
	struct rig r;

	(void)state;
	rig_start(&r, 1, 0, NULL);
	m.u.done = (struct vox_msg_done){ 3, 0, 1 };
	send_msg(&r, r.parent, VOX_NODE_BROADCAST, &m);
	expect_text(&r, r.parent, "unexpected merge.done from upstream, ignored");
	rig_quit(&r);
}

static void test_distributor_reports_a_slice_no_node_below_holds(void **state)
{
	struct rig r;

	(void)state;
	/* the table gives slices [4,8) to node 2, but no child link leads there */
	rig_start(&r, 1, 0, NULL);
	send_setup(&r, 1, 2, NULL);
	expect_done(&r, r.parent, 1, 0, 1);
	send_load(&r, 2, 6, 1);
	expect_text(&r, r.parent, "slice 6: no node below holds it");
	rig_quit(&r);
}

static void duplicate_node(struct vox_msg_setup *s)
{
	s->nodes[1].node = 1;
}

static void test_distributor_refuses_a_bad_setup_table_saying_why(void **state)
{
	const uint16_t ids[] = { 2 };
	struct vox_link_msg raw;
	struct vox_msg m;
	struct rig r;

	(void)state;
	rig_start(&r, 1, 1, ids);
	send_setup(&r, 4, 2, duplicate_node);
	expect_text(&r, r.parent, "setup: node 1 is listed twice");
	expect(&r, r.child[0], VOX_MSG_SETUP, &raw, &m);
	child_done(&r, 0, 4, -EINVAL, 0);
	expect_done(&r, r.parent, 4, -EINVAL, 0);
	/* after the refusal, a good setup is taken as usual */
	send_setup(&r, 5, 1, NULL);
	expect(&r, r.child[0], VOX_MSG_SETUP, &raw, &m);
	child_done(&r, 0, 5, 0, 1);
	expect_done(&r, r.parent, 5, 0, 2);
	rig_quit(&r);
}

static void test_distributor_routes_a_halo_slice_down_towards_its_node(void **state)
{
	const uint16_t ids[] = { 2 };
	uint8_t data[DX * DY] = { 9 };
	struct vox_msg s = { .type = VOX_MSG_DATA_SLICE };
	struct vox_link_msg raw;
	struct vox_msg m;
	struct rig r;

	(void)state;
	rig_start(&r, 1, 1, ids);
	send_setup(&r, 1, 3, NULL);  /* 1 -> 2 -> 3 */
	expect(&r, r.child[0], VOX_MSG_SETUP, &raw, &m);
	child_done(&r, 0, 1, 0, 2);
	expect_done(&r, r.parent, 1, 0, 3);
	s.u.slice = (struct vox_msg_slice){ 2, 3, DX, DY, data };
	send_msg(&r, r.parent, 3, &s);
	expect(&r, r.child[0], VOX_MSG_DATA_SLICE, &raw, &m);
	assert_int_equal(raw.dst, 3);
	assert_int_equal(m.u.slice.z, 3);
	assert_int_equal(m.u.slice.data[0], 9);
	/* a node outside our subtree: dropped, saying so */
	send_msg(&r, r.parent, 9, &s);
	expect_text(&r, r.parent, "data.slice for node 9: not in this subtree, dropped");
	rig_quit(&r);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_distributor_forwards_setup_and_answers_for_its_subtree),
		cmocka_unit_test(test_distributor_keeps_its_slices_and_routes_the_others_down),
		cmocka_unit_test(test_distributor_forwards_commands_to_every_child),
		cmocka_unit_test(test_distributor_answers_an_unknown_message_with_a_text),
		cmocka_unit_test(test_distributor_reports_a_slice_no_node_below_holds),
		cmocka_unit_test(test_distributor_refuses_a_bad_setup_table_saying_why),
		cmocka_unit_test(test_distributor_routes_a_halo_slice_down_towards_its_node),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
