/* Tests for firmware/node/splat.c: the hole-free forward projection. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/compare.h"
#include "common/image.h"
#include "node/splat.h"
#include "root/local.h"
#include "support/scene.h"

static uint8_t *render(const struct vox_volume *v, const struct scene *s, enum vox_method method,
		       uint32_t nslabs, uint32_t *w, uint32_t *h)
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
	if (vox_local_render_method(&p, method, s->rot, v, nslabs, img, &err))
		fail_msg("%s: %s", vox_method_name(method), err.msg);
	out = malloc((size_t)img->w * img->h);
	assert_non_null(out);
	vox_image_final(img, out);
	*w = img->w;
	*h = img->h;
	vox_image_free(img);
	return out;
}

static void test_splat_equals_forward_at_axis_aligned_angles(void **state)
{
	static const double turns[][3] = { { 0, 0, 0 }, { 90, 0, 0 }, { 0, 270, 0 }, { 90, 90, 0 },
					   { 270, 90, 180 }, { 360, -270, 450 } };
	struct vox_volume *v = scene_volume(13, 10, 9);
	(void)state;

	scene_fill_random(v, 3, 30);
	for (size_t a = 0; a < sizeof(turns) / sizeof(turns[0]); a++)
		for (int m = 0; m < VOX_MODE_COUNT; m++) {
			struct scene s = { .mode = (enum vox_mode)m, .threshold = 40, .zcut = 2,
					   .rot = { turns[a][0], turns[a][1], turns[a][2] } };
			uint32_t w, h;
			uint8_t *fwd, *spl;

			if (!vox_splat_supports(s.mode))
				continue;
			fwd = render(v, &s, VOX_METHOD_FORWARD, 1, &w, &h);
			spl = render(v, &s, VOX_METHOD_SPLAT, 2, &w, &h);
			if (scene_diff(fwd, spl, w, h, vox_mode_name(s.mode)))
				fail_msg("%s (%g,%g,%g): splat differs from forward", vox_mode_name(s.mode),
					 s.rot[0], s.rot[1], s.rot[2]);
			free(fwd);
			free(spl);
		}
	vox_volume_free(v);
}

/*
 * One-voxel-thin sheets (planes x+y, y-z, x, and an oblique 2x+y+3z) and
 * rods through the centre: where the seed's nearest splat leaves holes.
 */
static struct vox_volume *thin(int kind)
{
	struct vox_volume *v = scene_volume(24, 24, 24);

	for (int z = 0; z < 24; z++)
		for (int y = 0; y < 24; y++)
			for (int x = 0; x < 24; x++) {
				bool on = false;

				switch (kind) {
				case 0: on = x + y == 24; break;
				case 1: on = y == z; break;
				case 2: on = x == 11; break;
				case 3: on = (2 * x + y + 3 * z) / 6 == 12; break;
				case 4: on = (x == y && y == z) || (x == 5 && z == 17); break;
				}
				if (on && x > 1 && y > 1 && z > 1 && x < 22 && y < 22 && z < 22)
					scene_set(v, (uint32_t)x, (uint32_t)y, (uint32_t)z, 180);
			}
	vox_volume_dst_changed(v);
	return v;
}

static void test_splat_leaves_no_hole_in_thin_sheets_and_rods_at_any_angle(void **state)
{
	size_t fwd_holes = 0;
	(void)state;

	for (int k = 0; k < 5; k++) {
		struct vox_volume *v = thin(k);

		for (int a = 0; a < 24; a++) {
			struct scene s = { .mode = VOX_MODE_MIP,
					   .rot = { (a * 37) % 360 - 180.0, a * 15.0 + 7, (a * 53) % 90 } };
			uint32_t w, h, rw, rh;
			uint8_t *ref = scene_render_ref(v, &s, 0, 1, &rw, &rh);
			uint8_t *spl = render(v, &s, VOX_METHOD_SPLAT, 3, &w, &h);
			uint8_t *fwd = render(v, &s, VOX_METHOD_FORWARD, 1, &w, &h);
			struct vox_compare c;

			assert_int_equal(vox_compare_images(ref, NULL, spl, NULL, w, h, &c, NULL), 0);
			if (c.holes)
				fail_msg("scene %d (%g,%g,%g): splat left %zu holes", k, s.rot[0],
					 s.rot[1], s.rot[2], c.holes);
			assert_int_equal(vox_compare_images(ref, NULL, fwd, NULL, w, h, &c, NULL), 0);
			fwd_holes += c.holes;
			free(ref);
			free(spl);
			free(fwd);
		}
		vox_volume_free(v);
	}
	print_message("the seed's forward projection left %zu holes in the same scenes\n", fwd_holes);
	assert_true(fwd_holes > 100); /* the scenes do show splatting holes */
}

static void test_splat_slabs_composite_exactly(void **state)
{
	struct vox_volume *v = scene_volume(15, 12, 17);
	(void)state;

	scene_fill_random(v, 9, 10);
	for (int m = 0; m < VOX_MODE_COUNT; m++) {
		struct scene s = { .mode = (enum vox_mode)m, .threshold = 20, .rot = { 30, 45, 60 } };
		uint32_t w, h;
		uint8_t *one, *five;

		if (!vox_splat_supports(s.mode))
			continue;
		one = render(v, &s, VOX_METHOD_SPLAT, 1, &w, &h);
		five = render(v, &s, VOX_METHOD_SPLAT, 5, &w, &h);
		s.no_skip = true;
		if (scene_diff(one, five, w, h, vox_mode_name(s.mode)))
			fail_msg("%s: 5 slabs differ from 1", vox_mode_name(s.mode));
		free(five);
		five = render(v, &s, VOX_METHOD_SPLAT, 1, &w, &h);
		if (scene_diff(one, five, w, h, vox_mode_name(s.mode)))
			fail_msg("%s: the row skip changed pixels", vox_mode_name(s.mode));
		free(one);
		free(five);
	}
	vox_volume_free(v);
}

static void test_splat_rejects_integrate(void **state)
{
	struct vox_volume *v = scene_volume(8, 8, 8);
	struct vox_render_params p = { .mode = VOX_MODE_INTEGRATE, .cue = 100 };
	struct vox_err err = { 0 };
	struct vox_image *img;
	(void)state;

	p.voi = vox_voi_all(8, 8, 8);
	assert_int_equal(vox_view_init(&p.view, 8, 8, 8, 10, 0, 0, 0, NULL), 0);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	assert_int_equal(vox_splat_slab(&p, v, 0, 0, 8, img, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "integrate"));
	assert_false(vox_splat_supports(VOX_MODE_INTEGRATE));
	vox_image_free(img);
	vox_volume_free(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_splat_equals_forward_at_axis_aligned_angles),
		cmocka_unit_test(test_splat_leaves_no_hole_in_thin_sheets_and_rods_at_any_angle),
		cmocka_unit_test(test_splat_slabs_composite_exactly),
		cmocka_unit_test(test_splat_rejects_integrate),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
