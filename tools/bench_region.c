/*
 * bench_region - region growing and measuring speed (printed, never
 * asserted): the head phantom (128^3) grown from its centre over 40..255
 * (the whole head, the threshold its renders use) and over a narrower band,
 * 6- and 26-connected, and the measurements of the result; median ms of
 * REPS runs on one core.  The target: growing a 128^3 head region <= 50 ms.
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "benchkit.h"
#include "common/dataset.h"
#include "common/measure.h"
#include "common/region.h"

#define REPS 11

static void bench(const struct vox_volume *v, uint8_t lo, uint8_t hi, unsigned conn, uint8_t *l)
{
	struct vox_region_params p = { { v->dx / 2, v->dy / 2, v->dz / 2 }, lo, hi, conn,
				       vox_voi_all(v->dx, v->dy, v->dz) };
	double tg[REPS], tm[REPS];
	struct vox_measure m;
	struct vox_err err = { 0 };
	uint64_t count = 0;

	for (int r = 0; r < REPS; r++) {
		double t0 = bench_now_ms();

		if (vox_region_grow(v, &p, l, &count, &err)) {
			fprintf(stderr, "bench_region: %s\n", err.msg);
			exit(1);
		}
		tg[r] = bench_now_ms() - t0;
		t0 = bench_now_ms();
		if (vox_measure_label(l, v->dx, v->dy, v->dz, v->spacing, &m, &err)) {
			fprintf(stderr, "bench_region: %s\n", err.msg);
			exit(1);
		}
		tm[r] = bench_now_ms() - t0;
	}
	qsort(tg, REPS, sizeof(tg[0]), bench_cmp_double);
	qsort(tm, REPS, sizeof(tm[0]), bench_cmp_double);
	printf("head %ux%ux%u range %3u:%3u %2u-connected: %8llu voxels  grow %7.2f ms  "
	       "(%.1f ns/voxel)  measure %7.2f ms\n", v->dx, v->dy, v->dz, lo, hi, conn,
	       (unsigned long long)count, tg[REPS / 2], tg[REPS / 2] * 1e6 / (double)(count ? count : 1),
	       tm[REPS / 2]);
}

int main(void)
{
	struct vox_volume *v = NULL;
	struct vox_err err = { 0 };
	uint8_t *l;

	if (vox_dataset_load("phantom:head", &v, &err)) {
		fprintf(stderr, "bench_region: %s\n", err.msg);
		return 1;
	}
	l = malloc((size_t)v->dx * v->dy * v->dz);
	if (!l)
		return 1;
	printf("bench_region: median of %d runs, one core\n", REPS);
	bench(v, 40, 255, 6, l);
	bench(v, 40, 255, 26, l);
	bench(v, v->dst[((size_t)v->dz / 2 * v->dy + v->dy / 2) * v->dx + v->dx / 2] - 20,
	      v->dst[((size_t)v->dz / 2 * v->dy + v->dy / 2) * v->dx + v->dx / 2] + 20, 6, l);
	free(l);
	vox_volume_free(v);
	return 0;
}
