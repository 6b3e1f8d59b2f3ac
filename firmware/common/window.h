/*
 * window.h - the window/level that maps a grid's values (grid.h: samples
 * times slope plus intercept) to the 8-bit voxels: LO maps to 0, HI to 255,
 * linearly between, clipped outside.
 *
 * Chosen automatically as the 0.5 and 99.5 percentiles of the values (exact
 * for 8- and 16-bit samples; for 32-bit and float samples to 1/65536 of the
 * range), or given (--window LO:HI).  8-bit samples without scaling need no
 * window: they are the voxels as they are.
 *
 * Threading: reentrant.
 */
#ifndef VOX_WINDOW_H
#define VOX_WINDOW_H

#include <stdbool.h>
#include <stdint.h>

#include "error.h"
#include "grid.h"

struct vox_window {
	double lo, hi;     /* value mapped to 0 and to 255; lo < hi */
	bool automatic;    /* the percentiles chose it */
};

/* True if @g's values are already 0..255 voxels (uint8, slope 1, intercept 0). */
bool vox_window_identity(const struct vox_grid *g);

/*
 * The 0.5 / 99.5 percentile window of @g's values into *@w (automatic set).
 * NaN and infinite samples are not counted.  A grid of one value gets
 * [v, v + 1].  Returns 0, -EINVAL if no sample is finite, or -ENOMEM (the
 * 65536-bin count), with a message.
 */
int vox_window_auto(const struct vox_grid *g, struct vox_window *w, struct vox_err *err);

/* Map every value of @g through @w into @out (vox_grid_count(g) bytes); NaN maps to 0. */
void vox_window_apply(const struct vox_grid *g, const struct vox_window *w, uint8_t *out);

/*
 * The full-range histogram of @g's values: 256 equal bins from the least
 * finite value *@lo to the greatest *@hi (the last bin holds *@hi; all in
 * bin 0 when there is one value).  NaN and infinities are not counted.
 * Returns 0, or -EINVAL if no value is finite.
 */
int vox_window_histogram(const struct vox_grid *g, uint64_t bin[256], double *lo, double *hi,
			 struct vox_err *err);

/*
 * Parse "LO:HI" (two numbers, LO < HI) into *@w (automatic false).  Returns
 * 0 or -EINVAL with a message naming @opt.
 */
int vox_window_parse(const char *opt, const char *s, struct vox_window *w, struct vox_err *err);

#endif
