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
#include "support/noderig.h"

#define DZ 8u
#define DX 6u
#define DY 5u

/* Nothing arrives on @l for a while. */
static void expect_nothing(struct vox_link *l)
{
	struct vox_link_msg raw;

	assert_int_equal(vox_link_recv(l, &raw, 200), -ETIMEDOUT);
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
	rig_send(r, r->parent, VOX_NODE_BROADCAST, m);
	free(m);
}

static void send_load(struct rig *r, uint32_t request, uint32_t z, uint8_t fill)
{
	uint8_t data[DX * DY];
	struct vox_msg m = { .type = VOX_MSG_PE_LOAD_SLICE };

	memset(data, fill, sizeof(data));
	m.u.slice = (struct vox_msg_slice){ request, z, DX, DY, data };
	rig_send(r, r->parent, VOX_NODE_BROADCAST, &m);
}

static void send_request(struct rig *r, uint16_t type, uint32_t request, uint32_t arg)
{
	struct vox_msg m = { .type = type };

	m.u.request = (struct vox_msg_request){ request, arg };
	rig_send(r, r->parent, VOX_NODE_BROADCAST, &m);
}

static void test_distributor_forwards_setup_and_answers_for_its_subtree(void **state)
{
	const uint16_t ids[] = { 2 };
	struct vox_link_msg raw;
	struct vox_msg m;
	struct rig r;

	(void)state;
	rig_start(&r, 1, 1, ids, 2000);
	send_setup(&r, 7, 2, NULL);
	rig_expect(&r, r.child[0], VOX_MSG_SETUP, &raw, &m);
	assert_int_equal(m.u.setup.request, 7);
	assert_int_equal(m.u.setup.count, 2);
	rig_child_done(&r, 0, 7, 0, 1);
	rig_expect_done(&r, r.parent, 7, 0, 2);
	rig_quit(&r);
}

static void test_distributor_keeps_its_slices_and_routes_the_others_down(void **state)
{
	const uint16_t ids[] = { 2 };
	struct vox_link_msg raw;
	struct vox_msg m;
	struct rig r;

	(void)state;
	rig_start(&r, 1, 1, ids, 2000);
	send_setup(&r, 1, 2, NULL);   /* node 1: [0,4), node 2: [4,8) */
	rig_expect(&r, r.child[0], VOX_MSG_SETUP, &raw, &m);
	rig_child_done(&r, 0, 1, 0, 1);
	rig_expect_done(&r, r.parent, 1, 0, 2);

	send_load(&r, 2, 5, 0x55);
	rig_expect(&r, r.child[0], VOX_MSG_PE_LOAD_SLICE, &raw, &m);
	assert_int_equal(m.u.slice.z, 5);
	assert_int_equal(m.u.slice.data[0], 0x55);
	send_load(&r, 3, 1, 0x11);     /* ours: the child never sees it */
	send_request(&r, VOX_MSG_PE_SEND_SLICE, 4, 1);
	rig_expect(&r, r.parent, VOX_MSG_DATA_SLICE, &raw, &m);
	assert_int_equal(m.u.slice.request, 4);
	assert_int_equal(m.u.slice.z, 1);
	assert_int_equal(raw.src, 1);
	for (unsigned i = 0; i < DX * DY; i++)
		assert_int_equal(m.u.slice.data[i], 0x11);
	send_request(&r, VOX_MSG_PE_SEND_SLICE, 5, 6);
	rig_expect(&r, r.child[0], VOX_MSG_PE_SEND_SLICE, &raw, &m);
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
	rig_start(&r, 1, 2, ids, 2000);
	for (size_t t = 0; t < 2; t++) {
		send_request(&r, types[t], 10 + (uint32_t)t, 0);
		for (unsigned k = 0; k < 2; k++) {
			rig_expect(&r, r.child[k], types[t], &raw, &m);
			assert_int_equal(m.u.request.request, 10 + t);
			rig_child_done(&r, k, 10 + (uint32_t)t, 0, 1);
		}
		/* before any setup our own part fails, the children's count */
		rig_expect_done(&r, r.parent, 10 + (uint32_t)t, -EINVAL, 2);
	}
	rig_quit(&r);
}

static void test_distributor_answers_an_unknown_message_with_a_text(void **state)
{
	struct vox_msg m = { .type = VOX_MSG_MERGE_DONE };
	struct rig r;

	(void)state;
	rig_start(&r, 1, 0, NULL, 2000);
	m.u.done = (struct vox_msg_done){ 3, 0, 1 };
	rig_send(&r, r.parent, VOX_NODE_BROADCAST, &m);
	rig_expect_text(&r, r.parent, "unexpected merge.done from upstream, ignored", -1);
	rig_quit(&r);
}

static void test_distributor_reports_a_slice_no_node_below_holds(void **state)
{
	struct rig r;

	(void)state;
	/* the table gives slices [4,8) to node 2, but no child link leads there */
	rig_start(&r, 1, 0, NULL, 2000);
	send_setup(&r, 1, 2, NULL);
	rig_expect_done(&r, r.parent, 1, 0, 1);
	send_load(&r, 2, 6, 1);
	rig_expect_text(&r, r.parent, "slice 6: no node below holds it", -1);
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
	rig_start(&r, 1, 1, ids, 2000);
	send_setup(&r, 4, 2, duplicate_node);
	rig_expect_text(&r, r.parent, "setup: node 1 is listed twice", -1);
	rig_expect(&r, r.child[0], VOX_MSG_SETUP, &raw, &m);
	rig_child_done(&r, 0, 4, -EINVAL, 0);
	rig_expect_done(&r, r.parent, 4, -EINVAL, 0);
	/* after the refusal, a good setup is taken as usual */
	send_setup(&r, 5, 1, NULL);
	rig_expect(&r, r.child[0], VOX_MSG_SETUP, &raw, &m);
	rig_child_done(&r, 0, 5, 0, 1);
	rig_expect_done(&r, r.parent, 5, 0, 2);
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
	rig_start(&r, 1, 1, ids, 2000);
	send_setup(&r, 1, 3, NULL);  /* 1 -> 2 -> 3 */
	rig_expect(&r, r.child[0], VOX_MSG_SETUP, &raw, &m);
	rig_child_done(&r, 0, 1, 0, 2);
	rig_expect_done(&r, r.parent, 1, 0, 3);
	s.u.slice = (struct vox_msg_slice){ 2, 3, DX, DY, data };
	rig_send(&r, r.parent, 3, &s);
	rig_expect(&r, r.child[0], VOX_MSG_DATA_SLICE, &raw, &m);
	assert_int_equal(raw.dst, 3);
	assert_int_equal(m.u.slice.z, 3);
	assert_int_equal(m.u.slice.data[0], 9);
	/* a node outside our subtree: dropped, saying so */
	rig_send(&r, r.parent, 9, &s);
	rig_expect_text(&r, r.parent, "data.slice for node 9: not in this subtree, dropped", -1);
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
