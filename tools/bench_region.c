/*
 * bench_region - region growing and measuring speed (printed, never
 * asserted): the head phantom (128^3) grown from its centre over 40..255
 * (the whole head, the threshold its renders use) and over a narrower band,
 * 6- and 26-connected, and the measurements of the result; median ms of
 * REPS runs on one core.  The target: growing a 128^3 head region <= 50 ms.
 * Then the same region on in-process clusters (pe.region rounds over the
 * slabs, the label set collected at the root): rounds and median ms of
 * CLUSTER_REPS, against the one-process figure (docs/bench.md "Regions").
 */
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "benchkit.h"
#include "common/dataset.h"
#include "common/measure.h"
#include "common/region.h"
#include "root/executor.h"

#define REPS 11
#define CLUSTER_REPS 5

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

/* The head's 40..255 region from the centre on the cluster @spec: rounds and median ms. */
static int bench_cluster(struct vox_volume *v, const char *spec, unsigned conn, uint8_t *l)
{
	struct vox_region_params p = { { v->dx / 2, v->dy / 2, v->dz / 2 }, 40, 255, conn,
				       vox_voi_all(v->dx, v->dy, v->dz) };
	struct vox_err err = { 0 };
	struct vox_measure_sums s;
	double t[CLUSTER_REPS];
	uint32_t rounds = 0;
	struct vox_exec *x = vox_exec_cluster(spec, v, 0, NULL, &err);

	if (!x) {
		fprintf(stderr, "bench_region: %s: %s\n", spec, err.msg);
		return 1;
	}
	for (int r = 0; r < CLUSTER_REPS; r++) {
		double t0 = bench_now_ms();

		if (vox_exec_region(x, &p, l, &s, &rounds, &err)) {
			fprintf(stderr, "bench_region: %s: %s\n", spec, err.msg);
			vox_exec_close(x, NULL);
			return 1;
		}
		t[r] = bench_now_ms() - t0;
	}
	vox_exec_close(x, NULL);
	qsort(t, CLUSTER_REPS, sizeof(t[0]), bench_cmp_double);
	printf("head cluster %-14s range  40:255 %2u-connected: %8llu voxels  %2u rounds  %7.2f ms "
	       "(grow, measure, labels to the root)\n", spec, conn, (unsigned long long)s.voxels,
	       rounds, t[CLUSTER_REPS / 2]);
	return 0;
}

int main(void)
{
	static const char *const specs[] = { "1x1,pair", "1x2,pair", "1x4,pair", "1x4,pair,tree",
					     "1x8,pair,tree" };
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
	for (size_t i = 0; i < sizeof(specs) / sizeof(specs[0]); i++)
		if (bench_cluster(v, specs[i], 6, l))
			return 1;
	free(l);
	vox_volume_free(v);
	return 0;
}
