/*
 * phantom.c - the built-in datasets, in integers only.
 *
 * Bytes must be identical on every architecture, so no value depends on
 * floating point: geometry is fixed point (positions in 1/256 voxel), square
 * roots are integer, "smooth" texture is a piecewise-parabolic wave, and the
 * random parts come from our own splitmix64 stream with fixed seeds.
 *
 * Ellipsoids are filled a row at a time: for row (y, z) the x extent of an
 * ellipsoid is one integer square root (ph_span), so the cost is one isqrt
 * per ellipsoid per row plus a plain fill per voxel; the 512x512x128 CT
 * stack builds in tens of milliseconds.  The head model is written in
 * coordinates normalised to the volume (-1..1 on each axis) so head and
 * ct512 are the same anatomy at two sizes.
 *
 * Noise is a function of (seed, voxel index) only, drawn for every voxel in
 * index order and applied to non-zero voxels, clamped to 1..255: it never
 * turns a zero voxel non-zero or the reverse.
 */
#include "phantom.h"

#include <stdio.h>
#include <string.h>

#include "alloc.h"

#define PH_FP 256               /* fixed point: 1/256 voxel */
#define PH_HALF (PH_FP / 2)
#define PH_R1 (1LL << 30)       /* 1.0 for squared ratios (ratio in 1/32768) */

const char *const vox_phantom_names[] = { "head", "ic", "pollen", "ct512", "marker", NULL };

/* ---- integer helpers ---------------------------------------------------- */

static int64_t ph_floor_div(int64_t a, int64_t b) /* b > 0 */
{
	int64_t q = a / b;

	return (a % b != 0 && a < 0) ? q - 1 : q;
}

static uint64_t ph_isqrt(uint64_t n)
{
	uint64_t r = 0, bit = 1ULL << 62;

	while (bit > n)
		bit >>= 2;
	while (bit) {
		if (n >= r + bit) {
			n -= r + bit;
			r = (r >> 1) + bit;
		} else {
			r >>= 1;
		}
		bit >>= 2;
	}
	return r;
}

static int ph_clamp(int v, int lo, int hi)
{
	return v < lo ? lo : v > hi ? hi : v;
}

/* splitmix64: a counter-based stream, so value i depends on (seed, i) only. */
static uint64_t ph_mix64(uint64_t z)
{
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
	return z ^ (z >> 31);
}

struct ph_rng {
	uint64_t state;
};

static uint32_t ph_next(struct ph_rng *r)
{
	r->state += 0x9e3779b97f4a7c15ULL;
	return (uint32_t)(ph_mix64(r->state) >> 32);
}

/* Uniform in 0..n-1 (n >= 1), without modulo bias worth the name. */
static uint32_t ph_below(struct ph_rng *r, uint32_t n)
{
	return (uint32_t)(((uint64_t)ph_next(r) * n) >> 32);
}

static uint32_t ph_hash(uint32_t a, uint32_t b, uint32_t c)
{
	return (uint32_t)(ph_mix64(((uint64_t)a << 40) ^ ((uint64_t)b << 20) ^ c) >> 32);
}

/*
 * Smooth periodic texture: one period per 4096 phase steps, a parabola per
 * half period, range -256..256.
 */
static int ph_wave(int64_t phase)
{
	int p = (int)(phase & 4095), h = p & 2047;
	int v = (h * (2048 - h)) >> 12;

	return p & 2048 ? -v : v;
}

/* Phase of voxel @i of @n at @freq periods per normalised unit, plus @offset. */
static int64_t ph_phase(uint32_t i, uint32_t n, int freq, int offset)
{
	int64_t u = ((int64_t)(2 * i + 1) * 1000) / n; /* (u + 1) in 1/1000, 0..2000 */

	return u * freq * 4096 / 1000 + offset;
}

/* ---- ellipsoids ---------------------------------------------------------- */

struct ph_ell {
	int64_t cx, cy, cz;     /* centre, 1/256 voxel */
	int64_t a, b, c;        /* semi-axes, 1/256 voxel, > 0 */
	int64_t shear;          /* centre x moves shear/65536 voxel per voxel of y */
};

/* An ellipsoid in coordinates normalised to the volume, in 1/1000 of the half-size. */
struct ph_shape {
	int cu, cv, cw;
	int a, b, c;
	int shear;              /* centre u moves shear/1000 per unit of v */
};

static struct ph_ell ph_ell_of(const struct ph_shape *s, const struct vox_volume *v)
{
	struct ph_ell e = {
		.cx = (int64_t)(1000 + s->cu) * v->dx * PH_HALF / 1000,
		.cy = (int64_t)(1000 + s->cv) * v->dy * PH_HALF / 1000,
		.cz = (int64_t)(1000 + s->cw) * v->dz * PH_HALF / 1000,
		.a = (int64_t)s->a * v->dx * PH_HALF / 1000,
		.b = (int64_t)s->b * v->dy * PH_HALF / 1000,
		.c = (int64_t)s->c * v->dz * PH_HALF / 1000,
		.shear = (int64_t)s->shear * v->dx * 65536 / (1000 * (int64_t)v->dy),
	};

	return e;
}

/* An ellipsoid given in voxels (centre may be fractional through @e's 1/256 units). */
static struct ph_ell ph_ell_vox(int64_t cx, int64_t cy, int64_t cz, int64_t a, int64_t b,
				int64_t c)
{
	struct ph_ell e = { cx, cy, cz, a * PH_FP, b * PH_FP, c * PH_FP, 0 };

	return e;
}

/*
 * The x range [*lo, *hi) of row (y, z) inside @e, with its x semi-axis
 * scaled by @scale/1024, clipped to the volume's width.  Returns false for
 * an empty range.  *@rowterm (if not NULL) gets the row's part of the
 * ellipsoid equation, (y/b)^2 + (z/c)^2 in units of PH_R1.
 */
static bool ph_span(const struct ph_ell *e, int scale, const struct vox_volume *v, uint32_t y,
		    uint32_t z, uint32_t *lo, uint32_t *hi, int64_t *rowterm)
{
	int64_t qy = (int64_t)y * PH_FP + PH_HALF - e->cy;
	int64_t qz = (int64_t)z * PH_FP + PH_HALF - e->cz;
	int64_t ry, rz, r, hw, cx, xl, xh;

	if (qy <= -e->b || qy >= e->b || qz <= -e->c || qz >= e->c)
		return false;
	ry = qy * 32768 / e->b;
	rz = qz * 32768 / e->c;
	r = PH_R1 - ry * ry - rz * rz;
	if (r < 0)
		return false;
	hw = e->a * (int64_t)ph_isqrt((uint64_t)r) / 32768 * scale / 1024;
	cx = e->cx + ph_floor_div(e->shear * qy, 65536);
	/* voxel x is inside when |x * 256 + 128 - cx| <= hw */
	xl = -ph_floor_div(-(cx - hw - PH_HALF), PH_FP);
	xh = ph_floor_div(cx + hw - PH_HALF, PH_FP) + 1;
	if (xl < 0)
		xl = 0;
	if (xh > (int64_t)v->dx)
		xh = v->dx;
	if (xl >= xh)
		return false;
	*lo = (uint32_t)xl;
	*hi = (uint32_t)xh;
	if (rowterm)
		*rowterm = PH_R1 - r;
	return true;
}

static uint8_t *ph_row(struct vox_volume *v, uint32_t y, uint32_t z)
{
	return v->dst + ((size_t)z * v->dy + y) * v->dx;
}

/* Fill the box [x0,x1) x [y0,y1) x [z0,z1), clipped to the volume. */
static void ph_box(struct vox_volume *v, uint32_t x0, uint32_t x1, uint32_t y0, uint32_t y1,
		   uint32_t z0, uint32_t z1, uint8_t val)
{
	if (x1 > v->dx)
		x1 = v->dx;
	if (y1 > v->dy)
		y1 = v->dy;
	if (z1 > v->dz)
		z1 = v->dz;
	if (x0 >= x1)
		return;
	for (uint32_t z = z0; z < z1; z++)
		for (uint32_t y = y0; y < y1; y++)
			memset(ph_row(v, y, z) + x0, val, x1 - x0);
}

/* ---- head ------------------------------------------------------------------
 *
 * Axial CT of a head, x left to right, y front (0) to back, z bottom to top:
 *   skull      ellipsoidal shell ~6.5 % of the size thick, 200..255: compact
 *              outer and inner tables at 255/250, spongy diploe ~205 between
 *   grey       cortex under the skull, 122 +- 14
 *   white      folded core (its x extent wobbles with y and z), 90 +- 14
 *   ganglia    a pair of deep grey nuclei, 110 +- 7
 *   ventricles a pair of sheared ellipsoids, close at the front and spread
 *              at the back (the butterfly of an axial slice), 22 +- 3
 *   pineal     a small calcified spot on the midline behind them, 190 +- 3
 *   outside    0.  About 39 % of the voxels are non-zero.
 */

static const struct ph_shape head_skull = { 0, 0, 0, 860, 950, 920, 0 };
static const struct ph_shape head_brain = { 0, 0, 0, 795, 885, 855, 0 };
static const struct ph_shape head_white = { 0, 20, 20, 640, 730, 680, 0 };
static const struct ph_shape head_ganglia[2] = {
	{ -230, 80, 40, 90, 160, 110, 0 }, { 230, 80, 40, 90, 160, 110, 0 },
};
static const struct ph_shape head_ventricle[2] = {
	{ -130, 0, 120, 75, 300, 160, -300 }, { 130, 0, 120, 75, 300, 160, 300 },
};
static const struct ph_shape head_pineal = { 0, 300, 60, 35, 35, 35, 0 };

/* Depth into the skull where the inner table lies, as 1 - (inner/outer)^2 of PH_R1. */
#define HEAD_SHELL_DEPTH (PH_R1 * 138 / 1000)

static uint8_t head_bone(int64_t term, int tex)
{
	int64_t d = PH_R1 - term, f;

	if (d < 0)
		d = 0;
	f = d * 1024 / HEAD_SHELL_DEPTH;        /* 0 outer surface .. 1024 inner */
	if (f > 1024)
		f = 1024;
	f = f > 512 ? 2 * f - 1024 : 1024 - 2 * f;      /* 1024 at the tables, 0 mid */
	return (uint8_t)ph_clamp(205 + (int)(f * 50 / 1024) + tex / 4, 200, 255);
}

static void ph_fill(uint8_t *row, uint32_t lo, uint32_t hi, int base, const int8_t *gx, int tyz,
		    int div)
{
	for (uint32_t x = lo; x < hi; x++)
		row[x] = (uint8_t)ph_clamp(base + (gx[x] + tyz) / div, 1, 255);
}

static int build_head(struct vox_volume *v)
{
	struct ph_ell skull = ph_ell_of(&head_skull, v), brain = ph_ell_of(&head_brain, v);
	struct ph_ell white = ph_ell_of(&head_white, v), pineal = ph_ell_of(&head_pineal, v);
	struct ph_ell gang[2], vent[2];
	int64_t *tx;            /* skull's x term per column */
	int8_t *gx;             /* texture per column */

	for (int i = 0; i < 2; i++) {
		gang[i] = ph_ell_of(&head_ganglia[i], v);
		vent[i] = ph_ell_of(&head_ventricle[i], v);
	}
	tx = vox_malloc(v->dx * sizeof(*tx));
	if (!tx)
		return -ENOMEM;
	gx = vox_malloc(v->dx);
	if (!gx) {
		vox_free(tx);
		return -ENOMEM;
	}
	for (uint32_t x = 0; x < v->dx; x++) {
		int64_t qx = (int64_t)x * PH_FP + PH_HALF - skull.cx;
		int64_t rx = qx * 32768 / skull.a;

		tx[x] = rx * rx;
		gx[x] = (int8_t)((4 * ph_wave(ph_phase(x, v->dx, 3, 0)) +
				  2 * ph_wave(ph_phase(x, v->dx, 7, 1300))) / 256);
	}

	for (uint32_t z = 0; z < v->dz; z++) {
		int gz = 3 * ph_wave(ph_phase(z, v->dz, 4, 700)) / 256;
		int fz = 40 * ph_wave(ph_phase(z, v->dz, 6, 300)) / 256;

		for (uint32_t y = 0; y < v->dy; y++) {
			uint8_t *row = ph_row(v, y, z);
			int tyz = gz + (3 * ph_wave(ph_phase(y, v->dy, 3, 2100)) +
					2 * ph_wave(ph_phase(y, v->dy, 8, 500))) / 256;
			int fold = 1024 + fz + 50 * ph_wave(ph_phase(y, v->dy, 9, 0)) / 256;
			uint32_t ol, oh, il, ih, lo, hi;
			int64_t rt;

			if (!ph_span(&skull, 1024, v, y, z, &ol, &oh, &rt))
				continue;
			if (!ph_span(&brain, 1024, v, y, z, &il, &ih, NULL))
				il = ih = oh;
			for (uint32_t x = ol; x < il; x++)
				row[x] = head_bone(tx[x] + rt, gx[x] + tyz);
			for (uint32_t x = ih; x < oh; x++)
				row[x] = head_bone(tx[x] + rt, gx[x] + tyz);
			if (il == ih)
				continue;
			ph_fill(row, il, ih, 122, gx, tyz, 1);
			if (ph_span(&white, fold, v, y, z, &lo, &hi, NULL))
				ph_fill(row, lo, hi, 90, gx, tyz, 1);
			for (int i = 0; i < 2; i++)
				if (ph_span(&gang[i], 1024, v, y, z, &lo, &hi, NULL))
					ph_fill(row, lo, hi, 110, gx, tyz, 2);
			for (int i = 0; i < 2; i++)
				if (ph_span(&vent[i], 1024, v, y, z, &lo, &hi, NULL))
					ph_fill(row, lo, hi, 22, gx, tyz, 4);
			if (ph_span(&pineal, 1024, v, y, z, &lo, &hi, NULL))
				ph_fill(row, lo, hi, 190, gx, tyz, 4);
		}
	}
	vox_free(gx);
	vox_free(tx);
	return 0;
}

/* ---- ic ---------------------------------------------------------------------
 *
 * A die seen by a confocal microscope: glass is transparent (0), so what is
 * left is silicon and the conductors, one distinct value per layer, rising
 * upwards.  The stack is imaged from above, so slice 0 is nearest the
 * objective (and the viewer at angles 0,0,0): height h above the bottom of
 * the die is slice 31 - h.
 *   h  0..3   substrate 40, with n-wells 60 at h = 3 under each cell row
 *   h  4..5   polysilicon gates 90: short vertical strips in eight cell rows
 *   h  6..7   contacts 120 where a gate meets a metal-1 track
 *   h  8..9   metal 1 140: horizontal tracks, width 3, pitch 8, segmented
 *   h 10..12  via 1 160
 *   h 13..14  metal 2 180: vertical tracks, width 4, pitch 12, segmented
 *   h 15..17  via 2 195
 *   h 18..20  metal 3 210: power rails (width 8, pitch 32), a ring, and a
 *             landing under every pad
 *   h 21..23  via 3 225 under each pad
 *   h 24..26  bond pads 245, 20x20, seven per edge
 *   h 27..31  0 (slices 0..4: the air above the chip)
 * The layout is fixed (hash of position), independent of the noise seed.
 */

enum {
	IC_SUBSTRATE = 40, IC_WELL = 60, IC_POLY = 90, IC_CONTACT = 120, IC_METAL1 = 140,
	IC_VIA1 = 160, IC_METAL2 = 180, IC_VIA2 = 195, IC_METAL3 = 210, IC_VIA3 = 225,
	IC_PAD = 245,
};

/* The same, given heights [h0,h1) above the bottom of the die (slice dz-1-h). */
static void ic_box(struct vox_volume *v, uint32_t x0, uint32_t x1, uint32_t y0, uint32_t y1,
		   uint32_t h0, uint32_t h1, uint8_t val)
{
	ph_box(v, x0, x1, y0, y1, v->dz - h1, v->dz - h0, val);
}

/*
 * A track along x (@along_x) or y at cross position [@at, @at + @width),
 * broken into segments of 10..69 voxels with gaps of 3..16 between
 * @from and @to.
 */
static void ic_track(struct vox_volume *v, bool along_x, uint32_t at, uint32_t width,
		     uint32_t from, uint32_t to, uint32_t h0, uint32_t h1, uint8_t val,
		     uint32_t salt)
{
	uint32_t pos = from + ph_hash(salt, at, 999) % 8;

	for (uint32_t k = 0; pos < to; k++) {
		uint32_t h = ph_hash(salt, at, k);
		uint32_t end = pos + 10 + h % 60;

		if (end > to)
			end = to;
		if (along_x)
			ic_box(v, pos, end, at, at + width, h0, h1, val);
		else
			ic_box(v, at, at + width, pos, end, h0, h1, val);
		pos = end + 3 + (h >> 8) % 14;
	}
}

static bool ic_at(struct vox_volume *v, uint32_t x, uint32_t y, uint32_t h, uint8_t val)
{
	return x < v->dx && y < v->dy && *vox_volume_dst_at(v, x, y, v->dz - 1 - h) == val;
}

#define IC_ROWS 8
#define IC_ROW_Y(k) (20 + 28 * (k))    /* cell row k covers [IC_ROW_Y(k), +20) */
#define IC_M1_Y(i) (18 + 8 * (i))      /* metal-1 track i, width 3 */
#define IC_M2_X(j) (20 + 12 * (j))     /* metal-2 track j, width 4 */
#define IC_M3_Y(k) (24 + 32 * (k))     /* power rail k, width 8 */
#define IC_PAD_C(k) (28 + 32 * (k))    /* pad centres on the left/right edges */
#define IC_PAD_T(k) (44 + 28 * (k))    /* pad centres on the top/bottom edges */

static int build_ic(struct vox_volume *v)
{
	ic_box(v, 0, v->dx, 0, v->dy, 0, 4, IC_SUBSTRATE);

	for (uint32_t k = 0; k < IC_ROWS; k++) {
		uint32_t y0 = IC_ROW_Y(k);

		ic_box(v, 18, 238, y0, y0 + 10, 3, 4, IC_WELL);
		for (uint32_t x = 20; x + 2 <= 236; x += 6)
			if (ph_hash(1, k, x) % 8 != 0)
				ic_box(v, x, x + 2, y0 + 2, y0 + 18, 4, 6, IC_POLY);
	}
	for (uint32_t i = 0; IC_M1_Y(i) + 3 <= 238; i++)
		ic_track(v, true, IC_M1_Y(i), 3, 16, 240, 8, 10, IC_METAL1, 2);
	for (uint32_t j = 0; IC_M2_X(j) + 4 <= 238; j++)
		ic_track(v, false, IC_M2_X(j), 4, 16, 240, 13, 15, IC_METAL2, 3);

	/* Contacts: gate under a metal-1 track (gate strips 2 wide). */
	for (uint32_t i = 0; IC_M1_Y(i) + 3 <= 238; i++)
		for (uint32_t x = 20; x + 2 <= 236; x += 6) {
			uint32_t y = IC_M1_Y(i);

			if (ic_at(v, x, y, 4, IC_POLY) && ic_at(v, x, y + 1, 4, IC_POLY) &&
			    ic_at(v, x, y, 8, IC_METAL1) && ic_at(v, x + 1, y, 8, IC_METAL1) &&
			    ph_hash(4, i, x) % 3 == 0)
				ic_box(v, x, x + 2, y, y + 2, 6, 8, IC_CONTACT);
		}
	/* Via 1: metal 1 crossing metal 2. */
	for (uint32_t i = 0; IC_M1_Y(i) + 3 <= 238; i++)
		for (uint32_t j = 0; IC_M2_X(j) + 4 <= 238; j++) {
			uint32_t x = IC_M2_X(j) + 1, y = IC_M1_Y(i);

			if (ic_at(v, x, y, 8, IC_METAL1) && ic_at(v, x + 1, y, 8, IC_METAL1) &&
			    ic_at(v, x, y, 13, IC_METAL2) && ic_at(v, x, y + 2, 13, IC_METAL2) &&
			    ph_hash(5, i, j) % 4 == 0)
				ic_box(v, x, x + 2, y, y + 2, 10, 13, IC_VIA1);
		}

	/* Metal 3: rails, ring, pad landings; via 2 where a rail covers metal 2. */
	for (uint32_t k = 0; IC_M3_Y(k) + 8 <= 232; k++) {
		ic_box(v, 4, 252, IC_M3_Y(k), IC_M3_Y(k) + 8, 18, 21, IC_METAL3);
		for (uint32_t j = 0; IC_M2_X(j) + 4 <= 238; j++) {
			uint32_t x = IC_M2_X(j), y = IC_M3_Y(k) + 2;

			if (ic_at(v, x, y, 13, IC_METAL2) && ic_at(v, x, y + 3, 13, IC_METAL2) &&
			    ph_hash(6, k, j) % 2 == 0)
				ic_box(v, x, x + 4, y, y + 4, 15, 18, IC_VIA2);
		}
	}
	ic_box(v, 22, 234, 22, 26, 18, 21, IC_METAL3);
	ic_box(v, 22, 234, 230, 234, 18, 21, IC_METAL3);
	ic_box(v, 22, 26, 22, 234, 18, 21, IC_METAL3);
	ic_box(v, 230, 234, 22, 234, 18, 21, IC_METAL3);

	for (uint32_t k = 0; k < 7; k++) {
		const uint32_t side[4][2] = {
			{ 12, IC_PAD_C(k) }, { 244, IC_PAD_C(k) },      /* left, right */
			{ IC_PAD_T(k), 12 }, { IC_PAD_T(k), 244 },      /* top, bottom */
		};

		for (int s = 0; s < 4; s++) {
			uint32_t x = side[s][0] - 10, y = side[s][1] - 10;

			ic_box(v, x, x + 20, y, y + 20, 18, 21, IC_METAL3);
			ic_box(v, x + 7, x + 13, y + 7, y + 13, 21, 24, IC_VIA3);
			ic_box(v, x, x + 20, y, y + 20, 24, 27, IC_PAD);
		}
	}
	return 0;
}

/* ---- pollen -----------------------------------------------------------------
 *
 * A spiny (echinate) pollen grain as a confocal stack:
 *   exine      ellipsoidal shell, semi-axes 104 x 96 x 14 voxels outside,
 *              100 x 92 x 11 inside, 180 +- 10
 *   cytoplasm  the interior, 42 +- 5, with a nucleus 72 +- 5
 *   apertures  three round pores through the shell on the equator (0)
 *   spines     about 160 cones (base radius 2.5, tip 0.5 voxel) standing
 *              out radially 11..16 voxels in the plane and 4 in z (clipped
 *              at the top and bottom slices), 222..255, brighter at the tip;
 *              they cover only what was empty
 *   outside    0
 * The layout is fixed (our PRNG with a constant seed), not the noise seed.
 */

#define POL_CX (128 * PH_FP)
#define POL_CY (128 * PH_FP)
#define POL_CZ (16 * PH_FP)
#define POL_A 104
#define POL_B 96
#define POL_C 14
#define POL_SPINES 160
#define POL_UNIT 4096           /* direction vectors in 1/4096 */

/* Pore directions in the grain's normalised frame (unit vectors, 1/4096). */
static const int pol_pore[3][3] = { { 0, 4096, 0 }, { -3547, -2048, 0 }, { 3547, -2048, 0 } };

static int64_t pol_dot(const int64_t *a, const int64_t *b)
{
	return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/*
 * Paint the cone from @b to @t (1/16 voxel) of radius @rb at the base and
 * @rt at the tip (1/16 voxel) into voxels that are still 0.
 */
static void pol_cone(struct vox_volume *v, const int64_t *b, const int64_t *t, int64_t rb,
		     int64_t rt, int val)
{
	int64_t d[3] = { t[0] - b[0], t[1] - b[1], t[2] - b[2] };
	int64_t len2 = pol_dot(d, d), lo[3], hi[3];
	const uint32_t dim[3] = { v->dx, v->dy, v->dz };

	if (len2 == 0)
		return;
	for (int i = 0; i < 3; i++) {
		int64_t mn = (b[i] < t[i] ? b[i] : t[i]) - rb, mx = (b[i] > t[i] ? b[i] : t[i]) + rb;

		lo[i] = ph_floor_div(mn, 16);
		hi[i] = ph_floor_div(mx, 16) + 1;
		if (lo[i] < 0)
			lo[i] = 0;
		if (hi[i] > (int64_t)dim[i])
			hi[i] = dim[i];
	}
	for (int64_t z = lo[2]; z < hi[2]; z++)
		for (int64_t y = lo[1]; y < hi[1]; y++)
			for (int64_t x = lo[0]; x < hi[0]; x++) {
				int64_t q[3] = { 16 * x + 8 - b[0], 16 * y + 8 - b[1], 16 * z + 8 - b[2] };
				int64_t dot = pol_dot(q, d), perp, r;
				uint8_t *p = vox_volume_dst_at(v, (uint32_t)x, (uint32_t)y, (uint32_t)z);

				if (dot < 0 || dot > len2 || *p != 0)
					continue;
				perp = pol_dot(q, q) * len2 - dot * dot;        /* perp^2 * len2 */
				r = rb * len2 + (rt - rb) * dot;                /* radius * len2 */
				if (perp * len2 <= r * r)
					*p = (uint8_t)ph_clamp(val + (int)(12 * dot / len2), 1, 255);
			}
}

static void pol_spines(struct vox_volume *v)
{
	int64_t dir[POL_SPINES][3];
	struct ph_rng rng = { 0x706f6c6c656eULL };
	int n = 0;

	for (int tries = 0; tries < 20000 && n < POL_SPINES; tries++) {
		int64_t c[3], len, *u = dir[n];
		bool ok = true;

		for (int i = 0; i < 3; i++)
			c[i] = (int64_t)ph_below(&rng, 2048) - 1024;
		len = (int64_t)ph_isqrt((uint64_t)pol_dot(c, c));
		if (len < 256 || len > 1024)
			continue;
		for (int i = 0; i < 3; i++)
			u[i] = c[i] * POL_UNIT / len;
		for (int p = 0; p < 3 && ok; p++) {
			int64_t pd[3] = { pol_pore[p][0], pol_pore[p][1], pol_pore[p][2] };

			ok = pol_dot(u, pd) < (int64_t)POL_UNIT * POL_UNIT * 94 / 100;
		}
		for (int k = 0; k < n && ok; k++)
			ok = pol_dot(u, dir[k]) < (int64_t)POL_UNIT * POL_UNIT * 985 / 1000;
		if (!ok)
			continue;
		n++;
	}

	for (int k = 0; k < n; k++) {
		const int64_t *u = dir[k];
		uint32_t h = ph_hash(7, (uint32_t)k, 0);
		int64_t len = 11 + h % 6;
		int64_t base[3], tip[3];
		const int64_t ctr[3] = { POL_CX / 16, POL_CY / 16, POL_CZ / 16 };
		const int64_t ax[3] = { POL_A, POL_B, POL_C }, ext[3] = { len, len, 4 };

		for (int i = 0; i < 3; i++) {
			base[i] = ctr[i] + ax[i] * 16 * u[i] / POL_UNIT;
			tip[i] = ctr[i] + (ax[i] + ext[i]) * 16 * u[i] / POL_UNIT;
		}
		pol_cone(v, base, tip, 40, 8, 222 + (int)((h >> 8) % 22));
	}
}

static int build_pollen(struct vox_volume *v)
{
	struct ph_ell outer = ph_ell_vox(POL_CX, POL_CY, POL_CZ, POL_A, POL_B, POL_C);
	struct ph_ell inner = ph_ell_vox(POL_CX, POL_CY, POL_CZ, POL_A - 4, POL_B - 4, POL_C - 3);
	struct ph_ell nucleus = ph_ell_vox(POL_CX + 18 * PH_FP, POL_CY - 12 * PH_FP, POL_CZ, 20, 16, 5);
	struct ph_ell pore[3];
	int8_t gx[256];

	for (int p = 0; p < 3; p++) {
		int64_t px = POL_CX + (int64_t)POL_A * PH_FP * pol_pore[p][0] / POL_UNIT;
		int64_t py = POL_CY + (int64_t)POL_B * PH_FP * pol_pore[p][1] / POL_UNIT;

		pore[p] = ph_ell_vox(px, py, POL_CZ, 9, 9, 9);
	}
	for (uint32_t x = 0; x < v->dx && x < 256; x++)
		gx[x] = (int8_t)(6 * ph_wave(ph_phase(x, v->dx, 5, 900)) / 256);

	for (uint32_t z = 0; z < v->dz; z++)
		for (uint32_t y = 0; y < v->dy; y++) {
			uint8_t *row = ph_row(v, y, z);
			int tyz = 4 * ph_wave(ph_phase(y, v->dy, 4, 0)) / 256 +
				  2 * ph_wave(ph_phase(z, v->dz, 2, 1500)) / 256;
			uint32_t lo, hi;

			if (!ph_span(&outer, 1024, v, y, z, &lo, &hi, NULL))
				continue;
			ph_fill(row, lo, hi, 180, gx, tyz, 1);
			if (ph_span(&inner, 1024, v, y, z, &lo, &hi, NULL))
				ph_fill(row, lo, hi, 42, gx, tyz, 2);
			if (ph_span(&nucleus, 1024, v, y, z, &lo, &hi, NULL))
				ph_fill(row, lo, hi, 72, gx, tyz, 2);
			for (int p = 0; p < 3; p++)
				if (ph_span(&pore[p], 1024, v, y, z, &lo, &hi, NULL))
					for (uint32_t x = lo; x < hi; x++)
						if (row[x] >= 150)
							row[x] = 0;
		}
	pol_spines(v);
	return 0;
}

/* ---- marker (values and positions are a contract: see phantom.h) ---------- */

static int build_marker(struct vox_volume *v)
{
	*vox_volume_dst_at(v, 2, 3, 1) = 100;
	*vox_volume_dst_at(v, 12, 3, 1) = 150;
	*vox_volume_dst_at(v, 2, 9, 5) = 200;
	ph_box(v, 4, 11, 6, 7, 3, 4, 250);
	ph_box(v, 4, 5, 7, 11, 3, 4, 250);
	return 0;
}

/* ---- the table and the entry point ----------------------------------------- */

struct ph_kind {
	const char *name;
	uint32_t dx, dy, dz;
	int (*build)(struct vox_volume *v);
};

static const struct ph_kind ph_kinds[] = {
	{ "head", 128, 128, 128, build_head },
	{ "ic", 256, 256, 32, build_ic },
	{ "pollen", 256, 256, 32, build_pollen },
	{ "ct512", 512, 512, 128, build_head },
	{ "marker", 16, 12, 8, build_marker },
};

static void ph_noise(uint8_t *vox, size_t n, unsigned amp, uint32_t seed)
{
	struct ph_rng rng = { ph_mix64(((uint64_t)seed << 1) | 1) };
	uint32_t span = 2 * amp + 1;

	for (size_t i = 0; i < n; i++) {
		int d = (int)ph_below(&rng, span) - (int)amp;

		if (vox[i])
			vox[i] = (uint8_t)ph_clamp(vox[i] + d, 1, 255);
	}
}

int vox_phantom_new(const char *name, const struct vox_phantom_opts *opts,
		    struct vox_volume **out, struct vox_err *err)
{
	const struct ph_kind *k = NULL;
	unsigned noise = opts ? opts->noise : 0;
	struct vox_volume *v;
	int ret;

	for (size_t i = 0; name && i < sizeof(ph_kinds) / sizeof(ph_kinds[0]); i++)
		if (strcmp(name, ph_kinds[i].name) == 0)
			k = &ph_kinds[i];
	if (!k) {
		char known[128] = "";
		size_t len = 0;

		for (size_t i = 0; vox_phantom_names[i] && len < sizeof(known); i++)
			len += (size_t)snprintf(known + len, sizeof(known) - len, "%s%s",
						i ? ", " : "", vox_phantom_names[i]);
		return vox_err_set(err, -EINVAL, "unknown phantom '%s' (known: %s)",
				   name ? name : "(null)", known);
	}
	if (noise > 255)
		return vox_err_set(err, -EINVAL, "phantom %s: noise %u out of range 0..255",
				   name, noise);

	v = vox_volume_new(k->dx, k->dy, k->dz);
	if (!v)
		return vox_err_set(err, errno ? -errno : -ENOMEM, "phantom %s: cannot allocate %ux%ux%u volume",
				   name, k->dx, k->dy, k->dz);
	ret = k->build(v);
	if (ret < 0) {
		vox_volume_free(v);
		return vox_err_set(err, ret, "phantom %s: out of memory", name);
	}
	if (noise)
		ph_noise(v->dst, (size_t)k->dx * k->dy * k->dz, noise, opts->seed);
	memcpy(v->src, v->dst, (size_t)k->dx * k->dy * k->dz);
	vox_volume_dst_changed(v);
	*out = v;
	return 0;
}
