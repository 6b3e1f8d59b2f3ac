/*
 * bench_render - renderer speed on fixed scenes (printed, never asserted).
 *
 * Scenes: the built-in phantoms head (128^3), ic and pollen (256x256x32)
 * and ct512 (512x512x128); threshold fixed per scene; 10 fixed angles; each
 * render from scratch (nothing cached between frames), one core.  Prints
 * per mode the median ms over all angles and repetitions, ns per voxel of
 * the volume, and the same with the empty-space skip off, measured in the
 * same run as the reference for the skip's gain.
 *
 * Then forward against the reference ray caster (node/reference.h), per
 * mode, on head 128^3 at a few angles only (the reference is slow on
 * purpose): the median forward time, the median reference time (nearest
 * and trilinear), and how many times slower the reference is, all in the
 * same run.  With scene names as arguments: only those scenes, and no
 * reference part (bench_render head: the per-core goal's scene).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "benchkit.h"
#include "common/image.h"
#include "common/dataset.h"
#include "node/render.h"
#include "root/local.h"

#define ANGLES 10
#define REPS 7

static const double angles[ANGLES][3] = {
	{ 0, 0, 0 }, { 30, 45, 60 }, { 90, 0, 0 }, { 0, 90, 0 }, { 15, 30, 0 },
	{ 45, 45, 45 }, { 120, 10, 200 }, { 200, 300, 30 }, { 10, 170, 80 }, { 330, 60, 250 },
};

struct bench_scene {
	const char *phantom;
	unsigned threshold;
	int reps;
};

/*
 * Median ms of one render of @vol in @mode over all angles and @reps.  The
 * repetitions go round all angles in turn, so a burst of load from other
 * tenants of the machine spreads over every angle instead of hitting one.
 */
static double bench_mode(const struct vox_volume *vol, enum vox_mode mode, unsigned threshold,
			 bool skip, int reps)
{
	struct vox_render_params p[ANGLES];
	struct vox_image *img[ANGLES];
	double t[ANGLES * REPS];
	int n = 0;

	for (int a = 0; a < ANGLES; a++) {
		p[a] = (struct vox_render_params){ .mode = mode, .threshold = (uint8_t)threshold,
						   .skip_empty = skip };
		p[a].voi = vox_voi_all(vol->dx, vol->dy, vol->dz);
		if (vox_view_init(&p[a].view, vol->dx, vol->dy, vol->dz, angles[a][0], angles[a][1],
				  angles[a][2], 0, NULL))
			exit(1);
		img[a] = vox_image_new(p[a].view.w, p[a].view.h, mode);
		if (!img[a])
			exit(1);
	}
	for (int r = 0; r < reps; r++)
		for (int a = 0; a < ANGLES; a++) {
			double t0 = bench_now_ms();
			if (vox_render_slab(&p[a], vol, 0, 0, vol->dz, img[a], NULL))
				exit(1);
			t[n++] = bench_now_ms() - t0;
		}
	for (int a = 0; a < ANGLES; a++)
		vox_image_free(img[a]);
	qsort(t, (size_t)n, sizeof(t[0]), bench_cmp_double);
	return (t[(n - 1) / 2] + t[n / 2]) / 2;
}

#define REF_ANGLES 3

static const double ref_angles[REF_ANGLES][3] = { { 0, 0, 0 }, { 30, 45, 60 }, { 120, 10, 200 } };

/* Median ms of one render of @vol in @mode by @method over ref_angles and @reps. */
static double bench_method(const struct vox_volume *vol, enum vox_mode mode,
			   enum vox_method method, unsigned threshold, int reps)
{
	double t[REF_ANGLES * REPS];
	int n = 0;

	for (int a = 0; a < REF_ANGLES; a++) {
		struct vox_render_params p = { .mode = mode, .threshold = (uint8_t)threshold,
					       .cue = 100, .skip_empty = true };
		struct vox_image *img;
		struct vox_err err = { 0 };

		p.voi = vox_voi_all(vol->dx, vol->dy, vol->dz);
		if (vox_view_init(&p.view, vol->dx, vol->dy, vol->dz, ref_angles[a][0],
				  ref_angles[a][1], ref_angles[a][2], 0, NULL))
			exit(1);
		img = vox_image_new(p.view.w, p.view.h, mode);
		if (!img)
			exit(1);
		for (int r = 0; r < reps; r++) {
			double t0 = bench_now_ms();
			if (vox_local_render_method(&p, method, ref_angles[a], vol, 1, img, &err)) {
				fprintf(stderr, "bench: %s\n", err.msg);
				exit(1);
			}
			t[n++] = bench_now_ms() - t0;
		}
		vox_image_free(img);
	}
	qsort(t, (size_t)n, sizeof(t[0]), bench_cmp_double);
	return (t[(n - 1) / 2] + t[n / 2]) / 2;
}

static int bench_reference(void)
{
	struct vox_volume *vol = NULL;
	struct vox_err err = { 0 };
	const unsigned threshold = 40;

	if (vox_dataset_load("phantom:head", &vol, &err)) {
		fprintf(stderr, "bench: %s\n", err.msg);
		return 1;
	}
	printf("\nforward vs reference: head %ux%ux%u, T %u, median over %d angles "
	       "(reference: one render per angle)\n", vol->dx, vol->dy, vol->dz, threshold,
	       REF_ANGLES);
	printf("%-10s %12s %12s %10s %14s %10s\n", "mode", "forward ms", "reference ms", "ratio",
	       "ref-linear ms", "ratio");
	for (int m = 0; m < VOX_MODE_COUNT; m++) {
		double fwd = bench_method(vol, (enum vox_mode)m, VOX_METHOD_FORWARD, threshold, REPS);
		double ref = bench_method(vol, (enum vox_mode)m, VOX_METHOD_REFERENCE, threshold, 1);
		double lin = bench_method(vol, (enum vox_mode)m, VOX_METHOD_REFERENCE_LINEAR,
					  threshold, 1);
		printf("%-10s %12.3f %12.1f %9.0fx %14.1f %9.0fx\n", vox_mode_name((enum vox_mode)m),
		       fwd, ref, ref / fwd, lin, lin / fwd);
	}
	vox_volume_free(vol);
	return 0;
}

/* bench_render [SCENE...]: only those scenes (head, ic, pollen, ct512), no reference part. */
int main(int argc, char **argv)
{
	const struct bench_scene scenes[] = {
		{ "head", 40, REPS }, { "ic", 20, REPS }, { "pollen", 20, REPS }, { "ct512", 40, 2 },
	};

	printf("render bench: median over %d angles, one core, no caching between frames\n",
	       ANGLES);
	printf("%-8s %-10s %-4s %10s %10s %12s %12s %8s\n", "scene", "mode", "T", "ms", "ns/voxel",
	       "noskip ms", "noskip ns/v", "gain");
	for (size_t s = 0; s < sizeof(scenes) / sizeof(scenes[0]); s++) {
		struct vox_volume *vol = NULL;
		struct vox_err err = { 0 };
		char spec[64];
		bool asked = argc < 2;

		for (int i = 1; i < argc; i++)
			asked = asked || !strcmp(argv[i], scenes[s].phantom);
		if (!asked)
			continue;

		snprintf(spec, sizeof(spec), "phantom:%s", scenes[s].phantom);
		if (vox_dataset_load(spec, &vol, &err)) {
			fprintf(stderr, "bench: %s\n", err.msg);
			return 1;
		}
		double nvox = (double)vol->dx * vol->dy * vol->dz;
		for (int m = 0; m < VOX_MODE_COUNT; m++) {
			double fast = bench_mode(vol, (enum vox_mode)m, scenes[s].threshold, true,
						 scenes[s].reps);
			double slow = bench_mode(vol, (enum vox_mode)m, scenes[s].threshold, false,
						 scenes[s].reps > 2 ? 2 : 1);
			printf("%-8s %-10s %-4u %10.3f %10.3f %12.3f %12.3f %7.2fx\n",
			       scenes[s].phantom, vox_mode_name((enum vox_mode)m), scenes[s].threshold,
			       fast, fast * 1e6 / nvox, slow, slow * 1e6 / nvox, slow / fast);
		}
		vox_volume_free(vol);
	}
	return argc < 2 ? bench_reference() : 0;
}
