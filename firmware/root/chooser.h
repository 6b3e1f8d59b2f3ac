/*
 * chooser.h - `--method auto`: the fastest method that meets an accuracy
 * floor, from the measurements `make chart` wrote (tools/sweep.c's CSV,
 * docs/figures/speed-vs-accuracy.csv, docs/accuracy.md).
 *
 * For a render of a dx*dy*dz volume in @mode at angles @rot it takes the
 * chart's rows of that mode for the measured volume nearest in voxel
 * count, and per method (and rate) the row at the measured angles nearest
 * to @rot (each angle taken modulo 360); of the methods whose PSNR there
 * is at least @min_psnr it picks the one with the least median time over
 * that volume's angles.  If none meets the floor, the most accurate one.
 * Reads the file per call; allocates nothing that outlives it.
 */
#ifndef VOX_CHOOSER_H
#define VOX_CHOOSER_H

#include <stdbool.h>
#include <stdint.h>

#include "common/error.h"
#include "common/geometry.h"
#include "common/method.h"

struct vox_choice {
	enum vox_method method;
	uint32_t rate;              /* 0 for the methods without one */
	bool met;                   /* the floor was met (else: the most accurate) */
	double psnr;                /* at the nearest measured angles, dB */
	double ms;                  /* median measured time per frame */
	char scene[32];             /* the measured volume it was judged on */
	uint32_t dx, dy, dz;
	double rot[3];              /* the measured angles nearest to the asked ones */
};

/*
 * Choose as above from the chart CSV at @csv.  Returns 0, or -ENOENT (no
 * such file: run `make chart`), -EINVAL (a bad row or header, or no row of
 * @mode) with a message naming the file and line.
 */
int vox_choose_method(const char *csv, uint32_t dx, uint32_t dy, uint32_t dz, enum vox_mode mode,
		      const double rot[3], double min_psnr, struct vox_choice *out,
		      struct vox_err *err);

#endif
