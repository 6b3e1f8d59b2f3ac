/* debounce.c - presses from a button's raw edges (debounce.h). */
#include "debounce.h"

void vox_debounce_init(struct vox_debounce *d, uint64_t quiet_ns)
{
	*d = (struct vox_debounce){ .quiet_ns = quiet_ns };
}

bool vox_debounce_edge(struct vox_debounce *d, bool rising, uint64_t ns)
{
	/* quiet since the last edge of either kind: a new contact, not a bounce */
	bool quiet = !d->seen || ns - d->last_ns >= d->quiet_ns;

	d->seen = true;
	d->last_ns = ns;
	if (rising && quiet) {
		d->presses++;
		return true;
	}
	return false;
}
