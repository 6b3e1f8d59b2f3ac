/*
 * test_resample.c - anisotropic voxels to cubic ones (resample.c), and the
 * proof on a phantom of known geometry: a ball sampled on 1 x 1 x 3 voxels,
 * loaded through its NRRD spacing and rendered at many angles, is a round
 * disc of the ball's diameter every time, with no gaps between the slices
 * seen from the side.  The same file with its spacing overridden to cubic
 * (--spacing 1,1,1) renders squashed: the check can fail.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "common/resample.h"
#include "common/volume.h"
#include "root/render_cli.h"
#include "support/args.h"
#include "support/fixture.h"
#include "support/volfile.h"

static void test_resample_dims_follow_the_finest_spacing(void **state)
{
	const uint32_t dim[3] = { 100, 80, 20 };
	const double sp[3] = { 0.2, 0.2, 1.0 }, cube[3] = { 2, 2, 2.001 };
	struct vox_err err = { 0 };
	uint32_t out[3];
	double s;

	(void)state;
	assert_true(vox_resample_is_cubic(cube));
	assert_false(vox_resample_is_cubic(sp));
	assert_int_equal(vox_resample_dims(dim, sp, out, &s, "v", &err), 0);
	assert_int_equal(out[0], 100);
	assert_int_equal(out[1], 80);
	assert_int_equal(out[2], 100);
	assert_float_equal(s, 0.2, 1e-12);
	/* 4000 slices of 1 mm at 0.001 mm pixels would need 4 million slices */
	{
		const uint32_t big[3] = { 16, 16, 4000 };
		const double fine[3] = { 0.001, 0.001, 1 };

		assert_int_equal(vox_resample_dims(big, fine, out, &s, "v", &err), -EINVAL);
		assert_non_null(strstr(err.msg, "--spacing"));
	}
}

static void test_resample_interpolates_between_slices(void **state)
{
	/* two slices of 2 x 1 voxels, z spacing 2: four slices of 1 */
	const uint8_t in[4] = { 0, 100, 200, 60 };
	const uint32_t dim[3] = { 2, 1, 2 };
	const double sp[3] = { 1, 1, 2 };
	struct vox_volume *v = NULL;
	struct vox_err err = { 0 };
	unsigned long before = vox_alloc_count();

	(void)state;
	vox_alloc_fail_after(1);
	assert_int_equal(vox_resample_cubic(in, dim, sp, &v, "v", &err), -ENOMEM);
	assert_null(v);
	vox_alloc_fail_after(0);
	(void)before;
	assert_int_equal(vox_resample_cubic(in, dim, sp, &v, "v", &err), 0);
	assert_int_equal(v->dz, 4);
	/* centres at z = 0.5, 1.5, 2.5, 3.5 from input centres 1 and 3 */
	assert_int_equal(v->dst[0], 0);     /* edge: the first slice */
	assert_int_equal(v->dst[2], 50);    /* a quarter of the way */
	assert_int_equal(v->dst[3], 90);
	assert_int_equal(v->dst[4], 150);
	assert_int_equal(v->dst[6], 200);   /* edge: the last slice */
	assert_int_equal(v->dst[7], 60);
	vf_assert_spans(v);
	vox_volume_free(v);

	/* the same along x (the general trilinear loop), and both ways at once */
	{
		const uint32_t dx[3] = { 2, 1, 1 }, dxz[3] = { 2, 1, 2 };
		const double sx[3] = { 2, 1, 1 }, sxz[3] = { 2, 1, 2 };

		assert_int_equal(vox_resample_cubic(in, dx, sx, &v, "v", &err), 0);
		assert_int_equal(v->dx, 4);
		assert_int_equal(v->dst[0], 0);
		assert_int_equal(v->dst[1], 25);
		assert_int_equal(v->dst[2], 75);
		assert_int_equal(v->dst[3], 100);
		vox_volume_free(v);
		assert_int_equal(vox_resample_cubic(in, dxz, sxz, &v, "v", &err), 0);
		assert_int_equal(v->dx, 4);
		assert_int_equal(v->dz, 4);
		/* x = 1 lies a quarter of the way from x 0 to 1 (25 in slice 0, 165 in
		   slice 1), z = 2 three quarters of the way from slice 0 to slice 1 */
		assert_int_equal(v->dst[2 * 4 + 1], (int)lround(0.25 * 25 + 0.75 * 165));
		vox_volume_free(v);
	}
}

#define BALL_R 12.0
/*
 * The file's slices are 3 apart: where the ball's poles fall between them
 * the data cannot say, so the disc's extent along z is known to within one
 * slice (the sampling, not the resampling; the cubic ball is exact).
 */
#define SLICE 3.0

/*
 * A ball of radius BALL_R (value 200) centred in a 32 x 32 x 33 box, sampled
 * on 32 x 32 x (33 / @sz) voxels of 1 x 1 x @sz.
 */
static void write_ball(const char *path, int sz)
{
	static uint8_t vox[32 * 32 * 33];
	int nz = 33 / sz;
	char hdr[256];

	for (int z = 0; z < nz; z++)
		for (int y = 0; y < 32; y++)
			for (int x = 0; x < 32; x++) {
				double px = x + 0.5 - 16, py = y + 0.5 - 16, pz = (z + 0.5) * sz - 16.5;

				vox[(z * 32 + y) * 32 + x] = px * px + py * py + pz * pz <= BALL_R * BALL_R
							     ? 200 : 0;
			}
	snprintf(hdr, sizeof(hdr), "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 32 32 %d\n"
		 "spacings: 1 1 %d\nencoding: raw\n", nz, sz);
	vf_write_nrrd(path, hdr, vox, (size_t)32 * 32 * nz);
}

struct disc {
	double area, w, h;   /* lit pixels; bounding box */
	unsigned holes;      /* dark pixels well inside the disc */
};

/*
 * Render @ball in mip mode at @rot (plus @extra options) and measure the lit
 * region.  The threshold at half the ball's value draws the interpolated
 * volume's half-way surface: the ball's own boundary.
 */
static struct disc render_disc(void **state, const char *ball, const char *rot, const char *extra)
{
	struct vox_render_cli cli;
	struct vox_err err = { 0 };
	struct disc d = { 0, 0, 0, 0 };
	char line[3 * PATH_LEN], out[PATH_LEN], dims[PATH_LEN], *argv[64];
	unsigned w = 0, h = 0, x0 = ~0u, x1 = 0, y0 = ~0u, y1 = 0;
	double cx = 0, cy = 0;
	uint8_t *pix;
	size_t n;
	FILE *f;

	fx_path(state, "disc.raw", out);
	fx_path(state, "dims.txt", dims);
	snprintf(line, sizeof(line), "%s -o %s --raw --mode mip --threshold 99 --rot %s %s", ball, out, rot, extra);
	assert_int_equal(vox_render_cli_parse(args_split("voxrender", line, argv, 64), argv, &cli,
					      &err), 0);
	f = fopen(dims, "w+");
	assert_non_null(f);
	if (vox_render_cli_run(&cli, f, &err))
		fail_msg("%s: %s", line, err.msg);
	rewind(f);
	assert_int_equal(fscanf(f, "%ux%u", &w, &h), 2);
	fclose(f);
	pix = fx_read_file(out, &n);
	assert_int_equal(n, (size_t)w * h);
	for (unsigned y = 0; y < h; y++)
		for (unsigned x = 0; x < w; x++)
			if (pix[y * w + x]) {
				d.area++;
				cx += x;
				cy += y;
				x0 = x < x0 ? x : x0;
				x1 = x > x1 ? x : x1;
				y0 = y < y0 ? y : y0;
				y1 = y > y1 ? y : y1;
			}
	assert_true(d.area > 0);
	cx /= d.area;
	cy /= d.area;
	d.w = x1 - x0 + 1;
	d.h = y1 - y0 + 1;
	for (unsigned y = 0; y < h; y++)
		for (unsigned x = 0; x < w; x++)
			if (hypot(x - cx, y - cy) < BALL_R - 2 && !pix[y * w + x])
				d.holes++;
	free(pix);
	return d;
}

static void test_resample_ball_on_anisotropic_voxels_renders_round_at_every_angle(void **state)
{
	static const char *const rots[] = { "0,0,0", "90,0,0", "0,90,0", "30,45,0", "60,20,10",
					    "90,0,45", "-45,70,0", "15,-80,30" };
	const double ideal = M_PI * BALL_R * BALL_R;
	char ball[PATH_LEN], cubic[PATH_LEN];
	struct disc d, c;

	fx_path(state, "ball.nrrd", ball);
	write_ball(ball, 3);
	fx_path(state, "cubic.nrrd", cubic);
	write_ball(cubic, 1);
	for (size_t i = 0; i < sizeof(rots) / sizeof(rots[0]); i++)
		for (int m = 0; m < 2; m++) {
			/* the exact ray caster and the forward projection, each against the ball
			   sampled on cubic voxels */
			const char *method = m ? "--method forward" : "--method reference";

			d = render_disc(state, ball, rots[i], method);
			c = render_disc(state, cubic, rots[i], method);
			print_message("rot %-9s %-18s disc %gx%g area %g holes %u, cubic ball %gx%g "
				      "area %g holes %u (ideal disc %.0f)\n", rots[i], method, d.w, d.h,
				      d.area, d.holes, c.w, c.h, c.area, c.holes, ideal);
			/*
			 * Holes: none from the ray caster; the forward projection leaves
			 * some at a few angles in any volume (the cubic ball's too), and
			 * the resampled one may not leave more.
			 */
			if (fabs(d.w - d.h) > SLICE || fabs(d.w - c.w) > SLICE ||
			    fabs(d.h - c.h) > SLICE || fabs(d.area / c.area - 1) > 0.1 ||
			    (m == 0 && d.holes) || d.holes > c.holes + c.area / 50)
				fail_msg("rot %s %s: %gx%g area %g, %u holes; the cubic ball: %gx%g "
					 "area %g", rots[i], method, d.w, d.h, d.area, d.holes, c.w,
					 c.h, c.area);
		}
	/* taken as cubic, the same file seen from the side is a third as tall as wide */
	d = render_disc(state, ball, "90,0,0", "--spacing 1,1,1");
	assert_true(d.w > 2 * d.h);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_resample_dims_follow_the_finest_spacing),
		cmocka_unit_test_setup_teardown(test_resample_interpolates_between_slices, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(
			test_resample_ball_on_anisotropic_voxels_renders_round_at_every_angle,
			fx_setup, fx_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
