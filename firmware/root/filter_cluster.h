/*
 * filter_cluster.h - voxfilter's chain steps on a cluster (session.h),
 * for filter_cli.c.
 *
 * filter_cli.c speaks filter.h, the controller speaks the wire
 * (link/message.h), and the two headers cannot meet in one file (both
 * define enum vox_filter_op); this header uses neither, so the chain loop
 * stays in one place and runs here or on the cluster step by step.
 *
 * Threading: one thread at a time per cluster.
 */
#ifndef VOX_FILTER_CLUSTER_H
#define VOX_FILTER_CLUSTER_H

#include <stdbool.h>
#include <stdint.h>

#include "common/error.h"
#include "common/geometry.h"
#include "common/kernel.h"
#include "common/volume.h"
#include "node/histogram.h"

struct vox_session;

/* Start cluster @spec (session.h) and load @v into it; NULL with a message. */
struct vox_session *vox_filter_cluster_start(const char *spec, const struct vox_volume *v,
					     struct vox_err *err);

/*
 * Filter op @op (filter.h's enum vox_filter_op) with @add and, for conv,
 * @kernel, inside @voi, on every node.  Returns 0 or a negative errno.
 */
int vox_filter_cluster_filter(struct vox_session *s, unsigned op, bool add,
			      const struct vox_kernel *kernel, const struct vox_voi *voi,
			      struct vox_err *err);

/* The cluster's histogram of @voi above @threshold (of the destination set). */
int vox_filter_cluster_histogram(struct vox_session *s, const struct vox_voi *voi,
				 uint8_t threshold, struct vox_histogram *h, struct vox_err *err);

/* dst = @table[src] inside @voi on every node. */
int vox_filter_cluster_grey(struct vox_session *s, const struct vox_voi *voi,
			    const uint8_t table[256], struct vox_err *err);

/* dst -> src on every node, between the steps of a chain. */
int vox_filter_cluster_result_as_orig(struct vox_session *s, struct vox_err *err);

/* Every slice of the cluster's destination set into @v->dst (row summary rebuilt). */
int vox_filter_cluster_fetch(struct vox_session *s, struct vox_volume *v, struct vox_err *err);

/* vox_session_stop(). */
int vox_filter_cluster_stop(struct vox_session *s, struct vox_err *err);

#endif
