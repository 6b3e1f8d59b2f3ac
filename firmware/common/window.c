/*
 * window.c - values to 8-bit voxels by a window (window.h).
 *
 * The percentiles come from a 65536-bin count: 8- and 16-bit samples get a
 * bin each (exact), wider and float samples bins over [min, max] of the
 * finite values, so the window is exact to 1/65536 of the range, far finer
 * than the 256 grey levels it maps to.  The bounds are found on the samples
 * and then scaled (value = slope * sample + intercept); a negative slope
 * swaps them.
 */
#include "window.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "alloc.h"

#define WIN_BINS 65536u
#define WIN_LO_FRAC 0.005
#define WIN_HI_FRAC 0.995

bool vox_window_identity(const struct vox_grid *g)
{
	return g->type == VOX_SAMPLE_U8 && g->slope == 1.0 && g->inter == 0.0;
}

/* Bin of sample @s: exact bins for narrow types (@base the sample of bin 0), else scaled. */
struct win_bins {
	bool exact;
	double base, scale;  /* bin = (s - base) * scale */
};

static bool win_exact(enum vox_sample t, double *base)
{
	switch (t) {
	case VOX_SAMPLE_U8: case VOX_SAMPLE_U16: *base = 0; return true;
	case VOX_SAMPLE_I8: *base = -128; return true;
	case VOX_SAMPLE_I16: *base = -32768; return true;
	default: return false;
	}
}

static size_t win_bin(const struct win_bins *b, double s)
{
	double x = (s - b->base) * b->scale;

	if (x <= 0)
		return 0;
	return x >= WIN_BINS - 1 ? WIN_BINS - 1 : (size_t)x;
}

/* Finite min and max of the samples; false if there is none. */
static bool win_range(const struct vox_grid *g, double *min, double *max, size_t *finite)
{
	size_t n = vox_grid_count(g);

	*finite = 0;
	*min = INFINITY;
	*max = -INFINITY;
	for (size_t i = 0; i < n; i++) {
		double s = vox_grid_sample(g, i);

		if (!isfinite(s))
			continue;
		(*finite)++;
		*min = s < *min ? s : *min;
		*max = s > *max ? s : *max;
	}
	return *finite > 0;
}

/* Sample value at the low edge of bin @k. */
static double win_edge(const struct win_bins *b, size_t k)
{
	return b->base + (double)k / b->scale;
}

/* 8/16-bit samples: a bin per value, counted straight from the samples. */
static void win_count_exact(const struct vox_grid *g, uint64_t *count)
{
	size_t n = vox_grid_count(g);

	switch (g->type) {
	case VOX_SAMPLE_U8: for (size_t i = 0; i < n; i++) count[((const uint8_t *)g->data)[i]]++; break;
	case VOX_SAMPLE_I8: for (size_t i = 0; i < n; i++) count[((const int8_t *)g->data)[i] + 128]++; break;
	case VOX_SAMPLE_U16: for (size_t i = 0; i < n; i++) count[((const uint16_t *)g->data)[i]]++; break;
	default: for (size_t i = 0; i < n; i++) count[((const int16_t *)g->data)[i] + 32768]++; break;
	}
}

/* Wider and float samples: bins over [min, max] of the finite values. */
static void win_count_scaled(const struct vox_grid *g, const struct win_bins *b, uint64_t *count)
{
	size_t n = vox_grid_count(g);

	for (size_t i = 0; i < n; i++) {
		double s = vox_grid_sample(g, i);

		if (isfinite(s))
			count[win_bin(b, s)]++;
	}
}

int vox_window_auto(const struct vox_grid *g, struct vox_window *w, struct vox_err *err)
{
	struct win_bins b = { 0 };
	size_t finite = vox_grid_count(g), rank_lo, rank_hi, acc = 0, klo = 0, khi = 0;
	double min = 0, max = 0, lo, hi;
	uint64_t *count;

	b.exact = win_exact(g->type, &b.base);
	b.scale = 1.0;
	if (!b.exact) {
		if (!win_range(g, &min, &max, &finite))
			return vox_err_set(err, -EINVAL, "window: no finite value in the volume");
		b.base = min;
		b.scale = max > min ? (WIN_BINS - 1) / (max - min) : 1.0;
	}
	if (finite == 0)
		return vox_err_set(err, -EINVAL, "window: an empty volume");
	count = vox_calloc(WIN_BINS, sizeof(*count));
	if (!count)
		return vox_err_set(err, -ENOMEM, "window: out of memory");
	if (b.exact)
		win_count_exact(g, count);
	else
		win_count_scaled(g, &b, count);
	rank_lo = (size_t)floor(WIN_LO_FRAC * (double)(finite - 1));
	rank_hi = (size_t)ceil(WIN_HI_FRAC * (double)(finite - 1));
	for (size_t k = 0; k < WIN_BINS; k++) {
		if (acc <= rank_lo && acc + count[k] > rank_lo)
			klo = k;
		if (acc <= rank_hi && acc + count[k] > rank_hi)
			khi = k;
		acc += count[k];
	}
	vox_free(count);
	lo = b.exact ? win_edge(&b, klo) : fmax(min, win_edge(&b, klo));
	hi = b.exact ? win_edge(&b, khi) : fmin(max, win_edge(&b, khi + 1));
	lo = g->slope * lo + g->inter;
	hi = g->slope * hi + g->inter;
	w->lo = fmin(lo, hi);
	w->hi = fmax(lo, hi);
	if (!(w->hi > w->lo))
		w->hi = w->lo + 1;
	w->automatic = true;
	return 0;
}

static uint8_t win_map(double v, double lo, double k)
{
	v = (v - lo) * k;
	return !(v > 0) ? 0 : v >= 255 ? 255 : (uint8_t)lround(v);
}

/*
 * 8- and 16-bit samples go through a table of every sample value (at most
 * 65536 entries, built once), the rest value by value.
 */
static bool win_apply_table(const struct vox_grid *g, const struct vox_window *w, uint8_t *out)
{
	double base, k = 255.0 / (w->hi - w->lo);
	size_t n = vox_grid_count(g), bins;
	uint8_t *t;

	if (!win_exact(g->type, &base))
		return false;
	bins = vox_sample_size(g->type) == 1 ? 256 : 65536;
	t = vox_malloc(bins);
	if (!t)
		return false;
	for (size_t i = 0; i < bins; i++)
		t[i] = win_map(g->slope * (base + (double)i) + g->inter, w->lo, k);
	switch (g->type) {
	case VOX_SAMPLE_U8: for (size_t i = 0; i < n; i++) out[i] = t[((const uint8_t *)g->data)[i]]; break;
	case VOX_SAMPLE_I8: for (size_t i = 0; i < n; i++) out[i] = t[((const int8_t *)g->data)[i] + 128]; break;
	case VOX_SAMPLE_U16: for (size_t i = 0; i < n; i++) out[i] = t[((const uint16_t *)g->data)[i]]; break;
	default: for (size_t i = 0; i < n; i++) out[i] = t[((const int16_t *)g->data)[i] + 32768]; break;
	}
	vox_free(t);
	return true;
}

void vox_window_apply(const struct vox_grid *g, const struct vox_window *w, uint8_t *out)
{
	size_t n = vox_grid_count(g);
	double k = 255.0 / (w->hi - w->lo);

	if (win_apply_table(g, w, out))
		return;
	/* wider samples, or no memory for the table: value by value, the same result */
	for (size_t i = 0; i < n; i++)
		out[i] = win_map(g->slope * vox_grid_sample(g, i) + g->inter, w->lo, k);
}

int vox_window_parse(const char *opt, const char *s, struct vox_window *w, struct vox_err *err)
{
	const char *arg = s;
	char *end;
	double lo, hi;

	errno = 0;
	lo = strtod(s, &end);
	if (end == s || *end != ':' || errno)
		goto err_bad;
	s = end + 1;
	hi = strtod(s, &end);
	if (end == s || *end || errno || !isfinite(lo) || !isfinite(hi))
		goto err_bad;
	if (!(lo < hi))
		return vox_err_set(err, -EINVAL, "--%s %g:%g: LO must be below HI", opt, lo, hi);
	w->lo = lo;
	w->hi = hi;
	w->automatic = false;
	return 0;

err_bad:
	return vox_err_set(err, -EINVAL, "--%s '%s': expected LO:HI (two numbers)", opt, arg);
}

int vox_window_histogram(const struct vox_grid *g, uint64_t bin[256], double *lo, double *hi,
			 struct vox_err *err)
{
	size_t n = vox_grid_count(g), finite;
	double min, max, scale;

	memset(bin, 0, 256 * sizeof(bin[0]));
	if (!win_range(g, &min, &max, &finite))
		return vox_err_set(err, -EINVAL, "no finite value to count");
	scale = max > min ? 256.0 / (max - min) : 0;
	for (size_t i = 0; i < n; i++) {
		double s = vox_grid_sample(g, i), x;

		if (!isfinite(s))
			continue;
		x = (s - min) * scale;
		bin[x >= 255 ? 255 : (size_t)x]++;
	}
	/* the values' range; a negative slope turns the bins round */
	*lo = g->slope * min + g->inter;
	*hi = g->slope * max + g->inter;
	if (g->slope < 0) {
		double t = *lo;

		*lo = *hi;
		*hi = t;
		for (int k = 0; k < 128; k++) {
			uint64_t c = bin[k];

			bin[k] = bin[255 - k];
			bin[255 - k] = c;
		}
	}
	return 0;
}
