#include "histogram.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "common/outfile.h"

/* Check @voi and [z0, z1); the part of the VOI inside the slab is [*a, *b) (maybe empty). */
static int voi_in_slab(const struct vox_voi *voi, uint32_t dx, uint32_t dy, uint32_t dz,
		       uint32_t z0, uint32_t z1, uint32_t *a, uint32_t *b,
		       struct vox_err *err)
{
	int ret = vox_voi_check(voi, dx, dy, dz, err);

	if (ret)
		return ret;
	if (z0 > z1 || z1 > dz)
		return vox_err_set(err, -EINVAL, "histogram: slices [%u, %u) not inside [0, %u)",
				   z0, z1, dz);
	*a = voi->z0 > z0 ? voi->z0 : z0;
	*b = voi->z1 < z1 ? voi->z1 : z1;
	if (*a > *b)
		*a = *b;
	return 0;
}

/* What one row of a VOI is given: its offset in the slab, its first and end column. */
typedef void voi_row_fn(void *ctx, size_t row, uint32_t x0, uint32_t x1);

/* @fn for every row of @voi inside the slab of slices [z0, z1) (voi_in_slab checks). */
static int voi_rows(const struct vox_voi *voi, uint32_t dx, uint32_t dy, uint32_t dz,
		    uint32_t z0, uint32_t z1, voi_row_fn *fn, void *ctx, struct vox_err *err)
{
	uint32_t za = 0, zb = 0;
	int ret = voi_in_slab(voi, dx, dy, dz, z0, z1, &za, &zb, err);

	if (ret)
		return ret;
	for (uint32_t z = za; z < zb; z++)
		for (uint32_t y = voi->y0; y < voi->y1; y++)
			fn(ctx, ((size_t)(z - z0) * dy + y) * dx, voi->x0, voi->x1);
	return 0;
}

struct count_ctx {
	const uint8_t *data;
	uint64_t bin[256];
};

static void count_row(void *ctx, size_t row, uint32_t x0, uint32_t x1)
{
	struct count_ctx *c = ctx;

	for (uint32_t x = x0; x < x1; x++)
		c->bin[c->data[row + x]]++;
}

int vox_histogram_count(struct vox_histogram *h, const uint8_t *data, uint32_t dx,
			uint32_t dy, uint32_t dz, uint32_t z0, uint32_t z1,
			const struct vox_voi *voi, uint8_t threshold, struct vox_err *err)
{
	struct count_ctx c = { .data = data };
	int ret = voi_rows(voi, dx, dy, dz, z0, z1, count_row, &c, err);

	if (ret)
		return ret;
	/* count everything, then drop the bins at or below the threshold */
	for (unsigned v = threshold + 1u; v < 256; v++)
		h->bin[v] += c.bin[v];
	return 0;
}

void vox_histogram_merge(struct vox_histogram *acc, const struct vox_histogram *part)
{
	for (int v = 0; v < 256; v++)
		acc->bin[v] += part->bin[v];
}

uint64_t vox_histogram_total(const struct vox_histogram *h)
{
	uint64_t n = 0;

	for (int v = 0; v < 256; v++)
		n += h->bin[v];
	return n;
}

void vox_histogram_equalise(const struct vox_histogram *h, uint8_t threshold,
			    uint8_t table[256])
{
	uint64_t n = 0, cmin = 0, c = 0, range = 254u - threshold;

	for (unsigned v = 0; v < 256; v++)
		table[v] = (uint8_t)v;
	for (unsigned v = threshold + 1u; v < 256; v++) {
		if (cmin == 0)
			cmin = h->bin[v];   /* the count of the lowest present value */
		n += h->bin[v];
	}
	if (n == cmin)
		return;                     /* empty, or a single value: identity */
	for (unsigned v = threshold + 1u; v < 256; v++) {
		uint64_t a;

		c += h->bin[v];
		/* below the lowest present value c < cmin: those map to threshold + 1 */
		a = c > cmin ? range * (c - cmin) : 0;
		/* round half up of a / (n - cmin) */
		table[v] = (uint8_t)(threshold + 1u + (2 * a + (n - cmin)) / (2 * (n - cmin)));
	}
}

int vox_histogram_gamma(double gamma, uint8_t table[256], struct vox_err *err)
{
	if (!isfinite(gamma) || gamma < 0.01 || gamma > 100)
		return vox_err_set(err, -EINVAL, "gamma %g: expected 0.01..100", gamma);
	for (int v = 0; v < 256; v++)
		table[v] = (uint8_t)floor(255.0 * pow(v / 255.0, gamma) + 0.5);
	return 0;
}

struct transform_ctx {
	const uint8_t *src;
	uint8_t *dst;
	const uint8_t *table;
};

static void transform_row(void *ctx, size_t row, uint32_t x0, uint32_t x1)
{
	struct transform_ctx *t = ctx;

	for (uint32_t x = x0; x < x1; x++)
		t->dst[row + x] = t->table[t->src[row + x]];
}

int vox_histogram_transform_slab(const uint8_t *src, uint8_t *dst, uint32_t dx, uint32_t dy,
				 uint32_t dz, uint32_t z0, uint32_t z1,
				 const struct vox_voi *voi, const uint8_t table[256],
				 struct vox_err *err)
{
	struct transform_ctx t = { src, dst, table };

	return voi_rows(voi, dx, dy, dz, z0, z1, transform_row, &t, err);
}

int vox_histogram_transform(struct vox_volume *v, const struct vox_voi *voi,
			    const uint8_t table[256], struct vox_err *err)
{
	struct vox_voi all = vox_voi_all(v->dx, v->dy, v->dz);
	int ret = vox_histogram_transform_slab(v->src, v->dst, v->dx, v->dy, v->dz, 0, v->dz,
					       voi ? voi : &all, table, err);

	if (ret == 0)
		vox_volume_dst_changed(v);
	return ret;
}

int vox_histogram_save(const char *path, const struct vox_histogram *h, const struct vox_voi *voi,
		       unsigned threshold, struct vox_err *err)
{
	struct vox_outfile f;
	char line[128];
	int ret, n;

	ret = vox_outfile_open(&f, path, err);
	if (ret)
		return ret;
	n = snprintf(line, sizeof(line),
		     "# voxfilter histogram: voi %u:%u,%u:%u,%u:%u, values > %u, %llu voxels\n",
		     voi->x0, voi->x1, voi->y0, voi->y1, voi->z0, voi->z1, threshold,
		     (unsigned long long)vox_histogram_total(h));
	ret = vox_outfile_write(&f, line, (size_t)n, err);
	for (int v = 0; v < 256 && ret == 0; v++) {
		n = snprintf(line, sizeof(line), "%d %llu\n", v, (unsigned long long)h->bin[v]);
		ret = vox_outfile_write(&f, line, (size_t)n, err);
	}
	if (ret) {
		vox_outfile_abort(&f);
		return ret;
	}
	return vox_outfile_commit(&f, err);
}
