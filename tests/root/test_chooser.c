/* Tests for firmware/root/chooser.c: --method auto from the chart's CSV. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <string.h>

#include "root/chooser.h"
#include "support/fixture.h"

static const char chart[] =
	"scene,dx,dy,dz,mode,method,ax,ay,az,axis,angle,ms,psnr,mean_abs,max_abs,within1,holes,extra\n"
	"head,128,128,128,mip,forward,0,0,0,x,0,1.0,99,0,0,1,0,0\n"
	"head,128,128,128,mip,forward,0,30,0,y,30,1.2,23,1,9,0.5,9,0\n"
	"head,128,128,128,mip,raycast-linear r2,0,0,0,x,0,50,99,0,0,1,0,0\n"
	"head,128,128,128,mip,raycast-linear r2,0,30,0,y,30,52,37,1,9,0.9,1,0\n"
	"head,128,128,128,mip,raycast-linear r4,0,0,0,x,0,80,99,0,0,1,0,0\n"
	"head,128,128,128,mip,raycast-linear r4,0,30,0,y,30,82,42,1,9,0.9,1,0\n"
	"head,128,128,128,mip,shear-warp,0,30,0,y,30,20,25,1,9,0.9,1,0\n"
	"head,64,64,64,mip,forward,0,30,0,y,30,0.2,60,1,9,0.5,9,0\n"
	"head,128,128,128,view,forward,0,30,0,y,30,1,20,1,9,0.5,9,0\n";

static void write_chart(void **state, char *path, const char *text)
{
	fx_path(state, "chart.csv", path);
	fx_write_file(path, text, strlen(text));
}

static void test_auto_picks_the_fastest_method_meeting_the_floor(void **state)
{
	char path[PATH_LEN];
	struct vox_choice c;
	struct vox_err err = { 0 };
	const double at30[3] = { 0, 31, 0 }, at0[3] = { 0, 359, 1 };

	write_chart(state, path, chart);
	/* 36 dB at 30 degrees: raycast-linear r2 (37 dB, 51 ms) beats r4 (42 dB, 81 ms) */
	assert_int_equal(vox_choose_method(path, 120, 130, 125, VOX_MODE_MIP, at30, 36, &c, &err), 0);
	assert_int_equal(c.method, VOX_METHOD_RAYCAST_LINEAR);
	assert_int_equal(c.rate, 2);
	assert_true(c.met);
	assert_int_equal(c.dx, 128);
	/* 40 dB: only r4 */
	assert_int_equal(vox_choose_method(path, 128, 128, 128, VOX_MODE_MIP, at30, 40, &c, &err), 0);
	assert_int_equal(c.rate, 4);
	/* near axis-aligned (359 is -1 degrees): forward is exact there and fastest */
	assert_int_equal(vox_choose_method(path, 128, 128, 128, VOX_MODE_MIP, at0, 40, &c, &err), 0);
	assert_int_equal(c.method, VOX_METHOD_FORWARD);
	/* 50 dB at 30 degrees: nothing meets it, so the most accurate */
	assert_int_equal(vox_choose_method(path, 128, 128, 128, VOX_MODE_MIP, at30, 50, &c, &err), 0);
	assert_false(c.met);
	assert_int_equal(c.rate, 4);
	/* a small volume is judged on the 64^3 measurements */
	assert_int_equal(vox_choose_method(path, 60, 70, 60, VOX_MODE_MIP, at30, 50, &c, &err), 0);
	assert_int_equal(c.dx, 64);
	assert_int_equal(c.method, VOX_METHOD_FORWARD);
	assert_true(c.met);
}

static void test_auto_names_a_missing_chart_a_bad_row_or_an_unmeasured_mode(void **state)
{
	char path[PATH_LEN];
	struct vox_choice c;
	struct vox_err err = { 0 };
	const double rot[3] = { 0, 0, 0 };

	fx_path(state, "none.csv", path);
	assert_int_equal(vox_choose_method(path, 8, 8, 8, VOX_MODE_MIP, rot, 36, &c, &err), -ENOENT);
	assert_non_null(strstr(err.msg, "make chart"));
	write_chart(state, path, "scene,dx\nhead,zz\n");
	assert_int_equal(vox_choose_method(path, 8, 8, 8, VOX_MODE_MIP, rot, 36, &c, &err), -EINVAL);
	assert_non_null(strstr(err.msg, ":2:"));
	write_chart(state, path, chart);
	assert_int_equal(vox_choose_method(path, 8, 8, 8, VOX_MODE_MEAN, rot, 36, &c, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "mean"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_auto_picks_the_fastest_method_meeting_the_floor,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(
			test_auto_names_a_missing_chart_a_bad_row_or_an_unmeasured_mode, fx_setup,
			fx_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
