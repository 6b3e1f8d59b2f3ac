/*
 * One codec per payload layout, run in either direction: the same function
 * walks the fields when encoding and when parsing, so the two cannot drift
 * apart.  A cursor either writes (or only counts, for vox_msg_size) or
 * reads; a failed check or a short payload marks it bad and every later
 * step is a no-op.  Range checks are the same both ways, so whatever
 * encodes also parses.
 */
#include "message.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "common/volume.h"
#include "frame.h"

struct cur {
	bool writing;
	uint8_t *w;            /* writing: output, NULL to count only */
	const uint8_t *r;      /* reading: input */
	size_t cap;            /* room (writing) or length (reading) */
	size_t n;              /* bytes done */
	int rc;                /* 0 or the first error */
	struct vox_err *err;
};

static bool c_room(struct cur *c, uint64_t k)
{
	if (c->rc)
		return false;
	if (c->writing && !c->w) {
		c->n += k;
		return false;   /* counting: nothing to copy */
	}
	if (k > c->cap - c->n) {
		c->rc = vox_err_set(c->err, c->writing ? -EMSGSIZE : -EBADMSG,
				    "payload too short: %zu bytes", c->cap);
		return false;
	}
	return true;
}

/* A @k-byte (k <= 4) little-endian integer: *@v written, or read into *@v. */
static void c_le(struct cur *c, uint32_t *v, unsigned k)
{
	if (!c_room(c, k))
		return;
	if (c->writing) {
		for (unsigned i = 0; i < k; i++)
			c->w[c->n + i] = (uint8_t)(*v >> 8 * i);
	} else {
		*v = 0;
		for (unsigned i = 0; i < k; i++)
			*v |= (uint32_t)c->r[c->n + i] << 8 * i;
	}
	c->n += k;
}

static void c_u8(struct cur *c, uint8_t *v)
{
	uint32_t u = *v;

	c_le(c, &u, 1);
	*v = (uint8_t)u;
}

static void c_pad(struct cur *c, size_t k)
{
	uint8_t z = 0;

	for (size_t i = 0; i < k; i++)
		c_u8(c, &z);    /* sent as 0, ignored on receipt */
}

static void c_u16(struct cur *c, uint16_t *v)
{
	uint32_t u = *v;

	c_le(c, &u, 2);
	*v = (uint16_t)u;
}

static void c_u32(struct cur *c, uint32_t *v)
{
	c_le(c, v, 4);
}

static void c_i32(struct cur *c, int32_t *v)
{
	uint32_t u = (uint32_t)*v;

	c_u32(c, &u);
	if (!c->writing)
		*v = (int32_t)u;   /* two's complement on every target we build for */
}

static void c_i16(struct cur *c, int16_t *v)
{
	uint16_t u = (uint16_t)*v;

	c_u16(c, &u);
	if (!c->writing)
		*v = (int16_t)u;
}

static void c_u64(struct cur *c, uint64_t *v)
{
	uint32_t lo = (uint32_t)*v, hi = (uint32_t)(*v >> 32);

	c_u32(c, &lo);
	c_u32(c, &hi);
	if (!c->writing)
		*v = (uint64_t)hi << 32 | lo;
}

/* @k bytes at *@p: copied out when writing, pointed at when reading. */
static void c_bytes(struct cur *c, const uint8_t **p, uint64_t k)
{
	if (!c_room(c, k))
		return;
	if (c->writing) {
		if (k)
			memcpy(c->w + c->n, *p, (size_t)k);
	} else {
		*p = c->r + c->n;
	}
	c->n += (size_t)k;
}

/* A fixed array copied both ways. */
static void c_array(struct cur *c, uint8_t *a, size_t k)
{
	if (!c_room(c, k))
		return;
	if (c->writing)
		memcpy(c->w + c->n, a, k);
	else
		memcpy(a, c->r + c->n, k);
	c->n += k;
}

/* Check a field; on failure the cursor turns bad with a message naming it. */
static bool c_check(struct cur *c, bool ok, const char *what)
{
	if (c->rc || ok)
		return !c->rc;
	c->rc = vox_err_set(c->err, c->writing ? -EINVAL : -EBADMSG, "bad %s", what);
	return false;
}

static void c_voi(struct cur *c, struct vox_voi *v)
{
	c_u32(c, &v->x0);
	c_u32(c, &v->x1);
	c_u32(c, &v->y0);
	c_u32(c, &v->y1);
	c_u32(c, &v->z0);
	c_u32(c, &v->z1);
	c_check(c, v->x0 <= v->x1 && v->x1 <= VOX_DIM_MAX && v->y0 <= v->y1 &&
		   v->y1 <= VOX_DIM_MAX && v->z0 <= v->z1 && v->z1 <= VOX_DIM_MAX, "voi");
}

static bool dim_ok(uint32_t d)
{
	return d >= 1 && d <= VOX_DIM_MAX;
}

static bool edge_ok(uint32_t e)
{
	return e >= 1 && e <= VOX_IMAGE_MAX;
}

static void k_hello(struct cur *c, struct vox_msg_hello *m)
{
	c_u16(c, &m->version);
	c_u16(c, &m->node);
	c_u8(c, &m->role);
	c_le(c, &m->mem_mib, 3);   /* v2: these bytes were reserved (sent 0: no limit stated) */
	c_u32(c, &m->max_payload);
	c_u32(c, &m->features);
	c_check(c, m->version >= 1, "hello version");
	c_check(c, m->mem_mib <= 0xffffffu, "hello memory limit");
}

static void k_setup(struct cur *c, struct vox_msg_setup *m)
{
	c_u32(c, &m->request);
	c_u32(c, &m->dx);
	c_u32(c, &m->dy);
	c_u32(c, &m->dz);
	c_u8(c, &m->topology);
	c_pad(c, 1);
	c_u16(c, &m->count);
	c_check(c, dim_ok(m->dx) && dim_ok(m->dy) && dim_ok(m->dz), "setup dimensions");
	c_check(c, m->topology <= VOX_TOPO_TREE, "setup topology");
	if (!c_check(c, m->count >= 1 && m->count <= VOX_NODES_MAX, "setup node count"))
		return;
	for (unsigned i = 0; i < m->count; i++) {
		struct vox_msg_node *n = &m->nodes[i];
		c_u16(c, &n->node);
		c_u16(c, &n->parent);
		c_u32(c, &n->z0);
		c_u32(c, &n->z1);
		c_check(c, n->z0 <= n->z1 && n->z1 <= m->dz, "setup slab");
	}
}

static void k_request(struct cur *c, struct vox_msg_request *m)
{
	c_u32(c, &m->request);
	c_u32(c, &m->arg);
}

static void k_slice(struct cur *c, struct vox_msg_slice *m)
{
	c_u32(c, &m->request);
	c_u32(c, &m->z);
	c_u32(c, &m->dx);
	c_u32(c, &m->dy);
	if (c_check(c, dim_ok(m->dx) && dim_ok(m->dy) && m->z < VOX_DIM_MAX, "slice size"))
		c_bytes(c, &m->data, (uint64_t)m->dx * m->dy);
}

static void k_render(struct cur *c, struct vox_msg_render *m)
{
	struct vox_render_params *p = &m->p;
	struct vox_view *v = &p->view;
	uint8_t mode = (uint8_t)p->mode, flags = p->skip_empty ? 1 : 0;

	c_u32(c, &m->request);
	c_u8(c, &mode);
	c_u8(c, &p->threshold);
	c_u8(c, &flags);
	c_u8(c, &p->cue);
	c_u32(c, &v->dx);
	c_u32(c, &v->dy);
	c_u32(c, &v->dz);
	c_u32(c, &v->id);
	c_u32(c, &v->w);
	c_u32(c, &v->h);
	for (int a = 0; a < 3; a++)
		for (int k = 0; k < 3; k++)
			c_i32(c, &v->step[a][k]);
	for (int k = 0; k < 3; k++)
		c_i32(c, &v->origin[k]);
	c_voi(c, &p->voi);
	c_u32(c, &p->zcut);
	if (mode == VOX_MODE_LIT) {     /* v2: the lit mode's light follows (docs/protocol.md) */
		for (int k = 0; k < 3; k++)
			c_i16(c, &p->light[k]);
		c_pad(c, 2);
	}
	/* alpha renders locally: no transfer function or float planes travel yet */
	c_check(c, mode < VOX_MODE_COUNT && mode != VOX_MODE_ALPHA, "render mode");
	c_check(c, (flags & ~1u) == 0, "render flags");
	c_check(c, p->cue <= 100, "render cue percentage");
	c_check(c, dim_ok(v->dx) && dim_ok(v->dy) && dim_ok(v->dz), "render dimensions");
	c_check(c, v->id >= 2 && v->id <= 2 * VOX_IMAGE_MAX, "render id");
	c_check(c, edge_ok(v->w) && edge_ok(v->h), "render image size");
	if (!c->writing) {
		p->mode = (enum vox_mode)mode;
		p->skip_empty = flags & 1;
	}
}

/*
 * A double as two integers, i64 m and i32 e with value m * 2^e: exact for
 * every finite double (|m| < 2^53), so no float travels and no rounding
 * happens on the way.
 */
static void c_exact(struct cur *c, double *v)
{
	int64_t mant = 0;
	int32_t e = 0;
	uint64_t u;

	if (c->writing && *v != 0 && isfinite(*v)) {
		int fe;
		double f = frexp(*v, &fe);

		mant = (int64_t)ldexp(f, 53);
		e = fe - 53;
	}
	u = (uint64_t)mant;
	c_u64(c, &u);
	c_i32(c, &e);
	if (!c->writing) {
		mant = (int64_t)u;
		if (c_check(c, mant > -(INT64_C(1) << 53) && mant < (INT64_C(1) << 53) &&
			       e >= -1126 && e <= 971, "angle encoding"))
			*v = ldexp((double)mant, e);
	}
}

static void k_render_method(struct cur *c, struct vox_msg_render_method *m)
{
	uint8_t method = (uint8_t)m->how.method;
	uint16_t rate = (uint16_t)m->how.rate;

	k_render(c, &m->r);
	if (c->writing)
		c_check(c, m->how.rate <= VOX_METHOD_RATE_MAX, "render rate");
	c_u8(c, &method);
	c_pad(c, 1);
	c_u16(c, &rate);
	for (int a = 0; a < 3; a++) {
		c_exact(c, &m->how.rot[a]);
		c_check(c, fabs(m->how.rot[a]) <= VOX_METHOD_ANGLE_MAX, "render angle");
	}
	c_check(c, method < VOX_METHOD_COUNT, "render method");
	c_check(c, rate <= VOX_METHOD_RATE_MAX, "render rate");
	if (!c->writing) {
		m->how.method = (enum vox_method)method;
		m->how.rate = rate;
	}
}

/*
 * pe.render.eye: pe.render.method's payload, then the eye's distance (u32,
 * 1..VOX_EYE_MAX voxels) and its offset along view x (i32, 1/16 voxel,
 * |x| <= VOX_EYE_X_MAX): perspective and stereo on a cluster.  ray.c
 * turns both into doubles, so no value here overflows there.
 */
static void k_render_eye(struct cur *c, struct vox_msg_render_method *m)
{
	k_render_method(c, m);
	c_u32(c, &m->r.p.eye);
	c_i32(c, &m->r.p.eye_x);
	c_check(c, m->r.p.eye >= 1 && m->r.p.eye <= VOX_EYE_MAX, "render eye distance");
	c_check(c, m->r.p.eye_x >= -VOX_EYE_X_MAX && m->r.p.eye_x <= VOX_EYE_X_MAX,
		"render eye offset");
}

static void k_histreq(struct cur *c, struct vox_msg_histreq *m)
{
	c_u32(c, &m->request);
	c_voi(c, &m->voi);
	c_u8(c, &m->threshold);
	c_pad(c, 3);
}

#define FILTER_WIRE_ADD 0x1u   /* flags bit 0: add the result to the original */

/*
 * The wire's FILTER layout around struct vox_filter_params: op code =
 * op + 1; kernel edges, weight count and bias exist on the wire (v1), but
 * only a 3x3x3 conv kernel without bias maps to a filter.
 */
static void k_filter(struct cur *c, struct vox_msg_filter *m)
{
	struct vox_filter_params *p = &m->p;
	bool conv = p->op == VOX_FILTER_CONV;
	uint8_t op = (uint8_t)(p->op + 1), flags = p->add ? FILTER_WIRE_ADD : 0;
	uint8_t kx = conv ? 3 : 1, ky = kx, kz = kx;
	int32_t divisor = conv ? p->kernel.divisor : 0, bias = 0;
	uint16_t nweights = conv ? 27 : 0;

	if (c->writing)
		c_check(c, (unsigned)p->op < VOX_FILTER_COUNT, "filter op");
	c_u32(c, &m->request);
	c_u8(c, &op);
	c_u8(c, &flags);
	c_u8(c, &kx);
	c_u8(c, &ky);
	c_u8(c, &kz);
	c_pad(c, 3);
	c_voi(c, &m->voi);
	c_i32(c, &divisor);
	c_i32(c, &bias);
	c_u16(c, &nweights);
	c_pad(c, 2);
	c_check(c, op >= 1 && op <= VOX_FILTER_COUNT, "filter op");
	c_check(c, (flags & ~FILTER_WIRE_ADD) == 0, "filter flags");
	c_check(c, kx >= 1 && kx <= VOX_KERNEL_EDGE_MAX && ky >= 1 && ky <= VOX_KERNEL_EDGE_MAX &&
		   kz >= 1 && kz <= VOX_KERNEL_EDGE_MAX, "filter kernel size");
	if (!c_check(c, nweights == 0 || nweights == (unsigned)kx * ky * kz, "filter weight count"))
		return;
	conv = op == VOX_FILTER_CONV + 1;
	if (conv)
		c_check(c, kx == 3 && ky == 3 && kz == 3 && nweights == 27 && bias == 0,
			"filter conv kernel (3x3x3, bias 0)");
	for (unsigned i = 0; i < nweights; i++) {
		int16_t w = c->writing ? (int16_t)p->kernel.w[i] : 0;

		if (c->writing)
			c_check(c, p->kernel.w[i] >= INT16_MIN && p->kernel.w[i] <= INT16_MAX,
				"filter kernel weight (16 bits on the wire)");
		c_i16(c, &w);
		if (!c->writing && conv)
			p->kernel.w[i] = w;
	}
	if (!c->writing && !c->rc) {
		p->op = (enum vox_filter_op)(op - 1);
		p->add = flags & FILTER_WIRE_ADD;
		p->kernel.divisor = conv ? (divisor ? divisor : 1) : 0;
	}
}

static void k_grey(struct cur *c, struct vox_msg_grey *m)
{
	c_u32(c, &m->request);
	c_voi(c, &m->voi);
	c_array(c, m->table, sizeof(m->table));
}

static bool plane_bytes_ok(uint8_t b)
{
	return b == 1 || b == 2 || b == 4;
}

static void k_image(struct cur *c, struct vox_msg_image *m)
{
	c_u32(c, &m->request);
	c_u32(c, &m->w);
	c_u32(c, &m->h);
	c_u8(c, &m->mode);
	c_u8(c, &m->flags);
	c_u8(c, &m->nplanes);
	c_pad(c, 1);
	c_u32(c, &m->z0);
	c_u32(c, &m->z1);
	c_u32(c, &m->row0);
	c_u32(c, &m->nrows);
	c_check(c, edge_ok(m->w) && edge_ok(m->h), "image size");
	c_check(c, m->mode != VOX_MODE_ALPHA, "image mode (alpha renders locally)");
	c_check(c, m->z0 <= m->z1 && m->z1 <= VOX_DIM_MAX, "image slice range");
	c_check(c, m->row0 <= m->h && m->nrows <= m->h - m->row0, "image band");
	if (!c_check(c, m->nplanes <= VOX_PLANES_MAX, "image plane count"))
		return;
	for (unsigned i = 0; i < m->nplanes; i++) {
		c_u8(c, &m->planes[i].kind);
		c_u8(c, &m->planes[i].bytes);
		c_pad(c, 2);
		c_check(c, m->planes[i].kind != 0 && plane_bytes_ok(m->planes[i].bytes),
			"image plane");
	}
	for (unsigned i = 0; i < m->nplanes; i++)
		c_bytes(c, &m->planes[i].data, (uint64_t)m->w * m->nrows * m->planes[i].bytes);
}

static uint32_t le16(const uint8_t *p)
{
	return (uint32_t)p[0] | (uint32_t)p[1] << 8;
}

/*
 * merge.spans planes, written straight from the image rows the runs
 * select (@src holds w*h elements of @esize bytes: 1, or 4 for counts and
 * sums), @wire bytes per sample, little-endian, so nothing is copied
 * twice on the way out.
 */
static void c_gather(struct cur *c, const struct vox_msg_spans *m, const void *src,
		     unsigned esize, unsigned wire)
{
	uint64_t k = (uint64_t)m->npix * wire;
	uint8_t *o;
	size_t run = 0;

	if (!c_room(c, k))
		return;
	o = c->w + c->n;
	for (uint32_t r = 0; r < m->ny; r++) {
		size_t row = (size_t)(m->y0 + r) * m->w;

		for (uint32_t nr = le16(m->rowruns + 2 * (size_t)r); nr; nr--, run++) {
			uint32_t x0 = le16(m->runs + 4 * run), x1 = le16(m->runs + 4 * run + 2);
			size_t at = row + x0, n = x1 - x0;
			const uint32_t *v = (const uint32_t *)src + at;

			if (esize == 1 || wire == 4) {
				memcpy(o, (const uint8_t *)src + at * esize, n * esize);
			} else if (wire == 1) {
				for (size_t i = 0; i < n; i++)
					o[i] = (uint8_t)v[i];
			} else {
				for (size_t i = 0; i < n; i++) {
					o[2 * i] = (uint8_t)v[i];
					o[2 * i + 1] = (uint8_t)(v[i] >> 8);
				}
			}
			o += n * wire;
		}
	}
	c->n += (size_t)k;
}

/* One plane of merge.spans: gathered from @src when encoding from an image, else packed. */
static void c_plane(struct cur *c, const struct vox_msg_spans *m, const uint8_t **packed,
		    const void *src, unsigned esize, unsigned wire)
{
	if (c->writing && m->src)
		c_gather(c, m, src, esize, wire);
	else
		c_bytes(c, packed, (uint64_t)m->npix * wire);
}

/* The runs lie in their rows left to right, nruns of them, npix pixels. */
static bool spans_ok(const struct vox_msg_spans *m)
{
	uint64_t pix = 0, run = 0;

	for (uint32_t r = 0; r < m->ny; r++) {
		uint32_t n = le16(m->rowruns + 2 * (size_t)r), end = 0;

		if (n > m->nruns - run)
			return false;
		for (; n; n--, run++) {
			uint32_t x0 = le16(m->runs + 4 * run), x1 = le16(m->runs + 4 * run + 2);

			if (x0 < end || x0 >= x1 || x1 > m->w)
				return false;
			end = x1;
			pix += x1 - x0;
		}
	}
	return run == m->nruns && pix == m->npix;
}

static void k_spans(struct cur *c, struct vox_msg_spans *m)
{
	const struct vox_image *src = m->src;
	bool counts, sums;

	c_u32(c, &m->request);
	c_u32(c, &m->w);
	c_u32(c, &m->h);
	c_u8(c, &m->mode);
	c_u8(c, &m->flags);
	c_u8(c, &m->count_bytes);
	c_u8(c, &m->sum_bytes);
	c_u32(c, &m->z0);
	c_u32(c, &m->z1);
	c_u32(c, &m->row0);
	c_u32(c, &m->nrows);
	c_u32(c, &m->y0);
	c_u32(c, &m->ny);
	c_u32(c, &m->nruns);
	c_u32(c, &m->npix);
	counts = m->mode == VOX_MODE_INTEGRATE || m->mode == VOX_MODE_MEAN;
	sums = m->mode == VOX_MODE_MEAN;
	c_check(c, edge_ok(m->w) && edge_ok(m->h) && m->mode < VOX_MODE_COUNT &&
		m->mode != VOX_MODE_ALPHA, "spans image");
	c_check(c, m->z0 <= m->z1 && m->z1 <= VOX_DIM_MAX, "spans slice range");
	c_check(c, m->row0 <= m->h && m->nrows <= m->h - m->row0 && m->y0 >= m->row0 &&
		   m->y0 <= m->row0 + m->nrows && m->ny <= m->row0 + m->nrows - m->y0,
		"spans band");
	c_check(c, counts ? plane_bytes_ok(m->count_bytes) : m->count_bytes == 0, "count bytes");
	c_check(c, sums ? plane_bytes_ok(m->sum_bytes) : m->sum_bytes == 0, "sum bytes");
	if (!c_check(c, (uint64_t)m->npix <= (uint64_t)m->w * m->ny &&
			   (uint64_t)m->nruns <= (uint64_t)m->npix, "spans run count"))
		return;
	if (c->writing) {
		bool planes = counts ? m->count && (!sums || m->sum) : m->val != NULL;

		c_check(c, (m->rowruns || !m->ny) && (m->runs || !m->nruns), "spans run list");
		c_check(c, src ? src->w == m->w && src->h == m->h && (uint8_t)src->mode == m->mode
			       : planes || !m->npix, "spans planes");
	}
	c_bytes(c, &m->rowruns, 2 * (uint64_t)m->ny);
	c_bytes(c, &m->runs, 4 * (uint64_t)m->nruns);
	if (c->rc || !c_check(c, spans_ok(m), "spans runs"))
		return;
	if (!counts)
		c_plane(c, m, &m->val, src ? src->val : NULL, 1, 1);
	if (counts)
		c_plane(c, m, &m->count, src ? src->count : NULL, 4, m->count_bytes);
	if (sums)
		c_plane(c, m, &m->sum, src ? src->sum : NULL, 4, m->sum_bytes);
}

static void k_histogram(struct cur *c, struct vox_msg_histogram *m)
{
	uint32_t nbins = VOX_HIST_BINS;

	c_u32(c, &m->request);
	c_u32(c, &nbins);
	if (!c_check(c, nbins == VOX_HIST_BINS, "histogram bin count"))
		return;
	for (unsigned i = 0; i < VOX_HIST_BINS; i++)
		c_u64(c, &m->bins[i]);
}

static void k_done(struct cur *c, struct vox_msg_done *m)
{
	c_u32(c, &m->request);
	c_i32(c, &m->status);
	c_u32(c, &m->nodes);
	c_check(c, m->status <= 0, "done status");
}

/* LINES: @bpp bytes a pixel (1 grey, 3 RGB); w * nrows * 3 < 2^36 cannot wrap a u64. */
static void k_lines_of(struct cur *c, struct vox_msg_lines *m, unsigned bpp)
{
	c_u32(c, &m->request);
	c_u32(c, &m->w);
	c_u32(c, &m->h);
	c_u32(c, &m->row0);
	c_u32(c, &m->nrows);
	c_check(c, edge_ok(m->w) && edge_ok(m->h), "lines image size");
	if (c_check(c, m->row0 <= m->h && m->nrows <= m->h - m->row0, "lines band"))
		c_bytes(c, &m->data, (uint64_t)m->w * m->nrows * bpp);
}

static void k_lines(struct cur *c, struct vox_msg_lines *m)
{
	k_lines_of(c, m, 1);
}

static void k_byte(struct cur *c, struct vox_msg_byte *m)
{
	c_u8(c, &m->value);
}

static void k_box(struct cur *c, struct vox_msg_box *m)
{
	c_i32(c, &m->x);
	c_i32(c, &m->y);
	c_u32(c, &m->w);
	c_u32(c, &m->h);
	c_u8(c, &m->colour);
	c_pad(c, 3);
	c_check(c, m->w <= VOX_IMAGE_MAX && m->h <= VOX_IMAGE_MAX, "box size");
}

static void k_string(struct cur *c, struct vox_msg_string *m)
{
	const uint8_t *t = (const uint8_t *)m->text;

	c_i32(c, &m->x);
	c_i32(c, &m->y);
	c_u8(c, &m->bg);
	c_u8(c, &m->fg);
	c_u16(c, &m->len);
	if (c_check(c, m->len <= VOX_TEXT_MAX, "string length"))
		c_bytes(c, &t, m->len);
	m->text = (const char *)t;
}

static void k_line(struct cur *c, struct vox_msg_line *m)
{
	c_i32(c, &m->x0);
	c_i32(c, &m->y0);
	c_i32(c, &m->x1);
	c_i32(c, &m->y1);
	c_u8(c, &m->colour);
	c_pad(c, 3);
}

static void k_lut(struct cur *c, struct vox_msg_lut *m)
{
	c_u8(c, &m->lut);
	c_pad(c, 3);
	c_array(c, m->r, 256);
	c_array(c, m->g, 256);
	c_array(c, m->b, 256);
	c_check(c, m->lut < 4, "lut number");
}

static void k_text(struct cur *c, struct vox_msg_text *m)
{
	const uint8_t *t = (const uint8_t *)m->text;

	c_array(c, (uint8_t *)m->sender, sizeof(m->sender));
	c_u16(c, &m->len);
	if (c_check(c, m->len <= VOX_TEXT_MAX, "text length"))
		c_bytes(c, &t, m->len);
	m->text = (const char *)t;
}

static void k_lost(struct cur *c, struct vox_msg_lost *m)
{
	c_u16(c, &m->node);
	c_pad(c, 2);
	c_u32(c, &m->z0);
	c_u32(c, &m->z1);
	c_i32(c, &m->error);
	c_check(c, m->z0 <= m->z1 && m->z1 <= VOX_DIM_MAX, "lost slice range");
	c_check(c, m->error < 0, "lost error");
}

/*
 * The descriptor travels as 64 bytes, NUL-padded: the text, then zeros to
 * the end, so that a parsed message encodes to the same bytes.
 */
static void k_params(struct cur *c, struct vox_msg_params *m)
{
	uint8_t desc[VOX_PARAMS_DESC_MAX] = { 0 };
	size_t n = c->writing ? strnlen(m->desc, sizeof(m->desc)) : 0;
	bool unit = true, padded = true;

	for (int a = 0; a < 3; a++)
		c_i32(c, &m->angle_cdeg[a]);
	c_u8(c, &m->mode);
	c_u8(c, &m->threshold);
	c_u8(c, &m->lut);
	c_pad(c, 1);
	c_u32(c, &m->zcut);
	for (int a = 0; a < 3; a++)
		for (int k = 0; k < 3; k++) {
			c_i16(c, &m->axis[a][k]);
			unit = unit && m->axis[a][k] >= -VOX_PARAMS_UNIT &&
			       m->axis[a][k] <= VOX_PARAMS_UNIT;
		}
	c_pad(c, 2);
	if (c->writing && c_check(c, n <= VOX_PARAMS_DESC_MAX, "params descriptor length"))
		memcpy(desc, m->desc, n);
	c_array(c, desc, sizeof(desc));
	if (!c->writing) {
		n = strnlen((const char *)desc, sizeof(desc));
		for (size_t i = n; i < sizeof(desc); i++)
			padded = padded && desc[i] == 0;
		memcpy(m->desc, desc, n);
		m->desc[n] = '\0';
	}
	for (int a = 0; a < 3; a++)
		c_check(c, m->angle_cdeg[a] >= -VOX_PARAMS_ANGLE_MAX &&
			   m->angle_cdeg[a] <= VOX_PARAMS_ANGLE_MAX, "params angle");
	c_check(c, m->mode < VOX_MODE_COUNT, "params mode");
	c_check(c, m->lut < 4, "params lut number");
	c_check(c, m->zcut <= 2 * VOX_DIM_MAX, "params zcut");
	c_check(c, unit, "params axis (beyond unit length)");
	c_check(c, padded, "params descriptor (bytes after its NUL)");
}

/* ---- region growing (v2): pe.region, merge.region ---------------------- */

static void k_region(struct cur *c, struct vox_msg_region *m)
{
	uint8_t conn = (uint8_t)m->p.connectivity;

	c_u32(c, &m->request);
	c_u32(c, &m->round);
	for (int a = 0; a < 3; a++)
		c_u32(c, &m->p.seed[a]);
	c_u8(c, &m->p.lo);
	c_u8(c, &m->p.hi);
	c_u8(c, &conn);
	c_u8(c, &m->flags);
	c_voi(c, &m->p.voi);
	if (!c->writing)
		m->p.connectivity = conn;
	c_check(c, m->p.connectivity == 6 || m->p.connectivity == 26, "region connectivity");
	c_check(c, m->p.lo <= m->p.hi, "region range");
	c_check(c, !(m->flags & ~(VOX_REGION_MEASURE | VOX_REGION_LABELS)), "region flags");
	c_check(c, m->p.seed[0] < VOX_DIM_MAX && m->p.seed[1] < VOX_DIM_MAX &&
		   m->p.seed[2] < VOX_DIM_MAX, "region seed");
}

static void k_region_sums(struct cur *c, struct vox_msg_region_sums *m)
{
	struct vox_measure_sums *s = &m->s;
	bool box = true;

	c_u32(c, &m->request);
	c_u32(c, &m->nodes);
	c_u64(c, &m->added);
	c_u64(c, &s->voxels);
	for (int k = 0; k < 3; k++)
		c_u64(c, &s->cross[k]);
	c_u64(c, &s->faces);
	for (int a = 0; a < 3; a++)
		c_u64(c, &s->sum[a]);
	for (int a = 0; a < 3; a++)
		c_u32(c, &s->lo[a]);
	for (int a = 0; a < 3; a++)
		c_u32(c, &s->hi[a]);
	for (int a = 0; a < 3; a++)
		box = box && (!s->voxels || (s->lo[a] <= s->hi[a] && s->hi[a] < VOX_DIM_MAX));
	c_check(c, box, "region box");
}

struct msg_info {
	uint16_t type;
	uint8_t kind;
	const char *name;
};

static const struct msg_info msg_table[] = {
	{ VOX_MSG_HELLO, VOX_KIND_HELLO, "hello" },
	{ VOX_MSG_SETUP, VOX_KIND_SETUP, "setup" },
	{ VOX_MSG_PE_LOAD_SLICE, VOX_KIND_SLICE, "pe.load.slice" },
	{ VOX_MSG_PE_SEND_SLICE, VOX_KIND_REQUEST, "pe.send.slice" },
	{ VOX_MSG_PE_RELOAD_ORIG, VOX_KIND_REQUEST, "pe.reload.orig" },
	{ VOX_MSG_PE_RESULT_AS_ORIG, VOX_KIND_REQUEST, "pe.result.as.orig" },
	{ VOX_MSG_PE_RENDER, VOX_KIND_RENDER, "pe.render" },
	{ VOX_MSG_PE_HISTOGRAM, VOX_KIND_HISTREQ, "pe.histogram" },
	{ VOX_MSG_PE_FILTER, VOX_KIND_FILTER, "pe.filter" },
	{ VOX_MSG_PE_GREY_TRANSFORM, VOX_KIND_GREY, "pe.grey.transform" },
	{ VOX_MSG_PE_RENDER_METHOD, VOX_KIND_RENDER_METHOD, "pe.render.method" },
	{ VOX_MSG_PE_RENDER_EYE, VOX_KIND_RENDER_EYE, "pe.render.eye" },
	{ VOX_MSG_MERGE_IMAGE, VOX_KIND_IMAGE, "merge.image" },
	{ VOX_MSG_MERGE_HISTOGRAM, VOX_KIND_HISTOGRAM, "merge.histogram" },
	{ VOX_MSG_MERGE_DONE, VOX_KIND_DONE, "merge.done" },
	{ VOX_MSG_MERGE_LOST, VOX_KIND_LOST, "merge.lost" },
	{ VOX_MSG_MERGE_SPANS, VOX_KIND_SPANS, "merge.spans" },
	/* region growing (v2) */
	{ VOX_MSG_PE_REGION, VOX_KIND_REGION, "pe.region" },
	{ VOX_MSG_MERGE_REGION, VOX_KIND_REGION_SUMS, "merge.region" },
	{ VOX_MSG_TFG_LOAD_SLICE, VOX_KIND_SLICE, "tfg.load.slice" },
	{ VOX_MSG_TFG_SEND_SLICE, VOX_KIND_REQUEST, "tfg.send.slice" },
	{ VOX_MSG_TFG_SEND_IMAGE, VOX_KIND_REQUEST, "tfg.send.image" },
	{ VOX_MSG_TFG_LOAD_IMAGE, VOX_KIND_LINES, "tfg.load.image" },
	{ VOX_MSG_TFG_LOAD_IMAGE_RGB, VOX_KIND_LINES_RGB, "tfg.load.image.rgb" },
	{ VOX_MSG_TFG_MEM_PRESET, VOX_KIND_BYTE, "tfg.mem.preset" },
	{ VOX_MSG_TFG_LOAD_HISTOGRAM, VOX_KIND_HISTOGRAM, "tfg.load.histogram" },
	{ VOX_MSG_TFG_SLICE_BORDER, VOX_KIND_BOX, "tfg.slice.border" },
	{ VOX_MSG_TFG_LOAD_STRING, VOX_KIND_STRING, "tfg.load.string" },
	{ VOX_MSG_TFG_LOGO, VOX_KIND_REQUEST, "tfg.logo" },
	{ VOX_MSG_TFG_DRAW_LINE, VOX_KIND_LINE, "tfg.draw.line" },
	{ VOX_MSG_TFG_GREY_REF_BAR, VOX_KIND_BOX, "tfg.grey.ref.bar" },
	{ VOX_MSG_TFG_TEST_PATTERN, VOX_KIND_REQUEST, "tfg.test.pattern" },
	{ VOX_MSG_TFG_CONTINUOUS_GRAB, VOX_KIND_REQUEST, "tfg.continuous.grab" },
	{ VOX_MSG_TFG_SNAPSHOT_GRAB, VOX_KIND_REQUEST, "tfg.snapshot.grab" },
	{ VOX_MSG_TFG_SELECT_LUT, VOX_KIND_BYTE, "tfg.select.lut" },
	{ VOX_MSG_TFG_LOAD_LUT, VOX_KIND_LUT, "tfg.load.lut" },
	{ VOX_MSG_TFG_LOAD_PARAMS, VOX_KIND_PARAMS, "tfg.load.params" },
	{ VOX_MSG_TFG_STOP_GRAB, VOX_KIND_REQUEST, "tfg.stop.grab" },
	{ VOX_MSG_TFG_STAGE_MOVE, VOX_KIND_REQUEST, "tfg.stage.move" },
	{ VOX_MSG_TFG_STAGE_HOME, VOX_KIND_REQUEST, "tfg.stage.home" },
	{ VOX_MSG_MESSAGE, VOX_KIND_TEXT, "message" },
	{ VOX_MSG_DATA_SLICE, VOX_KIND_SLICE, "data.slice" },
	{ VOX_MSG_DATA_IMAGE, VOX_KIND_LINES, "data.image" },
	{ VOX_MSG_QUIT, VOX_KIND_REQUEST, "quit" },
};

#define MSG_COUNT (sizeof(msg_table) / sizeof(msg_table[0]))

static const struct msg_info *msg_info(uint16_t type)
{
	for (size_t i = 0; i < MSG_COUNT; i++)
		if (msg_table[i].type == type)
			return &msg_table[i];
	return NULL;
}

int vox_msg_kind(uint16_t type)
{
	const struct msg_info *mi = msg_info(type);

	return mi ? mi->kind : -ENOMSG;
}

const char *vox_msg_name(uint16_t type)
{
	const struct msg_info *mi = msg_info(type);

	return mi ? mi->name : NULL;
}

int vox_msg_lookup(const char *name)
{
	for (size_t i = 0; i < MSG_COUNT; i++)
		if (strcmp(msg_table[i].name, name) == 0)
			return msg_table[i].type;
	return -ENOMSG;
}

size_t vox_msg_types(uint16_t *types, size_t cap)
{
	for (size_t i = 0; i < MSG_COUNT && i < cap; i++)
		types[i] = msg_table[i].type;
	return MSG_COUNT;
}

/* Walk @m's fields with @c; the union member follows from the kind. */
static int msg_walk(struct cur *c, int kind, struct vox_msg *m)
{
	switch (kind) {
	case VOX_KIND_HELLO: k_hello(c, &m->u.hello); break;
	case VOX_KIND_SETUP: k_setup(c, &m->u.setup); break;
	case VOX_KIND_REQUEST: k_request(c, &m->u.request); break;
	case VOX_KIND_SLICE: k_slice(c, &m->u.slice); break;
	case VOX_KIND_RENDER: k_render(c, &m->u.render); break;
	case VOX_KIND_HISTREQ: k_histreq(c, &m->u.histreq); break;
	case VOX_KIND_FILTER: k_filter(c, &m->u.filter); break;
	case VOX_KIND_GREY: k_grey(c, &m->u.grey); break;
	case VOX_KIND_IMAGE: k_image(c, &m->u.image); break;
	case VOX_KIND_HISTOGRAM: k_histogram(c, &m->u.histogram); break;
	case VOX_KIND_DONE: k_done(c, &m->u.done); break;
	case VOX_KIND_LINES: k_lines(c, &m->u.lines); break;
	case VOX_KIND_LINES_RGB: k_lines_of(c, &m->u.lines, 3); break;
	case VOX_KIND_BYTE: k_byte(c, &m->u.byte); break;
	case VOX_KIND_BOX: k_box(c, &m->u.box); break;
	case VOX_KIND_STRING: k_string(c, &m->u.string); break;
	case VOX_KIND_LINE: k_line(c, &m->u.line); break;
	case VOX_KIND_LUT: k_lut(c, &m->u.lut); break;
	case VOX_KIND_TEXT: k_text(c, &m->u.text); break;
	case VOX_KIND_LOST: k_lost(c, &m->u.lost); break;
	case VOX_KIND_PARAMS: k_params(c, &m->u.params); break;
	case VOX_KIND_SPANS: k_spans(c, &m->u.spans); break;
	case VOX_KIND_RENDER_METHOD: k_render_method(c, &m->u.render_method); break;
	case VOX_KIND_RENDER_EYE: k_render_eye(c, &m->u.render_method); break;
	case VOX_KIND_REGION: k_region(c, &m->u.region); break;
	case VOX_KIND_REGION_SUMS: k_region_sums(c, &m->u.region_sums); break;
	default: return -ENOMSG;
	}
	return c->rc;
}

static long msg_write(const struct vox_msg *m, uint8_t *out, size_t cap)
{
	/* the codec takes a mutable struct; encoding must not touch the caller's */
	struct vox_msg copy = *m;
	struct cur c = { .writing = true, .w = out, .cap = cap };
	int kind = vox_msg_kind(m->type);
	int rc;

	if (kind < 0)
		return -EINVAL;
	rc = msg_walk(&c, kind, &copy);
	return rc ? rc : (long)c.n;
}

size_t vox_msg_size(const struct vox_msg *m)
{
	long n = msg_write(m, NULL, 0);

	if (n < 0) {
		errno = EINVAL;
		return 0;
	}
	return (size_t)n;
}

long vox_msg_encode(const struct vox_msg *m, uint8_t *out, size_t cap)
{
	if (!out)
		return -EINVAL;
	return msg_write(m, out, cap);
}

int vox_msg_parse(uint16_t type, const uint8_t *p, size_t len, struct vox_msg *m,
		  struct vox_err *err)
{
	struct cur c = { .writing = false, .r = p, .cap = len, .err = err };
	int kind = vox_msg_kind(type);
	int rc;

	if (kind < 0)
		return vox_err_set(err, -ENOMSG, "unknown message type 0x%04x", type);
	memset(m, 0, sizeof(*m));
	m->type = type;
	rc = msg_walk(&c, kind, m);
	if (rc)
		return rc;
	if (c.n != len)
		return vox_err_set(err, -EBADMSG, "%s: %zu bytes, expected %zu",
				   vox_msg_name(type), len, c.n);
	return 0;
}

long vox_msg_render_encode(uint32_t request, const struct vox_render_params *p, uint8_t *out,
			   size_t cap)
{
	struct vox_msg m = { .type = VOX_MSG_PE_RENDER };

	m.u.render.request = request;
	m.u.render.p = *p;
	return vox_msg_encode(&m, out, cap);
}

int vox_msg_render_parse(const uint8_t *p, size_t len, uint32_t *request,
			 struct vox_render_params *out, struct vox_err *err)
{
	struct vox_msg m;
	int rc = vox_msg_parse(VOX_MSG_PE_RENDER, p, len, &m, err);

	if (rc)
		return rc;
	*request = m.u.render.request;
	*out = m.u.render.p;
	return 0;
}

int vox_msg_image_from(struct vox_msg *m, uint32_t request, const struct vox_image *img,
		       const struct vox_view *view, uint32_t row0, uint32_t nrows)
{
	struct vox_msg_image *im = &m->u.image;
	size_t off = (size_t)row0 * img->w;

	if (row0 > img->h || nrows > img->h - row0)
		return -EINVAL;
	memset(m, 0, sizeof(*m));
	m->type = VOX_MSG_MERGE_IMAGE;
	im->request = request;
	im->w = img->w;
	im->h = img->h;
	im->mode = (uint8_t)img->mode;
	im->flags = view && vox_view_forward(view, 2) ? VOX_IMAGE_NEAR_HIGH : 0;
	im->z0 = img->z0;
	im->z1 = img->z1;
	im->row0 = row0;
	im->nrows = nrows;
	im->planes[im->nplanes++] = (struct vox_msg_plane){ VOX_PLANE_MASK, 1, img->mask + off };
	if (img->count)
		im->planes[im->nplanes++] = (struct vox_msg_plane){
			VOX_PLANE_COUNT, 4, (const uint8_t *)(img->count + off) };
	if (img->sum)
		im->planes[im->nplanes++] = (struct vox_msg_plane){
			VOX_PLANE_SUM, 4, (const uint8_t *)(img->sum + off) };
	if (img->val)
		im->planes[im->nplanes++] = (struct vox_msg_plane){ VOX_PLANE_VALUE, 1,
								     img->val + off };
	return 0;
}

/*
 * The count plane is little-endian on the wire; vox_msg_image_from points
 * at the host's uint32_t array.  Every target we build for (x86_64,
 * aarch64) is little-endian, which this asserts at compile time.
 */
_Static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "count planes assume little-endian");

static const struct vox_msg_plane *image_plane(const struct vox_msg_image *m, uint8_t kind)
{
	for (unsigned i = 0; i < m->nplanes; i++)
		if (m->planes[i].kind == kind)
			return &m->planes[i];
	return NULL;
}

int vox_msg_image_apply(const struct vox_msg_image *m, struct vox_image *img,
			struct vox_err *err)
{
	const struct vox_msg_plane *mask = image_plane(m, VOX_PLANE_MASK);
	const struct vox_msg_plane *val = image_plane(m, VOX_PLANE_VALUE);
	const struct vox_msg_plane *cnt = image_plane(m, VOX_PLANE_COUNT);
	const struct vox_msg_plane *sum = image_plane(m, VOX_PLANE_SUM);
	size_t off = (size_t)m->row0 * m->w, n = (size_t)m->nrows * m->w;

	if (m->w != img->w || m->h != img->h || m->mode != (uint8_t)img->mode)
		return vox_err_set(err, -EBADMSG, "merge.image %ux%u mode %u does not fit %ux%u mode %u",
				   m->w, m->h, m->mode, img->w, img->h, (unsigned)img->mode);
	if (!mask || mask->bytes != 1)
		return vox_err_set(err, -EBADMSG, "merge.image without a mask plane");
	if (img->count && (!cnt || cnt->bytes != 4))
		return vox_err_set(err, -EBADMSG, "merge.image without a 32-bit count plane");
	if (img->sum && (!sum || sum->bytes != 4))
		return vox_err_set(err, -EBADMSG, "merge.image without a 32-bit sum plane");
	if (img->val && (!val || val->bytes != 1))
		return vox_err_set(err, -EBADMSG, "merge.image without a value plane");
	memcpy(img->mask + off, mask->data, n);
	if (img->count)
		memcpy(img->count + off, cnt->data, n * 4);
	if (img->sum)
		memcpy(img->sum + off, sum->data, n * 4);
	if (img->val)
		memcpy(img->val + off, val->data, n);
	img->z0 = m->z0;
	img->z1 = m->z1;
	return 0;
}

/* Bytes a sample of the band's largest value @max needs. */
static uint8_t spans_width(uint32_t max)
{
	return max <= 0xffu ? 1 : max <= 0xffffu ? 2 : 4;
}

/* Largest of @v over the pixels the runs select. */
static uint32_t spans_max(const struct vox_msg_spans *m, const uint32_t *v)
{
	uint32_t max = 0;
	size_t run = 0;

	for (uint32_t r = 0; r < m->ny; r++) {
		size_t row = (size_t)(m->y0 + r) * m->w;

		for (uint32_t nr = le16(m->rowruns + 2 * (size_t)r); nr; nr--, run++)
			for (uint32_t x = le16(m->runs + 4 * run); x < le16(m->runs + 4 * run + 2); x++)
				max = v[row + x] > max ? v[row + x] : max;
	}
	return max;
}

size_t vox_msg_spans_room(uint32_t w, uint32_t nrows)
{
	return 2 * (size_t)nrows + 4 * (size_t)nrows * ((w + 1) / 2);
}

int vox_msg_spans_from(struct vox_msg *m, uint32_t request, const struct vox_image *img,
		       const struct vox_view *view, uint32_t row0, uint32_t nrows,
		       uint8_t *lists)
{
	struct vox_msg_spans *sp = &m->u.spans;
	uint8_t *rowruns = lists, *runs = lists + 2 * (size_t)nrows;
	uint32_t first = nrows, last = 0;

	if (row0 > img->h || nrows > img->h - row0 || img->w > 0xffffu)
		return -EINVAL;
	memset(m, 0, sizeof(*m));
	m->type = VOX_MSG_MERGE_SPANS;
	*sp = (struct vox_msg_spans){ .request = request, .w = img->w, .h = img->h,
				      .mode = (uint8_t)img->mode, .z0 = img->z0, .z1 = img->z1,
				      .row0 = row0, .nrows = nrows, .src = img, .runs = runs };
	sp->flags = view && vox_view_forward(view, 2) ? VOX_IMAGE_NEAR_HIGH : 0;
	for (uint32_t r = 0; r < nrows; r++) {
		uint32_t n = vox_image_row_runs(img, row0 + r, runs + 4 * (size_t)sp->nruns,
						&sp->npix);

		rowruns[2 * r] = (uint8_t)n;
		rowruns[2 * r + 1] = (uint8_t)(n >> 8);
		sp->nruns += n;
		if (n) {
			first = first < r ? first : r;
			last = r + 1;
		}
	}
	sp->y0 = row0 + (first < nrows ? first : 0);
	sp->ny = first < nrows ? last - first : 0;
	sp->rowruns = rowruns + 2 * (size_t)(first < nrows ? first : 0);
	if (img->count)
		sp->count_bytes = spans_width(spans_max(sp, img->count));
	if (img->sum)
		sp->sum_bytes = spans_width(spans_max(sp, img->sum));
	return 0;
}

void vox_msg_spans_patch(const struct vox_msg_spans *m, struct vox_image_patch *p)
{
	*p = (struct vox_image_patch){
		.w = m->w, .h = m->h, .mode = (enum vox_mode)m->mode, .z0 = m->z0, .z1 = m->z1,
		.row0 = m->row0, .nrows = m->nrows, .y0 = m->y0, .ny = m->ny, .nruns = m->nruns,
		.npix = m->npix, .rowruns = m->rowruns, .runs = m->runs, .val = m->val,
		.count = m->count, .sum = m->sum, .count_bytes = m->count_bytes,
		.sum_bytes = m->sum_bytes,
	};
}

static int fmt_text(char *buf, size_t len, const char *what, const char *t, unsigned n)
{
	return snprintf(buf, len, "%s\"%.*s\"", what, (int)n, t);
}

bool vox_msg_reply_request(const struct vox_msg *m, uint32_t *request)
{
	switch (m->type) {
	case VOX_MSG_MERGE_IMAGE:
		*request = m->u.image.request;
		return true;
	case VOX_MSG_MERGE_SPANS:
		*request = m->u.spans.request;
		return true;
	case VOX_MSG_MERGE_HISTOGRAM:
		*request = m->u.histogram.request;
		return true;
	case VOX_MSG_MERGE_DONE:
		*request = m->u.done.request;
		return true;
	case VOX_MSG_DATA_SLICE:
		*request = m->u.slice.request;
		return true;
	case VOX_MSG_MERGE_REGION:
		*request = m->u.region_sums.request;
		return true;
	default:
		return false;
	}
}

/* vox_msg_format's fields for the small display and report layouts; 0 for others. */
static int fmt_small(const struct vox_msg *m, char *b, size_t l)
{
	switch (vox_msg_kind(m->type)) {
	case VOX_KIND_BYTE:
		return snprintf(b, l, " value=%u", m->u.byte.value);
	case VOX_KIND_BOX:
		return snprintf(b, l, " at=%d,%d size=%ux%u colour=%u", m->u.box.x, m->u.box.y,
				m->u.box.w, m->u.box.h, m->u.box.colour);
	case VOX_KIND_STRING:
		return fmt_text(b, l, " text=", m->u.string.text, m->u.string.len);
	case VOX_KIND_LINE:
		return snprintf(b, l, " from=%d,%d to=%d,%d colour=%u", m->u.line.x0,
				m->u.line.y0, m->u.line.x1, m->u.line.y1, m->u.line.colour);
	case VOX_KIND_LUT:
		return snprintf(b, l, " lut=%u", m->u.lut.lut);
	case VOX_KIND_TEXT:
		return snprintf(b, l, " from=%.8s text=\"%.*s\"", m->u.text.sender,
				(int)m->u.text.len, m->u.text.text);
	case VOX_KIND_LOST:
		return snprintf(b, l, " node=%u z=[%u,%u) error=%d", m->u.lost.node,
				m->u.lost.z0, m->u.lost.z1, m->u.lost.error);
	case VOX_KIND_REGION: {
		const struct vox_msg_region *r = &m->u.region;
		return snprintf(b, l, " request=%u round=%u seed=%u,%u,%u range=%u:%u connect=%u "
				"flags=0x%x", r->request, r->round, r->p.seed[0], r->p.seed[1],
				r->p.seed[2], r->p.lo, r->p.hi, r->p.connectivity, r->flags);
	}
	case VOX_KIND_REGION_SUMS:
		return snprintf(b, l, " request=%u nodes=%u added=%llu voxels=%llu",
				m->u.region_sums.request, m->u.region_sums.nodes,
				(unsigned long long)m->u.region_sums.added,
				(unsigned long long)m->u.region_sums.s.voxels);
	case VOX_KIND_PARAMS: {
		const struct vox_msg_params *p = &m->u.params;
		const char *mode = vox_mode_name((enum vox_mode)p->mode);
		return snprintf(b, l, " rot=%d,%d,%d cdeg mode=%s threshold=%u lut=%u zcut=%u desc=\"%s\"",
				p->angle_cdeg[0], p->angle_cdeg[1], p->angle_cdeg[2],
				mode ? mode : "?", p->threshold, p->lut, p->zcut, p->desc);
	}
	default:
		return 0;
	}
}

int vox_msg_format(const struct vox_msg *m, char *buf, size_t len)
{
	const char *name = vox_msg_name(m->type);
	int n = snprintf(buf, len, "%s", name ? name : "?");
	size_t at = n > 0 && (size_t)n < len ? (size_t)n : len ? len - 1 : 0;
	char *b = buf + at;
	size_t l = len - at;

	switch (vox_msg_kind(m->type)) {
	case VOX_KIND_HELLO: {
		const struct vox_msg_hello *h = &m->u.hello;
		return n + snprintf(b, l, " version=%u node=%u role=%u max_payload=%u features=0x%x",
				    h->version, h->node, h->role, h->max_payload, h->features);
	}
	case VOX_KIND_SETUP: {
		const struct vox_msg_setup *s = &m->u.setup;
		return n + snprintf(b, l, " request=%u volume=%ux%ux%u topology=%s nodes=%u",
				    s->request, s->dx, s->dy, s->dz,
				    s->topology == VOX_TOPO_TREE ? "tree" : "pipeline", s->count);
	}
	case VOX_KIND_REQUEST:
		return n + snprintf(b, l, " request=%u arg=%u", m->u.request.request,
				    m->u.request.arg);
	case VOX_KIND_SLICE:
		return n + snprintf(b, l, " request=%u z=%u %ux%u", m->u.slice.request,
				    m->u.slice.z, m->u.slice.dx, m->u.slice.dy);
	case VOX_KIND_RENDER: {
		const struct vox_render_params *p = &m->u.render.p;
		const char *mode = vox_mode_name(p->mode);
		return n + snprintf(b, l, " request=%u mode=%s image=%ux%u threshold=%u zcut=%u",
				    m->u.render.request, mode ? mode : "?", p->view.w, p->view.h,
				    p->threshold, p->zcut);
	}
	case VOX_KIND_RENDER_METHOD:
	case VOX_KIND_RENDER_EYE: {
		const struct vox_msg_render_method *rm = &m->u.render_method;
		const char *mode = vox_mode_name(rm->r.p.mode), *how = vox_method_name(rm->how.method);
		return n + snprintf(b, l, " request=%u mode=%s method=%s rate=%u image=%ux%u "
				    "threshold=%u zcut=%u rot=(%g,%g,%g)", rm->r.request,
				    mode ? mode : "?", how ? how : "?", rm->how.rate, rm->r.p.view.w,
				    rm->r.p.view.h, rm->r.p.threshold, rm->r.p.zcut, rm->how.rot[0],
				    rm->how.rot[1], rm->how.rot[2]);
	}
	case VOX_KIND_HISTREQ:
		return n + snprintf(b, l, " request=%u threshold=%u", m->u.histreq.request,
				    m->u.histreq.threshold);
	case VOX_KIND_FILTER: {
		const char *op = vox_filter_name(m->u.filter.p.op);
		return n + snprintf(b, l, " request=%u op=%s add=%d", m->u.filter.request,
				    op ? op : "?", m->u.filter.p.add);
	}
	case VOX_KIND_GREY:
		return n + snprintf(b, l, " request=%u", m->u.grey.request);
	case VOX_KIND_IMAGE: {
		const struct vox_msg_image *im = &m->u.image;
		return n + snprintf(b, l, " request=%u %ux%u mode=%u z=[%u,%u) rows=[%u,%u) planes=%u",
				    im->request, im->w, im->h, im->mode, im->z0, im->z1, im->row0,
				    im->row0 + im->nrows, im->nplanes);
	}
	case VOX_KIND_SPANS: {
		const struct vox_msg_spans *sp = &m->u.spans;
		return n + snprintf(b, l, " request=%u %ux%u mode=%u z=[%u,%u) rows=[%u,%u) "
				    "runs=[%u,%u) %u of %u pixels count=%u sum=%u", sp->request,
				    sp->w, sp->h, sp->mode, sp->z0, sp->z1, sp->row0,
				    sp->row0 + sp->nrows, sp->y0, sp->y0 + sp->ny, sp->nruns, sp->npix,
				    sp->count_bytes, sp->sum_bytes);
	}
	case VOX_KIND_HISTOGRAM: {
		uint64_t total = 0;
		for (unsigned i = 0; i < VOX_HIST_BINS; i++)
			total += m->u.histogram.bins[i];
		return n + snprintf(b, l, " request=%u total=%llu", m->u.histogram.request,
				    (unsigned long long)total);
	}
	case VOX_KIND_DONE:
		return n + snprintf(b, l, " request=%u status=%d nodes=%u", m->u.done.request,
				    m->u.done.status, m->u.done.nodes);
	case VOX_KIND_LINES:
	case VOX_KIND_LINES_RGB:
		return n + snprintf(b, l, " request=%u %ux%u rows=[%u,%u)", m->u.lines.request,
				    m->u.lines.w, m->u.lines.h, m->u.lines.row0,
				    m->u.lines.row0 + m->u.lines.nrows);
	default:
		return n + fmt_small(m, b, l);
	}
}
