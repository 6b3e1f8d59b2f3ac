#include "scene.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/image.h"
#include "common/phantom.h"
#include "common/slab.h"
#include "node/reference.h"
#include "root/local.h"

struct vox_volume *scene_volume(uint32_t dx, uint32_t dy, uint32_t dz)
{
	struct vox_volume *v = vox_volume_new(dx, dy, dz);

	assert_non_null(v);
	return v;
}

void scene_fill_random(struct vox_volume *v, uint32_t seed, unsigned percent)
{
	size_t n = (size_t)v->dx * v->dy * v->dz;
	uint32_t s = seed * 2654435761u + 1;

	for (size_t i = 0; i < n; i++) {
		s ^= s << 13;
		s ^= s >> 17;
		s ^= s << 5;
		v->dst[i] = (s % 100) < percent ? (uint8_t)(1 + (s >> 8) % 255) : 0;
	}
	memcpy(v->src, v->dst, n);
	vox_volume_dst_changed(v);
}

void scene_set(struct vox_volume *v, uint32_t x, uint32_t y, uint32_t z, uint8_t val)
{
	size_t i = ((size_t)z * v->dy + y) * v->dx + x;

	v->dst[i] = val;
	v->src[i] = val;
}

uint8_t *scene_render(const struct vox_volume *v, const struct scene *s, uint32_t nslabs,
		      uint32_t *w, uint32_t *h)
{
	struct vox_render_params p;
	struct vox_err err = { 0 };
	struct vox_image *img;
	uint8_t *out;
	int ret;

	memset(&p, 0, sizeof(p));
	p.mode = s->mode;
	p.threshold = s->threshold;
	p.zcut = s->zcut;
	p.cue = s->cue ? s->cue : 100;
	p.skip_empty = !s->no_skip;
	p.voi = s->have_voi ? s->voi : vox_voi_all(v->dx, v->dy, v->dz);
	ret = vox_view_init(&p.view, v->dx, v->dy, v->dz, s->rot[0], s->rot[1], s->rot[2],
			    s->size, &err);
	if (ret)
		fail_msg("view: %s", err.msg);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	assert_non_null(img);
	ret = vox_local_render_method(&p, s->method, s->rot, v, nslabs, img, &err);
	if (ret)
		fail_msg("render: %s", err.msg);
	out = malloc((size_t)img->w * img->h);
	assert_non_null(out);
	vox_image_final(img, out);
	*w = img->w;
	*h = img->h;
	vox_image_free(img);
	return out;
}

size_t scene_diff(const uint8_t *a, const uint8_t *b, uint32_t w, uint32_t h, const char *what)
{
	size_t bad = 0;

	for (uint32_t r = 0; r < h; r++)
		for (uint32_t c = 0; c < w; c++)
			if (a[(size_t)r * w + c] != b[(size_t)r * w + c]) {
				if (bad < 5)
					print_message("%s: pixel (%u,%u) %u != %u\n", what, c, r,
						      a[(size_t)r * w + c], b[(size_t)r * w + c]);
				bad++;
			}
	return bad;
}

uint8_t *scene_render_ref(const struct vox_volume *v, const struct scene *s, int sampling,
			  uint32_t nslabs, uint32_t *w, uint32_t *h)
{
	struct vox_render_params p;
	struct vox_err err = { 0 };
	struct vox_image *img, *part;
	uint32_t z0, z1;
	uint8_t *out;

	memset(&p, 0, sizeof(p));
	p.mode = s->mode;
	p.threshold = s->threshold;
	p.zcut = s->zcut;
	p.cue = s->cue ? s->cue : 100;
	p.voi = s->have_voi ? s->voi : vox_voi_all(v->dx, v->dy, v->dz);
	if (vox_view_init(&p.view, v->dx, v->dy, v->dz, s->rot[0], s->rot[1], s->rot[2],
			  s->size, &err))
		fail_msg("view: %s", err.msg);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	part = vox_image_new(p.view.w, p.view.h, p.mode);
	assert_non_null(img);
	assert_non_null(part);
	assert_true(nslabs >= 1 && nslabs <= v->dz);
	/* pipeline order, as local.c: the last slab first, earlier ones merged in */
	for (uint32_t i = nslabs; i-- > 0;) {
		assert_int_equal(vox_slab_bounds(v->dz, nslabs, i, &z0, &z1), 0);
		if (vox_reference_slab(&p, s->rot, (enum vox_sampling)sampling, v, 0, z0, z1,
				       i == nslabs - 1 ? img : part, &err))
			fail_msg("reference: %s", err.msg);
		if (i != nslabs - 1 && vox_image_combine(img, part, &p.view, &err))
			fail_msg("combine: %s", err.msg);
	}
	out = malloc((size_t)img->w * img->h);
	assert_non_null(out);
	vox_image_final(img, out);
	*w = img->w;
	*h = img->h;
	vox_image_free(part);
	vox_image_free(img);
	return out;
}

struct vox_volume *scene_phantom_reduced(const char *name, uint32_t fx, uint32_t fy,
					 uint32_t fz)
{
	struct vox_volume *full = NULL, *v;
	struct vox_err err = { 0 };

	if (vox_phantom_new(name, &(struct vox_phantom_opts){ 0 }, &full, &err))
		fail_msg("%s: %s", name, err.msg);
	v = scene_volume((full->dx + fx - 1) / fx, (full->dy + fy - 1) / fy,
			 (full->dz + fz - 1) / fz);
	for (uint32_t z = 0; z < v->dz; z++)
		for (uint32_t y = 0; y < v->dy; y++)
			for (uint32_t x = 0; x < v->dx; x++)
				scene_set(v, x, y, z, *vox_volume_dst_at(full, x * fx, y * fy, z * fz));
	vox_volume_dst_changed(v);
	vox_volume_free(full);
	return v;
}

double scene_psnr(const uint8_t *a, const uint8_t *b, uint32_t w, uint32_t h, size_t *n)
{
	double se = 0;
	size_t k = 0;

	for (size_t i = 0; i < (size_t)w * h; i++) {
		if (!a[i] && !b[i])
			continue;
		double d = (double)a[i] - b[i];
		se += d * d;
		k++;
	}
	if (n)
		*n = k;
	if (se == 0)
		return INFINITY;
	return 10 * log10(255.0 * 255.0 * (double)k / se);
}

void scene_depth_compare(const uint8_t *a, const uint8_t *b, uint32_t w, uint32_t h,
			 uint32_t id, struct scene_depth_cmp *out)
{
	int depth_of[256];
	double sum = 0;

	assert_true(id >= 2 && id <= 256);
	for (int s = 0; s < 256; s++)
		depth_of[s] = -1;
	for (uint32_t d = 0; d + 1 < id; d++) /* the last depth shades as "uncovered" */
		depth_of[vox_shade_value(d, id)] = (int)d;
	memset(out, 0, sizeof(*out));
	for (size_t i = 0; i < (size_t)w * h; i++) {
		if (!a[i] && !b[i])
			continue;
		if (!b[i]) {
			out->only_a++;
			continue;
		}
		if (!a[i]) {
			out->only_b++;
			continue;
		}
		assert_true(depth_of[a[i]] >= 0 && depth_of[b[i]] >= 0);
		unsigned diff = (unsigned)abs(depth_of[a[i]] - depth_of[b[i]]);
		out->both++;
		sum += diff;
		out->within1 += diff <= 1;
		if (diff > out->max_abs)
			out->max_abs = diff;
	}
	out->mean_abs = out->both ? sum / (double)out->both : 0;
}
