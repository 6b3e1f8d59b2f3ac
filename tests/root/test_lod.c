/*
 * test_lod.c - the level of detail (root/lod.c) and the root's `render
 * coarse`, `lod` and `rate`: the coarse frame is the coarse method's own
 * render (a second root told that method and rate), here and on a
 * cluster; the full render after it is a plain render's bytes; `rate`
 * gives voxrender --rate's bytes; forward-half (forward's coarse step)
 * has none, and forward has none in lit or alpha.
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

#include "common/method.h"
#include "root/lod.h"
#include "root/render_cli.h"
#include "root/root.h"
#include "support/args.h"
#include "support/fixture.h"
#include "support/roots.h"

#define SCENE "load phantom:head,noise=8; voi 24:104,20:108,30:100; threshold 20"

/* The root's last image, copied (caller frees), its size in *@n. */
static uint8_t *image_of(const struct vox_root *r, size_t *n)
{
	uint32_t w, h;
	const uint8_t *pix = vox_root_image(r, &w, &h);
	uint8_t *copy;

	assert_non_null(pix);
	*n = (size_t)w * h;
	copy = malloc(*n);
	assert_non_null(copy);
	memcpy(copy, pix, *n);
	return copy;
}

static void test_lod_every_method_but_forward_half_has_a_cheaper_step(void **state)
{
	enum vox_method m;
	uint32_t rate;

	(void)state;
	assert_true(vox_lod_coarse(VOX_METHOD_FORWARD, 0, VOX_MODE_MIP, &m, &rate));
	assert_int_equal(m, VOX_METHOD_FORWARD_HALF);
	assert_false(vox_lod_coarse(VOX_METHOD_FORWARD, 0, VOX_MODE_LIT, &m, &rate));
	assert_false(vox_lod_coarse(VOX_METHOD_FORWARD, 0, VOX_MODE_ALPHA, &m, &rate));
	assert_int_equal(m, VOX_METHOD_FORWARD);
	assert_false(vox_lod_coarse(VOX_METHOD_FORWARD_HALF, 0, VOX_MODE_MIP, &m, &rate));
	assert_int_equal(m, VOX_METHOD_FORWARD_HALF);
	assert_true(vox_lod_coarse(VOX_METHOD_RAYCAST_LINEAR, 0, VOX_MODE_MIP, &m, &rate));
	assert_int_equal(m, VOX_METHOD_RAYCAST_LINEAR);
	assert_int_equal(rate, 1);
	assert_true(vox_lod_coarse(VOX_METHOD_RAYCAST_LINEAR, 8, VOX_MODE_MIP, &m, &rate));
	assert_int_equal(m, VOX_METHOD_RAYCAST_LINEAR);
	assert_int_equal(rate, 1);
	assert_true(vox_lod_coarse(VOX_METHOD_RAYCAST_LINEAR, 1, VOX_MODE_MIP, &m, &rate));
	assert_int_equal(m, VOX_METHOD_RAYCAST);
	assert_int_equal(rate, 1);
	assert_true(vox_lod_coarse(VOX_METHOD_RAYCAST, 4, VOX_MODE_MIP, &m, &rate));
	assert_int_equal(m, VOX_METHOD_RAYCAST);
	assert_int_equal(rate, 1);
	assert_true(vox_lod_coarse(VOX_METHOD_RAYCAST, 1, VOX_MODE_MIP, &m, &rate));
	assert_int_equal(m, VOX_METHOD_FORWARD);
	assert_true(vox_lod_coarse(VOX_METHOD_SPLAT, 0, VOX_MODE_MIP, &m, &rate));
	assert_int_equal(m, VOX_METHOD_FORWARD);
	assert_true(vox_lod_coarse(VOX_METHOD_SHEARWARP, 0, VOX_MODE_MIP, &m, &rate));
	assert_int_equal(m, VOX_METHOD_FORWARD);
	assert_true(vox_lod_coarse(VOX_METHOD_REFERENCE, 0, VOX_MODE_MIP, &m, &rate));
	assert_int_equal(m, VOX_METHOD_RAYCAST);
	assert_true(vox_lod_coarse(VOX_METHOD_REFERENCE_LINEAR, 0, VOX_MODE_MIP, &m, &rate));
	assert_int_equal(m, VOX_METHOD_RAYCAST_LINEAR);
	assert_int_equal(rate, 1);
}

/*
 * For each method, on @cluster (NULL: here): `render coarse` gives the
 * bytes of a second root (here) told the coarse method and rate, is marked
 * coarse where there is a coarse step, and the `render` after it gives a
 * plain render's bytes.
 */
static void coarse_is_the_coarse_method(const char *cluster)
{
	static const char *const modes[] = { "mip", "mean", "view" };
	char line[256];

	for (int m = 0; m < VOX_METHOD_COUNT; m++) {
		struct vox_root *r = vox_root_new(), *ref = vox_root_new();
		uint8_t *coarse, *want, *full, *plain;
		size_t n1, n2, n3, n4;
		enum vox_method cm;
		uint32_t crate;
		const char *mode = modes[m % 3];
		bool has = vox_lod_coarse((enum vox_method)m, 0, (enum vox_mode)vox_mode_parse(mode),
					  &cm, &crate);

		assert_non_null(r);
		assert_non_null(ref);
		if (cluster) {
			snprintf(line, sizeof(line), "cluster %s", cluster);
			root_line(r, line);
		}
		snprintf(line, sizeof(line), "%s; method %s; render coarse %s 20,35,5", SCENE,
			 vox_method_name((enum vox_method)m), mode);
		root_line(r, line);
		assert_int_equal(vox_root_settings(r)->coarse, has);
		coarse = image_of(r, &n1);
		snprintf(line, sizeof(line), "%s; method %s; rate %u; render %s 20,35,5", SCENE,
			 vox_method_name(cm), crate, mode);
		root_line(ref, line);
		want = image_of(ref, &n2);
		assert_int_equal(n1, n2);
		assert_memory_equal(coarse, want, n1);
		root_line(r, "render");
		assert_false(vox_root_settings(r)->coarse);
		full = image_of(r, &n3);
		snprintf(line, sizeof(line), "%s; method %s; rate 0; render %s 20,35,5", SCENE,
			 vox_method_name((enum vox_method)m), mode);
		root_line(ref, line);
		plain = image_of(ref, &n4);
		assert_int_equal(n3, n4);
		assert_memory_equal(full, plain, n3);
		if (has && m != VOX_METHOD_SPLAT)   /* splat's coarse step may agree in a mode */
			assert_true(memcmp(coarse, full, n1) != 0);
		free(coarse);
		free(want);
		free(full);
		free(plain);
		vox_root_free(r);
		vox_root_free(ref);
	}
}

static void test_lod_render_coarse_is_the_coarse_method_here(void **state)
{
	(void)state;
	coarse_is_the_coarse_method(NULL);
}

static void test_lod_render_coarse_is_the_coarse_method_on_a_cluster(void **state)
{
	(void)state;
	coarse_is_the_coarse_method("1x2,pair");
}

/* `rate N` is voxrender's --rate N, here and on a cluster; out of range is refused. */
static void test_lod_rate_is_voxrenders_rate(void **state)
{
	char a[PATH_LEN], b[PATH_LEN], line[3 * PATH_LEN];
	struct vox_render_cli cli;
	struct vox_err err = { 0 };
	const char *clusters[] = { NULL, "1x2,pair" };

	for (unsigned c = 0; c < 2; c++) {
		struct vox_root *r = vox_root_new();
		char *argv[48];
		int argc;
		size_t na, nb;
		uint8_t *x, *y;

		fx_path(state, "root.raw", a);
		fx_path(state, "render.raw", b);
		if (clusters[c]) {
			snprintf(line, sizeof(line), "cluster %s", clusters[c]);
			root_line(r, line);
		}
		snprintf(line, sizeof(line), "%s; method raycast-linear; rate 5; render mip 10,40,0; "
			 "save-raw %s", SCENE, a);
		root_line(r, line);
		assert_int_equal(vox_root_settings(r)->rate, 5);
		assert_int_equal(vox_root_run(r, "rate 65", &err), -EINVAL);
		assert_int_equal(vox_root_settings(r)->rate, 5);
		assert_int_equal(vox_root_run(r, "render mip coarse", &err), -EINVAL);
		assert_int_equal(vox_root_run(r, "lod maybe", &err), -EINVAL);
		root_line(r, "lod off");
		assert_false(vox_root_settings(r)->lod);
		vox_root_free(r);
		snprintf(line, sizeof(line), "phantom:head,noise=8 --voi 24:104,20:108,30:100 "
			 "--threshold 20 --method raycast-linear --rate 5 --mode mip --rot 10,40,0 "
			 "--raw -o %s%s%s", b, clusters[c] ? " --cluster " : "",
			 clusters[c] ? clusters[c] : "");
		argc = args_split("voxrender", line, argv, 48);
		err = (struct vox_err){ 0 };
		if (vox_render_cli_parse(argc, argv, &cli, &err))
			fail_msg("voxrender %s: %s", line, err.msg);
		if (vox_render_cli_run(&cli, stdout, &err))
			fail_msg("voxrender %s: %s", line, err.msg);
		x = fx_read_file(a, &na);
		y = fx_read_file(b, &nb);
		assert_int_equal(na, nb);
		assert_memory_equal(x, y, na);
		free(x);
		free(y);
	}
}

static void test_lod_is_on_by_default(void **state)
{
	struct vox_root *r = vox_root_new();

	(void)state;
	assert_true(vox_root_settings(r)->lod);
	assert_int_equal(vox_root_settings(r)->rate, 0);
	vox_root_free(r);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_lod_every_method_but_forward_half_has_a_cheaper_step),
		cmocka_unit_test(test_lod_is_on_by_default),
		cmocka_unit_test(test_lod_render_coarse_is_the_coarse_method_here),
		cmocka_unit_test(test_lod_render_coarse_is_the_coarse_method_on_a_cluster),
		cmocka_unit_test_setup_teardown(test_lod_rate_is_voxrenders_rate, fx_setup,
						fx_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
