/*
 * filter.c - the 3x3x3 filters' hot loops (definitions: docs/filters.md).
 *
 * Rows.  Every filter works one output row (fixed y, z) at a time on the
 * nine source rows of its neighbourhood (y-1..y+1 by z-1..z+1, clamped at
 * the volume boundary), each copied into a padded row with the first and
 * last voxel replicated: pad[r][x + 1] is source voxel x, pad[r][0] and
 * pad[r][dx + 1] the replicated edges, r = 3 (k + 1) + (j + 1) for z offset
 * k and y offset j (-1..1).  The x neighbours of output x are then pad[r][x], pad[r][x + 1], pad[r][x + 2],
 * so no inner loop tests a boundary.  Rows are padded to a multiple of
 * LANES bytes and the row-wide operations run in fixed LANES-byte blocks,
 * which the compiler turns into vector instructions (min/max, adds) at -O2.
 *
 * Separable work.  Mean, minimum, maximum and the Sobel derivatives first
 * reduce the nine rows to one "column" value per padded x (the sum, min,
 * max or smoothed difference of the 3x3 (y, z) column at that x) and then
 * combine three neighbouring columns; each column serves three outputs.
 * Convolution adds weight times shifted row, row-wide, in 32 bits when the
 * kernel's weights bound every sum well inside that (else per voxel in 64).
 *
 * Median.  The median of 27 is their 14th smallest.  Per output row:
 *  1. Sort each 3x3 (y, z) column: a sorting network applied row-wide to
 *     the nine padded rows sorts all dx + 2 columns at once.  Column x is
 *     shared by outputs x-1, x and x+1.
 *  2. For output x, merge columns x and x+1 (two sorted lists of 9) with an
 *     odd-even merging network, keeping only ranks 5..14 of the 18: the
 *     comparators no kept rank depends on are pruned.
 *  3. With A = column x-1 (sorted, A_1..A_9) and M = that merge
 *     (M_1..M_18), the 14th smallest of A and M together is
 *         min over a = 0..9 of max(A_a, M_(14-a)),   A_0 = -infinity,
 *     because the 14 smallest consist of a prefix of A and a prefix of M,
 *     the split that takes exactly them gives the 14th, and every other
 *     split takes the maximum of some 14 values, which is no smaller.
 * All three steps are branch-free min/max over whole rows.  The networks
 * (Batcher's odd-even merge, for any list lengths, and the merge sort built
 * from it: 26 and 28 comparators after pruning) are generated per call;
 * both were checked exhaustively on 0/1 inputs (the 0-1 principle) when
 * written, and tests/node/test_filter.c checks the median against sorting
 * all 27 on random and few-level volumes.
 */
#include "filter.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "common/alloc.h"

#define LANES 32u

/* ---- comparator networks ------------------------------------------------ */

/*
 * A network over up to NET_WIRES wires; comparator (lo, hi) leaves the
 * smaller value on wire lo and the larger on wire hi.
 */
#define NET_WIRES 27
#define NET_MAX 128

struct net {
	uint8_t lo[NET_MAX], hi[NET_MAX];
	int n;
};

static void net_add(struct net *net, int lo, int hi)
{
	if (net->n == NET_MAX)
		return; /* not reached: the median's networks need about 60 */
	net->lo[net->n] = (uint8_t)lo;
	net->hi[net->n] = (uint8_t)hi;
	net->n++;
}

/*
 * Batcher's odd-even merge of the sorted wire lists a (na) and b (nb):
 * merge the even-indexed and the odd-indexed elements separately, then one
 * rank of comparators between them.  @out receives the na + nb wires in
 * rank order.
 */
static void net_merge(struct net *net, const int *a, int na, const int *b, int nb, int *out)
{
	int ae[NET_WIRES] = { 0 }, ao[NET_WIRES] = { 0 }, be[NET_WIRES] = { 0 };
	int bo[NET_WIRES] = { 0 }, v[NET_WIRES] = { 0 }, w[NET_WIRES] = { 0 };
	int nae = 0, nao = 0, nbe = 0, nbo = 0, nv, nw, k = 0;

	if (na == 0 || nb == 0) {
		memcpy(out, na ? a : b, (size_t)(na + nb) * sizeof(*out));
		return;
	}
	if (na == 1 && nb == 1) {
		net_add(net, a[0], b[0]);
		out[0] = a[0];
		out[1] = b[0];
		return;
	}
	for (int i = 0; i < na; i++) {
		if (i % 2)
			ao[nao++] = a[i];
		else
			ae[nae++] = a[i];
	}
	for (int i = 0; i < nb; i++) {
		if (i % 2)
			bo[nbo++] = b[i];
		else
			be[nbe++] = b[i];
	}
	net_merge(net, ae, nae, be, nbe, v);
	net_merge(net, ao, nao, bo, nbo, w);
	nv = nae + nbe;
	nw = nao + nbo;
	/* v has nw, nw + 1 or nw + 2 entries: v0, then (w_i, v_i+1) pairs, then what is left */
	out[k++] = v[0];
	for (int i = 0; i < nw; i++) {
		if (i + 1 < nv) {
			net_add(net, w[i], v[i + 1]);
			out[k++] = w[i];
			out[k++] = v[i + 1];
		} else {
			out[k++] = w[i];
		}
	}
	for (int i = nw + 1; i < nv; i++)
		out[k++] = v[i];
}

/* Merge sort of wires @in (n of them) by odd-even merges; @out gets them in rank order. */
static void net_sort(struct net *net, const int *in, int n, int *out)
{
	int a[NET_WIRES] = { 0 }, b[NET_WIRES] = { 0 };
	int h = n / 2;

	if (n <= 1) {
		memcpy(out, in, (size_t)n * sizeof(*out));
		return;
	}
	net_sort(net, in, h, a);
	net_sort(net, in + h, n - h, b);
	net_merge(net, a, h, b, n - h, out);
}

/* Drop the comparators that no wire in @need (a bit set over wires) depends on. */
static void net_prune(struct net *net, uint32_t need)
{
	int k = 0;

	for (int i = net->n - 1; i >= 0; i--) {
		uint32_t m = (1u << net->lo[i]) | (1u << net->hi[i]);

		if (need & m)
			need |= m;
		else
			net->lo[i] = net->hi[i] = 0xff;
	}
	for (int i = 0; i < net->n; i++)
		if (net->lo[i] != 0xff) {
			net->lo[k] = net->lo[i];
			net->hi[k] = net->hi[i];
			k++;
		}
	net->n = k;
}

/*
 * The median's two networks: @sort9 sorts wires 0..8 (col_rank[i] = wire
 * of rank i); @merge merges wires 9..17 with 18..26 (both already in rank
 * order), pruned to ranks 4..13 (0-based; m_rank[r] = wire of rank r).
 */
struct median_nets {
	struct net sort9, merge;
	int col_rank[9], m_rank[18];
};

static void median_nets_build(struct median_nets *mn)
{
	int in[9], a[9], b[9];
	uint32_t need = 0;

	memset(mn, 0, sizeof(*mn));
	for (int i = 0; i < 9; i++) {
		in[i] = i;
		a[i] = 9 + i;
		b[i] = 18 + i;
	}
	net_sort(&mn->sort9, in, 9, mn->col_rank);
	net_merge(&mn->merge, a, 9, b, 9, mn->m_rank);
	for (int r = 4; r <= 13; r++)
		need |= 1u << mn->m_rank[r];
	net_prune(&mn->merge, need);
}

/* ---- row-wide operations ------------------------------------------------ */

/*
 * Row-wide operations go block by block through local copies: the compiler
 * then sees LANES independent lanes (no aliasing between rows to prove) and
 * emits vector min/max for them.
 */
struct block {
	uint8_t v[LANES];
};

/* Compare-exchange rows @a and @b position by position over @len (a multiple of LANES). */
static void row_minmax(uint8_t *a, uint8_t *b, uint32_t len)
{
	for (uint32_t p = 0; p < len; p += LANES) {
		struct block x, y, lo, hi;

		memcpy(&x, a + p, LANES);
		memcpy(&y, b + p, LANES);
		for (uint32_t k = 0; k < LANES; k++) {
			lo.v[k] = x.v[k] < y.v[k] ? x.v[k] : y.v[k];
			hi.v[k] = x.v[k] < y.v[k] ? y.v[k] : x.v[k];
		}
		memcpy(a + p, &lo, LANES);
		memcpy(b + p, &hi, LANES);
	}
}

static void net_run(const struct net *net, uint8_t *const *wire, uint32_t len)
{
	for (int i = 0; i < net->n; i++)
		row_minmax(wire[net->lo[i]], wire[net->hi[i]], len);
}

/* acc = min(acc, max(a, m)) */
static void row_min_of_max(uint8_t *acc, const uint8_t *a, const uint8_t *m, uint32_t len)
{
	for (uint32_t p = 0; p < len; p += LANES) {
		struct block c, x, y;

		memcpy(&c, acc + p, LANES);
		memcpy(&x, a + p, LANES);
		memcpy(&y, m + p, LANES);
		for (uint32_t k = 0; k < LANES; k++) {
			uint8_t hi = x.v[k] > y.v[k] ? x.v[k] : y.v[k];

			c.v[k] = c.v[k] < hi ? c.v[k] : hi;
		}
		memcpy(acc + p, &c, LANES);
	}
}

/* acc = min(acc, b) or max(acc, b) */
static void row_extreme(uint8_t *acc, const uint8_t *b, uint32_t len, bool want_max)
{
	for (uint32_t p = 0; p < len; p += LANES) {
		struct block c, x;

		memcpy(&c, acc + p, LANES);
		memcpy(&x, b + p, LANES);
		if (want_max)
			for (uint32_t k = 0; k < LANES; k++)
				c.v[k] = c.v[k] > x.v[k] ? c.v[k] : x.v[k];
		else
			for (uint32_t k = 0; k < LANES; k++)
				c.v[k] = c.v[k] < x.v[k] ? c.v[k] : x.v[k];
		memcpy(acc + p, &c, LANES);
	}
}

/* acc += c * s, 32-bit */
static void row_mac(int32_t *acc, const uint8_t *s, int32_t c, uint32_t len)
{
	for (uint32_t p = 0; p < len; p += LANES) {
		int32_t a[LANES];
		uint8_t x[LANES];

		memcpy(a, acc + p, sizeof(a));
		memcpy(x, s + p, sizeof(x));
		for (uint32_t k = 0; k < LANES; k++)
			a[k] += c * x[k];
		memcpy(acc + p, a, sizeof(a));
	}
}

/* ---- one call's work area ----------------------------------------------- */

struct work {
	uint32_t dx, dy, dz;
	uint32_t len;             /* padded row length: a multiple of LANES, >= dx + 2 */
	uint8_t *wire[NET_WIRES]; /* 0..8: the padded neighbourhood rows; 9..26: median merge rows */
	uint8_t *acc;             /* median result row */
	int32_t *col[3];          /* per padded x: column sums / mins / maxes / Sobel terms */
	uint8_t *mem;
	int32_t *imem;
	struct median_nets nets;
	const struct vox_filter_params *p;
	int64_t kdiv;             /* conv: divisor made positive ... */
	int32_t kw[27];           /* ... and the weights' signs with it */
	bool conv32;              /* conv: |sum| <= 2^30, so sums and 2 sum + d fit in 32 bits */
};

static int work_init(struct work *wk, const struct vox_filter_params *p, uint32_t dx,
		     uint32_t dy, uint32_t dz, struct vox_err *err)
{
	size_t len = ((size_t)dx + 2 + LANES - 1) / LANES * LANES;

	memset(wk, 0, sizeof(*wk));
	wk->p = p;
	wk->dx = dx;
	wk->dy = dy;
	wk->dz = dz;
	wk->len = (uint32_t)len;
	/* slack after the last row: row-wide reads at offsets +1, +2 run past len */
	wk->mem = vox_calloc((NET_WIRES + 1) * len + LANES, 1);
	wk->imem = vox_calloc(3 * len, sizeof(int32_t));
	if (!wk->mem || !wk->imem) {
		vox_free(wk->mem);
		vox_free(wk->imem);
		return vox_err_set(err, -ENOMEM, "filter %s: out of memory for %u-voxel rows",
				   vox_filter_name(p->op), dx);
	}
	for (int i = 0; i < NET_WIRES; i++)
		wk->wire[i] = wk->mem + (size_t)i * len;
	wk->acc = wk->mem + (size_t)NET_WIRES * len;
	for (int i = 0; i < 3; i++)
		wk->col[i] = wk->imem + (size_t)i * len;
	if (p->op == VOX_FILTER_MEDIAN)
		median_nets_build(&wk->nets);
	if (p->op == VOX_FILTER_CONV) {
		int32_t s = p->kernel.divisor < 0 ? -1 : 1;
		int64_t bound = 0;

		wk->kdiv = (int64_t)p->kernel.divisor * s;
		for (int i = 0; i < 27; i++) {
			wk->kw[i] = p->kernel.w[i] * s;
			bound += 255 * (int64_t)(wk->kw[i] < 0 ? -wk->kw[i] : wk->kw[i]);
		}
		wk->conv32 = bound <= (INT64_C(1) << 30);
	}
	return 0;
}

static void work_free(struct work *wk)
{
	vox_free(wk->mem);
	vox_free(wk->imem);
}

static uint32_t clamp_index(int64_t i, uint32_t d)
{
	return i < 0 ? 0 : i >= d ? d - 1 : (uint32_t)i;
}

/* Copy the nine neighbourhood rows of output row (y, z) into wire[0..8], padded. */
static void work_load_rows(struct work *wk, const uint8_t *src, uint32_t src_z0, uint32_t y,
			   uint32_t z)
{
	uint32_t dx = wk->dx;

	for (int k = 0; k < 3; k++) {
		uint32_t zz = clamp_index((int64_t)z + k - 1, wk->dz) - src_z0;

		for (int j = 0; j < 3; j++) {
			uint32_t yy = clamp_index((int64_t)y + j - 1, wk->dy);
			const uint8_t *row = src + ((size_t)zz * wk->dy + yy) * dx;
			uint8_t *pad = wk->wire[k * 3 + j];

			pad[0] = row[0];
			memcpy(pad + 1, row, dx);
			pad[dx + 1] = row[dx - 1];
		}
	}
}

/* ---- the filters, one output row each ------------------------------------ */

static uint8_t clip255(int64_t v)
{
	return v < 0 ? 0 : v > 255 ? 255 : (uint8_t)v;
}

/* Edge value @e (already 0..255) applied to centre voxel @c: replace or add. */
static uint8_t edge_out(const struct work *wk, uint8_t c, uint32_t e)
{
	if (!wk->p->add)
		return (uint8_t)e;
	return c + e > 255 ? 255 : (uint8_t)(c + e);
}

/* floor(sqrt(s)) exactly: the double root of s < 2^52 is within one of it. */
static uint32_t isqrt(uint64_t s)
{
	uint64_t r = (uint64_t)sqrt((double)s);

	while (r * r > s)
		r--;
	while ((r + 1) * (r + 1) <= s)
		r++;
	return (uint32_t)r;
}

static void row_mean(struct work *wk, uint8_t *out)
{
	int32_t *col = wk->col[0];
	uint8_t *const *w = wk->wire;

	for (uint32_t i = 0; i < wk->len; i++)
		col[i] = w[0][i] + w[1][i] + w[2][i] + w[3][i] + w[4][i] + w[5][i] + w[6][i] +
			 w[7][i] + w[8][i];
	/* round half up: floor(sum / 27 + 1/2); 27 is odd, so there are no ties */
	for (uint32_t x = 0; x < wk->dx; x++)
		out[x] = (uint8_t)((2 * (col[x] + col[x + 1] + col[x + 2]) + 27) / 54);
}

static void row_minmax_filter(struct work *wk, uint8_t *out, bool want_max)
{
	uint8_t *c = wk->acc;
	uint8_t *const *w = wk->wire;

	memcpy(c, w[0], wk->len);
	for (int r = 1; r < 9; r++)
		row_extreme(c, w[r], wk->len, want_max);
	for (uint32_t x = 0; x < wk->dx; x++) {
		uint8_t a = c[x], b = c[x + 1], d = c[x + 2], m;

		if (want_max) {
			m = a > b ? a : b;
			m = m > d ? m : d;
		} else {
			m = a < b ? a : b;
			m = m < d ? m : d;
		}
		out[x] = m;
	}
}

static void row_median(struct work *wk, uint8_t *out)
{
	const struct median_nets *mn = &wk->nets;
	uint8_t *const *w = wk->wire;
	uint32_t dx = wk->dx, len = wk->len;

	net_run(&mn->sort9, w, len);                 /* columns -1..dx sorted */
	for (int i = 0; i < 9; i++) {
		/* merge inputs for output x: column x (padded x+1) and column x+1 */
		memcpy(w[9 + i], w[mn->col_rank[i]] + 1, dx);
		memcpy(w[18 + i], w[mn->col_rank[i]] + 2, dx);
	}
	net_run(&mn->merge, w, len);
	/* min over a of max(A_a, M_(14-a)); A = column x-1 = padded x; 0-based ranks */
	memcpy(wk->acc, w[mn->m_rank[13]], len);
	for (int a = 1; a <= 9; a++)
		row_min_of_max(wk->acc, w[mn->col_rank[a - 1]], w[mn->m_rank[13 - a]], len);
	memcpy(out, wk->acc, dx);
}

static void row_laplace(struct work *wk, uint8_t *out)
{
	uint8_t *const *w = wk->wire;

	/* wire 4 is the centre row; 3, 5: y -+ 1; 1, 7: z -+ 1 */
	for (uint32_t x = 0; x < wk->dx; x++) {
		int32_t c4 = 4 * w[4][x + 1];
		int32_t xs = w[4][x] + w[4][x + 2];
		int32_t ys = w[3][x + 1] + w[5][x + 1];
		int32_t zs = w[1][x + 1] + w[7][x + 1];
		int32_t lxy = c4 - xs - ys, lxz = c4 - xs - zs, lyz = c4 - ys - zs;
		int32_t m = lxy > lxz ? lxy : lxz;

		m = m > lyz ? m : lyz;
		out[x] = edge_out(wk, w[4][x + 1], clip255(m));
	}
}

static void row_sobel(struct work *wk, uint8_t *out)
{
	uint8_t *const *w = wk->wire;
	int32_t *sx = wk->col[0], *sy = wk->col[1], *sz = wk->col[2];

	/* wire 3k + j holds z offset k-1, y offset j-1; smoothing weights 1 2 1 */
	for (uint32_t i = 0; i < wk->len; i++) {
		int32_t z0 = w[0][i] + 2 * w[1][i] + w[2][i];
		int32_t z1 = w[3][i] + 2 * w[4][i] + w[5][i];
		int32_t z2 = w[6][i] + 2 * w[7][i] + w[8][i];
		int32_t y0 = w[0][i] + 2 * w[3][i] + w[6][i];
		int32_t y2 = w[2][i] + 2 * w[5][i] + w[8][i];

		sx[i] = z0 + 2 * z1 + z2;    /* smoothed along y and z */
		sy[i] = y2 - y0;             /* d/dy, smoothed along z */
		sz[i] = z2 - z0;             /* d/dz, smoothed along y */
	}
	for (uint32_t x = 0; x < wk->dx; x++) {
		int64_t gx = sx[x + 2] - sx[x];
		int64_t gy = sy[x] + 2 * sy[x + 1] + sy[x + 2];
		int64_t gz = sz[x] + 2 * sz[x + 1] + sz[x + 2];
		uint64_t s = (uint64_t)(gx * gx + gy * gy + gz * gz);

		/* floor(sqrt(s) / 16 + 1/2) exactly */
		out[x] = edge_out(wk, w[4][x + 1], clip255((isqrt(s) + 8) / 16));
	}
}

static void row_roberts(struct work *wk, uint8_t *out)
{
	uint8_t *const *w = wk->wire;

	/* the 2x2x2 cube from the voxel towards +x, +y, +z; its four body diagonals */
	for (uint32_t x = 0; x < wk->dx; x++) {
		int32_t d1 = w[4][x + 1] - w[8][x + 2];   /* (0,0,0) - (1,1,1) */
		int32_t d2 = w[4][x + 2] - w[8][x + 1];   /* (1,0,0) - (0,1,1) */
		int32_t d3 = w[5][x + 1] - w[7][x + 2];   /* (0,1,0) - (1,0,1) */
		int32_t d4 = w[7][x + 1] - w[5][x + 2];   /* (0,0,1) - (1,1,0) */
		uint64_t s = (uint64_t)(d1 * d1 + d2 * d2 + d3 * d3 + d4 * d4);

		/* floor(sqrt(s) / 2 + 1/2) exactly */
		out[x] = edge_out(wk, w[4][x + 1], clip255((isqrt(s) + 1) / 2));
	}
}

/* floor(n / d2) clipped to 0..255, for d2 > 0 */
static uint8_t conv_round(int64_t n, int64_t d2)
{
	int64_t q;

	if (n < 0)
		return 0;
	q = n / d2;
	return q > 255 ? 255 : (uint8_t)q;
}

static void row_conv(struct work *wk, uint8_t *out)
{
	uint8_t *const *w = wk->wire;
	const int32_t *kw = wk->kw;
	int64_t d = wk->kdiv;

	/* floor(sum / d + 1/2) = floor((2 sum + d) / 2d), d > 0 */
	if (wk->conv32) {
		int32_t *acc = wk->col[0];

		/* correlation order: weight (i, j, k) multiplies voxel (x+i, y+j, z+k) */
		memset(acc, 0, wk->len * sizeof(*acc));
		for (int r = 0; r < 9; r++)
			for (int i = 0; i < 3; i++) {
				const uint8_t *s = w[r] + i;
				int32_t c = kw[r * 3 + i];

				if (c)
					row_mac(acc, s, c, wk->len);
			}
		/* 2 sum + d < 2^31 + 2^30 and 2 d <= 2^31 here (d <= VOX_FILTER_DIVISOR_MAX,
		 * vox_filter_check): a 32-bit division, much cheaper than 64 */
		for (uint32_t x = 0; x < wk->dx; x++) {
			int64_t n = 2 * (int64_t)acc[x] + d;
			uint32_t q = n < 0 ? 0 : (uint32_t)n / (uint32_t)(2 * d);

			out[x] = q > 255 ? 255 : (uint8_t)q;
		}
		return;
	}
	for (uint32_t x = 0; x < wk->dx; x++) {
		int64_t sum = 0;

		for (int r = 0; r < 9; r++)
			for (int i = 0; i < 3; i++)
				sum += (int64_t)kw[r * 3 + i] * w[r][x + i];
		out[x] = conv_round(2 * sum + d, 2 * d);
	}
}

static void work_row(struct work *wk, uint8_t *out)
{
	switch (wk->p->op) {
	case VOX_FILTER_MEAN:
		row_mean(wk, out);
		break;
	case VOX_FILTER_MEDIAN:
		row_median(wk, out);
		break;
	case VOX_FILTER_MIN:
		row_minmax_filter(wk, out, false);
		break;
	case VOX_FILTER_MAX:
		row_minmax_filter(wk, out, true);
		break;
	case VOX_FILTER_LAPLACE:
		row_laplace(wk, out);
		break;
	case VOX_FILTER_SOBEL:
		row_sobel(wk, out);
		break;
	case VOX_FILTER_ROBERTS:
		row_roberts(wk, out);
		break;
	case VOX_FILTER_CONV:
	case VOX_FILTER_COUNT:
		row_conv(wk, out);
		break;
	}
}

/* ---- entry points ------------------------------------------------------- */

int vox_filter_slab(const struct vox_filter_params *p, uint32_t dx, uint32_t dy, uint32_t dz,
		    const uint8_t *src, uint32_t src_z0, uint32_t src_z1, uint32_t z0,
		    uint32_t z1, uint8_t *dst, struct vox_err *err)
{
	struct work wk;
	uint32_t need0, need1;
	int ret;

	ret = vox_filter_check(p, err);
	if (ret)
		return ret;
	ret = vox_volume_check_dims(dx, dy, dz, "filter", err);
	if (ret)
		return ret;
	if (z0 >= z1 || z1 > dz)
		return vox_err_set(err, -EINVAL, "filter %s: slices [%u, %u) not inside [0, %u)",
				   vox_filter_name(p->op), z0, z1, dz);
	need0 = z0 > 0 ? z0 - VOX_FILTER_HALO : 0;
	need1 = z1 + VOX_FILTER_HALO < dz ? z1 + VOX_FILTER_HALO : dz;
	if (src_z0 > need0 || src_z1 < need1 || src_z1 > dz)
		return vox_err_set(err, -EINVAL,
				   "filter %s: slices [%u, %u) need source slices [%u, %u), got [%u, %u)",
				   vox_filter_name(p->op), z0, z1, need0, need1, src_z0, src_z1);
	ret = work_init(&wk, p, dx, dy, dz, err);
	if (ret)
		return ret;
	for (uint32_t z = z0; z < z1; z++)
		for (uint32_t y = 0; y < dy; y++) {
			work_load_rows(&wk, src, src_z0, y, z);
			work_row(&wk, dst + ((size_t)(z - z0) * dy + y) * dx);
		}
	work_free(&wk);
	return 0;
}

int vox_filter_volume(const struct vox_filter_params *p, struct vox_volume *v,
		      const struct vox_voi *voi, struct vox_err *err)
{
	struct vox_voi all = vox_voi_all(v->dx, v->dy, v->dz);
	size_t slice = (size_t)v->dx * v->dy;
	uint8_t *tmp;
	int ret;

	if (!voi)
		voi = &all;
	ret = vox_voi_check(voi, v->dx, v->dy, v->dz, err);
	if (ret)
		return ret;
	if (memcmp(voi, &all, sizeof(all)) == 0) {
		ret = vox_filter_slab(p, v->dx, v->dy, v->dz, v->src, 0, v->dz, 0, v->dz, v->dst,
				      err);
		if (ret == 0)
			vox_volume_dst_changed(v);
		return ret;
	}
	tmp = vox_malloc(slice * (voi->z1 - voi->z0));
	if (!tmp)
		return vox_err_set(err, -ENOMEM, "filter: out of memory for %u slices",
				   voi->z1 - voi->z0);
	ret = vox_filter_slab(p, v->dx, v->dy, v->dz, v->src, 0, v->dz, voi->z0, voi->z1, tmp,
			      err);
	if (ret == 0) {
		for (uint32_t z = voi->z0; z < voi->z1; z++)
			for (uint32_t y = voi->y0; y < voi->y1; y++)
				memcpy(vox_volume_dst_at(v, voi->x0, y, z),
				       tmp + ((size_t)(z - voi->z0) * v->dy + y) * v->dx + voi->x0,
				       voi->x1 - voi->x0);
		vox_volume_dst_changed(v);
	}
	vox_free(tmp);
	return ret;
}

int vox_filter_slab_voi(const struct vox_filter_params *p, uint32_t dx, uint32_t dy,
			uint32_t dz, const uint8_t *src, uint32_t src_z0, uint32_t src_z1,
			uint32_t z0, uint32_t z1, const struct vox_voi *voi, uint8_t *dst,
			struct vox_err *err)
{
	uint32_t a = voi->z0 > z0 ? voi->z0 : z0, b = voi->z1 < z1 ? voi->z1 : z1;
	size_t slice = (size_t)dx * dy, row = voi->x1 - voi->x0;
	uint8_t *out;
	int ret = vox_filter_check(p, err);

	if (ret)
		return ret;
	ret = vox_voi_check(voi, dx, dy, dz, err);
	if (ret || a >= b)
		return ret;
	out = vox_malloc((b - a) * slice);
	if (!out)
		return vox_err_set(err, -ENOMEM, "filter: out of memory");
	ret = vox_filter_slab(p, dx, dy, dz, src, src_z0, src_z1, a, b, out, err);
	for (uint32_t z = a; z < b && ret == 0; z++)
		for (uint32_t y = voi->y0; y < voi->y1; y++)
			memcpy(dst + (z - z0) * slice + (size_t)y * dx + voi->x0,
			       out + (z - a) * slice + (size_t)y * dx + voi->x0, row);
	vox_free(out);
	return ret;
}
