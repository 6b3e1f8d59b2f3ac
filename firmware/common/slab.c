#include "slab.h"

#include <errno.h>

int vox_slab_bounds(uint32_t dz, uint32_t n, uint32_t i, uint32_t *z0, uint32_t *z1)
{
	if (n == 0 || n > dz || i >= n)
		return -EINVAL;
	*z0 = (uint32_t)((uint64_t)i * dz / n);
	*z1 = (uint32_t)((uint64_t)(i + 1) * dz / n);
	return 0;
}
