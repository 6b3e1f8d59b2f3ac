/*
 * benchkit.h - what every benchmark in tools/ times with: a monotonic
 * clock in milliseconds and the median of a set of runs (the machines are
 * shared and noisy, so the benchmarks quote medians, never means).
 *
 * Header-only, because each benchmark is one program built from one .c
 * file against the firmware library.
 */
#ifndef VOX_BENCHKIT_H
#define VOX_BENCHKIT_H

#include <stddef.h>
#include <stdlib.h>
#include <time.h>

/* CLOCK_MONOTONIC in milliseconds, with its fractions. */
static inline double bench_now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec / 1e6;
}

/* qsort's comparison of two doubles, ascending. */
static inline int bench_cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

/* Sorts @v; the median of its @n > 0 values (the mean of the middle two when @n is even). */
static inline double bench_median(double *v, size_t n)
{
	qsort(v, n, sizeof(*v), bench_cmp_double);
	return (v[(n - 1) / 2] + v[n / 2]) / 2;
}

#endif
