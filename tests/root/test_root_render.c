/*
 * test_root_render.c - the root's renders give voxrender's bytes, every mode at an
 * oblique angle with a VOI and a LUT: here, on in-board pairs (tree) and
 * on TCP (tree) and UART (pipeline) clusters.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdio.h>
#include <string.h>

#include "root/root.h"
#include "support/fixture.h"
#include "support/roots.h"

/* Every mode at an oblique angle, through the command language and through voxrender. */
static void renders_equal(void **state, const char *cluster)
{
	static const char *const modes[] = { "view", "shade", "integrate", "layer", "mip",
					     "minip", "mean", "cue" };
	char a[PATH_LEN], b[PATH_LEN], line[3 * PATH_LEN];
	struct vox_root *r = vox_root_new();

	assert_non_null(r);
	if (cluster) {
		snprintf(line, sizeof(line), "cluster %s", cluster);
		root_line(r, line);
	}
	root_line(r, "load phantom:head,noise=8; threshold 30; voi 4:120,0:128,10:118; lut 2");
	for (size_t i = 0; i < sizeof(modes) / sizeof(modes[0]); i++) {
		fx_path(state, "root.png", a);
		fx_path(state, "render.png", b);
		snprintf(line, sizeof(line), "render %s 30,45,10; save %s", modes[i], a);
		root_line(r, line);
		snprintf(line, sizeof(line),
			 "phantom:head,noise=8 --mode %s --rot 30,45,10 --threshold 30 --voi 4:120,0:128,10:118 --lut 2 -o %s%s%s",
			 modes[i], b, cluster ? " --cluster " : "", cluster ? cluster : "");
		run_voxrender(line);
		same_files(a, b);
	}
	root_line(r, "quit");
	assert_true(vox_root_quitting(r));
	vox_root_free(r);
}

static void test_root_renders_as_voxrender_does_here(void **state)
{
	renders_equal(state, NULL);
}

static void test_root_renders_as_voxrender_does_on_a_cluster(void **state)
{
	renders_equal(state, "2x2,pair,tree");
}

static void test_root_renders_as_voxrender_does_on_tcp_and_uart_clusters(void **state)
{
	renders_equal(state, "2x2,tcp,tree");
	renders_equal(state, "3x1,uart,pipeline");
}


int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_root_renders_as_voxrender_does_here, fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_root_renders_as_voxrender_does_on_a_cluster, fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_root_renders_as_voxrender_does_on_tcp_and_uart_clusters, fx_setup, fx_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
