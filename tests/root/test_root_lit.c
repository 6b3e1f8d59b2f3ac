/*
 * test_root_lit.c - the lit mode through the root's command language: the
 * same bytes as voxrender --mode lit --light, the light command's forms and
 * errors, and lit on a cluster (forward, with the render halo) equal to one process.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "root/render_cli.h"
#include "root/root.h"
#include "support/args.h"
#include "support/fixture.h"
#include "support/roots.h"

#define LINE_LEN 4096

static void test_root_lit_renders_as_voxrender_does(void **state)
{
	static const char *const lights[][2] = { { "viewer", "" }, { "1,-1,0", " --light 1,-1,0" },
						 { "0,0,-5", " --light 0,0,-5" } };
	char a[LINE_LEN], b[LINE_LEN], line[3 * LINE_LEN];
	struct vox_root *r = vox_root_new();

	assert_non_null(r);
	root_line(r, "load phantom:head,noise=8; threshold 30; mode lit");
	for (size_t i = 0; i < sizeof(lights) / sizeof(lights[0]); i++) {
		fx_path(state, "root.png", a);
		fx_path(state, "render.png", b);
		snprintf(line, sizeof(line), "light %s; rot 30,45,10; render; save %s", lights[i][0], a);
		root_line(r, line);
		snprintf(line, sizeof(line), "phantom:head,noise=8 --mode lit --rot 30,45,10 "
			 "--threshold 30%s -o %s", lights[i][1], b);
		run_voxrender(line);
		same_files(a, b);
	}
	vox_root_free(r);
}

/* eye D: perspective through the command language, the same bytes as voxrender --eye. */
static void test_root_eye_renders_as_voxrender_does(void **state)
{
	char a[LINE_LEN], b[LINE_LEN], line[3 * LINE_LEN];
	struct vox_root *r = vox_root_new();
	struct vox_err err = { 0 };

	fx_path(state, "root.png", a);
	fx_path(state, "render.png", b);
	snprintf(line, sizeof(line), "load phantom:head; threshold 40; method raycast; eye 200; "
		 "render lit 20,30,0; save %s", a);
	root_line(r, line);
	snprintf(line, sizeof(line), "phantom:head --method raycast --eye 200 --mode lit "
		 "--rot 20,30,0 --threshold 40 -o %s", b);
	run_voxrender(line);
	same_files(a, b);
	/* forward cannot: the method says so */
	assert_int_equal(vox_root_run(r, "method forward; render", &err), -EINVAL);
	assert_non_null(strstr(err.msg, "perspective"));
	vox_root_free(r);
}

static void test_root_light_rejects_what_is_no_direction(void **state)
{
	struct vox_root *r = vox_root_new();
	struct vox_err err = { 0 };
	(void)state;

	assert_int_equal(vox_root_run(r, "light 0,0,0", &err), -EINVAL);
	assert_non_null(strstr(err.msg, "not a direction"));
	memset(&err, 0, sizeof(err));
	assert_int_equal(vox_root_run(r, "light up", &err), -EINVAL);
	assert_non_null(strstr(err.msg, "light"));
	root_line(r, "light 0,3,4");
	assert_int_equal(vox_root_settings(r)->light[1], 9830);  /* 16384 * 3/5, rounded */
	assert_int_equal(vox_root_settings(r)->light[2], 13107);
	root_line(r, "light viewer");
	assert_int_equal(vox_root_settings(r)->light[2], 0);
	vox_root_free(r);
}

/* On a cluster lit renders forward (the one-slice render halo); the ray casters are refused. */
static void test_voxrender_lit_on_a_cluster_is_forward_only(void **state)
{
	char a[LINE_LEN], b[LINE_LEN], line[3 * LINE_LEN];
	struct vox_render_cli cli;
	struct vox_err err = { 0 };
	char *argv[48];
	int argc = args_split("voxrender", "phantom:head --mode lit -o x.png --nodes 2 "
			      "--method raycast", argv, 48);

	assert_int_equal(vox_render_cli_parse(argc, argv, &cli, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "forward only"));
	fx_path(state, "cluster.png", a);
	fx_path(state, "here.png", b);
	snprintf(line, sizeof(line), "phantom:head,noise=8 --mode lit --rot 30,45,10 --threshold 30 "
		 "--light 1,2,-3 --nodes 5 -o %s", a);
	run_voxrender(line);
	snprintf(line, sizeof(line), "phantom:head,noise=8 --mode lit --rot 30,45,10 --threshold 30 "
		 "--light 1,2,-3 -o %s", b);
	run_voxrender(line);
	same_files(a, b);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_root_lit_renders_as_voxrender_does, fx_setup,
						fx_teardown),
		cmocka_unit_test(test_root_light_rejects_what_is_no_direction),
		cmocka_unit_test_setup_teardown(test_root_eye_renders_as_voxrender_does, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_voxrender_lit_on_a_cluster_is_forward_only, fx_setup,
						fx_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
