/*
 * geometry.c - rotation, ID-cube size and the 16.16 view of a volume.
 *
 * The renderer never sees an angle: it gets integer steps and an integer
 * origin computed here once.  The origin is derived from the rounded steps
 * (not rounded separately) so that the centre voxel lands exactly on the
 * image centre and every slab of every node computes the same positions.
 */
#include "geometry.h"

#include <math.h>
#include <string.h>

#include "names.h"

static const char *const mode_names[VOX_MODE_COUNT] = {
	[VOX_MODE_VIEW] = "view",
	[VOX_MODE_SHADE] = "shade",
	[VOX_MODE_INTEGRATE] = "integrate",
	[VOX_MODE_LAYER] = "layer",
	[VOX_MODE_MIP] = "mip",
	[VOX_MODE_MINIP] = "minip",
	[VOX_MODE_MEAN] = "mean",
	[VOX_MODE_CUE] = "cue",
	[VOX_MODE_LIT] = "lit",
	[VOX_MODE_ALPHA] = "alpha",
};

const char *vox_mode_name(enum vox_mode mode)
{
	return vox_name_of(mode_names, VOX_MODE_COUNT, (unsigned)mode);
}

int vox_mode_parse(const char *name)
{
	return vox_name_find(mode_names, VOX_MODE_COUNT, name);
}

/* sin and cos of @deg degrees, exact at multiples of 90. */
static void geo_sincos(double deg, double *s, double *c)
{
	double q = fmod(deg, 360.0);

	if (q < 0)
		q += 360.0;
	if (q == 0.0) {
		*s = 0; *c = 1;
	} else if (q == 90.0) {
		*s = 1; *c = 0;
	} else if (q == 180.0) {
		*s = 0; *c = -1;
	} else if (q == 270.0) {
		*s = -1; *c = 0;
	} else {
		double rad = q * (M_PI / 180.0);
		*s = sin(rad);
		*c = cos(rad);
	}
}

static void geo_mul(const double a[3][3], const double b[3][3], double out[3][3])
{
	double t[3][3];

	for (int i = 0; i < 3; i++)
		for (int j = 0; j < 3; j++)
			t[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
	memcpy(out, t, sizeof(t));
}

void vox_rotation(double ax, double ay, double az, double r[3][3])
{
	double sx, cx, sy, cy, sz, cz;

	geo_sincos(ax, &sx, &cx);
	geo_sincos(ay, &sy, &cy);
	geo_sincos(az, &sz, &cz);
	const double rx[3][3] = { { 1, 0, 0 }, { 0, cx, -sx }, { 0, sx, cx } };
	const double ry[3][3] = { { cy, 0, sy }, { 0, 1, 0 }, { -sy, 0, cy } };
	const double rz[3][3] = { { cz, -sz, 0 }, { sz, cz, 0 }, { 0, 0, 1 } };
	double t[3][3];

	geo_mul(ry, rx, t);
	geo_mul(rz, t, r);
}

uint32_t vox_image_id(uint32_t dx, uint32_t dy, uint32_t dz)
{
	/* Farthest voxel centre from c = d/2 is at distance c on each axis. */
	double cx = dx / 2, cy = dy / 2, cz = dz / 2;
	double r = sqrt(cx * cx + cy * cy + cz * cz);
	/*
	 * floor(v + half + 0.5) must stay in [0, 2*half) for |v| <= r plus the
	 * accumulated 16.16 rounding (< 0.05 pixel for dims <= 4096).
	 */
	uint32_t half = (uint32_t)floor(r + 0.55) + 1;

	return 2 * half;
}

int vox_view_init(struct vox_view *view, uint32_t dx, uint32_t dy, uint32_t dz,
		  double ax, double ay, double az, uint32_t size, struct vox_err *err)
{
	double r[3][3];
	int32_t half[3];

	if (!dx || !dy || !dz || dx > 4096 || dy > 4096 || dz > 4096)
		return vox_err_set(err, -EINVAL, "volume %ux%ux%u: dimensions must be 1..4096",
				   dx, dy, dz);
	if (!isfinite(ax) || !isfinite(ay) || !isfinite(az))
		return vox_err_set(err, -EINVAL, "rotation angles must be finite numbers");
	memset(view, 0, sizeof(*view));
	view->dx = dx;
	view->dy = dy;
	view->dz = dz;
	view->id = vox_image_id(dx, dy, dz);
	if (size == 0) {
		view->w = view->h = view->id;
	} else {
		if (size < 2 || size > VOX_IMAGE_MAX)
			return vox_err_set(err, -EINVAL, "image size %u: must be 2..%u",
					   size, VOX_IMAGE_MAX);
		view->w = view->h = size;
	}
	vox_rotation(ax, ay, az, r);
	for (int a = 0; a < 3; a++)
		for (int k = 0; k < 3; k++)
			view->step[a][k] = (int32_t)lround(r[k][a] * VOX_FIX_ONE);

	half[0] = (int32_t)(view->w / 2);
	half[1] = (int32_t)(view->h / 2);
	half[2] = (int32_t)(view->id / 2);
	const int64_t c[3] = { dx / 2, dy / 2, dz / 2 };
	for (int k = 0; k < 3; k++) {
		int64_t centre = (int64_t)half[k] * VOX_FIX_ONE + VOX_FIX_ONE / 2;
		int64_t o = centre - (c[0] * view->step[0][k] + c[1] * view->step[1][k] +
				      c[2] * view->step[2][k]);
		view->origin[k] = (int32_t)o;
	}
	return 0;
}

struct vox_voi vox_voi_all(uint32_t dx, uint32_t dy, uint32_t dz)
{
	return (struct vox_voi){ 0, dx, 0, dy, 0, dz };
}

int vox_voi_check(const struct vox_voi *voi, uint32_t dx, uint32_t dy, uint32_t dz,
		  struct vox_err *err)
{
	const uint32_t lo[3] = { voi->x0, voi->y0, voi->z0 };
	const uint32_t hi[3] = { voi->x1, voi->y1, voi->z1 };
	const uint32_t d[3] = { dx, dy, dz };
	static const char axis[3] = { 'x', 'y', 'z' };

	for (int a = 0; a < 3; a++)
		if (lo[a] >= hi[a] || hi[a] > d[a])
			return vox_err_set(err, -EINVAL,
					   "VOI %c range [%u,%u) is empty or outside 0..%u",
					   axis[a], lo[a], hi[a], d[a]);
	return 0;
}

int vox_view_check(const struct vox_view *v, struct vox_err *err)
{
	if (v->w < 1 || v->w > VOX_IMAGE_MAX || v->h < 1 || v->h > VOX_IMAGE_MAX)
		return vox_err_set(err, -EINVAL, "view: image %ux%u outside 1..%u", v->w, v->h,
				   VOX_IMAGE_MAX);
	/*
	 * A rotation's entries lie in [-1, 1], so vox_view_init never makes a
	 * step above VOX_FIX_ONE.  With that bound, for any origin an i32 can
	 * hold and dimensions <= 2^12: a position origin + x sx + y sy + z sz
	 * stays below 2^31 + 3 * 2^28 in the renderer's 64-bit row set-up; a
	 * position clipped into the image (< 2^14 * 2^16 = 2^30) plus one more
	 * step (<= 2^16) stays below 2^31 in its 32-bit walk; and -step never
	 * overflows (INT32_MIN steps did).
	 */
	for (int a = 0; a < 3; a++)
		for (int k = 0; k < 3; k++)
			if (v->step[a][k] < -VOX_FIX_ONE || v->step[a][k] > VOX_FIX_ONE)
				return vox_err_set(err, -EINVAL,
						   "view: step[%d][%d] = %ld outside -%d..%d (16.16)",
						   a, k, (long)v->step[a][k], VOX_FIX_ONE,
						   VOX_FIX_ONE);
	return 0;
}
