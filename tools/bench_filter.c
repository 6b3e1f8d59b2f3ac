/*
 * bench_filter - filter, histogram and grey-transform speed (printed, never
 * asserted).
 *
 * Volume: the built-in head phantom, 128^3, the seed's benchmark size.
 * Each operation runs from scratch REPS times on one core; the median ms
 * is printed with ns per voxel, next to SciPy's ndimage on the same volume
 * in the same run (the volume goes to a temporary raw file; python3 times
 * its own calls with timeit, median of its repetitions, the uint8 -> float64
 * conversion outside the timing) and the seed's time on 16 Transputers.
 * "median/naive" sorts all 27 neighbours per voxel: the baseline for the
 * median's shared column sorts.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "benchkit.h"
#include "common/dataset.h"
#include "node/filter.h"
#include "node/histogram.h"

#define REPS 7

/* A general kernel (no separable shortcut possible): the same as SciPy gets. */
static const struct vox_kernel bench_kernel = {
	{ 1, 2, 1, 2, 4, 2, 1, 2, 1,  2, 4, 2, 4, -8, 4, 2, 4, 3,  1, 2, 1, 2, 4, 2, 1, 2, 5 },
	48,
};

enum bench_kind { BENCH_FILTER, BENCH_NAIVE_MEDIAN, BENCH_HISTOGRAM, BENCH_EQUALISE };

struct bench_row {
	const char *name;       /* as printed and as the python side knows it */
	enum bench_kind kind;
	enum vox_filter_op op;
	const char *seed16;     /* seed's seconds on 16 nodes, "" if it has no row */
};

static const struct bench_row rows[] = {
	{ "mean", BENCH_FILTER, VOX_FILTER_MEAN, "5.9" },
	{ "median", BENCH_FILTER, VOX_FILTER_MEDIAN, "15.5" },
	{ "median/naive", BENCH_NAIVE_MEDIAN, 0, "" },
	{ "min", BENCH_FILTER, VOX_FILTER_MIN, "" },
	{ "max", BENCH_FILTER, VOX_FILTER_MAX, "" },
	{ "laplace", BENCH_FILTER, VOX_FILTER_LAPLACE, "8.8 (edges)" },
	{ "sobel", BENCH_FILTER, VOX_FILTER_SOBEL, "8.8 (edges)" },
	{ "roberts", BENCH_FILTER, VOX_FILTER_ROBERTS, "8.8 (edges)" },
	{ "conv", BENCH_FILTER, VOX_FILTER_CONV, "17.0" },
	{ "histogram", BENCH_HISTOGRAM, 0, "0.5" },
	{ "equalise", BENCH_EQUALISE, 0, "" },
};
#define NROWS (sizeof(rows) / sizeof(rows[0]))

/*
 * The baseline the median's column sorts are measured against: gather the
 * 27 clamped neighbours and insertion-sort them, voxel by voxel.
 */
static void naive_median(struct vox_volume *v)
{
	for (uint32_t z = 0; z < v->dz; z++)
		for (uint32_t y = 0; y < v->dy; y++)
			for (uint32_t x = 0; x < v->dx; x++) {
				uint8_t n[27];
				int k = 0;

				for (int c = -1; c <= 1; c++)
					for (int b = -1; b <= 1; b++)
						for (int a = -1; a <= 1; a++) {
							int64_t xx = (int64_t)x + a, yy = (int64_t)y + b;
							int64_t zz = (int64_t)z + c;

							xx = xx < 0 ? 0 : xx >= v->dx ? v->dx - 1 : xx;
							yy = yy < 0 ? 0 : yy >= v->dy ? v->dy - 1 : yy;
							zz = zz < 0 ? 0 : zz >= v->dz ? v->dz - 1 : zz;
							n[k++] = v->src[((size_t)zz * v->dy + (size_t)yy) *
									v->dx + (size_t)xx];
						}
				for (int i = 1; i < 27; i++)
					for (int j = i; j > 0 && n[j - 1] > n[j]; j--) {
						uint8_t t = n[j];

						n[j] = n[j - 1];
						n[j - 1] = t;
					}
				*vox_volume_dst_at(v, x, y, z) = n[13];
			}
	vox_volume_dst_changed(v);
}

static double bench_one(const struct bench_row *r, struct vox_volume *v)
{
	struct vox_filter_params p = { r->op, false, bench_kernel };
	struct vox_voi all = vox_voi_all(v->dx, v->dy, v->dz);
	struct vox_err err = { 0 };
	double t[REPS];

	for (int i = 0; i < REPS; i++) {
		struct vox_histogram h = { { 0 } };
		uint8_t table[256];
		double t0 = bench_now_ms();
		int ret = 0;

		if (r->kind == BENCH_FILTER) {
			ret = vox_filter_volume(&p, v, NULL, &err);
		} else if (r->kind == BENCH_NAIVE_MEDIAN) {
			naive_median(v);
		} else {
			ret = vox_histogram_count(&h, v->src, v->dx, v->dy, v->dz, 0, v->dz, &all,
						  0, &err);
			if (ret == 0 && r->kind == BENCH_EQUALISE) {
				vox_histogram_equalise(&h, 0, table);
				ret = vox_histogram_transform(v, NULL, table, &err);
			}
		}
		t[i] = bench_now_ms() - t0;
		if (ret) {
			fprintf(stderr, "bench_filter: %s: %s\n", r->name, err.msg);
			exit(1);
		}
	}
	return bench_median(t, REPS);
}

/* SciPy's side, on the raw file argv[1] of argv[2] x argv[3] x argv[4]: "name ms" lines. */
static const char scipy_bench[] =
	"import sys, timeit\n"
	"import numpy as np\n"
	"from scipy import ndimage as nd\n"
	"w, h, d = (int(a) for a in sys.argv[2:5])\n"
	"f = np.fromfile(sys.argv[1], dtype=np.uint8).reshape(d, h, w).astype(np.float64)\n"
	"u = f.astype(np.uint8)\n"
	"k = np.array([1,2,1,2,4,2,1,2,1, 2,4,2,4,-8,4,2,4,3, 1,2,1,2,4,2,1,2,5],\n"
	"             dtype=np.float64).reshape(3, 3, 3) / 48.0\n"
	"def sob():\n"
	"    g = [nd.sobel(f, axis=a, mode='nearest') for a in range(3)]\n"
	"    return np.sqrt(g[0]**2 + g[1]**2 + g[2]**2)\n"
	"ops = [('mean', lambda: nd.uniform_filter(f, size=3, mode='nearest'), 7),\n"
	"       ('median', lambda: nd.median_filter(f, size=3, mode='nearest'), 3),\n"
	"       ('min', lambda: nd.minimum_filter(f, size=3, mode='nearest'), 7),\n"
	"       ('max', lambda: nd.maximum_filter(f, size=3, mode='nearest'), 7),\n"
	"       ('sobel', sob, 5),\n"
	"       ('conv', lambda: nd.correlate(f, k, mode='nearest'), 5),\n"
	"       ('histogram', lambda: np.bincount(u.ravel(), minlength=256), 7)]\n"
	"for name, fn, n in ops:\n"
	"    t = sorted(timeit.repeat(fn, number=1, repeat=n))\n"
	"    print(name, 1e3 * t[len(t) // 2])\n";

/* Fill @ms (per row, negative = no figure) from SciPy; returns its version or NULL. */
static const char *scipy_times(const struct vox_volume *v, double *ms, char *ver, size_t len)
{
	char path[] = "/tmp/bench_filter.XXXXXX", script[] = "/tmp/bench_filter_py.XXXXXX";
	const char *py = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
	char cmd[512], name[64];
	double t;
	int fd;
	FILE *f, *p;
	bool ok = false;

	for (size_t i = 0; i < NROWS; i++)
		ms[i] = -1;
	fd = mkstemp(path);
	if (fd < 0 || !(f = fdopen(fd, "wb")))
		return NULL;
	fwrite(v->src, 1, (size_t)v->dx * v->dy * v->dz, f);
	fclose(f);
	fd = mkstemp(script);
	if (fd < 0 || !(f = fdopen(fd, "w"))) {
		unlink(path);
		return NULL;
	}
	fputs(scipy_bench, f);
	fclose(f);
	snprintf(cmd, sizeof(cmd), "%s -c 'import scipy; print(scipy.__version__)' 2>/dev/null",
		 py);
	p = popen(cmd, "r");
	if (p && fgets(ver, (int)len, p)) {
		ver[strcspn(ver, "\n")] = '\0';
		ok = true;
	}
	if (p)
		pclose(p);
	if (ok) {
		snprintf(cmd, sizeof(cmd), "%s %s %s %u %u %u", py, script, path, v->dx, v->dy,
			 v->dz);
		p = popen(cmd, "r");
		while (p && fscanf(p, "%63s %lf", name, &t) == 2)
			for (size_t i = 0; i < NROWS; i++)
				if (strcmp(rows[i].name, name) == 0)
					ms[i] = t;
		if (p)
			pclose(p);
	}
	unlink(path);
	unlink(script);
	return ok ? ver : NULL;
}

int main(void)
{
	struct vox_volume *v = NULL;
	struct vox_err err = { 0 };
	double ours[NROWS], scipy[NROWS];
	char ver[64];
	const char *sv;

	if (vox_dataset_load("phantom:head", &v, &err)) {
		fprintf(stderr, "bench_filter: %s\n", err.msg);
		return 1;
	}
	for (size_t i = 0; i < NROWS; i++)
		ours[i] = bench_one(&rows[i], v);
	sv = scipy_times(v, scipy, ver, sizeof(ver));
	double nvox = (double)v->dx * v->dy * v->dz;
	printf("filter bench: head %ux%ux%u, median of %d runs, one core; SciPy %s in the same run\n",
	       v->dx, v->dy, v->dz, REPS, sv ? sv : "not available");
	printf("%-13s %10s %10s %12s %10s %16s\n", "op", "ms", "ns/voxel", "SciPy ms", "x faster",
	       "seed 16 nodes s");
	for (size_t i = 0; i < NROWS; i++) {
		char sp[32] = "-", gain[32] = "-";

		if (scipy[i] >= 0) {
			snprintf(sp, sizeof(sp), "%.1f", scipy[i]);
			snprintf(gain, sizeof(gain), "%.1fx", scipy[i] / ours[i]);
		}
		printf("%-13s %10.2f %10.2f %12s %10s %16s\n", rows[i].name, ours[i],
		       ours[i] * 1e6 / nvox, sp, gain, rows[i].seed16[0] ? rows[i].seed16 : "-");
	}
	vox_volume_free(v);
	return 0;
}
