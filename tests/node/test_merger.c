/*
 * Tests for firmware/node/merger.c: one node started over pair links with
 * the test as its parent and as its fake children, which answer with
 * bands, messages and halo slices of their own choosing.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common/image.h"
#include "link/frame.h"
#include "link/message.h"
#include "link/pair.h"
#include "node/node.h"
#include "node/render.h"
#include "support/cluster.h"
#include "support/noderig.h"
#include "support/scene.h"

#define DX 24u
#define DY 20u
#define DZ 12u
#define SIZE 384u    /* image edge: several bands of VOX_NODE_BAND_BYTES */

/* A typed merge.lost (protocol v2) from node 1 naming node @node, slices [@z0, @z1) and @error. */
static void expect_lost(struct rig *r, uint16_t node, uint32_t z0, uint32_t z1, int error)
{
	struct vox_link_msg raw;
	struct vox_msg m;

	rig_expect(r, r->parent, VOX_MSG_MERGE_LOST, &raw, &m);
	assert_int_equal(raw.src, 1);
	assert_int_equal(m.u.lost.node, node);
	assert_int_equal(m.u.lost.z0, z0);
	assert_int_equal(m.u.lost.z1, z1);
	assert_int_equal(m.u.lost.error, error);
}

/* merge.done {@request, @status, @nodes} from the node, upstream. */
static void expect_done(struct rig *r, uint32_t request, int status, uint32_t nodes)
{
	rig_expect_done(r, r->parent, request, status, nodes);
}

/* Send @type to the node; every live fake child sees it come down. */
static void command(struct rig *r, struct vox_msg *m)
{
	struct vox_link_msg raw;
	struct vox_msg got;

	rig_send(r, r->parent, VOX_NODE_BROADCAST, m);
	for (unsigned k = 0; k < r->nchild; k++)
		if (!r->lost[k])
			rig_expect(r, r->child[k], m->type, &raw, &got);
}

/*
 * Setup of @count nodes with the node table @table (node, parent, slab
 * index) over DZ slices cut in @count slabs; children answer at once.
 */
static void setup(struct rig *r, uint8_t topology, unsigned count, const uint16_t table[][3],
		  bool answer)
{
	struct vox_msg *m = calloc(1, sizeof(*m));

	assert_non_null(m);
	m->type = VOX_MSG_SETUP;
	m->u.setup = (struct vox_msg_setup){ .request = 1, .dx = DX, .dy = DY, .dz = DZ,
					     .topology = topology, .count = (uint16_t)count };
	for (unsigned i = 0; i < count; i++)
		m->u.setup.nodes[i] = (struct vox_msg_node){ table[i][0], table[i][1],
							     table[i][2] * DZ / count,
							     (table[i][2] + 1u) * DZ / count };
	command(r, m);
	free(m);
	for (unsigned k = 0; answer && k < r->nchild; k++)
		rig_child_done(r, k, 1, 0, 1);
}

/* The node's own slices [z0, z1) of @v, loaded from upstream. */
static void load(struct rig *r, const struct vox_volume *v, uint32_t z0, uint32_t z1)
{
	for (uint32_t z = z0; z < z1; z++) {
		struct vox_msg m = { .type = VOX_MSG_PE_LOAD_SLICE };

		m.u.slice = (struct vox_msg_slice){ 2, z, DX, DY, v->src + (size_t)z * DX * DY };
		rig_send(r, r->parent, VOX_NODE_BROADCAST, &m);
	}
}

static void params(struct vox_render_params *p)
{
	memset(p, 0, sizeof(*p));
	p->mode = VOX_MODE_VIEW;
	p->voi = vox_voi_all(DX, DY, DZ);
	p->threshold = 30;
	assert_int_equal(vox_view_init(&p->view, DX, DY, DZ, 30, 50, 20, SIZE, NULL), 0);
}

static uint32_t band_rows(const struct vox_render_params *p)
{
	size_t rows = VOX_NODE_BAND_BYTES / ((size_t)p->view.w * vox_image_pixel_bytes(p->mode));

	rows = rows ? rows : 1;
	return rows > p->view.h ? p->view.h : (uint32_t)rows;
}

/*
 * Fake child @k's answer to render @request: its slices [z0, z1) of @v,
 * band by band, as merge.spans (v2) or as v1's merge.image, which a merger
 * still takes.
 */
static void child_render(struct rig *r, unsigned k, uint32_t request,
			 const struct vox_render_params *p, const struct vox_volume *v,
			 uint32_t z0, uint32_t z1, bool spans)
{
	struct vox_image *img = vox_image_new(p->view.w, p->view.h, p->mode);
	struct vox_err err = { 0 };
	uint32_t rows = band_rows(p);
	uint8_t *list = malloc(vox_msg_spans_room(p->view.w, rows));

	assert_non_null(img);
	assert_non_null(list);
	if (vox_render_slab(p, v, 0, z0, z1, img, &err))
		fail_msg("render: %s", err.msg);
	for (uint32_t row0 = 0; row0 < p->view.h; row0 += rows) {
		struct vox_msg m;
		uint32_t n = row0 + rows <= p->view.h ? rows : p->view.h - row0;

		if (spans)
			assert_int_equal(vox_msg_spans_from(&m, request, img, &p->view, row0, n,
							    list), 0);
		else
			assert_int_equal(vox_msg_image_from(&m, request, img, &p->view, row0, n), 0);
		rig_send(r, r->child[k], VOX_NODE_ROOT, &m);
	}
	free(list);
	vox_image_free(img);
}

/* A tree of three: node 1 holds slab 1, node 2 (slab 0) and node 3 (slab 2) are its children. */
static const uint16_t tree3[][3] = { { 1, 0, 1 }, { 2, 1, 0 }, { 3, 1, 2 } };

static void test_merger_composites_child_bands_in_slab_order(void **state)
{
	/* links in the opposite order of the slabs: child[0] is node 3 */
	const uint16_t ids[] = { 3, 2 };
	struct vox_volume *v = scene_volume(DX, DY, DZ);
	struct vox_render_params p;
	struct vox_image *full, *got;
	struct vox_err err = { 0 };
	uint8_t *want, *have;
	uint32_t bands = 0;
	struct rig r;

	(void)state;
	scene_fill_random(v, 11, 30);
	params(&p);
	rig_start(&r, 1, 2, ids, 2000);
	setup(&r, VOX_TOPO_TREE, 3, tree3, true);
	expect_done(&r, 1, 0, 3);
	load(&r, v, 4, 8);
	{
		struct vox_msg m = { .type = VOX_MSG_PE_RENDER };

		m.u.render = (struct vox_msg_render){ 20, p };
		command(&r, &m);
	}
	/* the higher slab's child answers first: the merger must still wait for slab 0 */
	child_render(&r, 0, 20, &p, v, 8, 12, true);
	child_render(&r, 1, 20, &p, v, 0, 4, false);
	got = vox_image_new(p.view.w, p.view.h, p.mode);
	full = vox_image_new(p.view.w, p.view.h, p.mode);
	assert_non_null(got);
	assert_non_null(full);
	while (bands * band_rows(&p) < p.view.h) {
		struct vox_link_msg raw;
		struct vox_msg m;

		struct vox_image_patch patch;

		rig_expect(&r, r.parent, VOX_MSG_MERGE_SPANS, &raw, &m);
		assert_int_equal(m.u.spans.request, 20);
		assert_int_equal(m.u.spans.row0, bands * band_rows(&p));
		vox_msg_spans_patch(&m.u.spans, &patch);
		assert_int_equal(vox_image_patch_apply(got, &patch, NULL), 0);
		bands++;
	}
	assert_true(bands >= 2);
	if (vox_render_slab(&p, v, 0, 0, DZ, full, &err))
		fail_msg("render: %s", err.msg);
	want = malloc((size_t)p.view.w * p.view.h);
	have = malloc((size_t)p.view.w * p.view.h);
	assert_non_null(want);
	assert_non_null(have);
	vox_image_final(full, want);
	vox_image_final(got, have);
	assert_int_equal(scene_diff(want, have, p.view.w, p.view.h, "merged"), 0);
	/* after the quit: the merger counts a band once it is sent, after we saw it */
	rig_quit(&r);
	assert_int_equal(r.final.bands_sent, bands);
	assert_true(r.final.bands_buffered_max <= VOX_NODE_BANDS_QUEUED);
	free(want);
	free(have);
	vox_image_free(full);
	vox_image_free(got);
	vox_volume_free(v);
}

static void test_merger_passes_messages_and_halo_slices_on(void **state)
{
	const uint16_t ids[] = { 2, 3 };
	uint8_t data[DX * DY];
	struct vox_msg s = { .type = VOX_MSG_DATA_SLICE }, t;
	struct vox_link_msg raw;
	struct vox_msg m;
	struct rig r;

	(void)state;
	rig_start(&r, 1, 2, ids, 2000);
	setup(&r, VOX_TOPO_TREE, 3, tree3, true);
	expect_done(&r, 1, 0, 3);
	memset(data, 0x3c, sizeof(data));
	memset(&t, 0, sizeof(t));
	t.type = VOX_MSG_MESSAGE;
	memcpy(t.u.text.sender, "node2", 5);
	t.u.text.text = "hello from below";
	t.u.text.len = (uint16_t)strlen(t.u.text.text);
	rig_send(&r, r.child[0], VOX_NODE_ROOT, &t);
	rig_expect_text(&r, r.parent, "hello from below", 2);
	/* node 2's halo for node 3: across, down node 3's link, as sent */
	s.u.slice = (struct vox_msg_slice){ 5, 3, DX, DY, data };
	rig_send(&r, r.child[0], 3, &s);
	rig_expect(&r, r.child[1], VOX_MSG_DATA_SLICE, &raw, &m);
	assert_int_equal(raw.src, 2);
	assert_int_equal(raw.dst, 3);
	assert_int_equal(m.u.slice.z, 3);
	assert_memory_equal(m.u.slice.data, data, sizeof(data));
	/* slice data for the root: up */
	s.u.slice.z = 9;
	rig_send(&r, r.child[1], VOX_NODE_ROOT, &s);
	rig_expect(&r, r.parent, VOX_MSG_DATA_SLICE, &raw, &m);
	assert_int_equal(raw.src, 3);
	assert_int_equal(m.u.slice.z, 9);
	assert_memory_equal(m.u.slice.data, data, sizeof(data));
	rig_quit(&r);
}

static long ms_since(const struct timespec *t0)
{
	struct timespec t;

	clock_gettime(CLOCK_MONOTONIC, &t);
	return (t.tv_sec - t0->tv_sec) * 1000 + (t.tv_nsec - t0->tv_nsec) / 1000000;
}

static void test_merger_reports_a_silent_child_lost_within_its_timeout(void **state)
{
	static const uint16_t chain[][3] = { { 1, 0, 0 }, { 2, 1, 1 } };
	const uint16_t ids[] = { 2 };
	const int timeout = 300;
	struct timespec t0;
	struct rig r;
	long ms;

	(void)state;
	rig_start(&r, 1, 1, ids, timeout);
	clock_gettime(CLOCK_MONOTONIC, &t0);
	setup(&r, VOX_TOPO_PIPELINE, 2, chain, false);
	/* node 2 is a leaf: one timeout */
	expect_lost(&r, 2, 6, 12, -ETIMEDOUT);
	ms = ms_since(&t0);
	expect_done(&r, 1, -ECONNRESET, 1);
	assert_true(ms >= timeout);
	assert_true(ms < timeout + 2000 * cluster_time_scale());
	/* later jobs go on without it */
	r.lost[0] = true;
	{
		struct vox_msg m = { .type = VOX_MSG_PE_RELOAD_ORIG };

		m.u.request = (struct vox_msg_request){ 2, 0 };
		command(&r, &m);
	}
	expect_done(&r, 2, -ECONNRESET, 1);
	rig_quit(&r);
}

static void test_merger_fails_the_job_a_child_fails(void **state)
{
	const uint16_t ids[] = { 2, 3 };
	struct vox_volume *v = scene_volume(DX, DY, DZ);
	struct vox_render_params p;
	struct vox_msg m = { .type = VOX_MSG_PE_RENDER };
	struct rig r;

	(void)state;
	scene_fill_random(v, 3, 30);
	params(&p);
	rig_start(&r, 1, 2, ids, 2000);
	setup(&r, VOX_TOPO_TREE, 3, tree3, true);
	expect_done(&r, 1, 0, 3);
	load(&r, v, 4, 8);
	m.u.render = (struct vox_msg_render){ 30, p };
	command(&r, &m);
	/* node 2 fails the render; node 3 answers in full */
	rig_child_done(&r, 0, 30, -EIO, 0);
	child_render(&r, 1, 30, &p, v, 8, 12, true);
	expect_done(&r, 30, -EIO, 0);
	/* node 3's bands were drained: the next job is answered in step */
	m.type = VOX_MSG_PE_RESULT_AS_ORIG;
	m.u.request = (struct vox_msg_request){ 31, 0 };
	command(&r, &m);
	rig_child_done(&r, 0, 31, 0, 1);
	rig_child_done(&r, 1, 31, -ENOSPC, 0);
	expect_done(&r, 31, -ENOSPC, 2);
	rig_quit(&r);
	vox_volume_free(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_merger_composites_child_bands_in_slab_order),
		cmocka_unit_test(test_merger_passes_messages_and_halo_slices_on),
		cmocka_unit_test(test_merger_reports_a_silent_child_lost_within_its_timeout),
		cmocka_unit_test(test_merger_fails_the_job_a_child_fails),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
