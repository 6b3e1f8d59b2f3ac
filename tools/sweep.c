/*
 * sweep - speed against accuracy of every render method over angles,
 * scenes, sizes and modes: the CSV behind `make chart` (tools/chart.py
 * draws it; docs/accuracy.md reads it).
 *
 *   sweep OUT.csv CACHEDIR [--quick]
 *
 * Scenes: the head phantom at 64^3 (every 2nd voxel), 128^3 and 256^3
 * (each voxel doubled), pollen 256x256x32, ct512 (512x512x128, the head at
 * CT size) and a real scan, nibabel's example4d fMRI (Debian's
 * python3-nibabel, docs/data.md), resampled to cubic voxels at load.
 * Angles: head 128^3 every 5 degrees about each axis (0..90) and 8 random
 * triples; the others coarser.  Modes mip, mean and view.
 *
 * The reference is the converged trilinear ray caster: raycast-linear at
 * 8 samples per voxel of depth (reference-linear's samples; the first
 * line printed checks the two against each other).  Reference images are
 * cached in CACHEDIR by scene, size, mode, threshold and angles, so a
 * rerun renders only what changed.  Times: release build, one core, the
 * median of REPS frames (one at 512), each from scratch.
 */
#include <errno.h>
#include <math.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "benchkit.h"
#include "common/compare.h"
#include "common/dataset.h"
#include "common/image.h"
#include "root/local.h"

#define REPS 3
#define MAXANG 96

struct method {
	const char *name;
	enum vox_method m;
	uint32_t rate;
};

static const struct method methods[] = {
	{ "forward", VOX_METHOD_FORWARD, 0 },
	{ "splat", VOX_METHOD_SPLAT, 0 },
	{ "shear-warp", VOX_METHOD_SHEARWARP, 0 },
	{ "raycast r1", VOX_METHOD_RAYCAST, 1 },
	{ "raycast-linear r1", VOX_METHOD_RAYCAST_LINEAR, 1 },
	{ "raycast-linear r2", VOX_METHOD_RAYCAST_LINEAR, 2 },
	{ "raycast-linear r4", VOX_METHOD_RAYCAST_LINEAR, 4 },
};
#define NMETHODS (sizeof(methods) / sizeof(methods[0]))

static const struct method refm = { "reference", VOX_METHOD_RAYCAST_LINEAR, 8 };

struct angle {
	double r[3];
	char axis;          /* 'x', 'y', 'z' (a sweep about one axis) or 'r' (a random triple) */
	double deg;         /* the swept angle */
};

struct scene {
	const char *name;
	struct vox_volume *vol;
	unsigned threshold;
	struct angle ang[MAXANG];
	int nang;
	int reps;
};

static void *xmalloc(size_t n)
{
	void *p = malloc(n ? n : 1);

	if (!p) {
		fprintf(stderr, "sweep: out of memory\n");
		exit(1);
	}
	return p;
}

/* One frame: its time in ms; the picture and mask into @pix/@mask if not NULL. */
static double frame(const struct scene *s, enum vox_mode mode, const struct method *me,
		    const double rot[3], uint8_t *pix, uint8_t *mask, uint32_t *w, uint32_t *h)
{
	const struct vox_volume *vol = s->vol;
	struct vox_render_params p = { .mode = mode, .threshold = (uint8_t)s->threshold,
				       .cue = 100, .skip_empty = true };
	struct vox_err err = { 0 };
	struct vox_image *img;
	double t0, t;

	p.voi = vox_voi_all(vol->dx, vol->dy, vol->dz);
	if (vox_view_init(&p.view, vol->dx, vol->dy, vol->dz, rot[0], rot[1], rot[2], 0, &err)) {
		fprintf(stderr, "sweep: %s\n", err.msg);
		exit(1);
	}
	*w = p.view.w;
	*h = p.view.h;
	img = vox_image_new(p.view.w, p.view.h, mode);
	if (!img)
		exit(1);
	t0 = bench_now_ms();
	if (vox_local_render_rate(&p, me->m, me->rate, rot, vol, 1, img, &err)) {
		fprintf(stderr, "sweep: %s %s: %s\n", s->name, me->name, err.msg);
		exit(1);
	}
	t = bench_now_ms() - t0;
	if (pix) {
		vox_image_final(img, pix);
		memcpy(mask, img->mask, (size_t)img->w * img->h);
	}
	vox_image_free(img);
	return t;
}

/* The image size of @s's view (the ID-cube edge: the same at every angle). */
static uint32_t view_size(const struct scene *s)
{
	struct vox_view v;

	if (vox_view_init(&v, s->vol->dx, s->vol->dy, s->vol->dz, 0, 0, 0, 0, NULL))
		exit(1);
	return v.w;
}

/* The reference picture of @s at @a in @mode, from the cache or rendered (and cached). */
static void reference(const char *cache, const struct scene *s, enum vox_mode mode,
		      const struct angle *a, uint8_t *pix, uint8_t *mask, uint32_t w, uint32_t h)
{
	char path[512];
	size_t n = (size_t)w * h;
	uint32_t ww, hh;
	FILE *f;

	snprintf(path, sizeof(path), "%s/%s-%ux%ux%u-%s-T%u-%g_%g_%g.ref", cache, s->name,
		 s->vol->dx, s->vol->dy, s->vol->dz, vox_mode_name(mode), s->threshold, a->r[0],
		 a->r[1], a->r[2]);
	f = fopen(path, "rb");
	if (f) {
		bool ok = fread(pix, 1, n, f) == n && fread(mask, 1, n, f) == n && fgetc(f) == EOF;

		fclose(f);
		if (ok)
			return;
	}
	frame(s, mode, &refm, a->r, pix, mask, &ww, &hh);
	f = fopen(path, "wb");
	if (!f || fwrite(pix, 1, n, f) != n || fwrite(mask, 1, n, f) != n || fclose(f)) {
		fprintf(stderr, "sweep: %s: %s\n", path, strerror(errno));
		exit(1);
	}
}

static void sweep_scene(FILE *csv, const char *cache, const struct scene *s, enum vox_mode mode)
{
	uint32_t w = view_size(s), h = w;
	uint8_t *ref = xmalloc((size_t)w * h), *refk = xmalloc((size_t)w * h);
	uint8_t *pix = xmalloc((size_t)w * h), *pixk = xmalloc((size_t)w * h);

	for (int a = 0; a < s->nang; a++) {
		const struct angle *an = &s->ang[a];

		reference(cache, s, mode, an, ref, refk, w, h);
		for (size_t k = 0; k < NMETHODS; k++) {
			const struct method *me = &methods[k];
			double t[REPS];
			struct vox_compare c;

			if (me->m == VOX_METHOD_SPLAT && mode == VOX_MODE_INTEGRATE)
				continue;
			for (int r = 0; r < s->reps; r++)
				t[r] = frame(s, mode, me, an->r, r ? NULL : pix, r ? NULL : pixk, &w, &h);
			qsort(t, (size_t)s->reps, sizeof(t[0]), bench_cmp_double);
			vox_compare_images(ref, refk, pix, pixk, w, h, &c, NULL);
			fprintf(csv, "%s,%u,%u,%u,%s,%s,%g,%g,%g,%c,%g,%.3f,%.2f,%.3f,%u,%.4f,%zu,%zu\n",
				s->name, s->vol->dx, s->vol->dy, s->vol->dz, vox_mode_name(mode),
				me->name, an->r[0], an->r[1], an->r[2], an->axis, an->deg,
				t[s->reps / 2], isinf(c.psnr) ? 99.0 : c.psnr, c.mean_abs, c.max_abs,
				c.within1, c.holes, c.extra);
		}
		fflush(csv);
	}
	free(ref);
	free(refk);
	free(pix);
	free(pixk);
}

/* Angles about each axis every @step degrees over 0..90, then @nrand random triples. */
static void angles(struct scene *s, double step, int nrand, unsigned seed)
{
	s->nang = 0;
	for (int ax = 0; ax < 3; ax++)
		for (double d = ax ? step : 0; d <= 90.0001 && s->nang < MAXANG; d += step) {
			struct angle *a = &s->ang[s->nang++];

			memset(a, 0, sizeof(*a));
			a->r[ax] = d;
			a->axis = d == 0 ? 'x' : (char)('x' + ax);
			a->deg = d;
		}
	for (int i = 0; i < nrand && s->nang < MAXANG; i++) {
		struct angle *a = &s->ang[s->nang++];

		for (int k = 0; k < 3; k++)
			a->r[k] = (double)(rand_r(&seed) % 3600) / 10;
		a->axis = 'r';
		a->deg = i;
	}
}

/* @v with every voxel doubled along each axis (f 2) or every 2nd one kept (f -2). */
static struct vox_volume *rescaled(struct vox_volume *v, int f)
{
	uint32_t dx = f > 0 ? v->dx * 2 : v->dx / 2, dy = f > 0 ? v->dy * 2 : v->dy / 2;
	uint32_t dz = f > 0 ? v->dz * 2 : v->dz / 2;
	struct vox_volume *o = vox_volume_new(dx, dy, dz);

	if (!o)
		exit(1);
	for (uint32_t z = 0; z < dz; z++)
		for (uint32_t y = 0; y < dy; y++)
			for (uint32_t x = 0; x < dx; x++) {
				uint32_t sx = f > 0 ? x / 2 : x * 2, sy = f > 0 ? y / 2 : y * 2;
				uint32_t sz = f > 0 ? z / 2 : z * 2;
				size_t i = ((size_t)z * dy + y) * dx + x;

				o->src[i] = o->dst[i] = v->dst[((size_t)sz * v->dy + sy) * v->dx + sx];
			}
	vox_volume_dst_changed(o);
	return o;
}

static struct vox_volume *load(const char *spec)
{
	struct vox_volume *v;
	struct vox_err err = { 0 };

	if (vox_dataset_load(spec, &v, &err)) {
		fprintf(stderr, "sweep: %s: %s\n", spec, err.msg);
		exit(1);
	}
	return v;
}

/* raycast-linear r8 (the reference here) against reference-linear, one frame each mode. */
static void check_reference(const struct scene *s)
{
	static const struct method rl = { "reference-linear", VOX_METHOD_REFERENCE_LINEAR, 0 };
	static const double rot[3] = { 30, 45, 60 };
	static const enum vox_mode modes[] = { VOX_MODE_MIP, VOX_MODE_MEAN, VOX_MODE_VIEW };
	uint32_t w = view_size(s), h = w;
	uint8_t *a = xmalloc((size_t)w * h), *am = xmalloc((size_t)w * h);
	uint8_t *b = xmalloc((size_t)w * h), *bm = xmalloc((size_t)w * h);
	for (size_t m = 0; m < 3; m++) {
		struct vox_compare c;
		double ta = frame(s, modes[m], &rl, rot, a, am, &w, &h);
		double tb = frame(s, modes[m], &refm, rot, b, bm, &w, &h);

		vox_compare_images(a, am, b, bm, w, h, &c, NULL);
		printf("reference check %s %s (30,45,60): raycast-linear r8 %.0f ms against "
		       "reference-linear %.0f ms: %.2f dB, max %u\n", s->name, vox_mode_name(modes[m]),
		       tb, ta, isinf(c.psnr) ? 99.0 : c.psnr, c.max_abs);
	}
	free(a);
	free(am);
	free(b);
	free(bm);
}

int main(int argc, char **argv)
{
	static struct scene sc[6];
	bool quick = argc > 3 && strcmp(argv[3], "--quick") == 0;
	struct vox_volume *head;
	double t0 = bench_now_ms();
	int n = 0;
	FILE *csv;

	if (argc < 3) {
		fprintf(stderr, "usage: sweep OUT.csv CACHEDIR [--quick]\n");
		return 2;
	}
	if (mkdir(argv[2], 0777) && errno != EEXIST) {
		fprintf(stderr, "sweep: %s: %s\n", argv[2], strerror(errno));
		return 1;
	}
	setvbuf(stdout, NULL, _IOLBF, 0);
	head = load("phantom:head");
	sc[n] = (struct scene){ .name = "head", .vol = head, .threshold = 40, .reps = REPS };
	angles(&sc[n++], quick ? 45 : 5, quick ? 2 : 8, 17);
	sc[n] = (struct scene){ .name = "head", .vol = rescaled(head, -2), .threshold = 40,
				.reps = REPS };
	angles(&sc[n++], quick ? 45 : 15, 4, 23);
	sc[n] = (struct scene){ .name = "pollen", .vol = load("phantom:pollen"), .threshold = 20,
				.reps = REPS };
	angles(&sc[n++], quick ? 90 : 30, 4, 29);
	sc[n] = (struct scene){ .name = "mri", .threshold = 30, .reps = REPS,
				.vol = load("/usr/lib/python3/dist-packages/nibabel/tests/data/"
					    "example4d.nii.gz") };
	angles(&sc[n++], quick ? 90 : 15, 4, 31);
	if (!quick) {
		sc[n] = (struct scene){ .name = "head", .vol = rescaled(head, 2), .threshold = 40,
					.reps = 1 };
		angles(&sc[n++], 45, 2, 37);
		sc[n] = (struct scene){ .name = "ct512", .vol = load("phantom:ct512"), .threshold = 40,
					.reps = 1 };
		angles(&sc[n++], 45, 1, 41);
	}
	check_reference(&sc[0]);
	csv = fopen(argv[1], "w");
	if (!csv) {
		fprintf(stderr, "sweep: %s: %s\n", argv[1], strerror(errno));
		return 1;
	}
	fprintf(csv, "scene,dx,dy,dz,mode,method,ax,ay,az,axis,angle,ms,psnr,mean_abs,max_abs,"
		     "within1,holes,extra\n");
	for (int i = 0; i < n; i++) {
		static const enum vox_mode modes[] = { VOX_MODE_MIP, VOX_MODE_MEAN, VOX_MODE_VIEW };

		for (size_t m = 0; m < 3; m++) {
			/* the largest volumes: mip only, to keep the whole chart within its budget */
			if (sc[i].vol->dx >= 256 && sc[i].vol->dz >= 256 && m)
				continue;
			sweep_scene(csv, argv[2], &sc[i], modes[m]);
			printf("%s %ux%ux%u %s: %d angles, %.0f s so far\n", sc[i].name, sc[i].vol->dx,
			       sc[i].vol->dy, sc[i].vol->dz, vox_mode_name(modes[m]), sc[i].nang,
			       (bench_now_ms() - t0) / 1e3);
		}
	}
	if (fclose(csv)) {
		fprintf(stderr, "sweep: %s: %s\n", argv[1], strerror(errno));
		return 1;
	}
	for (int i = 0; i < n; i++)
		if (sc[i].vol != head)
			vox_volume_free(sc[i].vol);
	vox_volume_free(head);
	return 0;
}
