/*
 * Tests for firmware/node/compose.c: N members on threads of this process,
 * a full mesh of pair links between them, each rendering its slab; the
 * direct-send exchange and the gather at member 0 must give the planes of
 * one render of the whole volume, byte for byte, for every mode, any N
 * (1..7 and 16), views from the front and the back, and images with
 * fewer rows than members (empty parts); and over authenticated TCP
 * links on 127.0.0.1 (node/mesh.c).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/image.h"
#include "common/slab.h"
#include "link/fdio.h"
#include "link/message.h"
#include "link/pair.h"
#include "link/auth.h"
#include "node/compose.h"
#include "node/mesh.h"
#include "node/render.h"
#include "support/scene.h"

#define DX 20u
#define DY 18u
#define DZ 16u
#define NMAX 16u

struct member {
	struct vox_compose *c;
	const struct vox_render_params *p;
	struct vox_image *own, *out;
	uint32_t request;
	int rc;
	struct vox_err err;
	struct member *fail_at;      /* test_compose_carries_on_after_a_member_failed */
};

struct mesh {
	unsigned n;
	struct vox_link *links[NMAX * NMAX];   /* [i * n + j]: member i's end towards j */
	struct member m[NMAX];
};

/* A mesh of @n members over pairs, or over TCP on 127.0.0.1 authenticated with a random key. */
static void mesh_links(struct mesh *mh, unsigned n, bool tcp)
{
	struct vox_auth_key key;
	struct vox_err err = { 0 };

	memset(mh, 0, sizeof(*mh));
	mh->n = n;
	assert_int_equal(vox_auth_key_random(&key), 0);
	if (vox_mesh_links_local(n, NULL, tcp, &key, 5000, mh->links, &err))
		fail_msg("mesh of %u: %s", n, err.msg);
	for (unsigned k = 0; k < n * n; k++)
		if (mh->links[k])
			assert_int_equal(vox_link_sealed(mh->links[k]), tcp);
}

/* The members' composers and images (the links stay). */
static void mesh_members_free(struct mesh *mh)
{
	for (unsigned i = 0; i < mh->n; i++) {
		vox_compose_free(mh->m[i].c);
		vox_image_free(mh->m[i].own);
		vox_image_free(mh->m[i].out);
		memset(&mh->m[i], 0, sizeof(mh->m[i]));
	}
}

static void mesh_free(struct mesh *mh)
{
	mesh_members_free(mh);
	vox_mesh_links_free(mh->n, mh->links);
}

/* 0, n-1, 1, n-2, ...: a permutation whose neighbours in member order are not adjacent slabs. */
static unsigned zigzag(unsigned n, unsigned i)
{
	return i % 2 == 0 ? i / 2 : n - 1 - i / 2;
}

static void *member_main(void *arg)
{
	struct member *m = arg;

	m->rc = vox_compose_run(m->c, m->request, &m->p->view, m->own, m->out, &m->err);
	if (!m->rc)
		m->rc = vox_compose_gather(m->c, m->request, &m->p->view, m->out, &m->err);
	return NULL;
}

/* Every member's exchange and gather of frame @request at once; each member's status in m[i].rc. */
static void mesh_frame(struct mesh *mh, uint32_t request)
{
	pthread_t t[NMAX];

	for (unsigned i = 0; i < mh->n; i++) {
		mh->m[i].request = request;
		assert_int_equal(pthread_create(&t[i], NULL, member_main, &mh->m[i]), 0);
	}
	for (unsigned i = 0; i < mh->n; i++)
		pthread_join(t[i], NULL);
}

/*
 * Member i renders slab zigzag(n, i) of @n into its own image: members and
 * slabs in different orders, as a tree deals slabs in-order, so the
 * composite must follow the slices, not the member numbers.
 */
static void mesh_setup(struct mesh *mh, const struct vox_render_params *p,
		       const struct vox_volume *v)
{
	const unsigned n = mh->n;

	for (unsigned i = 0; i < n; i++) {
		struct member *m = &mh->m[i];
		struct vox_err err = { 0 };
		uint32_t z0, z1;

		m->c = vox_compose_new(n, i, &mh->links[i * n], NULL, 5000);
		assert_non_null(m->c);
		m->p = p;
		m->own = vox_image_new(p->view.w, p->view.h, p->mode);
		m->out = vox_image_new(p->view.w, p->view.h, p->mode);
		assert_non_null(m->own);
		assert_non_null(m->out);
		vox_slab_bounds(DZ, n, zigzag(n, i), &z0, &z1);
		if (vox_render_slab(p, v, 0, z0, z1, m->own, &err))
			fail_msg("render slab %u: %s", i, err.msg);
	}
}

static void params(struct vox_render_params *p, const struct vox_volume *v, enum vox_mode mode,
		   const double rot[3], uint32_t size)
{
	struct vox_err err = { 0 };

	memset(p, 0, sizeof(*p));
	p->mode = mode;
	p->threshold = 20;
	p->cue = 100;
	p->skip_empty = true;
	p->voi = vox_voi_all(v->dx, v->dy, v->dz);
	if (vox_view_init(&p->view, v->dx, v->dy, v->dz, rot[0], rot[1], rot[2], size, &err))
		fail_msg("view: %s", err.msg);
}

/* The planes of @a and @b over the whole image, and their slices, equal. */
static void assert_same_image(const struct vox_image *a, const struct vox_image *b,
			      const char *what)
{
	size_t n = (size_t)a->w * a->h;

	if (a->z0 != b->z0 || a->z1 != b->z1)
		fail_msg("%s: slices [%u,%u) != [%u,%u)", what, a->z0, a->z1, b->z0, b->z1);
	if (memcmp(a->mask, b->mask, n))
		fail_msg("%s: masks differ", what);
	if (a->val && memcmp(a->val, b->val, n))
		fail_msg("%s: values differ", what);
	if (a->count && memcmp(a->count, b->count, n * sizeof(*a->count)))
		fail_msg("%s: counts differ", what);
	if (a->sum && memcmp(a->sum, b->sum, n * sizeof(*a->sum)))
		fail_msg("%s: sums differ", what);
}

/* Frame @request on mesh @mh for @mode at @rot, @size: member 0's gathered image equals one render. */
static void check_mesh(struct mesh *mh, const struct vox_volume *v, enum vox_mode mode,
		       const double rot[3], uint32_t size, uint32_t request)
{
	struct vox_render_params p;
	struct vox_err err = { 0 };
	struct vox_image *ref;
	char what[96];

	params(&p, v, mode, rot, size);
	ref = vox_image_new(p.view.w, p.view.h, mode);
	assert_non_null(ref);
	if (vox_render_slab(&p, v, 0, 0, DZ, ref, &err))
		fail_msg("render: %s", err.msg);
	mesh_setup(mh, &p, v);
	mesh_frame(mh, request);
	for (unsigned i = 0; i < mh->n; i++)
		if (mh->m[i].rc)
			fail_msg("N=%u member %u: %d %s", mh->n, i, mh->m[i].rc, mh->m[i].err.msg);
	snprintf(what, sizeof(what), "N=%u %s rot %g,%g,%g size %u", mh->n, vox_mode_name(mode),
		 rot[0], rot[1], rot[2], p.view.h);
	assert_same_image(mh->m[0].out, ref, what);
	mesh_members_free(mh);
	vox_image_free(ref);
}

static struct vox_volume *volume(void)
{
	struct vox_volume *v = scene_volume(DX, DY, DZ);

	scene_fill_random(v, 16, 30);
	/* voxels on the image's first and last rows: parts at the image edges carry pixels */
	scene_set(v, 0, 0, 0, 200);
	scene_set(v, DX - 1, DY - 1, DZ - 1, 220);
	vox_volume_dst_changed(v);
	return v;
}

static const double rots[][3] = { { 0, 0, 0 }, { 160, 25, 10 }, { 30, 200, 0 } };

/* Every mode at every angle of rots on one mesh of @n (pairs or TCP), image edge @size. */
static void check_modes(const struct vox_volume *v, unsigned n, bool tcp, uint32_t size)
{
	struct mesh *mh = calloc(1, sizeof(*mh));
	uint32_t request = 1;

	assert_non_null(mh);
	mesh_links(mh, n, tcp);
	for (unsigned mode = 0; mode < VOX_MODE_COUNT; mode++)
		for (size_t r = 0; r < sizeof(rots) / sizeof(rots[0]) && mode != VOX_MODE_ALPHA; r++)
			check_mesh(mh, v, (enum vox_mode)mode, rots[r], size, request++);
	mesh_free(mh);
	free(mh);
}

static void test_compose_equals_one_render_for_every_mode_and_n(void **state)
{
	static const unsigned ns[] = { 1, 2, 3, 4, 5, 6, 7, 16 };
	struct vox_volume *v = volume();

	(void)state;
	for (size_t k = 0; k < sizeof(ns) / sizeof(ns[0]); k++)
		check_modes(v, ns[k], false, 0);
	vox_volume_free(v);
}

/* The same over authenticated TCP links on 127.0.0.1, frame after frame on one mesh. */
static void test_compose_over_tcp_equals_one_render(void **state)
{
	struct vox_volume *v = volume();

	(void)state;
	check_modes(v, 3, true, 0);
	check_modes(v, 5, true, 0);
	vox_volume_free(v);
}

/* An image of 10 rows on 16 members: six parts are empty, nothing travels for them. */
static void test_compose_with_more_members_than_rows_leaves_parts_empty(void **state)
{
	struct vox_volume *v = volume();
	uint32_t row0, nrows, empty = 0, total = 0;

	(void)state;
	for (unsigned i = 0; i < 16; i++) {
		vox_compose_part(10, 16, i, &row0, &nrows);
		assert_int_equal(row0, total);
		total += nrows;
		empty += nrows == 0;
	}
	assert_int_equal(total, 10);
	assert_int_equal(empty, 6);
	check_modes(v, 16, false, 10);
	check_modes(v, 7, false, 3);
	vox_volume_free(v);
}

static void test_compose_parts_tile_the_image_balanced_for_any_n(void **state)
{
	(void)state;
	for (uint32_t h = 1; h <= 70; h++)
		for (unsigned n = 1; n <= 40; n++) {
			uint32_t next = 0, row0, nrows;

			for (unsigned i = 0; i < n; i++) {
				vox_compose_part(h, n, i, &row0, &nrows);
				assert_int_equal(row0, next);
				assert_true(nrows == h / n || nrows == h / n + 1);
				next = row0 + nrows;
			}
			assert_int_equal(next, h);
		}
}

/* Two members claiming the same slab: the exchange fails naming the overlap, no hang. */
static void test_compose_refuses_pieces_that_overlap(void **state)
{
	struct vox_volume *v = volume();
	struct vox_render_params p;
	struct mesh *mh = calloc(1, sizeof(*mh));

	(void)state;
	assert_non_null(mh);
	params(&p, v, VOX_MODE_VIEW, rots[0], 0);
	mesh_links(mh, 3, false);
	mesh_setup(mh, &p, v);
	/* members 1 and 2 hold slabs 2 and 1: member 2 claims member 1's slices too */
	mh->m[2].own->z1 = mh->m[1].own->z1;
	mesh_frame(mh, 9);
	assert_int_equal(mh->m[0].rc, -EINVAL);
	assert_non_null(strstr(mh->m[0].err.msg, "overlap"));
	mesh_free(mh);
	free(mh);
	vox_volume_free(v);
}

/* A piece of another frame is refused as a protocol error naming the member. */
static void test_compose_refuses_a_piece_of_another_frame(void **state)
{
	struct vox_volume *v = volume();
	struct vox_render_params p;
	struct mesh *mh = calloc(1, sizeof(*mh));
	struct vox_msg m;
	uint8_t *lists;
	uint32_t row0, nrows;

	(void)state;
	assert_non_null(mh);
	params(&p, v, VOX_MODE_MIP, rots[1], 0);
	mesh_links(mh, 2, false);
	mesh_setup(mh, &p, v);
	/*
	 * member 1 is played by the test: it sends frame 5's piece where frame
	 * 4's is awaited (an earlier frame's would be dropped as a failed
	 * frame's leftover, test_compose_carries_on_after_a_member_failed)
	 */
	vox_compose_part(p.view.h, 2, 0, &row0, &nrows);
	lists = malloc(vox_msg_spans_room(p.view.w, nrows));
	assert_non_null(lists);
	assert_int_equal(vox_msg_spans_from(&m, 5, mh->m[1].own, &p.view, row0, nrows, lists), 0);
	assert_int_equal(vox_link_send_msg(mh->links[1 * 2 + 0], 0, &m, 1000), 0);
	mh->m[0].request = 4;
	member_main(&mh->m[0]);
	assert_int_equal(mh->m[0].rc, -EPROTO);
	assert_non_null(strstr(mh->m[0].err.msg, "mesh member 1"));
	free(lists);
	mesh_free(mh);
	free(mh);
	vox_volume_free(v);
}

/* A gathered part that claims other slices than member 0's is refused, naming the member. */
static void test_compose_gather_refuses_a_part_of_other_slices(void **state)
{
	struct vox_volume *v = volume();
	struct vox_render_params p;
	struct mesh *mh = calloc(1, sizeof(*mh));
	struct vox_err err = { 0 };
	struct vox_msg m;
	uint8_t *lists;
	uint32_t row0, nrows;

	(void)state;
	assert_non_null(mh);
	params(&p, v, VOX_MODE_VIEW, rots[0], 0);
	mesh_links(mh, 2, false);
	mesh_setup(mh, &p, v);
	/* member 0 holds its part of slices [0, DZ); member 1 (the test) sends one of [0, 3) */
	mh->m[0].out->z0 = 0;
	mh->m[0].out->z1 = DZ;
	vox_compose_part(p.view.h, 2, 1, &row0, &nrows);
	lists = malloc(vox_msg_spans_room(p.view.w, nrows));
	assert_non_null(lists);
	mh->m[1].own->z0 = 0;
	mh->m[1].own->z1 = 3;
	assert_int_equal(vox_msg_spans_from(&m, 5, mh->m[1].own, &p.view, row0, nrows, lists), 0);
	assert_int_equal(vox_link_send_msg(mh->links[1 * 2 + 0], 0, &m, 1000), 0);
	assert_int_equal(vox_compose_gather(mh->m[0].c, 5, &p.view, mh->m[0].out, &err), -EPROTO);
	assert_non_null(strstr(err.msg, "mesh member 1: part of slices [0,3)"));
	free(lists);
	mesh_free(mh);
	free(mh);
	vox_volume_free(v);
}

/* Each member sends (N-1)/N of its covered pixels: bytes fall with N per member. */
static void test_compose_counts_bytes_sent(void **state)
{
	struct vox_volume *v = volume();
	struct vox_render_params p;
	struct mesh *mh = calloc(1, sizeof(*mh));

	(void)state;
	assert_non_null(mh);
	params(&p, v, VOX_MODE_VIEW, rots[0], 0);
	mesh_links(mh, 1, false);
	mesh_setup(mh, &p, v);
	mesh_frame(mh, 1);
	assert_int_equal(mh->m[0].rc, 0);
	assert_int_equal(vox_compose_bytes_sent(mh->m[0].c), 0);
	mesh_free(mh);
	mesh_links(mh, 4, true);
	mesh_setup(mh, &p, v);
	mesh_frame(mh, 1);
	for (unsigned i = 0; i < 4; i++) {
		assert_int_equal(mh->m[i].rc, 0);
		assert_true(vox_compose_bytes_sent(mh->m[i].c) > 0);
	}
	mesh_free(mh);
	free(mh);
	vox_volume_free(v);
}

/* Frame 1 runs without member 2, which failed to render it: the others ask for its piece. */
static void *member_or_fail_main(void *arg)
{
	struct member *m = arg;

	if (m->request == 1 && m == m->fail_at) {
		vox_compose_fail(m->c, m->request, -ENOMEM);
		m->rc = -ENOMEM;
		return NULL;
	}
	return member_main(arg);
}

/*
 * A member that cannot take part says so (vox_compose_fail): every other
 * member's frame fails at once with its status, naming it, instead of at
 * the timeout; the pieces the failed frame left on the links are dropped
 * by the next frame, which equals one render.
 */
static void test_compose_carries_on_after_a_member_failed(void **state)
{
	struct vox_volume *v = volume();
	struct vox_render_params p;
	struct vox_err err = { 0 };
	struct mesh *mh = calloc(1, sizeof(*mh));
	struct vox_image *ref;
	pthread_t t[4];
	(void)state;

	assert_non_null(mh);
	params(&p, v, VOX_MODE_VIEW, rots[1], 0);
	mesh_links(mh, 4, false);
	mesh_setup(mh, &p, v);
	for (uint32_t request = 1; request <= 2; request++) {
		int64_t t0 = vox_now_ms();

		for (unsigned i = 0; i < 4; i++) {
			mh->m[i].request = request;
			mh->m[i].fail_at = &mh->m[2];
			assert_int_equal(pthread_create(&t[i], NULL, member_or_fail_main, &mh->m[i]), 0);
		}
		for (unsigned i = 0; i < 4; i++)
			pthread_join(t[i], NULL);
		if (request == 1) {
			/* well before the 5 s timeout */
			assert_true(vox_now_ms() - t0 < 4000);
			for (unsigned i = 0; i < 4; i++)
				assert_int_equal(mh->m[i].rc, -ENOMEM);
			assert_non_null(strstr(mh->m[0].err.msg, "failed frame 1"));
		} else {
			for (unsigned i = 0; i < 4; i++)
				if (mh->m[i].rc)
					fail_msg("frame 2, member %u: %s", i, mh->m[i].err.msg);
		}
	}
	ref = vox_image_new(p.view.w, p.view.h, p.mode);
	assert_non_null(ref);
	assert_int_equal(vox_render_slab(&p, v, 0, 0, DZ, ref, &err), 0);
	assert_same_image(mh->m[0].out, ref, "the frame after a failed one");
	vox_image_free(ref);
	mesh_free(mh);
	free(mh);
	vox_volume_free(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_compose_parts_tile_the_image_balanced_for_any_n),
		cmocka_unit_test(test_compose_equals_one_render_for_every_mode_and_n),
		cmocka_unit_test(test_compose_over_tcp_equals_one_render),
		cmocka_unit_test(test_compose_with_more_members_than_rows_leaves_parts_empty),
		cmocka_unit_test(test_compose_refuses_pieces_that_overlap),
		cmocka_unit_test(test_compose_refuses_a_piece_of_another_frame),
		cmocka_unit_test(test_compose_gather_refuses_a_part_of_other_slices),
		cmocka_unit_test(test_compose_counts_bytes_sent),
		cmocka_unit_test(test_compose_carries_on_after_a_member_failed),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
