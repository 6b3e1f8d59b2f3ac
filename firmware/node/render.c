/*
 * render.c - the hot loop: incremental 16.16 forward projection, painter's
 * order.
 *
 * Every voxel position is origin + x*sx + y*sy + z*sz in 32-bit integers
 * (geometry.h); walking a row adds the x step once per voxel.  Each axis is
 * walked in the direction that goes from far to near (vox_view_forward), so
 * a nearer voxel landing on the same pixel is written later and wins: the
 * painter's algorithm with no depth buffer.  Slice z is the outer loop, so
 * slabs composite exactly (image.h).
 *
 * Work is limited to what the scene needs, never changing a pixel:
 *  - rows (y, z) whose largest value is <= threshold are skipped, and only
 *    the row's non-zero extent is walked (struct vox_rowspan);
 *  - inside a row, the runs of voxels above the threshold are found 16 at
 *    a time (SSE2 or NEON compares into a bit mask, render_mask), and only
 *    they are walked, each by a loop with no test per voxel: the head's
 *    817 k drawn voxels lie in 12.5 k runs, so the per-voxel branch (and
 *    its mispredictions at every edge) is gone;
 *  - the VOI, the image bounds and the z-cut each cut the row to an
 *    interval of x computed once per row (positions are linear in x), so
 *    the inner loop has no per-voxel clip or cut test.
 * The first two are switched off by p->skip_empty = false: the plain loop
 * tests each voxel, which is how the tests prove the runs change nothing.
 * Runs are walked in the row's far-to-near order, so the painter's order
 * (and every pixel) is the plain loop's.
 */
#include "render.h"

#include <errno.h>
#include <string.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#elif defined(__aarch64__)
#include <arm_neon.h>
#endif

#include "common/tf.h"
#include "shading.h"

#define RENDER_ID_MAX 7200u /* > vox_image_id(4096, 4096, 4096) */

struct render_row {
	const uint8_t *d;       /* first voxel to visit */
	int dir;                /* +-1 along x, or +-2 (the half walk: every other voxel) */
	uint32_t n;             /* voxels to visit */
	int32_t px, py, pz;     /* 16.16 position of the first voxel */
	int32_t sx, sy, sz;     /* 16.16 steps per visited voxel (dir applied) */
};

/*
 * When the x step moves less than about half a pixel, consecutive voxels
 * of a row mostly land on the same pixel, and a read-modify-write per voxel
 * (mip, integrate) waits on the previous store.  These variants fold a run
 * of voxels on one pixel in a register and write once per run.
 */
enum {
	RENDER_MIP_RUN = VOX_MODE_COUNT,
	RENDER_INTEGRATE_RUN,
};

struct render_run {
	size_t i;       /* pixel of the pending run */
	uint32_t acc;   /* its max (mip) or count (integrate); 0 = nothing pending */
};

struct render_ctx {
	uint32_t *runs;                 /* room for a row's runs: [a, b) pairs */
	const uint8_t *end;             /* the slab's last voxel + 1 */
	int mode;                       /* enum vox_mode or a RENDER_*_RUN variant */
	uint8_t threshold;
	uint32_t w;
	uint8_t *val, *mask;
	uint32_t *count, *sum;
	uint8_t layer;                  /* current slice's layer value */
	const uint8_t *shade;           /* shade[depth] */
	const uint32_t *cue;            /* cue[depth]: 16.16 depth-cue weight */
	bool skip;
	float *rgba;                    /* alpha: the image's premultiplied planes */
	const struct vox_tf_samples *ts; /* alpha: one sample per voxel */
};

/*
 * The image pointers, width and threshold are copied into locals first: the
 * byte stores below may alias anything reachable through a pointer, and
 * would otherwise force a reload of every field after each voxel.
 */
struct render_out {
	uint8_t *val, *mask;
	uint32_t *count, *sum;
	const uint8_t *shade;
	const uint32_t *cue;
	size_t w;
	uint8_t threshold, layer;
	float *rgba;
	const struct vox_tf_samples *ts;
};

static inline __attribute__((always_inline)) void
render_run_flush(const struct render_out o, int mode, struct render_run *run)
{
	if (!run->acc)
		return;
	if (mode == RENDER_MIP_RUN) {
		if (run->acc > o.val[run->i])
			o.val[run->i] = (uint8_t)run->acc;
	} else {
		o.count[run->i] += run->acc;
	}
}

/* Draw voxel @v (above the threshold) on pixel @i at depth @iz (whole units). */
static inline __attribute__((always_inline)) void
render_draw(const struct render_out o, int mode, struct render_run *run, uint8_t v, size_t i,
	    uint32_t iz)
{
	switch (mode) {
	case VOX_MODE_VIEW:
		o.val[i] = v;
		break;
	case VOX_MODE_MIP: {
		uint8_t old = o.val[i];
		o.val[i] = v > old ? v : old; /* branch-free: the comparison is unpredictable */
		break;
	}
	case VOX_MODE_SHADE:
		o.val[i] = o.shade[iz];
		o.mask[i] = 1;
		break;
	case VOX_MODE_LAYER:
		o.val[i] = o.layer;
		o.mask[i] = 1;
		break;
	case VOX_MODE_INTEGRATE:
		o.count[i]++;
		break;
	case VOX_MODE_MINIP: {
		/* 0 is "nothing yet" (drawn values are > threshold >= 0); minus one wraps it to 255 */
		uint8_t old1 = (uint8_t)(o.val[i] - 1), v1 = (uint8_t)(v - 1);
		o.val[i] = (uint8_t)((v1 < old1 ? v1 : old1) + 1);
		break;
	}
	case VOX_MODE_MEAN:
		o.count[i]++;
		o.sum[i] += v;
		break;
	case VOX_MODE_CUE:
		o.val[i] = vox_cue_value(v, o.cue[iz]);
		o.mask[i] = 1;
		break;
	case VOX_MODE_ALPHA: {
		/* back to front: the voxel over what lies behind it (premultiplied) */
		float *px = o.rgba + 4 * i, t = 1.0f - o.ts->a[v];

		for (int k = 0; k < 3; k++)
			px[k] = o.ts->c[k][v] + t * px[k];
		px[3] = o.ts->a[v] + t * px[3];
		break;
	}
	case RENDER_MIP_RUN:
	case RENDER_INTEGRATE_RUN:
		if (i == run->i) {
			if (mode == RENDER_INTEGRATE_RUN)
				run->acc++;
			else if (v > run->acc)
				run->acc = v;
		} else {
			render_run_flush(o, mode, run);
			run->i = i;
			run->acc = mode == RENDER_INTEGRATE_RUN ? 1 : v;
		}
		break;
	default:
		break;
	}
}

/*
 * Draw voxel @v at 16.16 (px, py, pz); @check: only if above the threshold
 * (else known to be).  Lit stores the packed position in the depth plane.
 */
static inline __attribute__((always_inline)) void
render_voxel(const struct render_out o, int mode, struct render_run *run, uint8_t v,
	     int32_t px, int32_t py, int32_t pz, const bool check)
{
	size_t i = (size_t)(uint32_t)(py >> VOX_FIX_SHIFT) * o.w + (uint32_t)(px >> VOX_FIX_SHIFT);

	if (check && v <= o.threshold)
		return;
	if (mode == VOX_MODE_LIT) {
		/* the depth plane (the 16.16 fractions too): shaded afterwards */
		o.count[i] = vox_shading_pack(px, py, pz);
		return;
	}
	render_draw(o, mode, run, v, i, (uint32_t)(pz >> VOX_FIX_SHIFT));
}

/* Modes whose drawing needs the depth (the others leave it out of the index blocks). */
#define RENDER_NEEDS_Z(mode) ((mode) == VOX_MODE_SHADE || (mode) == VOX_MODE_CUE)

/*
 * Bit k of the result: @p[k] > @t, for k < @n <= 64.  Whole groups of 16
 * are compared while they lie before @end (the volume's end: the bytes
 * past the row are read, their bits dropped); the rest one by one.
 */
static inline uint64_t render_mask(const uint8_t *p, uint32_t n, uint8_t t, const uint8_t *end)
{
	uint64_t m = 0;
	uint32_t k = 0, whole = (n + 15) & ~15u;

	if ((size_t)(end - p) < whole)
		whole = n & ~15u;

#if defined(__SSE2__)
	/* unsigned v > t as max(v, t + 1) == v; t < 255 here (rows with max <= t are skipped) */
	const __m128i t1 = _mm_set1_epi8((char)(t + 1));

	for (; k < whole; k += 16) {
		__m128i v = _mm_loadu_si128((const __m128i *)(const void *)(p + k));
		uint32_t b = (uint32_t)_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(v, t1), v));
		m |= (uint64_t)b << k;
	}
#elif defined(__aarch64__)
	static const uint8_t bit[16] = { 1, 2, 4, 8, 16, 32, 64, 128, 1, 2, 4, 8, 16, 32, 64, 128 };
	const uint8x16_t tv = vdupq_n_u8(t), bv = vld1q_u8(bit);

	for (; k < whole; k += 16) {
		uint8x16_t b = vandq_u8(vcgtq_u8(vld1q_u8(p + k), tv), bv);
		uint64_t lo = vaddv_u8(vget_low_u8(b)), hi = vaddv_u8(vget_high_u8(b));
		m |= (lo | hi << 8) << k;
	}
#else
	whole = 0;
#endif
	if (k > n)
		return n == 64 ? m : m & ((1ull << n) - 1);
	for (; k < n; k++)
		m |= (uint64_t)(p[k] > t) << k;
	return m;
}

/*
 * The runs of voxels above @t among the @n at @p, as [a, b) offsets from
 * @p in address order, into @runs (room for n / 2 + 1 pairs).  Returns
 * their count.
 */
static uint32_t render_runs(const uint8_t *p, uint32_t n, uint8_t t, const uint8_t *end,
			    uint32_t *runs)
{
	uint32_t count = 0, start = 0;
	bool in = false;

	for (uint32_t base = 0; base < n; base += 64) {
		uint32_t len = n - base < 64 ? n - base : 64, pos = 0;
		uint64_t m = render_mask(p + base, len, t, end);

		while (pos < len) {
			/* beyond len the mask is 0, so ~m ends a run at the chunk's end */
			uint64_t rest = (in ? ~m : m) >> pos;

			if (!rest)
				break;
			pos += (uint32_t)__builtin_ctzll(rest);
			if (pos >= len)
				break;
			if (in) {
				runs[2 * count] = start;
				runs[2 * count++ + 1] = base + pos;
			} else {
				start = base + pos;
			}
			in = !in;
		}
	}
	if (in) {
		runs[2 * count] = start;
		runs[2 * count++ + 1] = n;
	}
	return count;
}

/*
 * @n voxels from @d on, every one above the threshold: no test per voxel.
 * Pixel indices (and depths) of 8 voxels at a time with SIMD: the whole
 * parts of (row, column) as a 16-bit pair, multiplied and added by (w, 1)
 * (SSE2 pmaddwd; NEON a multiply-accumulate).  Positions inside a clipped
 * row are >= 0 with whole parts < RENDER_ID_MAX < 32768, so they fit.  The
 * 8 draws are then done in walk order, so the painter's order holds; a
 * run's last few voxels take one more block.  Runs shorter than a block
 * go one by one.
 */
static inline __attribute__((always_inline)) void
render_span(const struct render_out o, int mode, struct render_run *run, const uint8_t *d,
	    uint32_t n, int32_t px, int32_t py, int32_t pz, int32_t sx, int32_t sy, int32_t sz,
	    const int dir)
{
#if defined(__SSE2__) || defined(__aarch64__)
	/* lit stores the packed positions (vox_shading_pack), computed in the lanes too */
	if (n >= 8) {
		uint32_t idx[8], iz[8] = { 0 }, pk[8] = { 0 }, done = 0;
#if defined(__SSE2__)
		const __m128i hi = _mm_set1_epi32((int32_t)0xffff0000u);
		const __m128i wm = _mm_set1_epi32((int32_t)((uint32_t)o.w << 16 | 1u));
		const __m128i s4x = _mm_set1_epi32(4 * sx), s4y = _mm_set1_epi32(4 * sy);
		const __m128i s4z = _mm_set1_epi32(4 * sz);
		__m128i vx = _mm_setr_epi32(px, px + sx, px + 2 * sx, px + 3 * sx);
		__m128i vy = _mm_setr_epi32(py, py + sy, py + 2 * sy, py + 3 * sy);
		__m128i vz = _mm_setr_epi32(pz, pz + sz, pz + 2 * sz, pz + 3 * sz);
#define RENDER_IDX4(X, Y) _mm_madd_epi16(_mm_or_si128(_mm_and_si128(Y, hi), \
						       _mm_srli_epi32(X, VOX_FIX_SHIFT)), wm)
		/* vox_shading_pack of four positions */
		const __m128i top = _mm_set1_epi32((int32_t)(1u << 31)), m31 = _mm_set1_epi32(31);
#define RENDER_PACK4(X, Y, Z)                                                            \
	_mm_or_si128(_mm_or_si128(top, _mm_slli_epi32(_mm_srli_epi32(Z, 11), 10)),     \
		     _mm_or_si128(_mm_slli_epi32(_mm_and_si128(_mm_srli_epi32(X, 11), m31), 5), \
				  _mm_and_si128(_mm_srli_epi32(Y, 11), m31)))
		for (; done < n; done += 8) {
			__m128i vx1 = _mm_add_epi32(vx, s4x), vy1 = _mm_add_epi32(vy, s4y);

			_mm_storeu_si128((__m128i *)(void *)idx, RENDER_IDX4(vx, vy));
			_mm_storeu_si128((__m128i *)(void *)(idx + 4), RENDER_IDX4(vx1, vy1));
			if (mode == VOX_MODE_LIT) {
				__m128i vz1 = _mm_add_epi32(vz, s4z);

				_mm_storeu_si128((__m128i *)(void *)pk, RENDER_PACK4(vx, vy, vz));
				_mm_storeu_si128((__m128i *)(void *)(pk + 4), RENDER_PACK4(vx1, vy1, vz1));
				vz = _mm_add_epi32(vz1, s4z);
			}
			if (RENDER_NEEDS_Z(mode)) {
				__m128i vz1 = _mm_add_epi32(vz, s4z);

				_mm_storeu_si128((__m128i *)(void *)iz, _mm_srli_epi32(vz, VOX_FIX_SHIFT));
				_mm_storeu_si128((__m128i *)(void *)(iz + 4),
						 _mm_srli_epi32(vz1, VOX_FIX_SHIFT));
				vz = _mm_add_epi32(vz1, s4z);
			}
			vx = _mm_add_epi32(vx1, s4x);
			vy = _mm_add_epi32(vy1, s4y);
#undef RENDER_IDX4
#undef RENDER_PACK4
#else
		const uint32x4_t s4x = vdupq_n_u32((uint32_t)(4 * sx)), s4y = vdupq_n_u32((uint32_t)(4 * sy));
		const uint32x4_t s4z = vdupq_n_u32((uint32_t)(4 * sz));
		const uint32_t k4[4] = { 0, 1, 2, 3 };
		const uint32x4_t k = vld1q_u32(k4);
		uint32x4_t vx = vmlaq_n_u32(vdupq_n_u32((uint32_t)px), k, (uint32_t)sx);
		uint32x4_t vy = vmlaq_n_u32(vdupq_n_u32((uint32_t)py), k, (uint32_t)sy);
		uint32x4_t vz = vmlaq_n_u32(vdupq_n_u32((uint32_t)pz), k, (uint32_t)sz);
#define RENDER_IDX4(X, Y) vmlaq_n_u32(vshrq_n_u32(X, VOX_FIX_SHIFT), \
				      vshrq_n_u32(Y, VOX_FIX_SHIFT), (uint32_t)o.w)
		/* vox_shading_pack of four positions */
		const uint32x4_t top = vdupq_n_u32(1u << 31), m31 = vdupq_n_u32(31);
#define RENDER_PACK4(X, Y, Z)                                                             \
	vorrq_u32(vorrq_u32(top, vshlq_n_u32(vshrq_n_u32(Z, 11), 10)),                   \
		  vorrq_u32(vshlq_n_u32(vandq_u32(vshrq_n_u32(X, 11), m31), 5),           \
			    vandq_u32(vshrq_n_u32(Y, 11), m31)))
		for (; done < n; done += 8) {
			uint32x4_t vx1 = vaddq_u32(vx, s4x), vy1 = vaddq_u32(vy, s4y);

			vst1q_u32(idx, RENDER_IDX4(vx, vy));
			vst1q_u32(idx + 4, RENDER_IDX4(vx1, vy1));
			if (mode == VOX_MODE_LIT) {
				uint32x4_t vz1 = vaddq_u32(vz, s4z);

				vst1q_u32(pk, RENDER_PACK4(vx, vy, vz));
				vst1q_u32(pk + 4, RENDER_PACK4(vx1, vy1, vz1));
				vz = vaddq_u32(vz1, s4z);
			}
			if (RENDER_NEEDS_Z(mode)) {
				uint32x4_t vz1 = vaddq_u32(vz, s4z);

				vst1q_u32(iz, vshrq_n_u32(vz, VOX_FIX_SHIFT));
				vst1q_u32(iz + 4, vshrq_n_u32(vz1, VOX_FIX_SHIFT));
				vz = vaddq_u32(vz1, s4z);
			}
			vx = vaddq_u32(vx1, s4x);
			vy = vaddq_u32(vy1, s4y);
#undef RENDER_IDX4
#undef RENDER_PACK4
#endif
			if (mode == VOX_MODE_LIT) {   /* the painter's order: the nearer lane last */
				uint32_t m = n - done < 8 ? n - done : 8;

				for (uint32_t j = 0; j < m; j++)
					o.count[idx[j]] = pk[j];
				if (m < 8)
					return;
				d += 8 * dir;
				continue;
			}
			if (n - done < 8) {   /* the run's last voxels: a block too */
				for (uint32_t j = 0; j < n - done; j++)
					render_draw(o, mode, run, d[(int)j * dir], idx[j], iz[j]);
				return;
			}
			for (int j = 0; j < 8; j++)
				render_draw(o, mode, run, d[j * dir], idx[j], iz[j]);
			d += 8 * dir;
		}
		return;
	}
#endif
	for (; n > 0; n--) {
		render_voxel(o, mode, run, *d, px, py, pz, false);
		d += dir;
		px += sx;
		py += sy;
		pz += sz;
	}
}

static inline __attribute__((always_inline)) void
render_row_mode(const struct render_ctx *c, const struct render_row *r, int mode,
		const int dir)
{
	struct render_run run = { 0, 0 };
	const struct render_out o = { c->val, c->mask, c->count, c->sum, c->shade, c->cue, c->w,
				      c->threshold, c->layer, c->rgba, c->ts };
	const uint8_t *d = r->d;
	int32_t px = r->px, py = r->py, pz = r->pz;
	const int32_t sx = r->sx, sy = r->sy, sz = r->sz;
	uint32_t n = r->n;

	if ((dir == 1 || dir == -1) && c->skip) {
		/* the row's voxels in address order from @base; walk offset of address a: dir>0 a,
		   else n - 1 - a */
		const uint8_t *base = dir > 0 ? d : d - (n - 1);
		uint32_t nr = render_runs(base, n, o.threshold, c->end, c->runs);

		for (uint32_t j = 0; j < nr; j++) {
			uint32_t k = dir > 0 ? j : nr - 1 - j;
			uint32_t a = c->runs[2 * k], b = c->runs[2 * k + 1];
			int32_t off = (int32_t)(dir > 0 ? a : n - b);

			render_span(o, mode, &run, base + (dir > 0 ? a : b - 1), b - a, px + off * sx,
				    py + off * sy, pz + off * sz, sx, sy, sz, dir);
		}
		render_run_flush(o, mode, &run);
		return;
	}
	for (; n > 0; n--) {
		render_voxel(o, mode, &run, *d, px, py, pz, true);
		d += dir;
		px += sx;
		py += sy;
		pz += sz;
	}
	render_run_flush(o, mode, &run);
}

/* One copy of the row loop per mode and direction, so each is straight code. */
static void render_row(const struct render_ctx *c, const struct render_row *r)
{
#define ROW(m)                                                                        \
	(r->dir == 1    ? render_row_mode(c, r, m, 1)                                  \
	 : r->dir == -1 ? render_row_mode(c, r, m, -1)                                 \
	 : r->dir == 2  ? render_row_mode(c, r, m, 2)                                  \
			: render_row_mode(c, r, m, -2))
	switch (c->mode) {
	case VOX_MODE_VIEW:
		ROW(VOX_MODE_VIEW);
		break;
	case VOX_MODE_SHADE:
		ROW(VOX_MODE_SHADE);
		break;
	case VOX_MODE_INTEGRATE:
		ROW(VOX_MODE_INTEGRATE);
		break;
	case VOX_MODE_LAYER:
		ROW(VOX_MODE_LAYER);
		break;
	case VOX_MODE_MIP:
		ROW(VOX_MODE_MIP);
		break;
	case VOX_MODE_MINIP:
		ROW(VOX_MODE_MINIP);
		break;
	case VOX_MODE_MEAN:
		ROW(VOX_MODE_MEAN);
		break;
	case VOX_MODE_CUE:
		ROW(VOX_MODE_CUE);
		break;
	case VOX_MODE_LIT:
		ROW(VOX_MODE_LIT);
		break;
	case VOX_MODE_ALPHA:
		ROW(VOX_MODE_ALPHA);
		break;
	case RENDER_MIP_RUN:
		ROW(RENDER_MIP_RUN);
		break;
	case RENDER_INTEGRATE_RUN:
		ROW(RENDER_INTEGRATE_RUN);
		break;

	default:
		break;
	}
#undef ROW
}

static int64_t floor_div(int64_t a, int64_t b)
{
	int64_t q = a / b;

	if ((a % b != 0) && ((a < 0) != (b < 0)))
		q--;
	return q;
}

static int64_t ceil_div(int64_t a, int64_t b)
{
	return -floor_div(-a, b);
}

/*
 * Narrow [*lo, *hi) to the x with min <= a + b*x <= max.  The ends are
 * checked first: a linear function inside at both ends is inside between.
 */
static void render_clip(int64_t a, int64_t b, int64_t min, int64_t max,
			int64_t *lo, int64_t *hi)
{
	int64_t f0, f1;

	if (*lo >= *hi)
		return;
	f0 = a + b * *lo;
	f1 = a + b * (*hi - 1);
	if (f0 >= min && f0 <= max && f1 >= min && f1 <= max)
		return;
	if (b == 0) {
		if (a < min || a > max)
			*hi = *lo;
		return;
	}
	if (b > 0) {
		int64_t xa = ceil_div(min - a, b), xb = floor_div(max - a, b) + 1;
		if (xa > *lo)
			*lo = xa;
		if (xb < *hi)
			*hi = xb;
	} else {
		int64_t xa = ceil_div(a - max, -b), xb = floor_div(a - min, -b) + 1;
		if (xa > *lo)
			*lo = xa;
		if (xb < *hi)
			*hi = xb;
	}
	if (*lo > *hi)
		*hi = *lo;
}

static void render_finish_mask(struct vox_image *img)
{
	size_t n = (size_t)img->w * img->h;

	if (img->mode == VOX_MODE_INTEGRATE || img->mode == VOX_MODE_MEAN) {
		for (size_t i = 0; i < n; i++)
			img->mask[i] = img->count[i] != 0;
	} else if (img->mode == VOX_MODE_LIT) {
		for (size_t i = 0; i < n; i++)
			img->mask[i] = img->depth[i] != 0; /* vox_shading_pack is never 0 */
	} else if (img->mode == VOX_MODE_ALPHA) {
		for (size_t i = 0; i < n; i++)
			img->mask[i] = img->rgba[4 * i + 3] > 0;
	} else if (img->mode == VOX_MODE_VIEW || img->mode == VOX_MODE_MIP ||
		   img->mode == VOX_MODE_MINIP) {
		/* values drawn are > threshold >= 0, so 0 means nothing landed */
		for (size_t i = 0; i < n; i++)
			img->mask[i] = img->val[i] != 0;
	}
}

/* Lit: shade the depth plane's hits (node/shading.h) with the rotation the steps stand for. */
static int render_lit(const struct vox_render_params *p, const struct vox_volume *vol,
		      uint32_t zbase, struct vox_image *img, struct vox_err *err)
{
	struct vox_shading s;
	double r[3][3];
	int ret;

	vox_shading_rotation(&p->view, r);
	ret = vox_shading_init(&s, p, r, vol, zbase, err);
	if (ret == 0)
		vox_shading_image(&s, &p->view, img);
	return ret;
}

/*
 * The walk over global slices [z0, z1): with @sh 0 every voxel into the
 * view's image, with @sh 1 the voxels of even x, y and z into an image of
 * half the view's edges (render.h, vox_render_half_slab).  Visited voxels
 * are indexed x' = x >> sh; the position of x = x' << sh is
 * o + x' a0 + y' a1 + z' a2 with the view's columns and rows halved
 * (o >> sh; a step of 2 voxels is one view step in half pixels, exactly)
 * and its depth kept (a step of 2 voxels is 2 view steps), so sh 0 is the
 * seed's arithmetic unchanged.
 */
static int render_walk(const struct vox_render_params *p, const struct vox_volume *vol,
		       uint32_t zbase, uint32_t z0, uint32_t z1, struct vox_image *img,
		       const unsigned sh, struct vox_err *err)
{
	const struct vox_view *v = &p->view;
	const uint32_t round = (1u << sh) - 1;
	uint8_t shade[RENDER_ID_MAX];
	uint32_t cue[RENDER_ID_MAX];
	struct vox_tf_samples ts;
	uint32_t runs[VOX_DIM_MAX + 2];
	struct render_ctx c;
	int32_t ys, o[3], a3[3][3];
	int64_t xlo0, xhi0;
	uint32_t ylo, yhi, zlo, zhi;
	bool fx = vox_view_forward(v, 0), fy = vox_view_forward(v, 1), fz = vox_view_forward(v, 2);

	/*
	 * A wire's view: |step| <= VOX_FIX_ONE (vox_view_check, which proves
	 * the bounds) keeps every position below in range for any origin.
	 */
	int rc = vox_view_check(v, err);

	if (rc)
		return rc;
	if (vol->dx != v->dx || vol->dy != v->dy)
		return vox_err_set(err, -EINVAL, "render: volume %ux%u slices, view expects %ux%u",
				   vol->dx, vol->dy, v->dx, v->dy);
	if (z0 > z1 || z0 < zbase || z1 > zbase + vol->dz || z1 > v->dz)
		return vox_err_set(err, -EINVAL,
				   "render: slices [%u,%u) outside the slab [%u,%u) or volume depth %u",
				   z0, z1, zbase, zbase + vol->dz, v->dz);
	if (img->w != (v->w + round) >> sh || img->h != (v->h + round) >> sh ||
	    img->mode != p->mode)
		return vox_err_set(err, -EINVAL, "render: image %ux%u %s, request %ux%u %s",
				   img->w, img->h, vox_mode_name(img->mode), (v->w + round) >> sh,
				   (v->h + round) >> sh, vox_mode_name(p->mode));
	if ((unsigned)p->mode >= VOX_MODE_COUNT || v->id > RENDER_ID_MAX || v->id < 2 ||
	    p->cue > 100)
		return vox_err_set(err, -EINVAL, "render: bad mode %d, ID-cube %u or depth cue %u%%",
				   p->mode, v->id, p->cue);
	if (sh && p->mode == VOX_MODE_LIT)
		return vox_err_set(err, -EINVAL, "forward-half: no lit mode (its shading reads the "
				   "full volume's depth plane)");
	if (sh && p->mode == VOX_MODE_ALPHA)
		return vox_err_set(err, -EINVAL, "forward-half: no alpha mode (its 2x2 blocks copy "
				   "the grey planes, not the colour ones)");
	if (vox_voi_check(&p->voi, v->dx, v->dy, v->dz, err))
		return err ? err->code : -EINVAL;

	vox_image_clear(img, z0, z1);
	memset(&c, 0, sizeof(c));
	c.mode = p->mode;
	c.threshold = p->threshold;
	c.w = img->w;
	c.val = img->val;
	c.mask = img->mask;
	c.count = p->mode == VOX_MODE_LIT ? img->depth : img->count;
	c.sum = img->sum;
	c.skip = p->skip_empty && !sh;
	c.runs = runs;
	c.end = vol->dst + (size_t)vol->dx * vol->dy * vol->dz;
	if (p->mode == VOX_MODE_MIP || p->mode == VOX_MODE_INTEGRATE) {
		/* x step shorter than half a pixel: fold runs (see RENDER_MIP_RUN) */
		int64_t sx = v->step[0][0], sy = v->step[0][1];
		if (sx * sx + sy * sy < (int64_t)VOX_FIX_ONE * VOX_FIX_ONE / 4)
			c.mode = p->mode == VOX_MODE_MIP ? RENDER_MIP_RUN : RENDER_INTEGRATE_RUN;
	}
	for (int k = 0; k < 3; k++) {
		o[k] = k < 2 ? v->origin[k] >> sh : v->origin[k];
		for (int ax = 0; ax < 3; ax++)
			a3[ax][k] = k < 2 ? v->step[ax][k] : (int32_t)((uint32_t)v->step[ax][k] << sh);
	}

	if (p->mode == VOX_MODE_SHADE) {
		for (uint32_t d = 0; d < v->id; d++)
			shade[d] = vox_shade_value(d, v->id);
		c.shade = shade;
	}
	if (p->mode == VOX_MODE_CUE) {
		for (uint32_t d = 0; d < v->id; d++)
			cue[d] = vox_cue_weight(d, v->id, p->cue);
		c.cue = cue;
	}
	if (p->mode == VOX_MODE_ALPHA) {
		struct vox_tf def;

		if (!p->tf)
			vox_tf_default(&def);
		vox_tf_samples(p->tf ? p->tf : &def, 1, &ts);
		c.rgba = img->rgba;
		c.ts = &ts;
	}

	/* the visited index ranges: x' with x = x' << sh in the VOI and the slab */
	zlo = ((z0 > p->voi.z0 ? z0 : p->voi.z0) + round) >> sh;
	zhi = ((z1 < p->voi.z1 ? z1 : p->voi.z1) + round) >> sh;
	ylo = (p->voi.y0 + round) >> sh;
	yhi = (p->voi.y1 + round) >> sh;
	xlo0 = (p->voi.x0 + round) >> sh;
	xhi0 = (p->voi.x1 + round) >> sh;
	ys = fy ? 1 : -1;

	const int64_t colmax = (int64_t)img->w * VOX_FIX_ONE - 1;
	const int64_t rowmax = (int64_t)img->h * VOX_FIX_ONE - 1;
	const int64_t depmin = (int64_t)p->zcut * VOX_FIX_ONE;
	const int64_t depmax = (int64_t)v->id * VOX_FIX_ONE - 1;
	const int64_t lim[3][2] = { { 0, colmax }, { 0, rowmax }, { depmin, depmax } };
	/*
	 * Positions are affine in (x, y, z): when the VOI box's corners all land
	 * inside the image and the depth range, so does every voxel in it, and
	 * no row needs clipping.
	 */
	bool clip = false;

	for (int corner = 0; corner < 8 && zlo < zhi && ylo < yhi && xlo0 < xhi0; corner++)
		for (int k = 0; k < 3; k++) {
			int64_t x = corner & 1 ? xhi0 - 1 : xlo0, y = corner & 2 ? yhi - 1 : ylo;
			int64_t z = corner & 4 ? zhi - 1 : zlo;
			int64_t pos = (int64_t)o[k] + x * a3[0][k] + y * a3[1][k] + z * a3[2][k];

			clip = clip || pos < lim[k][0] || pos > lim[k][1];
		}

	for (uint32_t zi = 0; zlo < zhi && zi < zhi - zlo; zi++) {
		uint32_t zv = fz ? zlo + zi : zhi - 1 - zi, z = zv << sh;
		const uint8_t *slice = vol->dst + (size_t)(z - zbase) * vol->dy * vol->dx;
		const struct vox_rowspan *spans = vol->span + (size_t)(z - zbase) * vol->dy;

		c.layer = vox_layer_value(z, v->dz);
		for (uint32_t yi = 0; yi < yhi - ylo; yi++) {
			uint32_t yv = ys > 0 ? ylo + yi : yhi - 1 - yi, y = yv << sh;
			int64_t lo = xlo0, hi = xhi0;
			int64_t a[3];
			struct render_row r;

			if (p->skip_empty) {
				const struct vox_rowspan *s = &spans[y];
				if (s->max <= p->threshold)
					continue;
				if ((s->lo + round) >> sh > lo)
					lo = (s->lo + round) >> sh;
				if ((s->hi + round) >> sh < hi)
					hi = (s->hi + round) >> sh;
			}
			for (int k = 0; k < 3; k++)
				a[k] = (int64_t)o[k] + (int64_t)yv * a3[1][k] + (int64_t)zv * a3[2][k];
			for (int k = 0; clip && k < 3; k++)
				render_clip(a[k], a3[0][k], lim[k][0], lim[k][1], &lo, &hi);
			if (lo >= hi)
				continue;

			int64_t x = fx ? lo : hi - 1;
			r.dir = (fx ? 1 : -1) * (1 << sh);
			r.n = (uint32_t)(hi - lo);
			r.d = slice + (size_t)y * vol->dx + (size_t)(x << sh);
			r.px = (int32_t)(a[0] + x * a3[0][0]);
			r.py = (int32_t)(a[1] + x * a3[0][1]);
			r.pz = (int32_t)(a[2] + x * a3[0][2]);
			r.sx = (fx ? 1 : -1) * a3[0][0];
			r.sy = (fx ? 1 : -1) * a3[0][1];
			r.sz = (fx ? 1 : -1) * a3[0][2];
			render_row(&c, &r);
		}
	}
	render_finish_mask(img);
	return p->mode == VOX_MODE_LIT ? render_lit(p, vol, zbase, img, err) : 0;
}

int vox_render_slab(const struct vox_render_params *p, const struct vox_volume *vol,
		    uint32_t zbase, uint32_t z0, uint32_t z1, struct vox_image *img,
		    struct vox_err *err)
{
	return render_walk(p, vol, zbase, z0, z1, img, 0, err);
}

/* Each pixel of @half (a walk with sh 1) onto its 2x2 block of @img. */
static void render_upscale(const struct vox_image *half, struct vox_image *img)
{
	/* integrate: a visited voxel stands for 2 along the ray (1/8 of them over 4 pixels) */
	const uint32_t k = img->mode == VOX_MODE_INTEGRATE ? 2 : 1;

	for (uint32_t row = 0; row < img->h; row++) {
		size_t from = (size_t)(row >> 1) * half->w, to = (size_t)row * img->w;

		for (uint32_t col = 0; col < img->w; col++) {
			size_t s = from + (col >> 1), d = to + col;

			img->mask[d] = half->mask[s];
			if (img->val)
				img->val[d] = half->val[s];
			if (img->count)
				img->count[d] = k * half->count[s];
			if (img->sum)
				img->sum[d] = half->sum[s];
		}
	}
}

int vox_render_half_slab(const struct vox_render_params *p, const struct vox_volume *vol,
			 uint32_t zbase, uint32_t z0, uint32_t z1, struct vox_image *img,
			 struct vox_err *err)
{
	struct vox_image *half;
	int ret;

	if (img->w != p->view.w || img->h != p->view.h || img->mode != p->mode)
		return vox_err_set(err, -EINVAL, "forward-half: image %ux%u %s, request %ux%u %s",
				   img->w, img->h, vox_mode_name(img->mode), p->view.w, p->view.h,
				   vox_mode_name(p->mode));
	half = vox_image_new((p->view.w + 1) / 2, (p->view.h + 1) / 2, p->mode);
	if (!half)
		return vox_err_set(err, errno == EINVAL ? -EINVAL : -ENOMEM,
				   "forward-half: no %ux%u image", (p->view.w + 1) / 2,
				   (p->view.h + 1) / 2);
	ret = render_walk(p, vol, zbase, z0, z1, half, 1, err);
	if (!ret) {
		vox_image_clear(img, z0, z1);
		render_upscale(half, img);
	}
	vox_image_free(half);
	return ret;
}
