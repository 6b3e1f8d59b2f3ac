/*
 * region.c - region growing by scanline flood fill (region.h).
 *
 * The work list holds runs' seeds, not voxels: a popped (x, y, z) is
 * extended left and right along x while the voxels belong, the whole run
 * labelled at once, and the rows next to it (4 for 6-connectivity, 8 for
 * 26) are scanned over the run's columns (one more each side for 26, whose
 * diagonal neighbours reach there) for the first voxel of every unlabelled
 * stretch that belongs, which is pushed.  Each voxel is labelled once and
 * each row stretch scanned a bounded number of times, so the work is
 * linear in the region's size; no division per voxel, and the list grows
 * with the region's boundary rather than its volume.
 */
#include "region.h"

#include <stdlib.h>
#include <string.h>

#include "alloc.h"
#include "args.h"

struct rg_item {
	uint32_t x, y, z;
};

struct rg_ctx {
	const uint8_t *v;
	uint8_t *label;
	size_t sy, sz;
	uint8_t lo, hi;
	struct vox_voi voi;
	struct rg_item *stack;
	size_t n, cap;
	uint64_t count;
};

static inline bool rg_in(const struct rg_ctx *c, size_t i)
{
	uint8_t v = c->v[i];

	return !c->label[i] && v >= c->lo && v <= c->hi;
}

static int rg_push(struct rg_ctx *c, uint32_t x, uint32_t y, uint32_t z)
{
	if (c->n == c->cap) {
		size_t cap = c->cap ? 2 * c->cap : 4096;
		struct rg_item *s = vox_realloc(c->stack, cap * sizeof(*s));

		if (!s)
			return -ENOMEM;
		c->stack = s;
		c->cap = cap;
	}
	c->stack[c->n++] = (struct rg_item){ x, y, z };
	return 0;
}

/* Push the first voxel of each stretch of row (y, z) in [x0, x1) that belongs. */
static int rg_scan(struct rg_ctx *c, int64_t x0, int64_t x1, int64_t y, int64_t z)
{
	const struct vox_voi *w = &c->voi;
	bool inside = false;

	if (y < w->y0 || y >= w->y1 || z < w->z0 || z >= w->z1)
		return 0;
	x0 = x0 < w->x0 ? w->x0 : x0;
	x1 = x1 > w->x1 ? w->x1 : x1;
	size_t row = (size_t)z * c->sz + (size_t)y * c->sy;
	for (int64_t x = x0; x < x1; x++) {
		bool in = rg_in(c, row + (size_t)x);

		if (in && !inside && rg_push(c, (uint32_t)x, (uint32_t)y, (uint32_t)z))
			return -ENOMEM;
		inside = in;
	}
	return 0;
}

/* Label the run through @it and scan its neighbour rows. */
static int rg_run(struct rg_ctx *c, struct rg_item it, unsigned conn)
{
	size_t row = (size_t)it.z * c->sz + (size_t)it.y * c->sy;
	int64_t a = it.x, b = it.x + 1;
	int ret = 0;

	if (!rg_in(c, row + it.x))
		return 0;       /* labelled since it was pushed */
	while (a > c->voi.x0 && rg_in(c, row + (size_t)a - 1))
		a--;
	while (b < c->voi.x1 && rg_in(c, row + (size_t)b))
		b++;
	memset(c->label + row + a, 1, (size_t)(b - a));
	c->count += (uint64_t)(b - a);
	for (int dz = -1; dz <= 1 && !ret; dz++)
		for (int dy = -1; dy <= 1 && !ret; dy++) {
			if ((dy == 0 && dz == 0) || (conn == 6 && dy != 0 && dz != 0))
				continue;
			if (conn == 26)
				ret = rg_scan(c, a - 1, b + 1, (int64_t)it.y + dy, (int64_t)it.z + dz);
			else
				ret = rg_scan(c, a, b, (int64_t)it.y + dy, (int64_t)it.z + dz);
		}
	return ret;
}

int vox_region_check(const struct vox_region_params *p, uint32_t dx, uint32_t dy, uint32_t dz,
		     struct vox_err *err)
{
	int ret = vox_voi_check(&p->voi, dx, dy, dz, err);

	if (ret)
		return ret;
	if (p->connectivity != 6 && p->connectivity != 26)
		return vox_err_set(err, -EINVAL, "region: connectivity %u (6 or 26)", p->connectivity);
	if (p->lo > p->hi)
		return vox_err_set(err, -EINVAL, "region: range %u:%u is empty", p->lo, p->hi);
	if (p->seed[0] < p->voi.x0 || p->seed[0] >= p->voi.x1 || p->seed[1] < p->voi.y0 ||
	    p->seed[1] >= p->voi.y1 || p->seed[2] < p->voi.z0 || p->seed[2] >= p->voi.z1)
		return vox_err_set(err, -EINVAL, "region: seed %u,%u,%u outside the VOI (volume %ux%ux%u)",
				   p->seed[0], p->seed[1], p->seed[2], dx, dy, dz);
	return 0;
}

/* Run the work list empty. */
static int rg_drain(struct rg_ctx *c, unsigned conn)
{
	int ret = 0;

	while (ret == 0 && c->n > 0)
		ret = rg_run(c, c->stack[--c->n], conn);
	return ret;
}

int vox_region_grow(const struct vox_volume *vol, const struct vox_region_params *p,
		    uint8_t *label, uint64_t *count, struct vox_err *err)
{
	struct rg_ctx c = { .v = vol->dst, .label = label, .sy = vol->dx,
			    .sz = (size_t)vol->dx * vol->dy, .lo = p->lo, .hi = p->hi, .voi = p->voi };
	int ret = vox_region_check(p, vol->dx, vol->dy, vol->dz, err);

	*count = 0;
	if (ret)
		return ret;
	memset(label, 0, (size_t)vol->dx * vol->dy * vol->dz);
	ret = rg_push(&c, p->seed[0], p->seed[1], p->seed[2]);
	if (ret == 0)
		ret = rg_drain(&c, p->connectivity);
	vox_free(c.stack);
	if (ret)
		return vox_err_set(err, ret, "region: out of memory for the growing front");
	*count = c.count;
	return 0;
}

/*
 * Push the voxels of slab slice @z that touch a labelled voxel of the
 * neighbour's border slice @nb (x, y within one for 26, equal for 6).
 */
static int rg_seed_border(struct rg_ctx *c, const uint8_t *nb, uint32_t z, unsigned conn)
{
	const struct vox_voi *w = &c->voi;
	const int64_t r = conn == 26 ? 1 : 0;
	size_t row = (size_t)z * c->sz;
	int ret = 0;

	if (z < w->z0 || z >= w->z1)
		return 0;
	for (int64_t y = w->y0; y < w->y1 && !ret; y++)
		for (int64_t x = w->x0; x < w->x1 && !ret; x++) {
			bool touch = false;

			if (!rg_in(c, row + (size_t)y * c->sy + (size_t)x))
				continue;
			for (int64_t ny = y - r; ny <= y + r && !touch; ny++)
				for (int64_t nx = x - r; nx <= x + r && !touch; nx++)
					touch = ny >= 0 && nx >= 0 && (size_t)ny * c->sy < c->sz &&
						(size_t)nx < c->sy &&
						nb[(size_t)ny * c->sy + (size_t)nx];
			if (touch)
				ret = rg_push(c, (uint32_t)x, (uint32_t)y, z);
		}
	return ret;
}

int vox_region_grow_slab(const uint8_t *values, uint8_t *label, uint32_t dx, uint32_t dy,
			 uint32_t nz, const struct vox_region_params *p, bool seed_here,
			 const uint8_t *below, const uint8_t *above, uint64_t *added,
			 struct vox_err *err)
{
	struct rg_ctx c = { .v = values, .label = label, .sy = dx, .sz = (size_t)dx * dy,
			    .lo = p->lo, .hi = p->hi, .voi = p->voi };
	int ret = 0;

	*added = 0;
	c.voi.z1 = c.voi.z1 > nz ? nz : c.voi.z1;
	if (c.voi.z0 >= c.voi.z1 || p->lo > p->hi)
		return 0;
	if (seed_here)
		ret = rg_push(&c, p->seed[0], p->seed[1], p->seed[2]);
	if (ret == 0 && below)
		ret = rg_seed_border(&c, below, 0, p->connectivity);
	if (ret == 0 && above)
		ret = rg_seed_border(&c, above, nz - 1, p->connectivity);
	if (ret == 0)
		ret = rg_drain(&c, p->connectivity);
	vox_free(c.stack);
	if (ret)
		return vox_err_set(err, ret, "region: out of memory for the growing front");
	*added = c.count;
	return 0;
}

int vox_region_parse_range(const char *opt, const char *arg, uint8_t *lo, uint8_t *hi,
			   struct vox_err *err)
{
	const char *colon = strchr(arg, ':');
	char a[16];
	uint32_t l, h;

	if (!colon || (size_t)(colon - arg) >= sizeof(a))
		return vox_err_set(err, -EINVAL, "--%s '%s': expected LO:HI (0..255)", opt, arg);
	memcpy(a, arg, (size_t)(colon - arg));
	a[colon - arg] = '\0';
	if (vox_arg_uint(opt, a, 0, 255, &l, err) || vox_arg_uint(opt, colon + 1, 0, 255, &h, err))
		return -EINVAL;
	if (l > h)
		return vox_err_set(err, -EINVAL, "--%s '%s': LO above HI", opt, arg);
	*lo = (uint8_t)l;
	*hi = (uint8_t)h;
	return 0;
}
