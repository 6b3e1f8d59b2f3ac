/*
 * bench_lod - what voxroot's level of detail (root/lod.h) saves and costs
 * (printed, never asserted; docs/accuracy.md and docs/root.md quote it).
 *
 * The head phantom 128^3 through the root's command language, in this
 * process and on a small in-process cluster (1x4,pair), for each method
 * and mode: the median frame time (the root's own, vox_root_settings
 * last_ms) of `render` and `render coarse` over the angles and
 * repetitions, and the coarse frame against the full one (common/compare.h,
 * the non-zero pixels as coverage): worst and median PSNR over the angles
 * and the largest absolute error.
 *
 * bench_lod [METHOD]: only that method.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "benchkit.h"
#include "common/compare.h"
#include "root/root.h"

#define ANGLES 6
#define REPS 3

static const char *const angles[ANGLES] = {
	"0,30,0", "30,0,0", "0,45,0", "30,45,60", "120,10,200", "10,170,80",
};

static int run(struct vox_root *r, const char *line)
{
	struct vox_err err = { 0 };

	if (vox_root_run(r, line, &err)) {
		fprintf(stderr, "bench_lod: %s: %s\n", line, err.msg);
		return -1;
	}
	return 0;
}

/* The last image and its coverage (non-zero pixels), copied; NULL on failure. */
static uint8_t *grab(const struct vox_root *r, uint8_t **mask, uint32_t *w, uint32_t *h)
{
	const uint8_t *pix = vox_root_image(r, w, h);
	size_t n = (size_t)*w * *h;
	uint8_t *copy = malloc(n);

	*mask = malloc(n);
	if (!copy || !*mask) {
		free(copy);
		free(*mask);
		return NULL;
	}
	memcpy(copy, pix, n);
	for (size_t i = 0; i < n; i++)
		(*mask)[i] = pix[i] != 0;
	return copy;
}

/* One row: @method in @mode on @cluster ("" here). */
static int row(const char *cluster, const char *method, const char *mode)
{
	double tf[ANGLES * REPS], tc[ANGLES * REPS], psnr[ANGLES];
	unsigned maxabs = 0, n = 0;
	struct vox_root *r = vox_root_new();
	char line[256];
	int ret = -1;

	if (!r)
		return -1;
	snprintf(line, sizeof(line), "%s%s%sload phantom:head; method %s; mode %s",
		 cluster[0] ? "cluster " : "", cluster, cluster[0] ? "; " : "", method, mode);
	if (run(r, line))
		goto out;
	for (unsigned a = 0; a < ANGLES; a++) {
		uint8_t *full = NULL, *fm = NULL, *co = NULL, *cm = NULL;
		struct vox_compare c;
		uint32_t w, h;

		snprintf(line, sizeof(line), "rot %s; render", angles[a]);
		if (run(r, line))
			goto out;
		for (unsigned k = 0; k < REPS; k++, n++) {
			if (run(r, "render"))
				goto out;
			tf[n] = vox_root_settings(r)->last_ms;
			if (run(r, "render coarse"))
				goto out;
			tc[n] = vox_root_settings(r)->last_ms;
		}
		co = grab(r, &cm, &w, &h);
		if (co && !run(r, "render"))
			full = grab(r, &fm, &w, &h);
		if (full && !vox_compare_images(full, fm, co, cm, w, h, &c, NULL)) {
			psnr[a] = c.psnr;
			maxabs = c.max_abs > maxabs ? c.max_abs : maxabs;
		}
		free(full);
		free(fm);
		free(co);
		free(cm);
		if (!full)
			goto out;
	}
	{
		double full_ms = bench_median(tf, (size_t)n), coarse_ms = bench_median(tc, (size_t)n);
		double worst = psnr[0];

		for (unsigned a = 1; a < ANGLES; a++)
			worst = psnr[a] < worst ? psnr[a] : worst;
		printf("| %s | %s | %s | %.2f | %.2f | %.2fx | %.1f / %.1f | %u |\n",
		       cluster[0] ? cluster : "here", method, mode, full_ms, coarse_ms,
		       coarse_ms > 0 ? full_ms / coarse_ms : 0, worst, bench_median(psnr, ANGLES), maxabs);
		fflush(stdout);
	}
	ret = 0;
out:
	vox_root_free(r);
	return ret;
}

int main(int argc, char **argv)
{
	static const char *const methods[] = { "forward", "raycast-linear", "raycast", "shear-warp",
					       "splat" };
	static const char *const modes[] = { "mip", "view" };
	static const char *const clusters[] = { "", "1x4,pair" };

	printf("head 128^3, %d angles x %d reps; PSNR and max error: coarse against full "
	       "(inf: identical)\n", ANGLES, REPS);
	printf("| where | method | mode | full ms | coarse ms | saved | worst / median dB | "
	       "max err |\n|---|---|---|---|---|---|---|---|\n");
	for (unsigned c = 0; c < 2; c++)
		for (unsigned m = 0; m < sizeof(methods) / sizeof(methods[0]); m++)
			for (unsigned k = 0; k < 2; k++)
				if ((argc < 2 || !strcmp(argv[1], methods[m])) &&
				    row(clusters[c], methods[m], modes[k]))
					return 1;
	return 0;
}
