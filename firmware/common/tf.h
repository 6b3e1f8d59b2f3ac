/*
 * tf.h - transfer functions of the alpha mode: voxel value -> colour and
 * opacity (docs/geometry.md "Transparency").
 *
 * A transfer function is a table of 256 entries: the colour (r, g, b) a
 * voxel of that value emits and its opacity a per unit of depth (one
 * voxel), each 0..255 (a = 255 opaque).  A grey function has r = g = b
 * everywhere and renders to a grey PNG; a colour one to an RGB PNG.
 *
 * Specs (vox_tf_parse):
 *   ramp:LO:HI[:OPACITY][:RRGGBB]
 *       opacity 0 up to LO, rising linearly to OPACITY (0..1, default 1)
 *       at HI and held above it; colour the value as grey, or the hex
 *       colour RRGGBB scaled by value / 255 (a tinted grey)
 *   FILE
 *       a text table, one control point a line:
 *         VALUE GREY ALPHA          (a grey function)
 *         VALUE R G B ALPHA         (a colour one)
 *       whole numbers 0..255, VALUE strictly increasing, every line the
 *       same form; '#' starts a comment, blank lines are skipped.  Between
 *       points each channel is interpolated linearly (rounded to nearest),
 *       below the first and above the last held at that point's.
 *
 * All functions are reentrant and never print.
 */
#ifndef VOX_TF_H
#define VOX_TF_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "error.h"

/* The largest table file read. */
#define VOX_TF_FILE_MAX (64u * 1024)

struct vox_tf {
	bool colour;                 /* false: r == g == b for every value */
	uint8_t r[256], g[256], b[256];
	uint8_t a[256];              /* opacity per unit of depth, 255 = opaque */
};

/*
 * A ray's accumulated opacity past which the walk stops (early ray
 * termination): what lies behind can add at most 1 - VOX_TF_OPAQUE of
 * full brightness, a quarter of an 8-bit level.
 */
#define VOX_TF_OPAQUE (1.0f - 1.0f / 1024)

/* The function a render in alpha mode takes without one: ramp:0:255, grey. */
void vox_tf_default(struct vox_tf *tf);

/*
 * @spec ("ramp:..." or a FILE) into *@tf.  Returns 0, or -EINVAL with a
 * message (a ramp's bad field; a file's line and field), or the errors of
 * vox_infile_read naming the file.  On failure *@tf is untouched.
 */
int vox_tf_parse(const char *spec, struct vox_tf *tf, struct vox_err *err);

/*
 * The table text @text (NUL-terminated) of a file called @name into
 * *@tf.  Returns 0, or -EINVAL with "NAME:LINE: field N: ..." or
 * "NAME: no control points".  On failure *@tf is untouched.
 */
int vox_tf_parse_text(const char *name, const char *text, struct vox_tf *tf,
		      struct vox_err *err);

/*
 * What one sample of a ray taking @rate samples per unit of depth adds:
 * the opacity a_s = 1 - (1 - a/255)^(1/rate), so @rate samples through a
 * voxel are as opaque as its table entry, and the colour premultiplied by
 * it, c_s = (c/255) a_s.  Values at or below the render's threshold are
 * never sampled.
 */
struct vox_tf_samples {
	float a[256];
	float c[3][256];
};

void vox_tf_samples(const struct vox_tf *tf, uint32_t rate, struct vox_tf_samples *s);

/* Whether values lo..hi all have opacity 0 (a brick of them changes no ray). */
bool vox_tf_clear(const struct vox_tf *tf, uint8_t lo, uint8_t hi);

#endif
