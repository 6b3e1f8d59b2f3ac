/* Tests for firmware/node/raycast.c and bricks.c: the fast ray caster against the reference. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "common/compare.h"
#include "common/image.h"
#include "node/bricks.h"
#include "node/raycast.h"
#include "root/local.h"
#include "support/scene.h"

/* The final picture of @s by @method at @rate in @nslabs slabs (skipping unless s->no_skip). */
static uint8_t *render(const struct vox_volume *v, const struct scene *s, enum vox_method method,
		       uint32_t rate, uint32_t nslabs, uint32_t *w, uint32_t *h)
{
	struct vox_render_params p;
	struct vox_err err = { 0 };
	struct vox_image *img;
	uint8_t *out;

	memset(&p, 0, sizeof(p));
	p.mode = s->mode;
	p.threshold = s->threshold;
	p.zcut = s->zcut;
	p.cue = s->cue ? s->cue : 100;
	p.skip_empty = !s->no_skip;
	p.voi = s->have_voi ? s->voi : vox_voi_all(v->dx, v->dy, v->dz);
	if (vox_view_init(&p.view, v->dx, v->dy, v->dz, s->rot[0], s->rot[1], s->rot[2], s->size,
			  &err))
		fail_msg("view: %s", err.msg);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	assert_non_null(img);
	if (vox_local_render_rate(&p, method, rate, s->rot, v, nslabs, img, &err))
		fail_msg("%s: %s", vox_method_name(method), err.msg);
	out = malloc((size_t)img->w * img->h);
	assert_non_null(out);
	vox_image_final(img, out);
	*w = img->w;
	*h = img->h;
	vox_image_free(img);
	return out;
}

/* Two balls and a slab-crossing rod in an otherwise empty volume: most bricks empty. */
static struct vox_volume *blobs(uint32_t dx, uint32_t dy, uint32_t dz)
{
	struct vox_volume *v = scene_volume(dx, dy, dz);

	for (uint32_t z = 0; z < dz; z++)
		for (uint32_t y = 0; y < dy; y++)
			for (uint32_t x = 0; x < dx; x++) {
				double a = hypot(hypot(x - dx * 0.3, y - dy * 0.4), z - dz * 0.5);
				double b = hypot(hypot(x - dx * 0.7, y - dy * 0.6), z - dz * 0.3);
				uint8_t val = 0;

				if (a < dx * 0.15)
					val = (uint8_t)(250 - 8 * a);
				else if (b < dx * 0.1)
					val = (uint8_t)(90 + (x * 7 + y * 3) % 120);
				else if (x == dx / 2 && y == dy / 3)
					val = 200;
				scene_set(v, x, y, z, val);
			}
	vox_volume_dst_changed(v);
	return v;
}

static const double oblique[][3] = {
	{ 30, 0, 0 }, { 0, 30, 0 }, { 30, 45, 60 }, { 120, 10, 200 }, { 45, 45, 45 }, { 0, 0, 90 },
	{ 200, 300, 30 }, { -17, 400, 3 },
};
#define N_OBLIQUE (sizeof(oblique) / sizeof(oblique[0]))

static void test_raycast_nearest_at_the_reference_rate_is_the_reference(void **state)
{
	struct vox_volume *v = scene_volume(12, 9, 10);
	(void)state;

	scene_fill_random(v, 7, 20);
	for (size_t a = 0; a < N_OBLIQUE; a += 2)
		for (int m = 0; m < VOX_MODE_COUNT; m++)
			for (uint32_t ns = 1; ns <= 3 && m != VOX_MODE_ALPHA; ns += 2) { /* test_alpha */
				struct scene s = { .mode = (enum vox_mode)m, .threshold = 60,
						   .zcut = 3, .have_voi = true,
						   .voi = { 1, 11, 0, 8, 1, 10 },
						   .rot = { oblique[a][0], oblique[a][1], oblique[a][2] } };
				uint32_t w, h, rw, rh;
				uint8_t *ref = scene_render_ref(v, &s, 0, ns, &rw, &rh);
				uint8_t *rc = render(v, &s, VOX_METHOD_RAYCAST, VOX_REF_STEPS, ns, &w, &h);

				assert_int_equal(w, rw);
				if (scene_diff(ref, rc, w, h, vox_mode_name(s.mode)))
					fail_msg("%s (%g,%g,%g) %u slabs: raycast differs from reference",
						 vox_mode_name(s.mode), s.rot[0], s.rot[1], s.rot[2], ns);
				free(ref);
				free(rc);
			}
	vox_volume_free(v);
}

static void test_raycast_linear_agrees_with_the_reference_linear(void **state)
{
	struct vox_volume *v = blobs(20, 18, 16);
	const enum vox_mode modes[] = { VOX_MODE_MIP, VOX_MODE_MEAN, VOX_MODE_VIEW,
					VOX_MODE_INTEGRATE, VOX_MODE_SHADE };
	(void)state;

	for (size_t a = 0; a < N_OBLIQUE; a += 3)
		for (size_t m = 0; m < sizeof(modes) / sizeof(modes[0]); m++) {
			struct scene s = { .mode = modes[m], .threshold = 30,
					   .rot = { oblique[a][0], oblique[a][1], oblique[a][2] } };
			uint32_t w, h, rw, rh;
			uint8_t *ref = scene_render_ref(v, &s, 1, 2, &rw, &rh);
			uint8_t *rc = render(v, &s, VOX_METHOD_RAYCAST_LINEAR, VOX_REF_STEPS, 2, &w, &h);
			struct vox_compare c;

			assert_int_equal(vox_compare_images(ref, NULL, rc, NULL, w, h, &c, NULL), 0);
			/* only the lerp's rounding differs from the reference's weighted sum */
			if (c.psnr < 50 || c.max_abs > 1)
				fail_msg("%s (%g,%g,%g): PSNR %.2f, max error %u", vox_mode_name(s.mode),
					 s.rot[0], s.rot[1], s.rot[2], c.psnr, c.max_abs);
			free(ref);
			free(rc);
		}
	vox_volume_free(v);
}

static void test_raycast_brick_skipping_changes_no_pixel(void **state)
{
	struct vox_volume *vols[2] = { blobs(27, 22, 19), scene_volume(17, 13, 11) };
	const uint8_t thresholds[] = { 0, 100, 230 };
	(void)state;

	scene_fill_random(vols[1], 5, 4);
	for (int i = 0; i < 2; i++)
		for (size_t a = 0; a < N_OBLIQUE; a++)
			for (int m = 0; m < VOX_MODE_COUNT; m++) {
				if (m == VOX_MODE_ALPHA)
					continue;       /* the reference has none: test_alpha.c */
				struct scene s = { .mode = (enum vox_mode)m,
						   .threshold = thresholds[(a + (size_t)m) % 3],
						   .rot = { oblique[a][0], oblique[a][1], oblique[a][2] } };
				enum vox_method meth = (a + (size_t)i) % 2 ? VOX_METHOD_RAYCAST
									   : VOX_METHOD_RAYCAST_LINEAR;
				uint32_t rate = 1 + (uint32_t)(a % 3), ns = 1 + (uint32_t)(m % 3);
				uint32_t w, h;
				uint8_t *skip = render(vols[i], &s, meth, rate, ns, &w, &h), *plain;

				s.no_skip = true;
				plain = render(vols[i], &s, meth, rate, ns, &w, &h);
				if (scene_diff(plain, skip, w, h, vox_mode_name(s.mode)))
					fail_msg("%s %s rate %u T %u (%g,%g,%g): skipping changed pixels",
						 vox_method_name(meth), vox_mode_name(s.mode), rate,
						 s.threshold, s.rot[0], s.rot[1], s.rot[2]);
				free(skip);
				free(plain);
			}
	vox_volume_free(vols[0]);
	vox_volume_free(vols[1]);
}

static void test_raycast_slab_with_its_halo_renders_as_the_whole_volume(void **state)
{
	struct vox_volume *whole = blobs(19, 15, 23), *part;
	struct vox_render_params p = { .mode = VOX_MODE_MIP, .threshold = 10, .cue = 100 };
	const double rot[3] = { 30, 45, 60 };
	const uint32_t z0 = 8, z1 = 15, halo = 1; /* one slice each side is enough */
	struct vox_raycast_opts o = { VOX_SAMPLING_LINEAR, 3, NULL };
	struct vox_image *a, *b;
	struct vox_bricks *bw, *bp;
	size_t plane = (size_t)whole->dx * whole->dy;
	(void)state;

	p.voi = vox_voi_all(whole->dx, whole->dy, whole->dz);
	assert_int_equal(vox_view_init(&p.view, 19, 15, 23, rot[0], rot[1], rot[2], 0, NULL), 0);
	part = scene_volume(19, 15, z1 - z0 + 2 * halo);
	memcpy(part->dst, whole->dst + (z0 - halo) * plane, (size_t)part->dz * plane);
	vox_volume_dst_changed(part);
	bw = vox_bricks_new(whole);
	bp = vox_bricks_new(part);
	assert_non_null(bw);
	assert_non_null(bp);
	a = vox_image_new(p.view.w, p.view.h, p.mode);
	b = vox_image_new(p.view.w, p.view.h, p.mode);
	o.bricks = bw;
	assert_int_equal(vox_raycast_slab(&p, rot, &o, whole, 0, z0, z1, a, NULL), 0);
	o.bricks = bp;
	assert_int_equal(vox_raycast_slab(&p, rot, &o, part, z0 - halo, z0, z1, b, NULL), 0);
	assert_memory_equal(a->val, b->val, (size_t)a->w * a->h);
	assert_memory_equal(a->mask, b->mask, (size_t)a->w * a->h);
	vox_image_free(a);
	vox_image_free(b);
	vox_bricks_free(bw);
	vox_bricks_free(bp);
	vox_volume_free(part);
	vox_volume_free(whole);
}

static void test_bricks_hold_min_and_max_with_the_apron(void **state)
{
	struct vox_volume *v = scene_volume(20, 9, 9);
	struct vox_bricks *b;
	(void)state;

	memset(v->dst, 50, (size_t)20 * 9 * 9);
	scene_set(v, 8, 0, 0, 200); /* first voxel of brick x=1: also in brick 0's apron */
	scene_set(v, 19, 8, 8, 3);
	vox_volume_dst_changed(v);
	b = vox_bricks_new(v);
	assert_non_null(b);
	assert_int_equal(b->nx, 3);
	assert_int_equal(b->ny, 2);
	assert_int_equal(b->nz, 2);
	assert_int_equal(b->max[0], 200);
	assert_int_equal(b->max[1], 200);
	assert_int_equal(b->max[2], 50);
	assert_int_equal(b->min[(1 * 2 + 1) * 3 + 2], 3);
	assert_int_equal(b->min[0], 50);
	vox_bricks_free(b);
	vox_volume_free(v);
}

static void test_bricks_fail_cleanly_at_every_allocation(void **state)
{
	struct vox_volume *v = scene_volume(10, 9, 17);
	struct vox_bricks *b;
	unsigned long n;
	(void)state;

	for (n = 1; n < 20; n++) {
		vox_alloc_fail_after(n);
		b = vox_bricks_new(v);
		vox_alloc_fail_after(0);
		if (b)
			break;
		assert_int_equal(errno, ENOMEM);
	}
	assert_non_null(b);
	assert_true(n > 6); /* the grid, its two planes and four scratch buffers */
	vox_bricks_free(b);
	vox_bricks_free(NULL);
	vox_volume_free(v);
}

static void test_raycast_rejects_a_bad_rate_or_grid(void **state)
{
	struct vox_volume *v = scene_volume(8, 8, 8), *other = scene_volume(8, 8, 17);
	struct vox_render_params p = { .mode = VOX_MODE_MIP, .cue = 100 };
	const double rot[3] = { 0, 0, 0 };
	struct vox_raycast_opts o = { VOX_SAMPLING_NEAREST, 0, NULL };
	struct vox_err err = { 0 };
	struct vox_image *img;
	struct vox_bricks *b = vox_bricks_new(other);
	(void)state;

	p.voi = vox_voi_all(8, 8, 8);
	assert_int_equal(vox_view_init(&p.view, 8, 8, 8, 0, 0, 0, 0, NULL), 0);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	assert_int_equal(vox_raycast_slab(&p, rot, &o, v, 0, 0, 8, img, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "rate 0"));
	o.rate = VOX_RAYCAST_RATE_MAX + 1;
	assert_int_equal(vox_raycast_slab(&p, rot, &o, v, 0, 0, 8, img, &err), -EINVAL);
	o.rate = 1;
	o.bricks = b;
	assert_int_equal(vox_raycast_slab(&p, rot, &o, v, 0, 0, 8, img, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "brick grid"));
	vox_bricks_free(b);
	vox_image_free(img);
	vox_volume_free(v);
	vox_volume_free(other);
}

/*
 * Where methods break: one-voxel-thin volumes along each axis, exactly 45
 * and 90 degrees, edge-on angles whose z step rounds to 0 (89.9999), 180,
 * negative angles and angles past 360.  The nearest ray caster at the
 * reference's rate stays the reference's twin, in one slab and in one slab
 * per slice; the trilinear one stays within rounding of reference-linear.
 */
static void test_raycast_thin_volumes_and_edge_on_angles_stay_the_reference(void **state)
{
	static const uint32_t dims[][3] = { { 9, 7, 1 }, { 1, 8, 6 }, { 7, 1, 5 }, { 6, 5, 4 } };
	static const double rots[][3] = { { 45, 0, 0 }, { 0, 45, 0 }, { 0, 0, 45 }, { 90, 0, 0 },
					  { 0, 89.9999, 0 }, { 180, 0, 0 }, { -30, -45, 0 },
					  { 390, 0, 725 }, { 0, 90, 30 } };
	(void)state;

	for (size_t d = 0; d < sizeof(dims) / sizeof(dims[0]); d++) {
		struct vox_volume *v = scene_volume(dims[d][0], dims[d][1], dims[d][2]);

		scene_fill_random(v, 11 + (uint32_t)d, 60);
		for (size_t a = 0; a < sizeof(rots) / sizeof(rots[0]); a++)
			for (int m = 0; m < VOX_MODE_COUNT; m++) {
				if (m == VOX_MODE_ALPHA)
					continue;       /* the reference has none: test_alpha.c */
				struct scene s = { .mode = (enum vox_mode)m, .threshold = 20,
						   .rot = { rots[a][0], rots[a][1], rots[a][2] } };
				uint32_t w, h, rw, rh, ns = v->dz;
				uint8_t *ref = scene_render_ref(v, &s, 0, 1, &rw, &rh);
				uint8_t *one = render(v, &s, VOX_METHOD_RAYCAST, VOX_REF_STEPS, 1, &w, &h);
				uint8_t *per = render(v, &s, VOX_METHOD_RAYCAST, VOX_REF_STEPS, ns, &w, &h);
				uint8_t *lref = scene_render_ref(v, &s, 1, 1, &rw, &rh);
				uint8_t *lin = render(v, &s, VOX_METHOD_RAYCAST_LINEAR, VOX_REF_STEPS, ns, &w,
						      &h);
				struct vox_compare c;

				if (scene_diff(ref, one, w, h, "1 slab") || scene_diff(ref, per, w, h, "slabs"))
					fail_msg("%ux%ux%u %s (%g,%g,%g): raycast differs from reference",
						 v->dx, v->dy, v->dz, vox_mode_name(s.mode), s.rot[0],
						 s.rot[1], s.rot[2]);
				assert_int_equal(vox_compare_images(lref, NULL, lin, NULL, w, h, &c, NULL), 0);
				if (c.max_abs > 1)
					fail_msg("%ux%ux%u %s (%g,%g,%g): linear off by %u", v->dx, v->dy,
						 v->dz, vox_mode_name(s.mode), s.rot[0], s.rot[1], s.rot[2],
						 c.max_abs);
				free(ref);
				free(one);
				free(per);
				free(lref);
				free(lin);
			}
		vox_volume_free(v);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_raycast_nearest_at_the_reference_rate_is_the_reference),
		cmocka_unit_test(test_raycast_linear_agrees_with_the_reference_linear),
		cmocka_unit_test(test_raycast_brick_skipping_changes_no_pixel),
		cmocka_unit_test(test_raycast_slab_with_its_halo_renders_as_the_whole_volume),
		cmocka_unit_test(test_raycast_thin_volumes_and_edge_on_angles_stay_the_reference),
		cmocka_unit_test(test_bricks_hold_min_and_max_with_the_apron),
		cmocka_unit_test(test_bricks_fail_cleanly_at_every_allocation),
		cmocka_unit_test(test_raycast_rejects_a_bad_rate_or_grid),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
