/* filter_wire.c - pe.filter parameters to filter.h's (filter_wire.h). */
#include "filter_wire.h"

#include <string.h>

#include "common/alloc.h"
#include "filter.h"

_Static_assert(VOX_FILTER_WIRE_HALO == VOX_FILTER_HALO, "the wire's halo is the filter's");

int vox_filter_wire_from(unsigned op, bool add, const struct vox_kernel *kernel,
			 int16_t weights[27], struct vox_filter_wire *w, struct vox_err *err)
{
	memset(w, 0, sizeof(*w));
	if (op >= VOX_FILTER_COUNT)
		return vox_err_set(err, -EINVAL, "filter op %u out of range", op);
	w->op = (uint8_t)(op + 1);
	w->add = add;
	w->kx = w->ky = w->kz = 1;
	if (op != VOX_FILTER_CONV || !kernel)
		return 0;
	for (unsigned i = 0; i < 27; i++) {
		if (kernel->w[i] < INT16_MIN || kernel->w[i] > INT16_MAX)
			return vox_err_set(err, -EINVAL, "kernel weight %d does not fit the wire (16 bits)",
					   (int)kernel->w[i]);
		weights[i] = (int16_t)kernel->w[i];
	}
	w->kx = w->ky = w->kz = 3;
	w->nweights = 27;
	w->weights = weights;
	w->divisor = kernel->divisor;
	return 0;
}

/* filter.h's parameters for @w; @k receives the kernel @p points to. */
static int wire_params(const struct vox_filter_wire *w, struct vox_filter_params *p,
		       struct vox_kernel *k, struct vox_err *err)
{
	if (w->op < 1 || w->op > VOX_FILTER_COUNT)
		return vox_err_set(err, -EINVAL, "filter op %u out of range", w->op);
	p->op = (enum vox_filter_op)(w->op - 1);
	p->add = w->add;
	p->kernel = NULL;
	if (p->op != VOX_FILTER_CONV)
		return vox_filter_check(p, err);
	if (w->kx != 3 || w->ky != 3 || w->kz != 3 || w->nweights != 27 || !w->weights)
		return vox_err_set(err, -EINVAL, "conv: only 3x3x3 kernels (got %ux%ux%u, %u weights)",
				   w->kx, w->ky, w->kz, w->nweights);
	if (w->bias != 0)
		return vox_err_set(err, -EINVAL, "conv: a bias is not supported");
	for (unsigned i = 0; i < 27; i++)
		k->w[i] = w->weights[i];
	k->divisor = w->divisor ? w->divisor : 1;
	p->kernel = k;
	return vox_filter_check(p, err);
}

int vox_filter_wire_slab(const struct vox_filter_wire *w, uint32_t dx, uint32_t dy, uint32_t dz,
			 const uint8_t *src, uint32_t src_z0, uint32_t src_z1, uint32_t z0,
			 uint32_t z1, const struct vox_voi *voi, uint8_t *dst,
			 struct vox_err *err)
{
	struct vox_filter_params p;
	struct vox_kernel k;
	uint32_t a = voi->z0 > z0 ? voi->z0 : z0, b = voi->z1 < z1 ? voi->z1 : z1;
	size_t slice = (size_t)dx * dy, row = voi->x1 - voi->x0;
	uint8_t *out;
	int ret = wire_params(w, &p, &k, err);

	if (ret)
		return ret;
	ret = vox_voi_check(voi, dx, dy, dz, err);
	if (ret || a >= b)
		return ret;
	out = vox_malloc((b - a) * slice);
	if (!out)
		return vox_err_set(err, -ENOMEM, "filter: out of memory");
	ret = vox_filter_slab(&p, dx, dy, dz, src, src_z0, src_z1, a, b, out, err);
	for (uint32_t z = a; z < b && ret == 0; z++)
		for (uint32_t y = voi->y0; y < voi->y1; y++)
			memcpy(dst + (z - z0) * slice + (size_t)y * dx + voi->x0,
			       out + (z - a) * slice + (size_t)y * dx + voi->x0, row);
	vox_free(out);
	return ret;
}

int vox_filter_wire_volume(const struct vox_filter_wire *w, struct vox_volume *v,
			   const struct vox_voi *voi, struct vox_err *err)
{
	struct vox_filter_params p;
	struct vox_kernel k;
	int ret = wire_params(w, &p, &k, err);

	return ret ? ret : vox_filter_volume(&p, v, voi, err);
}
