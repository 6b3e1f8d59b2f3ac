/*
 * chooser.c - the fastest method meeting a PSNR floor (chooser.h).  Two
 * passes over the CSV: first the measured volume nearest in size, then
 * per method the row nearest in angle and the median time over its rows.
 */
#include "chooser.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"

#define CH_METHODS 32       /* method and rate pairs told apart */
#define CH_TIMES 256        /* times kept per pair for the median */

struct ch_row {
	char scene[32], mode[16], method[32];
	uint32_t dx, dy, dz;
	double rot[3], ms, psnr;
};

struct ch_pair {
	char method[32];
	double best_dist, psnr, rot[3];
	double ms[CH_TIMES];
	unsigned nms;
};

/* Fields of one CSV line (scene,dx,dy,dz,mode,method,ax,ay,az,axis,angle,ms,psnr,...). */
static bool ch_parse(char *line, struct ch_row *r)
{
	char *f[13], *save = NULL;
	int n = 0;

	for (char *t = strtok_r(line, ",\n", &save); t && n < 13; t = strtok_r(NULL, ",\n", &save))
		f[n++] = t;
	if (n < 13 || strlen(f[0]) >= sizeof(r->scene) || strlen(f[4]) >= sizeof(r->mode) ||
	    strlen(f[5]) >= sizeof(r->method))
		return false;
	strcpy(r->scene, f[0]);
	strcpy(r->mode, f[4]);
	strcpy(r->method, f[5]);
	r->dx = (uint32_t)strtoul(f[1], NULL, 10);
	r->dy = (uint32_t)strtoul(f[2], NULL, 10);
	r->dz = (uint32_t)strtoul(f[3], NULL, 10);
	for (int a = 0; a < 3; a++)
		r->rot[a] = strtod(f[6 + a], NULL);
	r->ms = strtod(f[11], NULL);
	r->psnr = strtod(f[12], NULL);
	return r->dx && r->dy && r->dz;
}

/* "raycast-linear r2" -> method and rate; false if unknown. */
static bool ch_method(const char *name, enum vox_method *m, uint32_t *rate)
{
	char base[32];
	const char *sp = strchr(name, ' ');
	size_t n = sp ? (size_t)(sp - name) : strlen(name);
	int v;

	if (n >= sizeof(base))
		return false;
	memcpy(base, name, n);
	base[n] = '\0';
	v = vox_method_parse(base);
	if (v < 0)
		return false;
	*m = (enum vox_method)v;
	*rate = sp && sp[1] == 'r' ? (uint32_t)strtoul(sp + 2, NULL, 10) : 0;
	return true;
}

static double ch_angle_dist(const double a[3], const double b[3])
{
	double d = 0;

	for (int k = 0; k < 3; k++) {
		double x = fmod(fabs(a[k] - b[k]), 360);

		x = x > 180 ? 360 - x : x;
		d += x * x;
	}
	return d;
}

static int ch_cmp(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

/* Pass 1: the measured volume of @mode nearest to dx*dy*dz in log voxel count. */
static int ch_nearest_volume(FILE *f, const char *csv, uint32_t dx, uint32_t dy, uint32_t dz,
			     const char *mode, struct ch_row *best, struct vox_err *err)
{
	double want = log((double)dx * dy * dz), bestd = INFINITY;
	char line[512];
	unsigned lineno = 0;

	while (fgets(line, sizeof(line), f)) {
		struct ch_row r;

		if (++lineno == 1)
			continue;
		if (!ch_parse(line, &r))
			return vox_err_set(err, -EINVAL, "%s:%u: not a chart row", csv, lineno);
		double d = fabs(log((double)r.dx * r.dy * r.dz) - want);
		if (strcmp(r.mode, mode) == 0 && d < bestd) {
			bestd = d;
			*best = r;
		}
	}
	if (isinf(bestd))
		return vox_err_set(err, -EINVAL, "%s: no measurement of mode %s", csv, mode);
	return 0;
}

/* Pass 2: per method on that volume, the nearest angle's PSNR and all its times. */
static unsigned ch_pairs(FILE *f, const struct ch_row *vol, const double rot[3],
			 struct ch_pair *p)
{
	char line[512];
	unsigned n = 0, lineno = 0;

	while (fgets(line, sizeof(line), f)) {
		struct ch_row r;
		unsigned k;

		if (++lineno == 1 || !ch_parse(line, &r) || strcmp(r.mode, vol->mode) ||
		    strcmp(r.scene, vol->scene) || r.dx != vol->dx || r.dy != vol->dy ||
		    r.dz != vol->dz)
			continue;
		for (k = 0; k < n && strcmp(p[k].method, r.method); k++)
			;
		if (k == n) {
			if (n == CH_METHODS)
				continue;
			memset(&p[k], 0, sizeof(p[k]));
			strcpy(p[k].method, r.method);
			p[k].best_dist = INFINITY;
			n++;
		}
		double d = ch_angle_dist(r.rot, rot);
		if (d < p[k].best_dist) {
			p[k].best_dist = d;
			p[k].psnr = r.psnr;
			memcpy(p[k].rot, r.rot, sizeof(p[k].rot));
		}
		if (p[k].nms < CH_TIMES)
			p[k].ms[p[k].nms++] = r.ms;
	}
	return n;
}

int vox_choose_method(const char *csv, uint32_t dx, uint32_t dy, uint32_t dz, enum vox_mode mode,
		      const double rot[3], double min_psnr, struct vox_choice *out,
		      struct vox_err *err)
{
	struct ch_pair *pairs;
	const char *mname = vox_mode_name(mode);
	struct ch_row vol;
	int best = -1, ret;
	unsigned n;
	FILE *f;

	if (!mname)
		return vox_err_set(err, -EINVAL, "--method auto: mode %d unknown", mode);
	f = fopen(csv, "r");
	if (!f)
		return vox_err_set(err, -errno, "%s: %s (make chart writes it)", csv, strerror(errno));
	pairs = vox_calloc(CH_METHODS, sizeof(*pairs));
	ret = pairs ? ch_nearest_volume(f, csv, dx, dy, dz, mname, &vol, err)
		    : vox_err_set(err, -ENOMEM, "out of memory");
	rewind(f);
	n = ret ? 0 : ch_pairs(f, &vol, rot, pairs);
	fclose(f);
	if (ret) {
		vox_free(pairs);
		return ret;
	}
	memset(out, 0, sizeof(*out));
	for (unsigned k = 0; k < n; k++) {
		struct ch_pair *p = &pairs[k];
		enum vox_method m;
		uint32_t rate;

		if (!ch_method(p->method, &m, &rate) || m == VOX_METHOD_REFERENCE ||
		    m == VOX_METHOD_REFERENCE_LINEAR)
			continue;
		qsort(p->ms, p->nms, sizeof(p->ms[0]), ch_cmp);
		double ms = p->ms[p->nms / 2];
		bool met = p->psnr >= min_psnr;
		if (best < 0 || (met && !out->met) ||
		    (met && out->met && ms < out->ms) || (!met && !out->met && p->psnr > out->psnr)) {
			best = (int)k;
			*out = (struct vox_choice){ m, rate, met, p->psnr, ms, "", vol.dx, vol.dy, vol.dz,
						    { p->rot[0], p->rot[1], p->rot[2] } };
			snprintf(out->scene, sizeof(out->scene), "%s", vol.scene);
		}
	}
	vox_free(pairs);
	if (best < 0)
		return vox_err_set(err, -EINVAL, "%s: no usable method measured", csv);
	return 0;
}
