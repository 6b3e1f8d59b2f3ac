/*
 * filter_params.h - what a neighbourhood filter is asked to do: the one
 * home of the filter operations and their parameters, shared by the
 * filters (node/filter.h), the wire (link/message.h: pe.filter embeds
 * struct vox_filter_params; only its codec knows the wire's codes) and
 * the front ends.  docs/filters.md defines each operation.
 *
 * All functions are reentrant.
 */
#ifndef VOX_FILTER_PARAMS_H
#define VOX_FILTER_PARAMS_H

#include <stdbool.h>

#include "error.h"
#include "kernel.h"

/* Slices a slab needs from each neighbour (node/filter.h, "Slabs"). */
#define VOX_FILTER_HALO 1u

enum vox_filter_op {
	VOX_FILTER_MEAN,     /* exact mean of 27, rounded half up */
	VOX_FILTER_MEDIAN,   /* 14th smallest of 27 */
	VOX_FILTER_MIN,
	VOX_FILTER_MAX,
	VOX_FILTER_LAPLACE,  /* max of the three orthogonal 2D Laplacians, clipped 0..255 */
	VOX_FILTER_SOBEL,    /* 3D Sobel gradient magnitude / 16, rounded, clipped */
	VOX_FILTER_ROBERTS,  /* 3D Roberts cross (four body diagonals) magnitude / 2, rounded */
	VOX_FILTER_CONV,     /* user kernel, correlation order, / divisor, rounded, clipped */
	VOX_FILTER_COUNT
};

/* A plain value: copy it freely (the kernel travels with it). */
struct vox_filter_params {
	enum vox_filter_op op;
	bool add;                    /* edge ops only: out = min(voxel + edge, 255) */
	struct vox_kernel kernel;    /* VOX_FILTER_CONV only (ignored otherwise) */
};

#define VOX_FILTER_DIVISOR_MAX (INT32_C(1) << 30)

/* Name of @op ("mean", "median", ...), NULL if out of range. */
const char *vox_filter_name(enum vox_filter_op op);

/* The op called @name, or -EINVAL. */
int vox_filter_parse(const char *name);

/* True for laplace, sobel and roberts (the ops that take @add). */
bool vox_filter_is_edge(enum vox_filter_op op);

/*
 * Check @p: op in range; for conv a non-zero divisor within
 * +-VOX_FILTER_DIVISOR_MAX and no weight INT32_MIN (the bounds under which
 * the filter's arithmetic cannot overflow); @add only with an edge op.  Returns 0 or -EINVAL with a message.
 */
int vox_filter_check(const struct vox_filter_params *p, struct vox_err *err);

#endif
