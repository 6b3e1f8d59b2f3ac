/*
 * resample.c - anisotropic voxels to cubic ones at load (resample.h).
 *
 * Output voxel i along an axis has its centre at (i + 0.5) * s in the
 * file's coordinates, which is input position p = (i + 0.5) * s / S - 0.5
 * in voxels of spacing S; it takes floor(p) and floor(p) + 1 with weights
 * from the fraction (clamped at the ends).  The weights are tabled per
 * axis, so the inner loop is eight loads and a weighted sum.
 */
#include "resample.h"

#include <inttypes.h>
#include <math.h>

#include "alloc.h"

bool vox_resample_is_cubic(const double sp[3])
{
	double lo = fmin(sp[0], fmin(sp[1], sp[2])), hi = fmax(sp[0], fmax(sp[1], sp[2]));

	return hi <= lo * 1.001;
}

int vox_resample_dims(const uint32_t dim[3], const double sp[3], uint32_t out[3], double *cube,
		      const char *what, struct vox_err *err)
{
	double s = fmin(sp[0], fmin(sp[1], sp[2])), n[3];

	if (!(s > 0))
		return vox_err_set(err, -EINVAL, "%s: voxel spacing must be positive", what);
	for (int i = 0; i < 3; i++) {
		n[i] = fmax(1.0, round(dim[i] * sp[i] / s));
		if (n[i] > VOX_DIM_MAX)
			return vox_err_set(err, -EINVAL,
					   "%s: cubic voxels of %g would make %.0f voxels along %c "
					   "(limit %u); give a coarser --spacing", what, s, n[i],
					   "xyz"[i], VOX_DIM_MAX);
		out[i] = (uint32_t)n[i];
	}
	*cube = s;
	if (!vox_volume_count(out[0], out[1], out[2]))
		return vox_err_set(err, -EOVERFLOW,
				   "%s: cubic voxels of %g make %ux%ux%u, more than %lu voxels; "
				   "give a coarser --spacing", what, s, out[0], out[1], out[2],
				   (unsigned long)VOX_VOXELS_MAX);
	return 0;
}

struct rs_tap {
	uint32_t i0, i1;
	float w1;       /* weight of i1; i0 has 1 - w1 */
};

static void rs_axis(struct rs_tap *t, uint32_t n_out, uint32_t n_in, double ratio)
{
	for (uint32_t i = 0; i < n_out; i++) {
		double p = (i + 0.5) * ratio - 0.5, f = floor(p);

		if (p <= 0) {
			t[i] = (struct rs_tap){ 0, 0, 0 };
		} else if (f >= n_in - 1) {
			t[i] = (struct rs_tap){ n_in - 1, n_in - 1, 0 };
		} else {
			t[i].i0 = (uint32_t)f;
			t[i].i1 = (uint32_t)f + 1;
			t[i].w1 = (float)(p - f);
		}
	}
}

/*
 * Only z resampled (the usual stack: fine pixels, coarse slices): each new
 * slice is two old ones blended, in 8.8 fixed point (the weight to 1/256,
 * well inside the half grey level the rounding allows).
 */
static void rs_fill_z(uint8_t *o, const uint8_t *in, size_t plane, uint32_t nz,
		      const struct rs_tap *tz)
{
	for (uint32_t z = 0; z < nz; z++, o += plane) {
		const uint8_t *p0 = in + tz[z].i0 * plane, *p1 = in + tz[z].i1 * plane;
		unsigned w1 = (unsigned)lrintf(tz[z].w1 * 256), w0 = 256 - w1;

		for (size_t i = 0; i < plane; i++)
			o[i] = (uint8_t)((p0[i] * w0 + p1[i] * w1 + 128) >> 8);
	}
}

static bool rs_identity(const struct rs_tap *t, uint32_t n_out, uint32_t n_in)
{
	if (n_out != n_in)
		return false;
	for (uint32_t i = 0; i < n_out; i++)
		if (t[i].i0 != i || t[i].w1 != 0)
			return false;
	return true;
}

/* The interpolation loop over the whole output. */
static void rs_fill(uint8_t *o, const uint8_t *in, const uint32_t dim[3], const uint32_t nd[3],
		    const struct rs_tap *tx, const struct rs_tap *ty, const struct rs_tap *tz)
{
	size_t sx = dim[0], sxy = (size_t)dim[0] * dim[1];

	for (uint32_t z = 0; z < nd[2]; z++) {
		const uint8_t *p0 = in + tz[z].i0 * sxy, *p1 = in + tz[z].i1 * sxy;
		float wz = tz[z].w1;

		for (uint32_t y = 0; y < nd[1]; y++) {
			size_t r0 = ty[y].i0 * sx, r1 = ty[y].i1 * sx;
			float wy = ty[y].w1;

			for (uint32_t x = 0; x < nd[0]; x++, o++) {
				uint32_t a = tx[x].i0, b = tx[x].i1;
				float wx = tx[x].w1;
				float c00 = p0[r0 + a] + wx * (p0[r0 + b] - p0[r0 + a]);
				float c01 = p0[r1 + a] + wx * (p0[r1 + b] - p0[r1 + a]);
				float c10 = p1[r0 + a] + wx * (p1[r0 + b] - p1[r0 + a]);
				float c11 = p1[r1 + a] + wx * (p1[r1 + b] - p1[r1 + a]);
				float c0 = c00 + wy * (c01 - c00), c1 = c10 + wy * (c11 - c10);

				*o = (uint8_t)lrintf(c0 + wz * (c1 - c0));
			}
		}
	}
}

int vox_resample_cubic(const uint8_t *in, const uint32_t dim[3], const double sp[3],
		       struct vox_volume **out, const char *what, struct vox_err *err)
{
	struct rs_tap *tap[3] = { NULL, NULL, NULL };
	struct vox_volume *v;
	uint32_t nd[3];
	double s;
	int rc = vox_resample_dims(dim, sp, nd, &s, what, err);

	if (rc)
		return rc;
	v = vox_volume_new(nd[0], nd[1], nd[2]);
	for (int i = 0; i < 3 && v; i++) {
		tap[i] = vox_calloc(nd[i], sizeof(**tap));
		if (!tap[i])
			break;
		rs_axis(tap[i], nd[i], dim[i], s / sp[i]);
	}
	if (!v || !tap[0] || !tap[1] || !tap[2]) {
		rc = vox_err_set(err, -ENOMEM, "%s: out of memory for %ux%ux%u cubic voxels",
				 what, nd[0], nd[1], nd[2]);
		vox_volume_free(v);
		goto out_free;
	}
	if (rs_identity(tap[0], nd[0], dim[0]) && rs_identity(tap[1], nd[1], dim[1]))
		rs_fill_z(v->src, in, (size_t)nd[0] * nd[1], nd[2], tap[2]);
	else
		rs_fill(v->src, in, dim, nd, tap[0], tap[1], tap[2]);
	for (int i = 0; i < 3; i++)
		v->spacing[i] = s;
	vox_volume_reload_orig(v);
	*out = v;
out_free:
	for (int i = 0; i < 3; i++)
		vox_free(tap[i]);
	return rc;
}
