/*
 * test_root_filter.c - the root's filters give voxfilter's bytes, every
 * operation and a chain here and on in-board pairs (pipeline); on TCP
 * (tree) and UART (pipeline) clusters the ops whose wire traffic differs.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "root/root.h"
#include "support/fixture.h"
#include "support/roots.h"

/* Every filter op and a chain. */
static const char *const all_ops[] = { "mean", "median", "min", "max", "laplace", "sobel",
				       "roberts", "conv", "equalise", "gamma", "table",
				       "median,sobel", NULL };

/*
 * Over TCP and UART the ops whose parameters or exchanges differ: a chain
 * (halos both ways, twice), the histogram's reduction, the kernel and the
 * table (a link carries the same frames for the other ops; pairs run them all).
 */
static const char *const wire_ops[] = { "median,sobel", "equalise", "conv", "table", NULL };

/* The ops in @ops, through the command language and through voxfilter. */
static void filters_equal(void **state, const char *cluster, const char *const *ops)
{
	char a[PATH_LEN], b[PATH_LEN], k[PATH_LEN], t[PATH_LEN], line[4 * PATH_LEN];
	char table[256 * 4 + 1] = "";
	struct vox_root *r = vox_root_new();

	fx_path(state, "k.txt", k);
	{
		static const char kernel[] = "1 2 1 2 4 2 1 2 1 2 4 2 4 8 4 2 4 2 1 2 1 2 4 2 1 2 1 64";
		fx_write_file(k, kernel, sizeof(kernel) - 1);
	}
	for (int v = 0; v < 256; v++)
		snprintf(table + strlen(table), sizeof(table) - strlen(table), "%d ", 255 - v);
	fx_path(state, "t.txt", t);
	fx_write_file(t, table, strlen(table));
	/* one root (one cluster) for every op: each load starts from the file again */
	assert_non_null(r);
	if (cluster) {
		snprintf(line, sizeof(line), "cluster %s", cluster);
		root_line(r, line);
	}
	for (size_t i = 0; ops[i]; i++) {
		fx_path(state, "root.nrrd", a);
		fx_path(state, "filter.nrrd", b);
		snprintf(line, sizeof(line),
			 "load phantom:pollen; threshold 10; voi 8:200,0:256,2:30; add yes; kernel %s; gamma 0.5; table %s; filter %s; save-object %s",
			 k, t, ops[i], a);
		root_line(r, line);
		/* voxfilter takes only the options its operations use */
		snprintf(line, sizeof(line),
			 "phantom:pollen %s --op %s --threshold 10 --voi 8:200,0:256,2:30%s%s%s%s%s%s%s%s",
			 b, ops[i], strstr(ops[i], "sobel") || strstr(ops[i], "laplace") ||
			 strstr(ops[i], "roberts") ? " --add" : "",
			 strcmp(ops[i], "conv") ? "" : " --kernel ", strcmp(ops[i], "conv") ? "" : k,
			 strcmp(ops[i], "gamma") ? "" : " --gamma 0.5",
			 strcmp(ops[i], "table") ? "" : " --table ", strcmp(ops[i], "table") ? "" : t,
			 cluster ? " --cluster " : "", cluster ? cluster : "");
		run_voxfilter(line);
		same_files(a, b);
	}
	vox_root_free(r);
}

static void test_root_filters_as_voxfilter_does_here(void **state)
{
	filters_equal(state, NULL, all_ops);
}

static void test_root_filters_as_voxfilter_does_on_a_cluster(void **state)
{
	/*
	 * Emulated (QEMU_RUN: the Pi's builds under qemu-user, 5-10x slower) the
	 * pairs take only the wire's ops: every op still runs in one process
	 * (the test above) on that build, and on pairs natively.
	 */
	const char *qemu = getenv("QEMU_RUN");

	filters_equal(state, "1x3,pair,pipeline", qemu && *qemu ? wire_ops : all_ops);
}

static void test_root_filters_as_voxfilter_does_on_tcp_and_uart_clusters(void **state)
{
	filters_equal(state, "2x1,tcp,tree", wire_ops);
	filters_equal(state, "2x1,uart,pipeline", wire_ops);
}


int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_root_filters_as_voxfilter_does_here, fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_root_filters_as_voxfilter_does_on_a_cluster, fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_root_filters_as_voxfilter_does_on_tcp_and_uart_clusters, fx_setup, fx_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
