/*
 * controller.h - the root's controller core: drives a cluster of nodes
 * through the link to its first node.  The batch tools (voxrender
 * --cluster) and, later, the menu controller are front ends of this.
 *
 * Every call sends one command and waits for its reply, with a bound: a
 * node that dies or stops answering is reported by its parent (a `message`
 * naming the node and its slices) and the call fails with that text in
 * @err within (tree height + 2) node timeouts, never hanging.  Messages
 * that nodes send on their own go to the callback, tagged with the sender.
 *
 * Node ids on the wire: the root is 0, node i of the topology is i + 1.
 * Threading: one thread at a time per controller.
 */
#ifndef VOX_CONTROLLER_H
#define VOX_CONTROLLER_H

#include <stdint.h>

#include "common/error.h"
#include "common/filter_params.h"
#include "common/geometry.h"
#include "common/image.h"
#include "common/measure.h"
#include "common/method.h"
#include "common/region.h"
#include "common/progress.h"
#include "common/topology.h"
#include "common/volume.h"
#include "link/link.h"

struct vox_ctl;

/* Called for each `message` from a node: its wire id, 8-byte sender name and text. */
typedef void (*vox_ctl_message_fn)(void *arg, uint16_t node, const char *sender,
				   const char *text);

/*
 * A controller over @link (to node 1, the topology's node 0; owned from
 * here, even on failure).  Says hello.  @node_timeout_ms is the nodes'
 * child timeout (the bound above).  Returns NULL with a message.
 */
struct vox_ctl *vox_ctl_new(struct vox_link *link, int node_timeout_ms, struct vox_err *err);

/* Free @c and its link; NULL is a no-op. */
void vox_ctl_free(struct vox_ctl *c);

void vox_ctl_on_message(struct vox_ctl *c, vox_ctl_message_fn fn, void *arg);

/*
 * Where node @node runs, for the words of a loss: @fn writes a phrase such
 * as "board 2 at 127.0.0.1:40123" into @buf (empty: unknown).  Set by the
 * session, which knows the boards.
 */
typedef void (*vox_ctl_name_fn)(void *arg, uint16_t node, char *buf, size_t size);
void vox_ctl_on_name(struct vox_ctl *c, vox_ctl_name_fn fn, void *arg);

/* The message callback set by vox_ctl_on_message (NULL, NULL: none). */
void vox_ctl_message_cb(const struct vox_ctl *c, vox_ctl_message_fn *fn, void **arg);

/*
 * The last node lost since the last setup (a merge.lost, or node 1 when
 * the root's own link failed or went silent) into *@out; false if none.
 */
bool vox_ctl_lost(const struct vox_ctl *c, struct vox_msg_lost *out);

/*
 * Tell the nodes the volume size and the cluster's shape; each allocates
 * its slab.  Returns 0, or a negative errno with a message (which node).
 */
int vox_ctl_setup(struct vox_ctl *c, uint32_t dx, uint32_t dy, uint32_t dz,
		  const struct vox_topo *topo, struct vox_err *err);

/*
 * Load every slice of @vol (its dst set), then wait until all nodes hold
 * them; @progress (may be NULL) hears "load" slice by slice.
 */
int vox_ctl_load(struct vox_ctl *c, const struct vox_volume *vol,
		 const struct vox_progress *progress, struct vox_err *err);

/*
 * As vox_ctl_load, sending only the slices z with @need[z] true (@need: dz
 * flags; NULL: all): after a setup that moved only some slices, the nodes
 * keep the ones their new slab shares with their old (node/subprocessor.c),
 * so only the moved ones travel.  The closing reload waits for them all.
 */
int vox_ctl_load_only(struct vox_ctl *c, const struct vox_volume *vol, const bool *need,
		      const struct vox_progress *progress, struct vox_err *err);

/* Slices sent by every load since vox_ctl_new (pe.load.slice messages). */
uint64_t vox_ctl_slices_sent(const struct vox_ctl *c);

/* The counters of the controller's link (link.h). */
void vox_ctl_link_stats(const struct vox_ctl *c, struct vox_link_stats *st);

/* Render: @out (p->view.w x h, mode p->mode) receives the composited image. */
int vox_ctl_render(struct vox_ctl *c, const struct vox_render_params *p, struct vox_image *out,
		   struct vox_err *err);

/*
 * The same with @how's method, rate and angles (a pe.render.method, v2;
 * forward still goes as the v1 pe.render): the nodes render
 * as vox_local_render_rate would, so @out gets its bytes.
 */
int vox_ctl_render_method(struct vox_ctl *c, const struct vox_render_params *p,
			  const struct vox_render_method *how, struct vox_image *out,
			  struct vox_err *err);

/* Histogram of @voi above @threshold over the whole cluster. */
int vox_ctl_histogram(struct vox_ctl *c, const struct vox_voi *voi, uint8_t threshold,
		      uint64_t bins[256], struct vox_err *err);

/*
 * Filter @p on every node: each filters its slab of the source set into
 * the destination set inside @voi, with the neighbours' halo slices
 * (docs/filters.md), so the cluster's result equals the single-process
 * one.  Waits for every node's merge.done.  -EINVAL when @p does not
 * travel (a conv weight beyond 16 bits).
 */
int vox_ctl_filter(struct vox_ctl *c, const struct vox_filter_params *p,
		   const struct vox_voi *voi, struct vox_err *err);

/* pe.grey.transform on every node: dst = @table[src] inside @voi; waits for every node. */
int vox_ctl_grey(struct vox_ctl *c, const struct vox_voi *voi, const uint8_t table[256],
		 struct vox_err *err);

/* Slice @z of the destination set back from its node into @out (dx*dy bytes). */
int vox_ctl_send_slice(struct vox_ctl *c, uint32_t z, uint8_t *out, struct vox_err *err);

/* The seed's pe.reload.orig (src -> dst) and pe.result.as.orig (dst -> src) on every node. */
int vox_ctl_reload_orig(struct vox_ctl *c, struct vox_err *err);
int vox_ctl_result_as_orig(struct vox_ctl *c, struct vox_err *err);

/*
 * Region growing over the slabs (pe.region, v2; docs/geometry.md "Regions
 * on a cluster"): rounds until no node labels a voxel more, each round's
 * border labels crossing to the neighbouring slabs, then one round that
 * measures.  @label (dx*dy*dz bytes, or NULL) receives the label set (1 in
 * the region), *@s the summed measurement sums, *@rounds the rounds made
 * (the final measuring one included).  The region, the labels and the sums
 * are exactly one process's (vox_region_grow, vox_measure_slab).  Returns
 * 0, -EINVAL (bad @p, as vox_region_check) or the failure of a node.
 */
int vox_ctl_region(struct vox_ctl *c, const struct vox_region_params *p, uint8_t *label,
		   struct vox_measure_sums *s, uint32_t *rounds, struct vox_err *err);

/* Quit: travels down, and returns when the echo has come back up. */
int vox_ctl_quit(struct vox_ctl *c, struct vox_err *err);

#endif
