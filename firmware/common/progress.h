/*
 * progress.h - how long work tells its caller how far it is: the root's
 * loads and saves slice by slice, for a console's percentage.  A NULL
 * struct or function means nobody asked.
 */
#ifndef VOX_PROGRESS_H
#define VOX_PROGRESS_H

#include <stdint.h>

/* @what names the work ("load", "fetch"); @done of @total units are done. */
typedef void (*vox_progress_fn)(void *arg, const char *what, uint32_t done, uint32_t total);

struct vox_progress {
	vox_progress_fn fn;
	void *arg;
};

/* Report through @p if someone asked. */
static inline void vox_progress_say(const struct vox_progress *p, const char *what, uint32_t done,
				    uint32_t total)
{
	if (p && p->fn)
		p->fn(p->arg, what, done, total);
}

#endif
