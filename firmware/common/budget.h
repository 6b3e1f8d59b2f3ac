/*
 * budget.h - a node's memory budget: what a setup, a render or a filter
 * will allocate, worked out from the request's sizes before any of it is,
 * and the check against the node's limit (voxnode --mem-limit MIB,
 * docs/reliability.md).  The root runs the same sums against the limit the
 * node reported in its hello, so it refuses before it sends.
 *
 * Every size is computed in 64 bits from values each below 2^32, so
 * products of two fit (< 2^64) and the sums here of a few such products
 * are kept below 2^63 by the dimension bounds (VOX_DIM_MAX, VOX_IMAGE_MAX):
 * nothing wraps for any value a frame can carry.
 *
 * Reentrant; no allocation.
 */
#ifndef VOX_BUDGET_H
#define VOX_BUDGET_H

#include <stdint.h>

#include "error.h"
#include "geometry.h"

#define VOX_BUDGET_MIB       (UINT64_C(1) << 20)
#define VOX_BUDGET_MIB_MAX   0xffffffu   /* what the hello's 24-bit field can say (16 TiB) */
#define VOX_BUDGET_RAM_SHARE 2u          /* default: 1/2 of the board's RAM, split over its cores */

/*
 * The default per-node limit in bytes for a board of @cores instances:
 * physical RAM (sysconf) / VOX_BUDGET_RAM_SHARE / cores; 256 MiB if the
 * RAM cannot be read.
 */
uint64_t vox_budget_default(int cores);

/* Bytes a slab of dx*dy*dz costs a node: both voxel sets and the row summary. */
uint64_t vox_budget_slab(uint32_t dx, uint32_t dy, uint32_t dz);

/*
 * Bytes a render of a w*h @mode image costs a node over its slab: @copies
 * images (its own, and one per child for the merge: 1 + children, <= 16).
 */
uint64_t vox_budget_image(uint32_t w, uint32_t h, enum vox_mode mode, unsigned copies);

/* Bytes a filter of a slab of dx*dy*dz costs over the slab: the source copy with halos. */
uint64_t vox_budget_filter(uint32_t dx, uint32_t dy, uint32_t dz);

/*
 * Refuse @need bytes for @what ("render: a 16384x16384 mean image") over
 * @limit (0: no limit).  Returns 0 or -ENOMEM with a message naming the
 * need and the limit in MiB.
 */
int vox_budget_check(uint64_t limit, uint64_t need, const char *what, struct vox_err *err);

#endif
