/*
 * bench_lit - what lighting costs (printed, never asserted): the lit mode
 * against the unlit view mode, forward and ray cast, on the head phantom
 * (128^3, threshold 40) and the real MRI when python3-nibabel is there.
 * Each figure is the median ms of REPS renders from scratch on one core,
 * the two modes measured in turns so a burst of load hits both alike; the
 * ratios are lit over view and over the depth-shaded mode (the unlit
 * surface it replaces); the target: at most 2 for the front view.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "benchkit.h"
#include "common/dataset.h"
#include "common/image.h"
#include "root/local.h"

#define REPS 15

/* One render of @vol in @mode by @method at @rot; ms. */
static double bench_one(const struct vox_volume *vol, enum vox_mode mode, enum vox_method method,
			const double rot[3], unsigned threshold, struct vox_image **img)
{
	struct vox_render_params p = { .mode = mode, .threshold = (uint8_t)threshold,
				       .skip_empty = true };
	struct vox_err err = { 0 };
	double t0;

	p.voi = vox_voi_all(vol->dx, vol->dy, vol->dz);
	if (vox_view_init(&p.view, vol->dx, vol->dy, vol->dz, rot[0], rot[1], rot[2], 0, &err))
		goto fail;
	if (!*img && !(*img = vox_image_new(p.view.w, p.view.h, mode)))
		goto fail;
	t0 = bench_now_ms();
	if (vox_local_render_method(&p, method, rot, vol, 1, *img, &err))
		goto fail;
	return bench_now_ms() - t0;
fail:
	fprintf(stderr, "bench_lit: %s\n", err.msg[0] ? err.msg : "out of memory");
	exit(1);
}

static void bench_scene(const char *name, const struct vox_volume *vol, unsigned threshold,
			enum vox_method method, const double rot[3])
{
	double tv[REPS], ts[REPS], tl[REPS];
	struct vox_image *iv = NULL, *is = NULL, *il = NULL;

	for (int r = 0; r < REPS; r++) {
		tv[r] = bench_one(vol, VOX_MODE_VIEW, method, rot, threshold, &iv);
		ts[r] = bench_one(vol, VOX_MODE_SHADE, method, rot, threshold, &is);
		tl[r] = bench_one(vol, VOX_MODE_LIT, method, rot, threshold, &il);
	}
	qsort(tv, REPS, sizeof(tv[0]), bench_cmp_double);
	qsort(ts, REPS, sizeof(ts[0]), bench_cmp_double);
	qsort(tl, REPS, sizeof(tl[0]), bench_cmp_double);
	printf("%-5s %-8s (%2g,%2g,%2g)  view %7.2f  shade %7.2f  lit %7.2f ms  "
	       "lit/view %.2f  lit/shade %.2f\n", name, vox_method_name(method), rot[0], rot[1],
	       rot[2], tv[REPS / 2], ts[REPS / 2], tl[REPS / 2], tl[REPS / 2] / tv[REPS / 2],
	       tl[REPS / 2] / ts[REPS / 2]);
	vox_image_free(iv);
	vox_image_free(is);
	vox_image_free(il);
}

int main(void)
{
	static const double rots[][3] = { { 0, 0, 0 }, { 30, 45, 60 } };
	static const char *const mri =
		"/usr/lib/python3/dist-packages/nibabel/tests/data/example4d.nii.gz";
	struct vox_volume *head = NULL, *brain = NULL;
	struct vox_err err = { 0 };

	if (vox_dataset_load("phantom:head", &head, &err)) {
		fprintf(stderr, "bench_lit: %s\n", err.msg);
		return 1;
	}
	printf("bench_lit: median of %d renders, one core\n", REPS);
	for (size_t k = 0; k < sizeof(rots) / sizeof(rots[0]); k++) {
		bench_scene("head", head, 40, VOX_METHOD_FORWARD, rots[k]);
		bench_scene("head", head, 40, VOX_METHOD_RAYCAST, rots[k]);
	}
	if (vox_dataset_load(mri, &brain, &err) == 0) {
		bench_scene("mri", brain, 60, VOX_METHOD_FORWARD, rots[0]);
		bench_scene("mri", brain, 60, VOX_METHOD_FORWARD, rots[1]);
	} else {
		printf("mri: %s (python3-nibabel missing?)\n", err.msg);
	}
	vox_volume_free(head);
	vox_volume_free(brain);
	return 0;
}
