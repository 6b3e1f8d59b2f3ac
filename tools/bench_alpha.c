/*
 * bench_alpha - what transparency costs (printed, never asserted): the
 * alpha mode (front-to-back over through a transfer function) beside the
 * view mode, forward and ray cast, on the head phantom (128^3).  Each
 * figure is the median ms of REPS renders from scratch on one core, the
 * modes measured in turns so a burst of load hits them alike.  Alpha runs
 * with early ray termination and, for comparison, without it
 * (no_early_stop): what termination saves on a ray caster.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "benchkit.h"
#include "common/dataset.h"
#include "common/image.h"
#include "common/tf.h"
#include "root/local.h"

#define REPS 11

static double bench_one(const struct vox_volume *vol, enum vox_mode mode, enum vox_method method,
			const double rot[3], const struct vox_tf *tf, bool no_stop,
			struct vox_image **img)
{
	struct vox_render_params p = { .mode = mode, .threshold = 40, .skip_empty = true,
				       .tf = tf, .no_early_stop = no_stop };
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
	fprintf(stderr, "bench_alpha: %s\n", err.msg[0] ? err.msg : "out of memory");
	exit(1);
}

static void bench_scene(const struct vox_volume *vol, enum vox_method method, const double rot[3],
			const char *spec, const struct vox_tf *tf)
{
	double tv[REPS], ta[REPS], tn[REPS];
	struct vox_image *iv = NULL, *ia = NULL, *in = NULL;

	for (int r = 0; r < REPS; r++) {
		tv[r] = bench_one(vol, VOX_MODE_VIEW, method, rot, NULL, false, &iv);
		ta[r] = bench_one(vol, VOX_MODE_ALPHA, method, rot, tf, false, &ia);
		tn[r] = method == VOX_METHOD_FORWARD ? ta[r]
			: bench_one(vol, VOX_MODE_ALPHA, method, rot, tf, true, &in);
	}
	qsort(tv, REPS, sizeof(tv[0]), bench_cmp_double);
	qsort(ta, REPS, sizeof(ta[0]), bench_cmp_double);
	qsort(tn, REPS, sizeof(tn[0]), bench_cmp_double);
	printf("head  %-8s (%2g,%2g,%2g)  %-22s view %7.2f  alpha %7.2f ms  alpha/view %5.2f  "
	       "no early stop %7.2f ms\n", vox_method_name(method), rot[0], rot[1], rot[2], spec,
	       tv[REPS / 2], ta[REPS / 2], ta[REPS / 2] / tv[REPS / 2], tn[REPS / 2]);
	vox_image_free(iv);
	vox_image_free(ia);
	vox_image_free(in);
}

int main(void)
{
	static const double rots[][3] = { { 0, 0, 0 }, { 30, 45, 60 } };
	static const char *const specs[] = { "ramp:40:200:0.05", "ramp:40:120:0.6:ffc090" };
	static const enum vox_method methods[] = { VOX_METHOD_FORWARD, VOX_METHOD_RAYCAST };
	struct vox_volume *head = NULL;
	struct vox_err err = { 0 };
	struct vox_tf tf;

	if (vox_dataset_load("phantom:head", &head, &err)) {
		fprintf(stderr, "bench_alpha: %s\n", err.msg);
		return 1;
	}
	printf("bench_alpha: median of %d renders, one core, threshold 40\n", REPS);
	for (size_t s = 0; s < sizeof(specs) / sizeof(specs[0]); s++) {
		if (vox_tf_parse(specs[s], &tf, &err)) {
			fprintf(stderr, "bench_alpha: %s\n", err.msg);
			return 1;
		}
		for (size_t m = 0; m < sizeof(methods) / sizeof(methods[0]); m++)
			for (size_t r = 0; r < sizeof(rots) / sizeof(rots[0]); r++)
				bench_scene(head, methods[m], rots[r], specs[s], &tf);
	}
	vox_volume_free(head);
	return 0;
}
