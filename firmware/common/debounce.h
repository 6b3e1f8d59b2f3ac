/*
 * debounce.h - a push button's raw edges (gpio.h; libgpiod 1.6 has no
 * debounce) turned into presses, on the edges' own timestamps.
 *
 * A press is a rising edge (logical: pressed) that comes at least
 * @quiet_ns after the last edge of any kind: the bounces of a contact
 * (edges closer together than that) are one press, and the release's
 * bounces none.  Times are the kernel's event timestamps, so how late the
 * program reads them does not matter.  Plain data, no allocation.
 */
#ifndef VOX_DEBOUNCE_H
#define VOX_DEBOUNCE_H

#include <stdbool.h>
#include <stdint.h>

#define VOX_DEBOUNCE_NS_DEFAULT (30u * 1000u * 1000u)   /* 30 ms */

struct vox_debounce {
	uint64_t quiet_ns;
	uint64_t last_ns;     /* the last edge's time */
	bool seen;            /* an edge came before */
	uint64_t presses;
};

void vox_debounce_init(struct vox_debounce *d, uint64_t quiet_ns);

/* One edge at @ns (non-decreasing); true if it is a press. */
bool vox_debounce_edge(struct vox_debounce *d, bool rising, uint64_t ns);

#endif
