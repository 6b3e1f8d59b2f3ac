/*
 * grid.c - typed samples as a file holds them (grid.h).
 */
#include "grid.h"

#include <inttypes.h>
#include <string.h>

#include "alloc.h"

size_t vox_sample_size(enum vox_sample t)
{
	switch (t) {
	case VOX_SAMPLE_U8:
	case VOX_SAMPLE_I8:
		return 1;
	case VOX_SAMPLE_U16:
	case VOX_SAMPLE_I16:
		return 2;
	case VOX_SAMPLE_U32:
	case VOX_SAMPLE_I32:
	case VOX_SAMPLE_F32:
		return 4;
	case VOX_SAMPLE_F64:
		return 8;
	}
	return 1;
}

const char *vox_sample_name(enum vox_sample t)
{
	static const char *const names[] = {
		[VOX_SAMPLE_U8] = "uint8", [VOX_SAMPLE_I8] = "int8",
		[VOX_SAMPLE_U16] = "uint16", [VOX_SAMPLE_I16] = "int16",
		[VOX_SAMPLE_U32] = "uint32", [VOX_SAMPLE_I32] = "int32",
		[VOX_SAMPLE_F32] = "float32", [VOX_SAMPLE_F64] = "float64",
	};

	return (unsigned)t < sizeof(names) / sizeof(names[0]) ? names[t] : "?";
}

void vox_grid_init(struct vox_grid *g)
{
	memset(g, 0, sizeof(*g));
	for (int i = 0; i < 3; i++)
		g->spacing[i] = 1.0;
	g->slope = 1.0;
}

void vox_grid_of_volume(struct vox_grid *g, const struct vox_volume *v)
{
	vox_grid_init(g);
	g->dim[0] = v->dx;
	g->dim[1] = v->dy;
	g->dim[2] = v->dz;
	g->data = v->dst;
}

int vox_grid_check(uint64_t dx, uint64_t dy, uint64_t dz, enum vox_sample t, const char *what,
		   struct vox_err *err)
{
	int rc = vox_volume_check_dims(dx, dy, dz, what, err);
	uint64_t bytes;

	if (rc)
		return rc;
	bytes = dx * dy * dz * vox_sample_size(t);
	if (bytes > VOX_GRID_BYTES_MAX || bytes > SIZE_MAX)
		return vox_err_set(err, -EOVERFLOW,
				   "%s: %" PRIu64 "x%" PRIu64 "x%" PRIu64 " %s samples are %" PRIu64
				   " bytes, more than the limit %llu", what ? what : "volume", dx, dy,
				   dz, vox_sample_name(t), bytes, (unsigned long long)VOX_GRID_BYTES_MAX);
	return 0;
}

int vox_grid_alloc(struct vox_grid *g, uint64_t dx, uint64_t dy, uint64_t dz, enum vox_sample t,
		   const char *what, struct vox_err *err)
{
	int rc = vox_grid_check(dx, dy, dz, t, what, err);
	void *data;

	if (rc)
		return rc;
	data = vox_calloc((size_t)(dx * dy * dz), vox_sample_size(t));
	if (!data)
		return vox_err_set(err, -ENOMEM, "%s: out of memory for %" PRIu64 "x%" PRIu64
				   "x%" PRIu64 " %s samples", what ? what : "volume", dx, dy, dz,
				   vox_sample_name(t));
	g->dim[0] = (uint32_t)dx;
	g->dim[1] = (uint32_t)dy;
	g->dim[2] = (uint32_t)dz;
	g->type = t;
	g->data = data;
	return 0;
}

size_t vox_grid_count(const struct vox_grid *g)
{
	return (size_t)g->dim[0] * g->dim[1] * g->dim[2];
}

double vox_grid_sample(const struct vox_grid *g, size_t i)
{
	const unsigned char *p = (const unsigned char *)g->data + i * vox_sample_size(g->type);
	union { uint8_t u8; int8_t i8; uint16_t u16; int16_t i16; uint32_t u32; int32_t i32;
		float f32; double f64; } u;

	memcpy(&u, p, vox_sample_size(g->type));
	switch (g->type) {
	case VOX_SAMPLE_U8: return u.u8;
	case VOX_SAMPLE_I8: return u.i8;
	case VOX_SAMPLE_U16: return u.u16;
	case VOX_SAMPLE_I16: return u.i16;
	case VOX_SAMPLE_U32: return u.u32;
	case VOX_SAMPLE_I32: return u.i32;
	case VOX_SAMPLE_F32: return u.f32;
	case VOX_SAMPLE_F64: return u.f64;
	}
	return 0;
}

void vox_grid_release(struct vox_grid *g)
{
	vox_free(g->data);
	g->data = NULL;
	memset(g->dim, 0, sizeof(g->dim));
}

void vox_grid_swap(struct vox_grid *g)
{
	size_t k = vox_sample_size(g->type), n = vox_grid_count(g);
	unsigned char *p = g->data;

	if (k == 1)
		return;
	for (size_t i = 0; i < n; i++, p += k)
		for (size_t a = 0, b = k - 1; a < b; a++, b--) {
			unsigned char t = p[a];

			p[a] = p[b];
			p[b] = t;
		}
}
