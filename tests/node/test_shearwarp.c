/* Tests for firmware/node/shearwarp.c: the shear-warp factorisation (local renders). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/image.h"
#include "node/shearwarp.h"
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
	p.skip_empty = true;
	p.voi = s->have_voi ? s->voi : vox_voi_all(v->dx, v->dy, v->dz);
	if (vox_view_init(&p.view, v->dx, v->dy, v->dz, s->rot[0], s->rot[1], s->rot[2], 0, &err))
		fail_msg("view: %s", err.msg);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	assert_non_null(img);
	if (vox_local_render_rate(&p, method, 8, s->rot, v, nslabs, img, &err))
		fail_msg("%s: %s", vox_method_name(method), err.msg);
	out = malloc((size_t)img->w * img->h);
	assert_non_null(out);
	vox_image_final(img, out);
	*w = img->w;
	*h = img->h;
	vox_image_free(img);
	return out;
}

/*
 * At quarter turns the shear is 0 and the warp a signed permutation, so
 * every sample sits on a voxel centre: the forward projection's pixels,
 * in every mode, whichever axis is the principal one.
 */
static void test_shearwarp_equals_forward_at_axis_aligned_angles(void **state)
{
	static const double turns[][3] = { { 0, 0, 0 }, { 90, 0, 0 }, { 0, 270, 0 }, { 90, 90, 0 },
					   { 270, 90, 180 }, { 360, -270, 450 } };
	struct vox_volume *v = scene_volume(13, 10, 9);
	(void)state;

	scene_fill_random(v, 3, 30);
	for (size_t a = 0; a < sizeof(turns) / sizeof(turns[0]); a++)
		for (int m = 0; m < VOX_MODE_COUNT; m++) {
			if (m == VOX_MODE_LIT || m == VOX_MODE_ALPHA)
				continue;       /* shear-warp has no lit or alpha mode */
			struct scene s = { .mode = (enum vox_mode)m, .threshold = 40, .zcut = 2,
					   .rot = { turns[a][0], turns[a][1], turns[a][2] } };
			uint32_t w, h, w2, h2;
			uint8_t *f = render(v, &s, VOX_METHOD_FORWARD, 1, &w, &h);
			uint8_t *g = render(v, &s, VOX_METHOD_SHEARWARP, 1, &w2, &h2);
			char what[96];

			snprintf(what, sizeof(what), "%s at (%g,%g,%g)", vox_mode_name(s.mode), s.rot[0],
				 s.rot[1], s.rot[2]);
			assert_int_equal(w, w2);
			if (scene_diff(f, g, w, h, what))
				fail_msg("shear-warp differs from forward: %s", what);
			free(f);
			free(g);
		}
	vox_volume_free(v);
}

/*
 * Slabs shear into one intermediate image, composited exactly, and the
 * warp runs once: any slab count gives the one-slab bytes, for every
 * principal axis (x, y, z) and mode.
 */
static void test_shearwarp_slabs_composite_exactly_for_every_principal_axis(void **state)
{
	static const double rot[][3] = { { 20, 30, 10 }, { 0, 70, 15 }, { 75, 5, 30 },
					 { -40, 400, 200 }, { 45, 45, 45 } };
	struct vox_volume *v = scene_volume(17, 15, 13);
	(void)state;

	scene_fill_random(v, 7, 30);
	for (size_t a = 0; a < sizeof(rot) / sizeof(rot[0]); a++)
		for (int m = 0; m < VOX_MODE_COUNT; m++) {
			if (m == VOX_MODE_LIT || m == VOX_MODE_ALPHA)
				continue;       /* shear-warp has no lit or alpha mode */
			struct scene s = { .mode = (enum vox_mode)m, .threshold = (uint8_t)(20 * a),
					   .rot = { rot[a][0], rot[a][1], rot[a][2] }, .cue = 50 };
			uint32_t w, h;
			uint8_t *one = render(v, &s, VOX_METHOD_SHEARWARP, 1, &w, &h);

			for (uint32_t n = 2; n <= 13; n += 5) {
				uint8_t *many = render(v, &s, VOX_METHOD_SHEARWARP, n, &w, &h);
				char what[96];

				snprintf(what, sizeof(what), "%u slabs %s at (%g,%g,%g)", n,
					 vox_mode_name(s.mode), s.rot[0], s.rot[1], s.rot[2]);
				if (scene_diff(one, many, w, h, what))
					fail_msg("shear-warp slabs differ: %s", what);
				free(many);
			}
			free(one);
		}
	vox_volume_free(v);
}

/* Against the converged trilinear reference on the head phantom: a bounded error at oblique angles. */
static void test_shearwarp_stays_near_the_reference_at_oblique_angles(void **state)
{
	static const double rot[][3] = { { 0, 30, 0 }, { 30, 45, 60 }, { 10, 170, 80 } };
	static const enum vox_mode modes[] = { VOX_MODE_MIP, VOX_MODE_MEAN, VOX_MODE_VIEW };
	struct vox_volume *v = scene_phantom_reduced("head", 2, 2, 2);
	(void)state;

	for (size_t a = 0; a < sizeof(rot) / sizeof(rot[0]); a++)
		for (size_t m = 0; m < sizeof(modes) / sizeof(modes[0]); m++) {
			struct scene s = { .mode = modes[m], .threshold = 40,
					   .rot = { rot[a][0], rot[a][1], rot[a][2] } };
			uint32_t w, h;
			uint8_t *ref = render(v, &s, VOX_METHOD_REFERENCE_LINEAR, 1, &w, &h);
			uint8_t *sw = render(v, &s, VOX_METHOD_SHEARWARP, 1, &w, &h);
			uint8_t *fw = render(v, &s, VOX_METHOD_FORWARD, 1, &w, &h);
			double psw = scene_psnr(ref, sw, w, h, NULL), pfw = scene_psnr(ref, fw, w, h, NULL);

			print_message("head 64^3 %s (%g,%g,%g): shear-warp %.1f dB, forward %.1f dB\n",
				      vox_mode_name(s.mode), s.rot[0], s.rot[1], s.rot[2], psw, pfw);
			/* as good as the seed's forward projection, less a margin for the warp */
			if (!(psw >= pfw - 1.5 && psw >= 15))
				fail_msg("shear-warp %.1f dB, forward %.1f dB", psw, pfw);
			free(ref);
			free(sw);
			free(fw);
		}
	vox_volume_free(v);
}

static void test_shearwarp_refuses_angles_not_of_the_view(void **state)
{
	struct vox_render_params p = { .mode = VOX_MODE_MIP };
	const double rot[3] = { 10, 20, 30 }, other[3] = { 10, 20, 31 };
	struct vox_sw_plan plan;
	struct vox_err err = { 0 };
	(void)state;

	assert_int_equal(vox_view_init(&p.view, 9, 9, 9, rot[0], rot[1], rot[2], 0, NULL), 0);
	assert_int_equal(vox_shearwarp_plan(&p, rot, &plan, &err), 0);
	assert_true(plan.k >= 0 && plan.k < 3 && plan.i != plan.k && plan.j != plan.k);
	assert_int_equal(vox_shearwarp_plan(&p, other, &plan, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "not those of the view"));
}

/*
 * The encoding kept in the volume (vol->runs) changes no pixel: a sequence
 * of renders (principal axes x, y and z, thresholds, VOIs, slab counts, a
 * change to .dst) gives the bytes of the same volume keeping none; it is
 * reused across angles of one axis and dropped when .dst changes.
 */
static void test_shearwarp_kept_encoding_changes_no_pixel(void **state)
{
	static const double rot[][3] = { { 0, 20, 10 }, { 5, 30, 0 }, { 0, 80, 10 },
					 { 80, 10, 0 } };
	struct vox_volume *v = scene_volume(17, 13, 15), bare;
	const uint32_t *kept = NULL;
	(void)state;

	scene_fill_random(v, 11, 25);
	bare = *v;
	bare.runs = NULL;
	for (int step = 0; step < 24; step++) {
		size_t a = (size_t)step % 4;
		struct scene s = { .mode = (enum vox_mode)(step % 3 == 0 ? VOX_MODE_MIP :
							   step % 3 == 1 ? VOX_MODE_VIEW :
									   VOX_MODE_MEAN),
				   .rot = { rot[a][0], rot[a][1], rot[a][2] },
				   .threshold = (uint8_t)(step / 8 * 60) };
		uint32_t w, h, nslabs = 1 + (uint32_t)step % 3;
		uint8_t *x, *y;

		if (step % 8 >= 6) {
			s.have_voi = true;
			s.voi = (struct vox_voi){ 2, 15, 1, 12, 3, 13 };
		}
		if (step == 12) {   /* new voxels: the kept encodings go */
			scene_set(v, 8, 6, 7, 250);
			scene_set(v, 3, 4, 5, 0);
			vox_volume_dst_changed(v);
			for (int k = 0; k < 3; k++)
				assert_null(v->runs[k].off);
		}
		x = render(v, &s, VOX_METHOD_SHEARWARP, nslabs, &w, &h);
		y = render(&bare, &s, VOX_METHOD_SHEARWARP, nslabs, &w, &h);
		if (scene_diff(x, y, w, h, "kept"))
			fail_msg("the kept encoding changed pixels at step %d", step);
		free(x);
		free(y);
		if (step == 0) {   /* (0, 20, 10): the rays run nearest z... */
			assert_null(v->runs[0].off);
			assert_null(v->runs[1].off);
			kept = v->runs[2].off;
		}
		if (step == 1)     /* ...and at (5, 30, 0) too: the same encoding, not rebuilt */
			assert_ptr_equal(v->runs[2].off, kept);
		if (step == 3)     /* (80, 10, 0): nearest y, kept beside z's */
			assert_non_null(v->runs[1].off);
	}
	assert_non_null(kept);
	vox_volume_free(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_shearwarp_equals_forward_at_axis_aligned_angles),
		cmocka_unit_test(test_shearwarp_slabs_composite_exactly_for_every_principal_axis),
		cmocka_unit_test(test_shearwarp_stays_near_the_reference_at_oblique_angles),
		cmocka_unit_test(test_shearwarp_refuses_angles_not_of_the_view),
		cmocka_unit_test(test_shearwarp_kept_encoding_changes_no_pixel),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
