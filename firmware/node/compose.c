/*
 * compose.c - direct-send compositing between the members of a mesh
 * (compose.h).
 *
 * The exchange runs in rounds with no barrier between them: in round r
 * (1..N-1) member i sends to i+r and receives from i-r (mod N), so in
 * every round each member is the receiver of exactly one sender and no
 * link carries two pieces at once.  Sends run on a thread of their own:
 * were every member to send all its pieces before receiving, pieces
 * larger than a socket buffer would deadlock the mesh.
 *
 * Each received piece is kept where the link put it (a link's payload
 * stays valid until its next receive, and each link receives one piece
 * per exchange), so compositing reads straight from the received buffers
 * once all are in, folding them in slab order: the fold needs every
 * piece of a lower slab first, and arrival order is the network's.
 *
 * A failed frame leaves pieces on some links (a member stops receiving at
 * its first error): request ids only grow, so the next frame drops
 * whatever carries an older one, and the mesh needs no rebuilding.
 */
#include "compose.h"

#include <errno.h>
#include <pthread.h>
#include <string.h>
#include <time.h>

#include "common/alloc.h"
#include "link/message.h"

struct piece {
	uint32_t z0, z1;
	bool own;                     /* our own slab, else @patch */
	struct vox_image_patch patch; /* points into the link's payload */
};

struct vox_compose {
	unsigned n, self;
	int timeout_ms;
	struct vox_link **link;
	uint16_t *peer;
	struct piece *piece;
	unsigned *order;              /* piece indices in slab order */
	uint8_t *lists;               /* run lists of the piece being sent */
	size_t lists_size;
	uint64_t bytes;
	uint64_t sender_ns;           /* the sender thread's CPU time, last run */
	/* the sender thread's frame */
	uint32_t request;
	const struct vox_view *view;
	const struct vox_image *own;
	int send_rc;
};

void vox_compose_part(uint32_t h, unsigned n, unsigned i, uint32_t *row0, uint32_t *nrows)
{
	uint32_t a = (uint32_t)((uint64_t)i * h / n), b = (uint32_t)((uint64_t)(i + 1) * h / n);

	*row0 = a;
	*nrows = b - a;
}

struct vox_compose *vox_compose_new(unsigned n, unsigned self, struct vox_link *const links[],
				    const uint16_t *peer, int timeout_ms)
{
	struct vox_compose *c;

	if (n < 1 || n > VOX_COMPOSE_MAX || self >= n || !links) {
		errno = EINVAL;
		return NULL;
	}
	for (unsigned j = 0; j < n; j++)
		if (j != self && !links[j]) {
			errno = EINVAL;
			return NULL;
		}
	c = vox_calloc(1, sizeof(*c));
	if (!c)
		return NULL;
	c->n = n;
	c->self = self;
	c->timeout_ms = timeout_ms;
	c->link = vox_calloc(n, sizeof(*c->link));
	c->peer = vox_calloc(n, sizeof(*c->peer));
	c->piece = vox_calloc(n, sizeof(*c->piece));
	c->order = vox_calloc(n, sizeof(*c->order));
	if (!c->link || !c->peer || !c->piece || !c->order) {
		vox_compose_free(c);
		errno = ENOMEM;
		return NULL;
	}
	for (unsigned j = 0; j < n; j++) {
		c->link[j] = j == self ? NULL : links[j];
		c->peer[j] = peer ? peer[j] : (uint16_t)j;
	}
	return c;
}

void vox_compose_free(struct vox_compose *c)
{
	if (!c)
		return;
	vox_free(c->link);
	vox_free(c->peer);
	vox_free(c->piece);
	vox_free(c->order);
	vox_free(c->lists);
	vox_free(c);
}

uint64_t vox_compose_bytes_sent(const struct vox_compose *c)
{
	return c->bytes;
}

uint64_t vox_compose_sender_cpu_ns(const struct vox_compose *c)
{
	return c->sender_ns;
}

static uint64_t thread_ns(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
	return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

/* Room for the run lists of the largest part of a @w x @h image. */
static int compose_lists(struct vox_compose *c, uint32_t w, uint32_t h)
{
	size_t need = vox_msg_spans_room(w, (uint32_t)((h + c->n - 1) / c->n));

	if (need <= c->lists_size)
		return 0;
	vox_free(c->lists);
	c->lists = vox_malloc(need);
	c->lists_size = c->lists ? need : 0;
	return c->lists ? 0 : -ENOMEM;
}

/* Part @part of @img to member @to as one merge.spans; adds to c->bytes. */
static int compose_send(struct vox_compose *c, uint32_t request, const struct vox_view *view,
			const struct vox_image *img, unsigned part, unsigned to)
{
	struct vox_msg m;
	uint32_t row0, nrows;
	int rc;

	vox_compose_part(img->h, c->n, part, &row0, &nrows);
	if (!nrows)
		return 0;
	rc = vox_msg_spans_from(&m, request, img, view, row0, nrows, c->lists);
	if (rc)
		return rc;
	rc = vox_link_send_msg(c->link[to], c->peer[to], &m, c->timeout_ms);
	if (!rc)
		c->bytes += vox_msg_size(&m);
	return rc;
}

/* The sender thread: part i+r of our slab to member i+r, for every round r. */
static void *compose_sender(void *arg)
{
	struct vox_compose *c = arg;
	uint64_t t0 = thread_ns();

	for (unsigned r = 1; r < c->n; r++) {
		unsigned to = (c->self + r) % c->n;
		int rc = compose_send(c, c->request, c->view, c->own, to, to);

		/* carry on: the other members still wait for their pieces */
		if (rc && !c->send_rc)
			c->send_rc = rc;
	}
	c->sender_ns = thread_ns() - t0;
	return NULL;
}

/*
 * Member @from's piece of part @part of frame @request, received into
 * @patch (pointing into the link's payload).
 */
static int compose_recv(struct vox_compose *c, unsigned from, uint32_t request, unsigned part,
			uint32_t h, struct vox_image_patch *patch, struct vox_err *err)
{
	struct vox_link_msg raw;
	struct vox_msg m;
	uint32_t row0, nrows, req = 0;
	int rc;

	for (;;) {
		rc = vox_link_recv_msg(c->link[from], &raw, &m, c->timeout_ms);
		if (rc)
			return vox_err_set(err, rc, "mesh member %u: no piece of frame %u (%s)", from,
					   request, strerror(-rc));
		/* what a failed frame left on the link is older: dropped */
		if (!vox_msg_reply_request(&m, &req) || (int32_t)(req - request) >= 0)
			break;
	}
	if (m.type == VOX_MSG_MERGE_DONE && req == request)
		return vox_err_set(err, m.u.done.status < 0 ? m.u.done.status : -EPROTO,
				   "mesh member %u failed frame %u (%s)", from, request,
				   strerror(m.u.done.status < 0 ? -m.u.done.status : EPROTO));
	vox_compose_part(h, c->n, part, &row0, &nrows);
	if (m.type != VOX_MSG_MERGE_SPANS || m.u.spans.request != request ||
	    m.u.spans.row0 != row0 || m.u.spans.nrows != nrows || m.u.spans.z0 >= m.u.spans.z1)
		return vox_err_set(err, -EPROTO,
				   "mesh member %u: sent %s, not rows [%u,%u) of frame %u", from,
				   vox_msg_name(m.type) ? vox_msg_name(m.type) : "an unknown message",
				   row0, row0 + nrows, request);
	vox_msg_spans_patch(&m.u.spans, patch);
	return 0;
}

/* c->order: the pieces by ascending slices; -EINVAL unless they tile one range. */
static int compose_sort(struct vox_compose *c, struct vox_err *err)
{
	for (unsigned k = 0; k < c->n; k++) {
		unsigned j = k;

		while (j > 0 && c->piece[c->order[j - 1]].z0 > c->piece[k].z0) {
			c->order[j] = c->order[j - 1];
			j--;
		}
		c->order[j] = k;
	}
	for (unsigned k = 1; k < c->n; k++) {
		const struct piece *a = &c->piece[c->order[k - 1]], *b = &c->piece[c->order[k]];

		if (a->z1 != b->z0)
			return vox_err_set(err, -EINVAL,
					   "mesh pieces of slices [%u,%u) and [%u,%u) %s", a->z0,
					   a->z1, b->z0, b->z1, a->z1 > b->z0 ? "overlap" : "leave a gap");
	}
	return 0;
}

/* Rows [row0, row0 + nrows) of @img uncovered, and no slices. */
static void compose_clear(struct vox_image *img, uint32_t row0, uint32_t nrows)
{
	size_t off = (size_t)row0 * img->w, n = (size_t)nrows * img->w;

	memset(img->mask + off, 0, n);
	if (img->val)
		memset(img->val + off, 0, n);
	if (img->count)
		memset(img->count + off, 0, n * sizeof(*img->count));
	if (img->sum)
		memset(img->sum + off, 0, n * sizeof(*img->sum));
	img->z0 = img->z1 = 0;
}

/* Every piece of our part folded into @out in slab order. */
static int compose_fold(struct vox_compose *c, const struct vox_view *view,
			const struct vox_image *own, struct vox_image *out, struct vox_err *err)
{
	uint32_t row0, nrows;
	int rc = compose_sort(c, err);

	if (rc)
		return rc;
	vox_compose_part(out->h, c->n, c->self, &row0, &nrows);
	compose_clear(out, row0, nrows);
	for (unsigned k = 0; k < c->n && !rc; k++) {
		const struct piece *p = &c->piece[c->order[k]];

		rc = p->own ? vox_image_combine_rows(out, own, view, row0, nrows, err)
			    : vox_image_combine_patch(out, &p->patch, view, err);
	}
	return rc;
}

/* Receive every other member's piece of our part (round r: from self - r). */
static int compose_collect(struct vox_compose *c, uint32_t request, uint32_t h,
			   struct vox_err *err)
{
	for (unsigned r = 1; r < c->n; r++) {
		unsigned from = (c->self + c->n - r) % c->n;
		struct piece *p = &c->piece[from];
		int rc = compose_recv(c, from, request, c->self, h, &p->patch, err);

		if (rc)
			return rc;
		p->own = false;
		p->z0 = p->patch.z0;
		p->z1 = p->patch.z1;
	}
	return 0;
}

int vox_compose_run(struct vox_compose *c, uint32_t request, const struct vox_view *view,
		    const struct vox_image *own, struct vox_image *out, struct vox_err *err)
{
	pthread_t sender;
	uint32_t row0, nrows;
	int rc;

	if (own == out || own->w != out->w || own->h != out->h || own->mode != out->mode ||
	    own->z0 >= own->z1)
		return vox_err_set(err, -EINVAL, "mesh: own image %ux%u %s [%u,%u) does not fit "
				   "%ux%u %s", own->w, own->h, vox_mode_name(own->mode), own->z0,
				   own->z1, out->w, out->h, vox_mode_name(out->mode));
	rc = compose_lists(c, own->w, own->h);
	if (rc)
		return vox_err_set(err, rc, "mesh: no memory for run lists");
	c->bytes = 0;
	c->sender_ns = 0;
	c->request = request;
	c->view = view;
	c->own = own;
	c->send_rc = 0;
	c->piece[c->self] = (struct piece){ .z0 = own->z0, .z1 = own->z1, .own = true };
	rc = c->n > 1 ? -pthread_create(&sender, NULL, compose_sender, c) : 0;
	if (rc)
		return vox_err_set(err, rc, "mesh: no sender thread");
	vox_compose_part(own->h, c->n, c->self, &row0, &nrows);
	if (nrows) {
		rc = compose_collect(c, request, own->h, err);
		if (!rc)
			rc = compose_fold(c, view, own, out, err);
	}
	if (c->n > 1)
		pthread_join(sender, NULL);
	if (!rc && c->send_rc)
		rc = vox_err_set(err, c->send_rc, "mesh: sending pieces of frame %u: %s", request,
				 strerror(-c->send_rc));
	return rc;
}

void vox_compose_fail(struct vox_compose *c, uint32_t request, int status)
{
	struct vox_msg m = { .type = VOX_MSG_MERGE_DONE };

	m.u.done = (struct vox_msg_done){ request, status < 0 ? status : -EIO, 0 };
	for (unsigned j = 0; j < c->n; j++)
		if (j != c->self)
			vox_link_send_msg(c->link[j], c->peer[j], &m, c->timeout_ms);
}

int vox_compose_gather(struct vox_compose *c, uint32_t request, const struct vox_view *view,
		       struct vox_image *out, struct vox_err *err)
{
	int rc = compose_lists(c, out->w, out->h);

	if (rc)
		return vox_err_set(err, rc, "mesh: no memory for run lists");
	if (c->self != 0) {
		rc = compose_send(c, request, view, out, c->self, 0);
		return rc ? vox_err_set(err, rc, "mesh: sending part %u of frame %u: %s", c->self,
					request, strerror(-rc)) : 0;
	}
	uint32_t row0, nrows, z0 = out->z0, z1 = out->z1;
	bool have_z;

	/* every part covers the same slices: ours if we have a part, else the first one's */
	vox_compose_part(out->h, c->n, 0, &row0, &nrows);
	have_z = nrows > 0;
	for (unsigned j = 1; j < c->n && !rc; j++) {
		struct vox_image_patch patch;

		vox_compose_part(out->h, c->n, j, &row0, &nrows);
		if (!nrows)
			continue;
		rc = compose_recv(c, j, request, j, out->h, &patch, err);
		if (!rc && have_z && (patch.z0 != z0 || patch.z1 != z1))
			rc = vox_err_set(err, -EPROTO, "mesh member %u: part of slices [%u,%u), not "
					 "[%u,%u)", j, patch.z0, patch.z1, z0, z1);
		if (!rc)
			rc = vox_image_patch_apply(out, &patch, err);
		if (!rc && !have_z) {
			z0 = patch.z0;
			z1 = patch.z1;
			have_z = true;
		}
	}
	return rc;
}
