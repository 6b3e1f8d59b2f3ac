/*
 * grid.h - a volume's samples as a file holds them, before they become the
 * 8-bit voxels of volume.h: their type (8/16/32-bit integers, float), the
 * voxel spacing and unit, the NIfTI value scaling, and what the file says
 * about orientation.
 *
 * The readers (nrrd.h, tiff.h, nifti.h, slices.h) fill a grid; window.h maps
 * its values to 8 bits; dataset.h resamples them to cubic voxels and makes
 * the volume.  Samples are in this machine's byte order, x fastest, then y,
 * then z: sample (x, y, z) at [(z * dim[1] + y) * dim[0] + x].
 *
 * Threading: reentrant; a grid belongs to one thread.
 */
#ifndef VOX_GRID_H
#define VOX_GRID_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "error.h"
#include "volume.h"

enum vox_sample {
	VOX_SAMPLE_U8,
	VOX_SAMPLE_I8,
	VOX_SAMPLE_U16,
	VOX_SAMPLE_I16,
	VOX_SAMPLE_U32,
	VOX_SAMPLE_I32,
	VOX_SAMPLE_F32,
	VOX_SAMPLE_F64,
};

/* Largest sample buffer a reader allocates (a 1024^3 volume of 16-bit samples). */
#define VOX_GRID_BYTES_MAX (2ull << 30)

/* Length of the orientation statement, with its NUL. */
#define VOX_ORIENT_LEN 96

struct vox_grid {
	uint32_t dim[3];
	enum vox_sample type;
	void *data;                 /* owned; vox_grid_release frees it */
	bool have_spacing[3];       /* the file gave this axis' spacing */
	double spacing[3];          /* 1 where the file says nothing */
	char unit[VOX_UNIT_LEN];    /* "" when unknown */
	double slope, inter;        /* value = slope * sample + inter (slope 1, inter 0) */
	char orient[VOX_ORIENT_LEN];/* what the file says our axes point to; "" if nothing */
	char format[16];            /* "NRRD", "TIFF", "NIfTI-1", "slices" */
};

/* Bytes per sample of @t. */
size_t vox_sample_size(enum vox_sample t);

/* "uint8", "int16", "float32", ... */
const char *vox_sample_name(enum vox_sample t);

/* Set *@g to an empty grid: no data, spacing 1, slope 1, inter 0. */
void vox_grid_init(struct vox_grid *g);

/*
 * Set *@g to a view of @v's 8-bit voxels (v->dst, borrowed: @g must not be
 * released), for the writers that take a grid.
 */
void vox_grid_of_volume(struct vox_grid *g, const struct vox_volume *v);

/*
 * Check @dx x @dy x @dz samples of type @t against the volume limits
 * (vox_volume_check_dims) and VOX_GRID_BYTES_MAX without allocating.
 * Returns 0, or -EINVAL/-EOVERFLOW with a message naming @what.
 */
int vox_grid_check(uint64_t dx, uint64_t dy, uint64_t dz, enum vox_sample t, const char *what,
		   struct vox_err *err);

/*
 * Allocate zeroed samples for a @dx x @dy x @dz grid of type @t after
 * vox_grid_check; sets dim, type and data.  Returns 0 or a negative errno
 * (those of vox_grid_check, -ENOMEM) with a message naming @what; on failure
 * @g is unchanged.
 */
int vox_grid_alloc(struct vox_grid *g, uint64_t dx, uint64_t dy, uint64_t dz, enum vox_sample t,
		   const char *what, struct vox_err *err);

/* Number of samples of @g. */
size_t vox_grid_count(const struct vox_grid *g);

/* Sample @i of @g as stored, before slope/inter. */
double vox_grid_sample(const struct vox_grid *g, size_t i);

/* Free the samples (NULL data is fine); @g is left empty. */
void vox_grid_release(struct vox_grid *g);

/* Swap the bytes of every sample (a file of the other byte order). */
void vox_grid_swap(struct vox_grid *g);

#endif
