#include "scene.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/image.h"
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
	p.skip_empty = !s->no_skip;
	p.voi = s->have_voi ? s->voi : vox_voi_all(v->dx, v->dy, v->dz);
	ret = vox_view_init(&p.view, v->dx, v->dy, v->dz, s->rot[0], s->rot[1], s->rot[2],
			    s->size, &err);
	if (ret)
		fail_msg("view: %s", err.msg);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	assert_non_null(img);
	ret = vox_local_render(&p, v, nslabs, img, &err);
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
