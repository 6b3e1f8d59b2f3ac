/* test_shading.c - lit surfaces (node/shading.c) in the forward method and the ray casters. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/image.h"
#include "node/raycast.h"
#include "node/reference.h"
#include "node/render.h"
#include "node/shading.h"
#include "root/local.h"
#include "support/scene.h"

#define SPHERE_N 72
#define SPHERE_R 24.0

/* A smooth ball: 128 at radius R, a ramp of 40 per voxel (0 outside, 255 inside it). */
static struct vox_volume *sphere_volume(void)
{
	struct vox_volume *v = scene_volume(SPHERE_N, SPHERE_N, SPHERE_N);
	const double c = SPHERE_N / 2;

	for (uint32_t z = 0; z < SPHERE_N; z++)
		for (uint32_t y = 0; y < SPHERE_N; y++)
			for (uint32_t x = 0; x < SPHERE_N; x++) {
				double r = sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c));
				double f = 128 + 40 * (SPHERE_R - r);

				scene_set(v, x, y, z, (uint8_t)(f < 0 ? 0 : f > 255 ? 255 : lround(f)));
			}
	vox_volume_dst_changed(v);
	return v;
}

/* Angle in degrees between the shading normal at @q and the sphere's exact outward normal there. */
static double sphere_error(const struct vox_shading *s, const double q[3])
{
	const double c = SPHERE_N / 2;
	double g[3], e[3], dot = 0, ng = 0, ne = 0;

	vox_shading_gradient(s, q, g);
	for (int a = 0; a < 3; a++) {
		e[a] = q[a] - c;
		dot += -g[a] * e[a];
		ng += g[a] * g[a];
		ne += e[a] * e[a];
	}
	dot /= sqrt(ng * ne);
	return acos(dot > 1 ? 1 : dot) * 180 / M_PI;
}

static void params(struct vox_render_params *p, const struct vox_volume *v, const double rot[3],
		   uint8_t threshold)
{
	memset(p, 0, sizeof(*p));
	p->mode = VOX_MODE_LIT;
	p->threshold = threshold;
	p->skip_empty = true;
	p->voi = vox_voi_all(v->dx, v->dy, v->dz);
	assert_int_equal(vox_view_init(&p->view, v->dx, v->dy, v->dz, rot[0], rot[1], rot[2], 0,
				       NULL), 0);
}

/*
 * Where the forward method shades: every covered pixel's nearest voxel
 * (found again from the depth plane), against the exact normal there.
 */
static void test_lit_forward_normals_of_a_sphere_are_exact_within_bounds(void **state)
{
	static const double rots[][3] = { { 0, 0, 0 }, { 30, 45, 60 }, { 10, 200, 33 } };
	struct vox_volume *v = sphere_volume();
	(void)state;

	for (size_t k = 0; k < sizeof(rots) / sizeof(rots[0]); k++) {
		struct vox_render_params p;
		struct vox_shading s;
		struct vox_image *img;
		double r[3][3], sum = 0, max = 0;
		size_t n = 0;

		params(&p, v, rots[k], 127);
		img = vox_image_new(p.view.w, p.view.h, p.mode);
		assert_non_null(img);
		assert_int_equal(vox_render_slab(&p, v, 0, 0, v->dz, img, NULL), 0);
		vox_shading_rotation(&p.view, r);
		assert_int_equal(vox_shading_init(&s, &p, r, v, 0, NULL), 0);
		for (uint32_t row = 0; row < img->h; row++)
			for (uint32_t col = 0; col < img->w; col++) {
				size_t i = (size_t)row * img->w + col;
				double q[3], e;

				if (!img->mask[i])
					continue;
				vox_shading_voxel(&p.view, r, col, row, img->depth[i], q);
				/* the voxel found again is a drawn one (a centre: integers) */
				assert_true(q[0] >= 0 && q[0] < SPHERE_N && q[1] >= 0 &&
					    q[1] < SPHERE_N && q[2] >= 0 && q[2] < SPHERE_N);
				assert_true(*vox_volume_dst_at(v, (uint32_t)q[0], (uint32_t)q[1],
							       (uint32_t)q[2]) > 127);
				/* ... and lands on this pixel */
				int64_t pc = p.view.origin[0], pr = p.view.origin[1];
				for (int ax = 0; ax < 3; ax++) {
					pc += (int64_t)q[ax] * p.view.step[ax][0];
					pr += (int64_t)q[ax] * p.view.step[ax][1];
				}
				assert_int_equal(pc >> VOX_FIX_SHIFT, col);
				assert_int_equal(pr >> VOX_FIX_SHIFT, row);
				e = sphere_error(&s, q);
				sum += e;
				max = e > max ? e : max;
				n++;
				/* the pixel is the model applied to that normal */
				assert_int_equal(img->val[i], vox_shading_at(&s, q));
			}
		print_message("forward (%g,%g,%g): %zu pixels, angle error mean %.3f max %.3f deg\n",
			      rots[k][0], rots[k][1], rots[k][2], n, sum / (double)n, max);
		assert_true(n > 1500);
		assert_true(sum / (double)n <= 2.0);
		assert_true(max <= 10.0);
		vox_image_free(img);
	}
	vox_volume_free(v);
}

/* Where nearest ray casting shades: the centres of the surface voxels (drawn, a neighbour not). */
static void test_lit_normals_at_surface_voxels_of_a_sphere_are_exact_within_bounds(void **state)
{
	const double rot[3] = { 0, 0, 0 };
	struct vox_volume *v = sphere_volume();
	struct vox_render_params p;
	struct vox_shading s;
	double r[3][3], sum = 0, max = 0;
	size_t n = 0;
	(void)state;

	params(&p, v, rot, 127);
	vox_rotation(0, 0, 0, r);
	assert_int_equal(vox_shading_init(&s, &p, r, v, 0, NULL), 0);
	for (uint32_t z = 1; z + 1 < SPHERE_N; z++)
		for (uint32_t y = 1; y + 1 < SPHERE_N; y++)
			for (uint32_t x = 1; x + 1 < SPHERE_N; x++) {
				const uint8_t *d = vox_volume_dst_at(v, x, y, z);
				size_t sy = SPHERE_N, sz = (size_t)SPHERE_N * SPHERE_N;
				double q[3] = { x, y, z }, e;

				if (*d <= 127 || (d[1] > 127 && d[-1] > 127 && d[sy] > 127 &&
						  d[-sy] > 127 && d[sz] > 127 && d[-sz] > 127))
					continue;
				e = sphere_error(&s, q);
				sum += e;
				max = e > max ? e : max;
				n++;
			}
	print_message("surface voxels: %zu, angle error mean %.3f max %.3f deg\n", n,
		      sum / (double)n, max);
	assert_true(n > 5000);
	assert_true(sum / (double)n <= 2.0);
	assert_true(max <= 10.0);
	vox_volume_free(v);
}

/* A headlight makes the facing centre brightest; a light from +x brightens the right half. */
static void test_lit_light_direction_moves_the_bright_side(void **state)
{
	const double rot[3] = { 0, 0, 0 };
	struct vox_volume *v = sphere_volume();
	struct vox_render_params p;
	struct vox_image *img;
	double left = 0, right = 0;
	uint32_t c;
	(void)state;

	params(&p, v, rot, 127);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	assert_int_equal(vox_render_slab(&p, v, 0, 0, v->dz, img, NULL), 0);
	c = img->w / 2;
	/* facing the viewer: ambient + diffuse + specular, clipped at 255 */
	assert_int_equal(img->val[(size_t)c * img->w + c], 255);
	assert_true(img->val[(size_t)c * img->w + c] > img->val[(size_t)c * img->w + c + 20]);
	p.light[0] = 1000;      /* towards +x: the image's right (object fixed) */
	assert_int_equal(vox_render_slab(&p, v, 0, 0, v->dz, img, NULL), 0);
	for (uint32_t col = c - 20; col <= c + 20; col++) {
		uint8_t val = img->val[(size_t)c * img->w + col];

		if (col < c)
			left += val;
		else if (col > c)
			right += val;
	}
	print_message("light from +x: left half %.0f, right half %.0f\n", left, right);
	assert_true(right > 2 * left);
	/* turned 180 degrees about y, the same object light is now on the image's left */
	const double turned[3] = { 0, 180, 0 };
	params(&p, v, turned, 127);
	p.light[0] = 1000;
	assert_int_equal(vox_render_slab(&p, v, 0, 0, v->dz, img, NULL), 0);
	assert_true(img->val[(size_t)c * img->w + c - 15] > 2 * img->val[(size_t)c * img->w + c + 15]);
	vox_image_free(img);
	vox_volume_free(v);
}

/*
 * A node holding its slab and a halo renders lit as the whole volume:
 * forward needs one slice past each face (the gradient), the nearest ray
 * casters two, trilinear three (the sample's reach plus the gradient's).
 */
static void test_lit_slab_with_its_halo_renders_as_the_whole_volume(void **state)
{
	struct vox_volume *whole = scene_volume(19, 15, 23);
	const double rot[3] = { 33, 66, 99 };
	(void)state;

	scene_fill_random(whole, 5, 25);
	for (int method = 0; method < 4; method++) {
		uint32_t halo = method == 0 ? 1 : method == 3 ? 3 : 2, zbase = 9 - halo;
		struct vox_volume *part = scene_volume(19, 15, 7 + 2 * halo);
		struct vox_raycast_opts o = { method == 2 ? VOX_SAMPLING_LINEAR : VOX_SAMPLING_NEAREST,
					      4, NULL };
		struct vox_render_params p;
		struct vox_image *a, *b;

		memcpy(part->dst, vox_volume_dst_at(whole, 0, 0, zbase), (size_t)19 * 15 * part->dz);
		vox_volume_dst_changed(part);
		params(&p, whole, rot, 0);
		a = vox_image_new(p.view.w, p.view.h, p.mode);
		b = vox_image_new(p.view.w, p.view.h, p.mode);
		if (method == 0) {
			assert_int_equal(vox_render_slab(&p, whole, 0, 9, 16, a, NULL), 0);
			assert_int_equal(vox_render_slab(&p, part, zbase, 9, 16, b, NULL), 0);
		} else if (method < 3) {
			assert_int_equal(vox_raycast_slab(&p, rot, &o, whole, 0, 9, 16, a, NULL), 0);
			assert_int_equal(vox_raycast_slab(&p, rot, &o, part, zbase, 9, 16, b, NULL), 0);
		} else {
			assert_int_equal(vox_reference_slab(&p, rot, VOX_SAMPLING_LINEAR, whole, 0, 9, 16,
							    a, NULL), 0);
			assert_int_equal(vox_reference_slab(&p, rot, VOX_SAMPLING_LINEAR, part, zbase, 9,
							    16, b, NULL), 0);
		}
		assert_memory_equal(a->mask, b->mask, (size_t)a->w * a->h);
		assert_memory_equal(a->val, b->val, (size_t)a->w * a->h);
		vox_image_free(a);
		vox_image_free(b);
		vox_volume_free(part);
	}
	vox_volume_free(whole);
}

/* N slabs composite to the unsplit picture, for the forward method and both ray casters. */
static void test_lit_slabs_composite_as_one_render(void **state)
{
	static const enum vox_method methods[] = { VOX_METHOD_FORWARD, VOX_METHOD_RAYCAST,
						   VOX_METHOD_RAYCAST_LINEAR, VOX_METHOD_REFERENCE };
	const double rot[3] = { 20, 130, 75 };
	struct vox_volume *v = sphere_volume();
	(void)state;

	for (size_t k = 0; k < sizeof(methods) / sizeof(methods[0]); k++) {
		struct vox_render_params p;
		struct vox_image *one, *many;
		uint8_t *a, *b;
		size_t n;

		params(&p, v, rot, 100);
		p.light[1] = -3;
		p.light[2] = -2;
		n = (size_t)p.view.w * p.view.h;
		one = vox_image_new(p.view.w, p.view.h, p.mode);
		many = vox_image_new(p.view.w, p.view.h, p.mode);
		a = malloc(n);
		b = malloc(n);
		assert_int_equal(vox_local_render_method(&p, methods[k], rot, v, 1, one, NULL), 0);
		assert_int_equal(vox_local_render_method(&p, methods[k], rot, v, 7, many, NULL), 0);
		vox_image_final(one, a);
		vox_image_final(many, b);
		assert_int_equal(scene_diff(a, b, p.view.w, p.view.h, vox_method_name(methods[k])), 0);
		free(a);
		free(b);
		vox_image_free(one);
		vox_image_free(many);
	}
	vox_volume_free(v);
}

/* Flat data has no gradient: it faces the viewer (full light), never NaN. */
static void test_lit_flat_data_faces_the_viewer(void **state)
{
	const double rot[3] = { 0, 0, 0 };
	struct vox_volume *v = scene_volume(8, 8, 8);
	struct vox_render_params p;
	struct vox_image *img;
	(void)state;

	memset(v->dst, 200, 8 * 8 * 8);
	vox_volume_dst_changed(v);
	params(&p, v, rot, 10);
	p.voi.z0 = 3;   /* the VOI face is where the first surface is */
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	assert_int_equal(vox_render_slab(&p, v, 0, 0, 8, img, NULL), 0);
	for (size_t i = 0; i < (size_t)img->w * img->h; i++)
		if (img->mask[i])
			assert_int_equal(img->val[i], 255);
	vox_image_free(img);
	vox_volume_free(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_lit_forward_normals_of_a_sphere_are_exact_within_bounds),
		cmocka_unit_test(test_lit_normals_at_surface_voxels_of_a_sphere_are_exact_within_bounds),
		cmocka_unit_test(test_lit_light_direction_moves_the_bright_side),
		cmocka_unit_test(test_lit_slab_with_its_halo_renders_as_the_whole_volume),
		cmocka_unit_test(test_lit_slabs_composite_as_one_render),
		cmocka_unit_test(test_lit_flat_data_faces_the_viewer),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
