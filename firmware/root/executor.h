/*
 * executor.h - where the front ends' work runs: one set of operations
 * (render, filter, grey transform, histogram, result-as-orig, reload-orig,
 * send-slice) over two backends, this process (local.h) or a cluster
 * (session.h).  A chain of operations is written once against these calls
 * and gives the same bytes on either backend.
 *
 * Both backends work on the two sets of a volume (volume.h): filters and
 * grey transforms read src and write dst inside a VOI, result-as-orig
 * copies dst to src, reload-orig src to dst, the histogram and renders
 * read dst.  The local backend works on the caller's volume in place; the
 * cluster backend holds a copy on its nodes, so vox_exec_fetch brings the
 * destination set back.
 *
 * The two backends sit behind a private ops table in executor.c, each
 * entry a thin call into local.h / node's filter and histogram code or the
 * controller (controller.h).  Every call returns 0 or a negative errno
 * with a message in @err.
 * Threading: one thread at a time per executor.
 */
#ifndef VOX_EXECUTOR_H
#define VOX_EXECUTOR_H

#include <stdbool.h>
#include <stdint.h>

#include "common/error.h"
#include "common/filter_params.h"
#include "common/geometry.h"
#include "common/image.h"
#include "common/kernel.h"
#include "common/measure.h"
#include "common/region.h"
#include "common/progress.h"
#include "common/volume.h"
#include "local.h"

struct vox_ctl;

struct vox_exec;

/*
 * This process on @vol (borrowed; must outlive the executor, and is
 * changed in place).  Renders use @method and @nslabs slabs (1..dz) as
 * vox_local_render_method.  Returns NULL with a message.
 */
struct vox_exec *vox_exec_local(struct vox_volume *vol, enum vox_method method, uint32_t nslabs,
				struct vox_err *err);

/* The same with the ray casters' sampling @rate (vox_local_render_rate; 0 = the default). */
struct vox_exec *vox_exec_local_rate(struct vox_volume *vol, enum vox_method method,
				     uint32_t rate, uint32_t nslabs, struct vox_err *err);

/*
 * The cluster @spec (session.h), started and loaded with @vol (its dst
 * set).  @node_timeout_ms and @progress (may be NULL) as
 * vox_session_start (0: its default timeout).  Renders are forward, one
 * slab per node, until vox_exec_set_method says otherwise.  Returns NULL with a message; nothing is
 * left running then.
 */
struct vox_exec *vox_exec_cluster(const char *spec, const struct vox_volume *vol,
				  int node_timeout_ms, const struct vox_progress *progress,
				  struct vox_err *err);

/*
 * Render with @method and the ray casters' @rate (0: the default) from now
 * on, on either backend (a cluster gets them in pe.render.method, v2, and
 * gives the bytes of this process).  Returns 0 or -EINVAL (unknown method,
 * rate above VOX_METHOD_RATE_MAX).
 */
int vox_exec_set_method(struct vox_exec *x, enum vox_method method, uint32_t rate,
			struct vox_err *err);

/*
 * Render: @out (p->view.w x h, mode p->mode) receives the image.  @rot are
 * the angles p->view was made from (the reference methods cast with them).
 */
int vox_exec_render(struct vox_exec *x, const struct vox_render_params *p, const double rot[3],
		    struct vox_image *out, struct vox_err *err);

/* Filter @p inside @voi (src -> dst). */
int vox_exec_filter(struct vox_exec *x, const struct vox_filter_params *p,
		    const struct vox_voi *voi, struct vox_err *err);

/* dst = @table[src] inside @voi. */
int vox_exec_grey(struct vox_exec *x, const struct vox_voi *voi, const uint8_t table[256],
		  struct vox_err *err);

/* Histogram of the dst voxels of @voi above @threshold into @bins. */
int vox_exec_histogram(struct vox_exec *x, const struct vox_voi *voi, uint8_t threshold,
		       uint64_t bins[256], struct vox_err *err);

/* dst -> src (between the steps of a chain), and src -> dst. */
int vox_exec_result_as_orig(struct vox_exec *x, struct vox_err *err);
int vox_exec_reload_orig(struct vox_exec *x, struct vox_err *err);

/* Slice @z of the destination set into @out (dx*dy bytes). */
int vox_exec_send_slice(struct vox_exec *x, uint32_t z, uint8_t *out, struct vox_err *err);

/*
 * Every slice of the destination set into @vol->dst (row summary rebuilt);
 * @progress (may be NULL) hears "fetch" slice by slice.
 */
int vox_exec_fetch(struct vox_exec *x, struct vox_volume *vol, const struct vox_progress *progress,
		   struct vox_err *err);

/* Operations of a chain beyond the neighbourhood filters: grey-scale transforms. */
enum vox_exec_op {
	VOX_EXEC_EQUALISE = VOX_FILTER_COUNT,  /* histogram equalisation of the VOI */
	VOX_EXEC_GAMMA,                        /* a gamma table */
	VOX_EXEC_TABLE,                        /* a 256-entry table */
	VOX_EXEC_OP_END
};

#define VOX_EXEC_OPS_MAX 16

/*
 * A chain (voxfilter's --op a,b,c; the root's `filter a,b,c`): each
 * operation after the first starts with result-as-orig, so it works on the
 * previous result, as the seed chained its operations (docs/filters.md).
 */
struct vox_exec_chain {
	int ops[VOX_EXEC_OPS_MAX];     /* enum vox_filter_op or enum vox_exec_op */
	unsigned nops;
	bool add;                      /* edge filters add to the voxel */
	struct vox_kernel kernel;      /* conv */
	double gamma;                  /* VOX_EXEC_GAMMA */
	uint8_t table[256];            /* VOX_EXEC_TABLE */
	uint8_t threshold;             /* equalisation counts values above it */
	struct vox_voi voi;
};

/* Name of a chain operation, NULL if out of range. */
const char *vox_exec_op_name(int op);

/*
 * "mean,sobel" into @c's ops.  Returns 0, or -EINVAL naming the unknown or
 * missing operation (@opt names the option or command in the message).
 */
int vox_exec_parse_ops(const char *opt, const char *s, struct vox_exec_chain *c,
		       struct vox_err *err);

/* Run the chain @c.  Returns 0 or a negative errno with a message. */
int vox_exec_run_chain(struct vox_exec *x, const struct vox_exec_chain *c, struct vox_err *err);

/*
 * Grow the region of @p over the destination set: @label (dx*dy*dz bytes,
 * or NULL) receives the label set, *@s the measurement sums
 * (common/measure.h), *@rounds the rounds it took (1 in this process; on a
 * cluster vox_ctl_region's).  The same labels and sums on either backend.
 */
int vox_exec_region(struct vox_exec *x, const struct vox_region_params *p, uint8_t *label,
		    struct vox_measure_sums *s, uint32_t *rounds, struct vox_err *err);

/* The cluster's controller (to set its message callback), NULL for this process. */
struct vox_ctl *vox_exec_ctl(struct vox_exec *x);

/* The backend's name ("local", "cluster"). */
const char *vox_exec_name(const struct vox_exec *x);

/*
 * Close: quit the cluster and reap its boards (the local backend has
 * nothing to stop), free @x.  Returns 0, or a negative errno with @err
 * saying what did not stop in order.  NULL is a no-op.
 */
int vox_exec_close(struct vox_exec *x, struct vox_err *err);

#endif
