/*
 * grab_synth.c - the synthetic grab source (grab.h): a fixed scene plus
 * seeded Gaussian noise, for tests and for machines without a camera.
 *
 * The scene keeps to grey 32..223 so that noise up to 8 grey levels is
 * clipped at 0 or 255 less than once in 10^4 pixels: the noise of a frame
 * then has the stated variance, and a mean of N frames 1/N of it (plus the
 * 1/12 of the final rounding).  Noise comes from splitmix64 through the
 * Box-Muller transform; the generator is the source's own, so two sources
 * of one seed give the same frames.
 */
#include "grab.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "common/args.h"

#define SYNTH_W_DEFAULT 256u
#define SYNTH_H_DEFAULT 256u
#define SYNTH_NOISE_DEFAULT 8.0
#define SYNTH_NOISE_MAX 40.0

struct synth {
	uint32_t w, h;
	double noise;
	uint64_t state;
	uint8_t *scene;
};

static uint64_t splitmix(uint64_t *s)
{
	uint64_t z = (*s += 0x9e3779b97f4a7c15ull);

	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
	return z ^ (z >> 31);
}

/* A uniform in (0, 1]. */
static double uniform(uint64_t *s)
{
	return ((double)(splitmix(s) >> 11) + 1.0) / 9007199254740992.0;
}

/* A ramp in x and y with a bright disc at the centre: grey 32..221. */
static void scene_make(uint8_t *out, uint32_t w, uint32_t h)
{
	double r2 = (double)(w < h ? w : h) * (w < h ? w : h) / 16.0;

	for (uint32_t y = 0; y < h; y++)
		for (uint32_t x = 0; x < w; x++) {
			double dx = x - w / 2.0, dy = y - h / 2.0;
			unsigned v = 32 + x * 96u / w + y * 64u / h + (dx * dx + dy * dy < r2 ? 29 : 0);

			out[(size_t)y * w + x] = (uint8_t)v;
		}
}

static int synth_start(void *priv, struct vox_err *err)
{
	(void)priv;
	(void)err;
	return 0;
}

static int synth_frame(void *priv, uint8_t *out, struct vox_err *err)
{
	struct synth *s = priv;
	size_t px = (size_t)s->w * s->h;

	(void)err;
	if (s->noise == 0) {
		memcpy(out, s->scene, px);
		return 0;
	}
	for (size_t i = 0; i < px; i += 2) {
		/* Box-Muller: two independent normals from two uniforms */
		double r = s->noise * sqrt(-2.0 * log(uniform(&s->state)));
		double t = 6.283185307179586 * uniform(&s->state);
		double v[2] = { s->scene[i] + r * cos(t), 0 };

		if (i + 1 < px)
			v[1] = s->scene[i + 1] + r * sin(t);
		for (size_t k = 0; k < 2 && i + k < px; k++) {
			double q = floor(v[k] + 0.5);

			out[i + k] = (uint8_t)(q < 0 ? 0 : q > 255 ? 255 : q);
		}
	}
	return 0;
}

static void synth_stop(void *priv)
{
	(void)priv;
}

static void synth_close(void *priv)
{
	struct synth *s = priv;

	if (s)
		vox_free(s->scene);
	vox_free(s);
}

static const struct vox_grab_ops synth_ops = {
	.name = "synth", .start = synth_start, .frame = synth_frame, .stop = synth_stop,
	.close = synth_close,
};

/* One item of "WxH,noise=S,seed=N". */
static int synth_item(struct synth *s, char *item, struct vox_err *err)
{
	uint32_t v;
	char *x = strchr(item, 'x');

	if (!strncmp(item, "noise=", 6))
		return vox_arg_double("synth noise", item + 6, 0, SYNTH_NOISE_MAX, &s->noise, err);
	if (!strncmp(item, "seed=", 5)) {
		if (vox_arg_uint("synth seed", item + 5, 0, UINT32_MAX, &v, err))
			return -EINVAL;
		s->state = v;
		return 0;
	}
	if (!x)
		return vox_err_set(err, -EINVAL, "synth: '%s' is not WxH, noise=S or seed=N", item);
	*x = '\0';
	if (vox_arg_uint("synth width", item, 1, VOX_GRAB_DIM_MAX, &v, err))
		return -EINVAL;
	s->w = v;
	if (vox_arg_uint("synth height", x + 1, 1, VOX_GRAB_DIM_MAX, &v, err))
		return -EINVAL;
	s->h = v;
	return 0;
}

static int synth_parse(struct synth *s, const char *args, struct vox_err *err)
{
	char buf[128], *save = NULL;

	if (strlen(args) >= sizeof(buf))
		return vox_err_set(err, -EINVAL, "synth: '%s' is too long", args);
	snprintf(buf, sizeof(buf), "%s", args);
	for (char *it = strtok_r(buf, ",", &save); it; it = strtok_r(NULL, ",", &save))
		if (synth_item(s, it, err))
			return -EINVAL;
	return 0;
}

struct vox_grab *vox_grab_synth_open(const char *args, struct vox_err *err)
{
	struct synth *s = vox_calloc(1, sizeof(*s));

	if (!s) {
		vox_err_set(err, -ENOMEM, "synth: no memory");
		errno = ENOMEM;
		return NULL;
	}
	*s = (struct synth){ SYNTH_W_DEFAULT, SYNTH_H_DEFAULT, SYNTH_NOISE_DEFAULT, 1, NULL };
	if (synth_parse(s, args, err)) {
		synth_close(s);
		errno = EINVAL;
		return NULL;
	}
	s->scene = vox_malloc((size_t)s->w * s->h);
	if (!s->scene) {
		synth_close(s);
		vox_err_set(err, -ENOMEM, "synth: no memory for a %ux%u scene", s->w, s->h);
		errno = ENOMEM;
		return NULL;
	}
	scene_make(s->scene, s->w, s->h);
	return vox_grab_new(&synth_ops, s, s->w, s->h, err);
}
