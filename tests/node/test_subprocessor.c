/*
 * Tests for firmware/node/subprocessor.c: the wire values a hostile or
 * broken root can put in a frame.  One node runs over pair links with the
 * test as its root; each bad request is answered with a message naming
 * what was wrong and a merge.done carrying the error, and the node goes on
 * serving (the next request works, the quit is orderly).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "common/budget.h"
#include "common/geometry.h"
#include "link/message.h"
#include "support/noderig.h"

#define DX 8u
#define DY 8u
#define DZ 8u

/* Setup for node 1 alone over DX*DY*DZ, answered, and every slice loaded with @fill. */
static void setup_and_load(struct rig *r, uint8_t fill)
{
	struct vox_msg *m = calloc(1, sizeof(*m));
	uint8_t data[DX * DY];

	assert_non_null(m);
	m->type = VOX_MSG_SETUP;
	m->u.setup = (struct vox_msg_setup){ .request = 1, .dx = DX, .dy = DY, .dz = DZ,
					     .topology = VOX_TOPO_PIPELINE, .count = 1 };
	m->u.setup.nodes[0] = (struct vox_msg_node){ 1, 0, 0, DZ };
	rig_send(r, r->parent, VOX_NODE_BROADCAST, m);
	rig_expect_done(r, r->parent, 1, 0, 1);
	memset(data, fill, sizeof(data));
	for (uint32_t z = 0; z < DZ; z++) {
		m->type = VOX_MSG_PE_LOAD_SLICE;
		m->u.slice = (struct vox_msg_slice){ 0, z, DX, DY, data };
		rig_send(r, r->parent, VOX_NODE_BROADCAST, m);
	}
	free(m);
}

static void send_render(struct rig *r, uint32_t request, const struct vox_render_params *p)
{
	struct vox_msg m = { .type = VOX_MSG_PE_RENDER };

	m.u.render = (struct vox_msg_render){ request, *p };
	rig_send(r, r->parent, VOX_NODE_BROADCAST, &m);
}

/* A good render of the whole volume, answered by its image and merge.done. */
static void render_works(struct rig *r, uint32_t request)
{
	struct vox_render_params p = { .mode = VOX_MODE_MIP, .voi = vox_voi_all(DX, DY, DZ) };
	struct vox_link_msg raw;
	struct vox_msg m;

	assert_int_equal(vox_view_init(&p.view, DX, DY, DZ, 0, 0, 0, 0, NULL), 0);
	send_render(r, request, &p);
	do {
		rig_expect(r, r->parent, VOX_MSG_MERGE_SPANS, &raw, &m);
		assert_int_equal(m.u.spans.request, request);
	} while (m.u.spans.row0 + m.u.spans.nrows < p.view.h);
}

static void test_subprocessor_answers_an_int32_min_divisor_and_lives(void **state)
{
	struct vox_msg m = { .type = VOX_MSG_PE_FILTER };
	struct rig r;

	(void)state;
	rig_start(&r, 1, 0, NULL, 2000);
	setup_and_load(&r, 100);
	m.u.filter.request = 2;
	m.u.filter.p.op = VOX_FILTER_CONV;
	m.u.filter.p.kernel.w[13] = 1;
	m.u.filter.p.kernel.divisor = INT32_MIN;   /* 2 |d| = 2^32: a SIGFPE once */
	m.u.filter.voi = vox_voi_all(DX, DY, DZ);
	rig_send(&r, r.parent, VOX_NODE_BROADCAST, &m);
	rig_expect_text(&r, r.parent, "divisor -2147483648 outside", 1);
	rig_expect_done(&r, r.parent, 2, -EINVAL, 0);
	render_works(&r, 3);
	rig_quit(&r);
}

static void test_subprocessor_answers_int32_min_steps_and_lives(void **state)
{
	struct vox_render_params p = { .mode = VOX_MODE_VIEW, .voi = vox_voi_all(DX, DY, DZ) };
	struct rig r;

	(void)state;
	rig_start(&r, 1, 0, NULL, 2000);
	setup_and_load(&r, 100);
	assert_int_equal(vox_view_init(&p.view, DX, DY, DZ, 0, 0, 0, 0, NULL), 0);
	for (int a = 0; a < 3; a++)
		for (int k = 0; k < 3; k++)
			p.view.step[a][k] = INT32_MIN;
	p.view.origin[0] = p.view.origin[1] = p.view.origin[2] = INT32_MIN;
	send_render(&r, 2, &p);
	rig_expect_text(&r, r.parent, "step[0][0] = -2147483648 outside", 1);
	rig_expect_done(&r, r.parent, 2, -EINVAL, 0);
	render_works(&r, 3);
	rig_quit(&r);
}

/* pe.region (v2): a seed or VOI beyond the node's volume is refused before a voxel is read. */
static void test_subprocessor_refuses_a_region_outside_its_volume_and_lives(void **state)
{
	struct vox_msg m = { .type = VOX_MSG_PE_REGION };
	struct vox_link_msg raw;
	struct vox_msg got;
	struct rig r;

	(void)state;
	rig_start(&r, 1, 0, NULL, 2000);
	setup_and_load(&r, 100);
	m.u.region = (struct vox_msg_region){ 2, 0, { { 4000, 1, 1 }, 1, 255, 6,
						     { 0, 4096, 0, DY, 0, DZ } }, 0 };
	rig_send(&r, r.parent, VOX_NODE_BROADCAST, &m);
	rig_expect_text(&r, r.parent, "region", 1);
	rig_expect_done(&r, r.parent, 2, -EINVAL, 0);
	m.u.region.p.voi = vox_voi_all(DX, DY, DZ);
	m.u.region.p.seed[0] = DX;
	m.u.region.request = 3;
	rig_send(&r, r.parent, VOX_NODE_BROADCAST, &m);
	rig_expect_text(&r, r.parent, "outside the VOI", 1);
	rig_expect_done(&r, r.parent, 3, -EINVAL, 0);
	/* a good one after them: the whole volume of 100s, measured, its labels sent up */
	m.u.region.p.seed[0] = 1;
	m.u.region.request = 4;
	m.u.region.flags = VOX_REGION_MEASURE | VOX_REGION_LABELS;
	rig_send(&r, r.parent, VOX_NODE_BROADCAST, &m);
	for (uint32_t z = 0; z < DZ; z++) {
		rig_expect(&r, r.parent, VOX_MSG_DATA_SLICE, &raw, &got);
		assert_int_equal(got.u.slice.z, z);
		assert_int_equal(got.u.slice.data[0], 1);
	}
	rig_expect(&r, r.parent, VOX_MSG_MERGE_REGION, &raw, &got);
	assert_int_equal(got.u.region_sums.request, 4);
	assert_int_equal(got.u.region_sums.added, DX * DY * DZ);
	assert_int_equal(got.u.region_sums.s.voxels, DX * DY * DZ);
	assert_int_equal(got.u.region_sums.s.faces, 6 * DX * DY);
	render_works(&r, 5);
	rig_quit(&r);
}

static void test_subprocessor_refuses_a_render_above_its_memory_limit(void **state)
{
	struct vox_render_params p = { .mode = VOX_MODE_MEAN, .voi = vox_voi_all(DX, DY, DZ) };
	struct rig r;

	(void)state;
	rig_start_limited(&r, 1, 0, NULL, 2000, 64 * VOX_BUDGET_MIB);
	setup_and_load(&r, 100);
	/* 128 bytes on the wire asking for 16384^2 * 9 bytes = 2.3 GiB */
	assert_int_equal(vox_view_init(&p.view, DX, DY, DZ, 0, 0, 0, VOX_IMAGE_MAX, NULL), 0);
	send_render(&r, 2, &p);
	rig_expect_text(&r, r.parent, "render: a 16384x16384 mean image needs 2305 MiB, above the node memory limit of 64 MiB", 1);
	rig_expect_done(&r, r.parent, 2, -ENOMEM, 0);
	render_works(&r, 3);
	rig_quit(&r);
}

static void test_subprocessor_refuses_a_setup_above_its_memory_limit(void **state)
{
	struct vox_msg *m = calloc(1, sizeof(*m));
	struct rig r;

	(void)state;
	assert_non_null(m);
	rig_start_limited(&r, 1, 0, NULL, 2000, 64 * VOX_BUDGET_MIB);
	m->type = VOX_MSG_SETUP;
	m->u.setup = (struct vox_msg_setup){ .request = 1, .dx = 4096, .dy = 4096, .dz = 16,
					     .topology = VOX_TOPO_PIPELINE, .count = 1 };
	m->u.setup.nodes[0] = (struct vox_msg_node){ 1, 0, 0, 16 };
	rig_send(&r, r.parent, VOX_NODE_BROADCAST, m);
	free(m);
	rig_expect_text(&r, r.parent, "setup: a 4096x4096x16 slab needs 513 MiB, above the node memory limit of 64 MiB", 1);
	rig_expect_done(&r, r.parent, 1, -ENOMEM, 0);
	/* a setup that fits is taken after the refusal */
	setup_and_load(&r, 100);
	render_works(&r, 3);
	rig_quit(&r);
}

static void test_budget_sums_cannot_wrap_for_any_wire_value(void **state)
{
	(void)state;
	assert_int_equal(vox_budget_slab(UINT32_MAX, UINT32_MAX, UINT32_MAX), UINT64_MAX);
	assert_int_equal(vox_budget_image(UINT32_MAX, 2, VOX_MODE_MEAN, 3), UINT64_MAX);
	assert_true(vox_budget_slab(4096, 4096, 4096) == 2 * (UINT64_C(1) << 36) + 4096ull * 4096 * 6);
	assert_int_equal(vox_budget_check(0, UINT64_MAX, "anything", NULL), 0);
	assert_int_equal(vox_budget_check(100, 101, "x", NULL), -ENOMEM);
	assert_true(vox_budget_default(4) > 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_subprocessor_answers_an_int32_min_divisor_and_lives),
		cmocka_unit_test(test_subprocessor_answers_int32_min_steps_and_lives),
		cmocka_unit_test(test_subprocessor_refuses_a_region_outside_its_volume_and_lives),
		cmocka_unit_test(test_subprocessor_refuses_a_render_above_its_memory_limit),
		cmocka_unit_test(test_subprocessor_refuses_a_setup_above_its_memory_limit),
		cmocka_unit_test(test_budget_sums_cannot_wrap_for_any_wire_value),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
