/* budget.c - memory budget sums and the check (budget.h). */
#include "budget.h"

#include <unistd.h>

#include "image.h"
#include "volume.h"

uint64_t vox_budget_default(int cores)
{
	long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
	uint64_t ram;

	if (pages <= 0 || page <= 0)
		return 256 * VOX_BUDGET_MIB;
	ram = (uint64_t)pages * (uint64_t)page;
	return ram / VOX_BUDGET_RAM_SHARE / (uint64_t)(cores > 0 ? cores : 1);
}

uint64_t vox_budget_slab(uint32_t dx, uint32_t dy, uint32_t dz)
{
	/* dx*dy < 2^64; times dz can wrap only for dz*dx*dy >= 2^64, so bound first */
	if (dx > VOX_DIM_MAX || dy > VOX_DIM_MAX || dz > VOX_DIM_MAX)
		return UINT64_MAX;
	return 2 * (uint64_t)dx * dy * dz + (uint64_t)dy * dz * sizeof(struct vox_rowspan);
}

uint64_t vox_budget_image(uint32_t w, uint32_t h, enum vox_mode mode, unsigned copies)
{
	if (w > VOX_IMAGE_MAX || h > VOX_IMAGE_MAX || copies > 16)
		return UINT64_MAX;
	/* <= 16 * 2^28 * 9 < 2^36 */
	return (uint64_t)copies * w * h * vox_image_pixel_bytes(mode);
}

uint64_t vox_budget_filter(uint32_t dx, uint32_t dy, uint32_t dz)
{
	if (dx > VOX_DIM_MAX || dy > VOX_DIM_MAX || dz > VOX_DIM_MAX)
		return UINT64_MAX;
	return (uint64_t)dx * dy * ((uint64_t)dz + 2);
}

int vox_budget_check(uint64_t limit, uint64_t need, const char *what, struct vox_err *err)
{
	if (!limit || need <= limit)
		return 0;
	return vox_err_set(err, -ENOMEM,
			   "%s needs %llu MiB, above the node memory limit of %llu MiB "
			   "(voxnode --mem-limit)",
			   what, (unsigned long long)((need + VOX_BUDGET_MIB - 1) / VOX_BUDGET_MIB),
			   (unsigned long long)(limit / VOX_BUDGET_MIB));
}
