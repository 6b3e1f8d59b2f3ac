/*
 * compose.h - direct-send image compositing (IceT's strategy) between the
 * N members of a mesh: every member holds a link to every other.
 *
 * Each member has rendered its slab into a whole-image partial image.  The
 * image is cut into N parts, strips of rows: part i is rows
 * [floor(i*h/N), floor((i+1)*h/N)), balanced to within one row for any N
 * (not only powers of two); with N > h some parts are empty, and nothing
 * travels for them.  Member i sends part j of its image to member j (one
 * merge.spans, only the runs of covered pixels) and receives part i of
 * everyone's; it then composites the N pieces of its part strictly in
 * slab order (ascending slices), so the part equals the single-process
 * render: the combine of two adjacent ranges (image.h) is associative, so
 * folding left in slab order gives what the pipeline's or the tree's
 * bracketing gives, and only adjacency matters (the view modes are not
 * commutative, which is why the order is by slices, not by arrival).
 * Finally the parts are gathered at member 0 (vox_compose_gather), which
 * then holds the whole image.  Each member sends (N-1)/N of an image's
 * covered pixels in N-1 messages, one hop each, and composites 1/N of the
 * image: the work no longer grows with the depth of a tree.
 *
 * Threading: one vox_compose per member, used by one thread at a time;
 * vox_compose_run sends from a thread of its own while it receives, so N
 * members exchanging at once never wait on each other's full socket
 * buffers.  The links are borrowed; nothing else may receive on them
 * while a call runs (sending to them from elsewhere is safe, link.h).
 */
#ifndef VOX_COMPOSE_H
#define VOX_COMPOSE_H

#include <stdint.h>

#include "common/error.h"
#include "common/geometry.h"
#include "common/image.h"
#include "link/link.h"

#define VOX_COMPOSE_MAX 256u   /* members, as nodes of a cluster */

struct vox_compose;

/* Rows [*row0, *row0 + *nrows) of part @i of @n (1 <= n, i < n) of an @h-row image. */
void vox_compose_part(uint32_t h, unsigned n, unsigned i, uint32_t *row0, uint32_t *nrows);

/*
 * Member @self of @n (1..VOX_COMPOSE_MAX): @links[j] reaches member j
 * (@links[self] is unused and may be NULL; @links is copied, the links
 * are borrowed and must outlive the object), @peer[j] its node id as
 * messages address it (NULL: j itself).  @timeout_ms bounds each send and
 * receive (negative: the link's default).  Returns NULL with errno EINVAL
 * or ENOMEM.  Free with vox_compose_free().
 */
struct vox_compose *vox_compose_new(unsigned n, unsigned self, struct vox_link *const links[],
				    const uint16_t *peer, int timeout_ms);

/* Free @c (NULL is a no-op). */
void vox_compose_free(struct vox_compose *c);

/*
 * The exchange of frame @request: @own (this member's slab, whole image)
 * is read; @out (same size and mode) receives this member's part, the N
 * pieces composited in slab order, and out->z0/z1 the union of the
 * slices, which must be contiguous.  Other rows of @out are left alone.
 * @own and @out must be different images; @own is read by the sender
 * thread until the call returns.  Returns 0; -EINVAL (images of other
 * sizes, pieces whose slices overlap or leave a gap), -EPROTO (a peer sent
 * something other than its piece of this frame) with @err naming the
 * member; a member's failure it announced (vox_compose_fail: its
 * status); or a link's error (-ETIMEDOUT, -ECONNRESET, ...).  After a
 * failure the links may still hold pieces of the failed frame: a later
 * frame (a larger @request, in the sense of serial numbers) drops every
 * piece or failure of an earlier one, so the mesh carries on.
 */
int vox_compose_run(struct vox_compose *c, uint32_t request, const struct vox_view *view,
		    const struct vox_image *own, struct vox_image *out, struct vox_err *err);

/*
 * Gather the parts at member 0: a member other than 0 sends its part of
 * @out (as vox_compose_run left it); member 0 receives every other part
 * into @out, which then holds the whole image.  Returns as
 * vox_compose_run.
 */
int vox_compose_gather(struct vox_compose *c, uint32_t request, const struct vox_view *view,
		       struct vox_image *out, struct vox_err *err);

/*
 * This member cannot take part in frame @request (its own render failed
 * with @status, a negative errno): tell every other member, whose
 * vox_compose_run or vox_compose_gather of that frame then fails with
 * @status at once instead of waiting for its piece.  Best effort.
 */
void vox_compose_fail(struct vox_compose *c, uint32_t request, int status);

/* Bytes this member sent in its last run and gather (encoded payloads). */
uint64_t vox_compose_bytes_sent(const struct vox_compose *c);

/* CPU time of the sender thread of the last run, in ns (the caller's thread has its own clock). */
uint64_t vox_compose_sender_cpu_ns(const struct vox_compose *c);

#endif
