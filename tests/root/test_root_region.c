/*
 * test_root_region.c - the root's `region` and `distance` commands
 * (firmware/root/root.c): the same measurements on a local object and on
 * a cluster, the menus' one-word answers, refusals, and the region drawn
 * in its own colour in saved renders (pixels of its projection in the
 * region colour, every other pixel unchanged).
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

#include "common/alloc.h"
#include "common/measure.h"
#include "common/png.h"
#include "common/region.h"
#include "root/root.h"
#include "support/fixture.h"

#define D 40

struct results {
	char text[4096];
	unsigned lines;
};

static void on_result(void *arg, const char *line)
{
	struct results *res = arg;
	size_t n = strlen(res->text);

	snprintf(res->text + n, sizeof(res->text) - n, "%s\n", line);
	res->lines++;
}

/* Two balls, 200 (radius 10) and 120 (radius 6), apart, on 10: as a raw file; its spec in @spec. */
static void write_object(void **state, char *spec, uint8_t *vox)
{
	char path[4096];

	memset(vox, 10, (size_t)D * D * D);
	for (int z = 0; z < D; z++)
		for (int y = 0; y < D; y++)
			for (int x = 0; x < D; x++) {
				if ((x - 14) * (x - 14) + (y - 20) * (y - 20) + (z - 18) * (z - 18) <= 100)
					vox[(z * D + y) * D + x] = 200;
				if ((x - 31) * (x - 31) + (y - 22) * (y - 22) + (z - 25) * (z - 25) <= 36)
					vox[(z * D + y) * D + x] = 120;
			}
	fx_path(state, "balls.raw", path);
	fx_write_file(path, vox, (size_t)D * D * D);
	snprintf(spec, 4200, "raw:%ux%ux%u:%s", D, D, D, path);
}

static struct vox_root *root_with(struct results *res)
{
	struct vox_root *r = vox_root_new();

	assert_non_null(r);
	memset(res, 0, sizeof(*res));
	vox_root_on_result(r, on_result, res);
	return r;
}

static void run(struct vox_root *r, const char *line)
{
	struct vox_err err = { 0 };

	if (vox_root_run(r, line, &err))
		fail_msg("voxroot -c '%s': %s", line, err.msg);
}

/* The measurement line of @res without its ", N rounds, T ms" tail. */
static void measurement(const struct results *res, char *out, size_t len)
{
	const char *tail = strstr(res->text, " round");

	assert_non_null(tail);
	while (tail > res->text && *tail != ',')
		tail--;
	snprintf(out, len, "%.*s", (int)(tail - res->text), res->text);
}

static void test_region_reports_one_process_measurements_here_and_on_a_cluster(void **state)
{
	static const char *const clusters[] = { "1x1,pair", "1x3,pair", "1x5,pair,tree" };
	uint8_t *vox = malloc((size_t)D * D * D), *label = malloc((size_t)D * D * D);
	char spec[4200], line[4400], want[512], got[512], small[64];
	struct vox_volume *v = vox_volume_new(D, D, D);
	uint64_t n120 = 0;
	struct vox_region_params p = { { 14, 20, 18 }, 150, 255, 26, vox_voi_all(D, D, D) };
	const double sp[3] = { 1, 1, 1 };
	struct results res;
	struct vox_measure m;
	struct vox_root *r;
	uint64_t count;

	write_object(state, spec, vox);
	memcpy(v->dst, vox, (size_t)D * D * D);
	assert_int_equal(vox_region_grow(v, &p, label, &count, NULL), 0);
	assert_int_equal(vox_measure_label(label, D, D, D, sp, &m, NULL), 0);
	assert_true(vox_measure_format(&m, "", want, sizeof(want)) > 0);

	for (size_t i = 0; i < (size_t)D * D * D; i++)
		n120 += vox[i] == 120;
	snprintf(small, sizeof(small), "region: %llu voxels,", (unsigned long long)n120);
	r = root_with(&res);
	snprintf(line, sizeof(line), "load %s; region 14,20,18 150:255 26", spec);
	run(r, line);
	assert_int_equal(res.lines, 1);
	measurement(&res, got, sizeof(got));
	assert_string_equal(got, want);
	assert_non_null(strstr(res.text, ", 1 round, "));
	vox_root_free(r);

	for (size_t i = 0; i < sizeof(clusters) / sizeof(clusters[0]); i++) {
		r = root_with(&res);
		snprintf(line, sizeof(line), "cluster %s; load %s; region 14,20,18 150:255 26",
			 clusters[i], spec);
		run(r, line);
		measurement(&res, got, sizeof(got));
		print_message("%s: %s", clusters[i], res.text);
		assert_string_equal(got, want);
		/* the menu's answer is one word: the same command */
		res.text[0] = '\0';
		run(r, "region \"14,20,18 150:255 26\"");
		measurement(&res, got, sizeof(got));
		assert_string_equal(got, want);
		/* the other ball, only through its bounds */
		res.text[0] = '\0';
		run(r, "region 31,22,25 100:130");
		assert_non_null(strstr(res.text, small));
		vox_root_free(r);
	}
	vox_volume_free(v);
	free(vox);
	free(label);
}

static void test_distance_and_bad_region_commands(void **state)
{
	uint8_t *vox = malloc((size_t)D * D * D);
	char spec[4200], line[4400];
	struct vox_err err = { 0 };
	struct results res;
	struct vox_root *r = root_with(&res);

	assert_int_equal(vox_root_run(r, "region 1,2,3 1:2", &err), -ENOENT);
	write_object(state, spec, vox);
	snprintf(line, sizeof(line), "load %s; distance 0,0,0 3,4,12; distance \"1,1,1 1,1,2\"", spec);
	run(r, line);
	assert_string_equal(res.text, "distance: 13 voxels\ndistance: 1 voxels\n");
	assert_int_equal(vox_root_run(r, "region 40,0,0 1:2", &err), -EINVAL);
	assert_non_null(strstr(err.msg, "inside"));
	assert_int_equal(vox_root_run(r, "region 1,2,3 9:1", &err), -EINVAL);
	assert_int_equal(vox_root_run(r, "region 1,2,3 1:9 8", &err), -EINVAL);
	assert_non_null(strstr(err.msg, "6 or 26"));
	assert_int_equal(vox_root_run(r, "region 1,2,3", &err), -EINVAL);
	assert_int_equal(vox_root_run(r, "region \"1,2,3 1:9 6 7\"", &err), -EINVAL);
	assert_int_equal(vox_root_run(r, "distance 1,2,3", &err), -EINVAL);
	assert_int_equal(res.lines, 2);   /* no refusal reported a result */
	vox_root_free(r);
	free(vox);
}

/* Read the PNG @path: its pixels (caller frees) and channels. */
static uint8_t *read_png(const char *path, uint32_t *w, uint32_t *h, unsigned *ch)
{
	uint8_t *pix = NULL;
	struct vox_err err = { 0 };

	if (vox_png_read(path, &pix, w, h, ch, &err))
		fail_msg("%s", err.msg);
	return pix;
}

/*
 * After `region`, a saved render marks the region's projection in the
 * region colour (shaded by the render's value), every other pixel as
 * before; `region off` gives the plain render back.  Here and on a cluster.
 */
static void test_renders_show_the_region_in_its_colour(void **state)
{
	static const char *const where[] = { "", "cluster 1x3,pair; " };
	uint8_t *vox = malloc((size_t)D * D * D);
	char spec[4200], line[4200 + 3 * 4096 + 200], plain[4096], marked[4096], again[4096];

	write_object(state, spec, vox);
	fx_path(state, "plain.png", plain);
	fx_path(state, "marked.png", marked);
	fx_path(state, "again.png", again);
	for (size_t k = 0; k < 2; k++) {
		struct results res;
		struct vox_root *r = root_with(&res);
		uint32_t w, h, w2, h2, w3, h3, mw, mh;
		unsigned ch, ch2, ch3, nmark = 0;
		uint8_t colour[3], *a, *b, *c;
		const uint8_t *mark;

		snprintf(line, sizeof(line), "%sload %s; mode mip; rot 0,0,0; render; save %s; "
			 "region 31,22,25 100:130 6; render; save %s", where[k], spec, plain, marked);
		run(r, line);
		mark = vox_root_region_mark(r, colour);
		assert_non_null(mark);
		assert_non_null(vox_root_image(r, &mw, &mh));
		a = read_png(plain, &w, &h, &ch);
		b = read_png(marked, &w2, &h2, &ch2);
		assert_int_equal(ch, 1);
		assert_int_equal(ch2, 3);
		assert_int_equal(w, w2);
		assert_int_equal(h, h2);
		assert_int_equal(w, mw);
		for (size_t i = 0; i < (size_t)w * h; i++) {
			uint8_t want[3] = { a[i], a[i], a[i] };

			if (mark[i]) {
				vox_png_mark_rgb(a[i], colour, want);
				nmark++;
				/* the small ball seen along z: a MIP of 120 */
				assert_int_equal(a[i], 120);
			}
			if (memcmp(b + 3 * i, want, 3))
				fail_msg("%s: pixel %zu is %u,%u,%u, not %u,%u,%u", where[k], i, b[3 * i],
					 b[3 * i + 1], b[3 * i + 2], want[0], want[1], want[2]);
		}
		/* the ball of radius 6 seen from the front: its disc of columns */
		assert_true(nmark > 100 && nmark < 13 * 13);
		assert_true(colour[0] != colour[1]);
		snprintf(line, sizeof(line), "region off; render; save %s", again);
		run(r, line);
		assert_null(vox_root_region_mark(r, NULL));
		c = read_png(again, &w3, &h3, &ch3);
		assert_int_equal(ch3, 1);
		assert_memory_equal(a, c, (size_t)w * h);
		vox_free(a);
		vox_free(b);
		vox_free(c);
		vox_root_free(r);
	}
	free(vox);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(
			test_region_reports_one_process_measurements_here_and_on_a_cluster, fx_setup,
			fx_teardown),
		cmocka_unit_test_setup_teardown(test_distance_and_bad_region_commands, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_renders_show_the_region_in_its_colour,
						fx_setup, fx_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
