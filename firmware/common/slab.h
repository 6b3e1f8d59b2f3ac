/*
 * slab.h - how slices are shared out: contiguous, balanced slabs.
 *
 * Slab i of n over dz slices is [floor(i*dz/n), floor((i+1)*dz/n)): any dz
 * and any 1 <= n <= dz (the seed needed dz divisible by n); sizes differ by
 * at most one.
 */
#ifndef VOX_SLAB_H
#define VOX_SLAB_H

#include <stdint.h>

/* Bounds of slab @i of @n over @dz slices.  Returns 0, or -EINVAL if n == 0, n > dz or i >= n. */
int vox_slab_bounds(uint32_t dz, uint32_t n, uint32_t i, uint32_t *z0, uint32_t *z1);

#endif
