/*
 * test_perspective.c - perspective ray casting (node/ray.h, --eye): the
 * corners of a cube land where the projection through the eye puts them,
 * slabs composite exactly, and what cannot be perspective is refused.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/image.h"
#include "node/method.h"
#include "node/raycast.h"
#include "root/local.h"
#include "support/scene.h"

#define N 48
#define HALF_EDGE 12

/* Eight 3x3x3 blobs, values 100 + 10 k, centred on the corners c +- 12 of a cube. */
static struct vox_volume *corners(void)
{
	struct vox_volume *v = scene_volume(N, N, N);

	memset(v->dst, 0, (size_t)N * N * N);
	for (int k = 0; k < 8; k++)
		for (int dz = -1; dz <= 1; dz++)
			for (int dy = -1; dy <= 1; dy++)
				for (int dx = -1; dx <= 1; dx++)
					scene_set(v, (uint32_t)(N / 2 + ((k & 1) ? HALF_EDGE : -HALF_EDGE) + dx),
						  (uint32_t)(N / 2 + ((k & 2) ? HALF_EDGE : -HALF_EDGE) + dy),
						  (uint32_t)(N / 2 + ((k & 4) ? HALF_EDGE : -HALF_EDGE) + dz),
						  (uint8_t)(100 + 10 * k));
	vox_volume_dst_changed(v);
	return v;
}

static void params(struct vox_render_params *p, const struct vox_volume *v, const double rot[3],
		   uint32_t eye)
{
	memset(p, 0, sizeof(*p));
	p->mode = VOX_MODE_VIEW;
	p->skip_empty = true;
	p->eye = eye;
	p->voi = vox_voi_all(v->dx, v->dy, v->dz);
	assert_int_equal(vox_view_init(&p->view, v->dx, v->dy, v->dz, rot[0], rot[1], rot[2], 0,
				       NULL), 0);
}

static void test_perspective_puts_a_cubes_corners_where_the_projection_does(void **state)
{
	static const double rots[][3] = { { 0, 0, 0 }, { 20, 30, 10 }, { 100, 200, 45 } };
	static const uint32_t eyes[] = { 60, 45, 200 };
	struct vox_volume *v = corners();
	(void)state;

	for (size_t a = 0; a < sizeof(rots) / sizeof(rots[0]); a++)
		for (size_t e = 0; e < 2 * sizeof(eyes) / sizeof(eyes[0]); e++) {
			/* the second round: stereo eyes 3 voxels left or right of the axis */
			const int32_t ex16 = e < 3 ? 0 : (e % 2 ? 48 : -48);
			const double ex = ex16 / 16.0;
			struct vox_render_params p;
			struct vox_image *img;
			double r[3][3], worst = 0;
			int seen = 0;

			params(&p, v, rots[a], eyes[e % 3]);
			p.eye_x = ex16;
			img = vox_image_new(p.view.w, p.view.h, p.mode);
			assert_int_equal(vox_local_render_method(&p, VOX_METHOD_RAYCAST, rots[a], v, 1, img,
								 NULL), 0);
			vox_rotation(rots[a][0], rots[a][1], rots[a][2], r);
			for (int k = 0; k < 8; k++) {
				const double o[3] = { (k & 1) ? HALF_EDGE : -HALF_EDGE,
						      (k & 2) ? HALF_EDGE : -HALF_EDGE,
						      (k & 4) ? HALF_EDGE : -HALF_EDGE };
				double vv[3], sc = 0, sr = 0, n = 0;

				for (int i = 0; i < 3; i++)
					vv[i] = r[i][0] * o[0] + r[i][1] * o[1] + r[i][2] * o[2];
				/* the eye at view (0, 0, -E): a point at depth z shows at xy E / (E + z) */
				double f = eyes[e % 3] / (eyes[e % 3] + vv[2]);
				double col = p.view.w / 2 + ex + (vv[0] - ex) * f, row = p.view.h / 2 + vv[1] * f;

				for (uint32_t y = 0; y < img->h; y++)
					for (uint32_t x = 0; x < img->w; x++)
						if (img->mask[(size_t)y * img->w + x] &&
						    img->val[(size_t)y * img->w + x] == 100 + 10 * k) {
							sc += x;
							sr += y;
							n++;
						}
				if (n < 3)
					continue;       /* hidden behind a nearer corner */
				seen++;
				double d = hypot(sc / n - col, sr / n - row);
				worst = d > worst ? d : worst;
			}
			print_message("(%g,%g,%g) eye %u at x %+g: %d corners seen, worst %.3f pixel off\n",
				      rots[a][0], rots[a][1], rots[a][2], eyes[e % 3], ex, seen, worst);
			assert_true(seen >= 6);
			assert_true(worst <= 1.0);  /* a blob's covered pixels quantise its centroid */
			vox_image_free(img);
		}
	vox_volume_free(v);
}

/* Nearer is bigger: the front face of a solid cube covers more pixels than parallel projection. */
static void test_perspective_magnifies_what_is_near(void **state)
{
	const double rot[3] = { 0, 0, 0 };
	struct vox_volume *v = scene_volume(N, N, N);
	struct vox_render_params p;
	struct vox_image *img;
	uint32_t x0 = UINT32_MAX, x1 = 0;
	(void)state;

	memset(v->dst, 0, (size_t)N * N * N);
	for (uint32_t z = 12; z < 36; z++)
		for (uint32_t y = 12; y < 36; y++)
			for (uint32_t x = 12; x < 36; x++)
				scene_set(v, x, y, z, 90);
	vox_volume_dst_changed(v);
	params(&p, v, rot, 60);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	assert_int_equal(vox_local_render_method(&p, VOX_METHOD_RAYCAST, rot, v, 1, img, NULL), 0);
	for (uint32_t x = 0; x < img->w; x++)
		if (img->mask[(size_t)(img->h / 2) * img->w + x]) {
			x0 = x < x0 ? x : x0;
			x1 = x > x1 ? x : x1;
		}
	/* the front face x in [11.5, 35.5] at depth z - 24 = -12.5: edges at w/2 + (-12.5|11.5) * 60/47.5 */
	double f = 60 / (60 - 12.5), lo = img->w / 2 - 12.5 * f, hi = img->w / 2 + 11.5 * f;
	print_message("front face columns %u..%u, projected %.2f..%.2f\n", x0, x1, lo, hi);
	assert_true(fabs(x0 - ceil(lo - 0.5) ) <= 1 && fabs(x1 - floor(hi - 0.5)) <= 1);
	assert_true(x1 - x0 + 1 > 26);  /* parallel: 24 */
	vox_image_free(img);
	vox_volume_free(v);
}

static void test_perspective_slabs_composite_as_one_render(void **state)
{
	const double rot[3] = { 25, 140, 60 };
	struct vox_volume *v = scene_volume(21, 17, 19);
	static const enum vox_method methods[] = { VOX_METHOD_RAYCAST, VOX_METHOD_RAYCAST_LINEAR,
						   VOX_METHOD_REFERENCE };
	(void)state;

	scene_fill_random(v, 9, 20);
	for (size_t k = 0; k < 3; k++)
		for (int m = 0; m < VOX_MODE_COUNT; m++) {
			if (m == VOX_MODE_ALPHA)
				continue;       /* slabs within a tolerance: test_alpha.c */
			struct vox_render_params p;
			struct vox_image *one, *many;
			uint8_t *a, *b;

			params(&p, v, rot, 40);
			p.mode = (enum vox_mode)m;
			one = vox_image_new(p.view.w, p.view.h, p.mode);
			many = vox_image_new(p.view.w, p.view.h, p.mode);
			a = malloc((size_t)p.view.w * p.view.h);
			b = malloc((size_t)p.view.w * p.view.h);
			assert_int_equal(vox_local_render_method(&p, methods[k], rot, v, 1, one, NULL), 0);
			assert_int_equal(vox_local_render_method(&p, methods[k], rot, v, 6, many, NULL), 0);
			vox_image_final(one, a);
			vox_image_final(many, b);
			assert_int_equal(scene_diff(a, b, p.view.w, p.view.h, vox_mode_name(p.mode)), 0);
			free(a);
			free(b);
			vox_image_free(one);
			vox_image_free(many);
		}
	vox_volume_free(v);
}

static void test_perspective_is_refused_where_it_cannot_be(void **state)
{
	const double rot[3] = { 0, 0, 0 };
	struct vox_volume *v = corners();
	struct vox_render_params p;
	struct vox_image *img;
	struct vox_err err = { 0 };
	(void)state;

	params(&p, v, rot, 60);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	assert_int_equal(vox_local_render_method(&p, VOX_METHOD_FORWARD, rot, v, 1, img, &err),
			 -EINVAL);
	assert_non_null(strstr(err.msg, "perspective"));
	p.eye = p.view.id / 2;  /* the eye inside the ID-cube */
	assert_int_equal(vox_local_render_method(&p, VOX_METHOD_RAYCAST, rot, v, 1, img, &err),
			 -EINVAL);
	assert_non_null(strstr(err.msg, "eye distance"));
	vox_image_free(img);
	vox_volume_free(v);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_perspective_puts_a_cubes_corners_where_the_projection_does),
		cmocka_unit_test(test_perspective_magnifies_what_is_near),
		cmocka_unit_test(test_perspective_slabs_composite_as_one_render),
		cmocka_unit_test(test_perspective_is_refused_where_it_cannot_be),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
