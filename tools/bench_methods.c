/*
 * bench_methods - speed against accuracy of every render method (printed,
 * never asserted; docs/accuracy.md quotes it).
 *
 * Scenes: the head phantom 128^3 (T 40; mip, mean, view) and pollen 256x256x32
 * (T 20; mip, mean), the
 * ID-cube image, one core.  Reference: reference-linear (the trilinear ray
 * caster at VOX_REF_STEPS = 8 samples per voxel of depth); first the
 * convergence check (raycast-linear at 16 against 8 samples per voxel).
 * Then per mode (view also as shade for the depth error)
 * and method: the median ms per frame over all angles and repetitions
 * (each render from scratch, the brick grid built inside the call), and
 * against the reference over the angles: the worst and the median PSNR
 * (dB, over the union of covered pixels), the largest hole count, and for
 * view the mean depth error in voxels.  "noskip": the brick grid off, for
 * what skipping saves (it changes no pixel, so only the time differs).
 * "nokeep": shear-warp with the run-length encoding built every frame
 * (a volume keeping none), for what keeping it saves a turntable.
 *
 * bench_methods [SCENE:MODE [METHOD...]]: only that table (e.g. head:mip), no
 * convergence check; only the methods named (e.g. forward forward-half).
 */
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "benchkit.h"
#include "common/compare.h"
#include "common/dataset.h"
#include "common/image.h"
#include "node/reference.h"
#include "root/local.h"

#define ANGLES 8
#define REPS 3

static const double angles[ANGLES][3] = {
	{ 0, 0, 0 }, { 0, 30, 0 }, { 30, 0, 0 }, { 0, 45, 0 }, { 30, 45, 60 }, { 45, 45, 45 },
	{ 120, 10, 200 }, { 10, 170, 80 },
};

struct method {
	const char *name;
	enum vox_method m;
	uint32_t rate;
	bool noskip;    /* empty-space skip off: what the brick grid saves */
	bool nokeep;    /* shear-warp: the volume keeps no run-length encoding (built per frame) */
};

static const struct method methods[] = {
	{ "forward", VOX_METHOD_FORWARD, 0, false, false },
	{ "forward-half", VOX_METHOD_FORWARD_HALF, 0, false, false },
	{ "splat", VOX_METHOD_SPLAT, 0, false, false },
	{ "shear-warp", VOX_METHOD_SHEARWARP, 0, false, false },
	{ "shear-warp nokeep", VOX_METHOD_SHEARWARP, 0, false, true },
	{ "raycast r1", VOX_METHOD_RAYCAST, 1, false, false },
	{ "raycast r2", VOX_METHOD_RAYCAST, 2, false, false },
	{ "raycast-linear r1", VOX_METHOD_RAYCAST_LINEAR, 1, false, false },
	{ "raycast-linear r2", VOX_METHOD_RAYCAST_LINEAR, 2, false, false },
	{ "raycast-linear r4", VOX_METHOD_RAYCAST_LINEAR, 4, false, false },
	{ "raycast-linear r2 noskip", VOX_METHOD_RAYCAST_LINEAR, 2, true, false },
};
#define NMETHODS (sizeof(methods) / sizeof(methods[0]))

/* One frame of @vol by @m at angle @a into @pix (and @mask); its time in ms. */
static double frame(const struct vox_volume *vol, enum vox_mode mode, unsigned threshold,
		    const struct method *me, int a, uint8_t **pix, uint8_t **mask, uint32_t *w,
		    uint32_t *h)
{
	struct vox_render_params p = { .mode = mode, .threshold = (uint8_t)threshold, .cue = 100,
				       .skip_empty = !me->noskip };
	struct vox_err err = { 0 };
	struct vox_volume bare = *vol;
	struct vox_image *img;
	double t0, t;

	bare.runs = NULL;
	if (me->nokeep)
		vol = &bare;
	p.voi = vox_voi_all(vol->dx, vol->dy, vol->dz);
	if (vox_view_init(&p.view, vol->dx, vol->dy, vol->dz, angles[a][0], angles[a][1],
			  angles[a][2], 0, &err))
		exit(1);
	img = vox_image_new(p.view.w, p.view.h, mode);
	if (!img)
		exit(1);
	t0 = bench_now_ms();
	if (vox_local_render_rate(&p, me->m, me->rate, angles[a], vol, 1, img, &err)) {
		fprintf(stderr, "bench: %s\n", err.msg);
		exit(1);
	}
	t = bench_now_ms() - t0;
	*w = img->w;
	*h = img->h;
	if (pix) {
		*pix = malloc((size_t)img->w * img->h);
		*mask = malloc((size_t)img->w * img->h);
		if (!*pix || !*mask)
			exit(1);
		vox_image_final(img, *pix);
		memcpy(*mask, img->mask, (size_t)img->w * img->h);
	}
	vox_image_free(img);
	return t;
}

static bool supports(const struct method *me, enum vox_mode mode)
{
	return !(me->m == VOX_METHOD_SPLAT && mode == VOX_MODE_INTEGRATE);
}

/* The methods a run names (argv after the table), none: all. */
static char **bench_only;
static int bench_nonly;

static bool wanted(const struct method *me)
{
	for (int i = 0; i < bench_nonly; i++)
		if (!strcmp(bench_only[i], me->name))
			return true;
	return bench_nonly == 0;
}

static void bench_mode(const char *scene, const struct vox_volume *vol, unsigned threshold,
		       enum vox_mode mode)
{
	static const struct method refm_ = { "reference-linear", VOX_METHOD_REFERENCE_LINEAR, 0, false,
					      false };
	uint8_t *ref[ANGLES], *refm[ANGLES], *rsh[ANGLES], *rshm[ANGLES];
	uint32_t w, h;

	for (int a = 0; a < ANGLES; a++) {
		frame(vol, mode, threshold, &refm_, a, &ref[a], &refm[a], &w, &h);
		rsh[a] = rshm[a] = NULL;
		if (mode == VOX_MODE_VIEW)
			frame(vol, VOX_MODE_SHADE, threshold, &refm_, a, &rsh[a], &rshm[a], &w, &h);
	}
	printf("\n%s %ux%ux%u T %u, %s (reference-linear, %d angles):\n", scene, vol->dx, vol->dy,
	       vol->dz, threshold, vox_mode_name(mode), ANGLES);
	printf("  %-25s %9s %9s %9s %7s %9s\n", "method", "ms", "worst dB", "median dB", "holes",
	       mode == VOX_MODE_VIEW ? "depth err" : "");
	for (size_t k = 0; k < NMETHODS; k++) {
		const struct method *me = &methods[k];
		double t[ANGLES * REPS], psnr[ANGLES], worst = INFINITY, depth = 0;
		size_t holes = 0;
		int n = 0;

		if (!supports(me, mode) || !wanted(me))
			continue;
		for (int r = 0; r < REPS; r++)
			for (int a = 0; a < ANGLES; a++)
				t[n++] = frame(vol, mode, threshold, me, a, NULL, NULL, &w, &h);
		for (int a = 0; a < ANGLES; a++) {
			uint8_t *pix, *mask;
			struct vox_compare c;

			frame(vol, mode, threshold, me, a, &pix, &mask, &w, &h);
			vox_compare_images(ref[a], refm[a], pix, mask, w, h, &c, NULL);
			psnr[a] = isinf(c.psnr) ? 99 : c.psnr;
			worst = psnr[a] < worst ? psnr[a] : worst;
			holes = c.holes > holes ? c.holes : holes;
			free(pix);
			free(mask);
			if (mode == VOX_MODE_VIEW) {
				frame(vol, VOX_MODE_SHADE, threshold, me, a, &pix, &mask, &w, &h);
				vox_compare_shade_depth(rsh[a], rshm[a], pix, mask, w, h, w, &c, NULL);
				depth += c.depth_mean / ANGLES;
				free(pix);
				free(mask);
			}
		}
		printf("  %-25s %9.2f %9.2f %9.2f %7zu", me->name, bench_median(t, (size_t)n), worst,
		       bench_median(psnr, ANGLES), holes);
		if (mode == VOX_MODE_VIEW)
			printf(" %9.3f", depth);
		printf("\n");
	}
	for (int a = 0; a < ANGLES; a++) {
		free(ref[a]);
		free(refm[a]);
		free(rsh[a]);
		free(rshm[a]);
	}
}

/* Does doubling the reference's samples per voxel still change it?  16 against 8, per mode. */
static void bench_convergence(const struct vox_volume *vol, unsigned threshold)
{
	const enum vox_mode modes[] = { VOX_MODE_MIP, VOX_MODE_MEAN, VOX_MODE_VIEW };
	static const struct method r8 = { "r8", VOX_METHOD_RAYCAST_LINEAR, 8, false, false };
	static const struct method r16 = { "r16", VOX_METHOD_RAYCAST_LINEAR, 16, false, false };

	printf("convergence, head: raycast-linear at 16 samples/voxel against 8 (the reference's)\n");
	for (size_t m = 0; m < 3; m++) {
		double worst = INFINITY;

		for (int a = 0; a < ANGLES; a++) {
			uint8_t *p8, *m8, *p16, *m16;
			uint32_t w, h;
			struct vox_compare c;

			frame(vol, modes[m], threshold, &r8, a, &p8, &m8, &w, &h);
			frame(vol, modes[m], threshold, &r16, a, &p16, &m16, &w, &h);
			vox_compare_images(p8, m8, p16, m16, w, h, &c, NULL);
			worst = c.psnr < worst ? c.psnr : worst;
			free(p8);
			free(m8);
			free(p16);
			free(m16);
		}
		printf("  %-5s worst over %d angles: %.2f dB\n", vox_mode_name(modes[m]), ANGLES, worst);
	}
}

/* Run the table of @scene and @mode unless @only names another. */
static void bench_maybe(const char *only, const char *scene, const struct vox_volume *vol,
			unsigned threshold, enum vox_mode mode)
{
	char name[64];

	snprintf(name, sizeof(name), "%s:%s", scene, vox_mode_name(mode));
	if (!only || strcmp(only, name) == 0)
		bench_mode(scene, vol, threshold, mode);
}

int main(int argc, char **argv)
{
	const char *only = argc > 1 ? argv[1] : NULL;

	bench_only = argv + 2;
	bench_nonly = argc > 2 ? argc - 2 : 0;

	static const struct { const char *spec; unsigned t; } scenes[] = {
		{ "phantom:head", 40 }, { "phantom:pollen", 20 },
	};

	setvbuf(stdout, NULL, _IOLBF, 0);
	for (size_t s = 0; s < 2; s++) {
		struct vox_volume *vol;
		struct vox_err err = { 0 };

		if (vox_dataset_load(scenes[s].spec, &vol, &err)) {
			fprintf(stderr, "bench: %s\n", err.msg);
			return 1;
		}
		if (s == 0 && !only)
			bench_convergence(vol, scenes[s].t);
		bench_maybe(only, scenes[s].spec + 8, vol, scenes[s].t, VOX_MODE_MIP);
		bench_maybe(only, scenes[s].spec + 8, vol, scenes[s].t, VOX_MODE_MEAN);
		if (s == 0)
			bench_maybe(only, scenes[s].spec + 8, vol, scenes[s].t, VOX_MODE_VIEW);
		vox_volume_free(vol);
	}
	return 0;
}
