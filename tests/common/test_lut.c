/*
 * test_lut.c - the built-in colour tables against the seed's description,
 * and the 768-byte LUT file: round trip, layout, rejection paths.  Each
 * test gets its own directory under /tmp, removed afterwards.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <dirent.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/alloc.h"
#include "support/fixture.h"
#include "common/error.h"
#include "common/lut.h"

static struct vox_lut some_lut(void)
{
	struct vox_lut l;

	for (int i = 0; i < 256; i++) {
		l.r[i] = (uint8_t)(i * 7 + 3);
		l.g[i] = (uint8_t)(255 - i);
		l.b[i] = (uint8_t)(i ^ 0x5a);
	}
	return l;
}

/* ---- built-in tables ---------------------------------------------------- */

static void test_lut_builtin_has_four_tables_and_null_beyond(void **state)
{
	(void)state;
	for (unsigned n = 0; n < 4; n++)
		assert_non_null(vox_lut_builtin(n));
	assert_ptr_not_equal(vox_lut_builtin(0), vox_lut_builtin(1));
	assert_null(vox_lut_builtin(4));
	assert_null(vox_lut_builtin(1000));
	assert_null(vox_lut_builtin((unsigned)-1));
}

static void test_lut_builtin_0_is_grey_and_1_is_inverse_grey(void **state)
{
	const struct vox_lut *g = vox_lut_builtin(0), *inv = vox_lut_builtin(1);

	(void)state;
	assert_true(vox_lut_is_grey(g));
	assert_false(vox_lut_is_grey(inv));
	for (int i = 0; i < 256; i++) {
		assert_int_equal(inv->r[i], 255 - i);
		assert_int_equal(inv->g[i], 255 - i);
		assert_int_equal(inv->b[i], 255 - i);
	}
}

static void test_lut_builtin_2_runs_black_blue_cyan_green_yellow_red_white(void **state)
{
	const struct vox_lut *c = vox_lut_builtin(2);
	static const int knot[7][4] = {
		{ 0, 0, 0, 0 }, { 43, 0, 0, 255 }, { 85, 0, 255, 255 }, { 128, 0, 255, 0 },
		{ 170, 255, 255, 0 }, { 213, 255, 0, 0 }, { 255, 255, 255, 255 },
	};

	(void)state;
	for (int k = 0; k < 7; k++) {
		int i = knot[k][0];

		assert_int_equal(c->r[i], knot[k][1]);
		assert_int_equal(c->g[i], knot[k][2]);
		assert_int_equal(c->b[i], knot[k][3]);
	}
	/* smooth: no channel jumps by more than one knot step (255/42) per entry */
	for (int i = 1; i < 256; i++) {
		assert_true(abs(c->r[i] - c->r[i - 1]) <= 7);
		assert_true(abs(c->g[i] - c->g[i - 1]) <= 7);
		assert_true(abs(c->b[i] - c->b[i - 1]) <= 7);
	}
}

/* The seed's list for table 3, band by band: which channels ramp, and the level of the rest. */
static void test_lut_builtin_3_has_the_seed_16_bands(void **state)
{
	static const struct {
		int r, g, b; /* -1 = ramps 0..255 over the band, else held at this level */
	} band[16] = {
		{ -1, -1, -1 },  /*   0 grey */
		{ -1, 0, 0 },    /*  16 red */
		{ 0, -1, 0 },    /*  32 green */
		{ 0, 0, -1 },    /*  48 blue */
		{ -1, -1, 0 },   /*  64 yellow */
		{ 0, -1, -1 },   /*  80 cyan */
		{ -1, 0, -1 },   /*  96 magenta */
		{ -1, -1, 85 },  /* 112 red & green, third blue */
		{ 85, -1, -1 },  /* 128 green & blue, third red */
		{ -1, 85, -1 },  /* 144 blue & red, third green */
		{ -1, -1, 170 }, /* 160 red & green, two-thirds blue */
		{ 170, -1, -1 }, /* 176 green & blue, two-thirds red */
		{ -1, 170, -1 }, /* 192 blue & red, two-thirds green */
		{ -1, -1, 255 }, /* 208 red & green, full blue */
		{ 255, -1, -1 }, /* 224 green & blue, full red */
		{ -1, 255, -1 }, /* 240 blue & red, full green */
	};
	const struct vox_lut *t = vox_lut_builtin(3);

	(void)state;
	for (int k = 0; k < 16; k++)
		for (int j = 0; j < 16; j++) {
			int i = 16 * k + j, ramp = j * 255 / 15;

			assert_int_equal(t->r[i], band[k].r < 0 ? ramp : band[k].r);
			assert_int_equal(t->g[i], band[k].g < 0 ? ramp : band[k].g);
			assert_int_equal(t->b[i], band[k].b < 0 ? ramp : band[k].b);
		}
}

static void test_lut_is_grey_rejects_any_changed_entry(void **state)
{
	struct vox_lut l = *vox_lut_builtin(0);

	(void)state;
	assert_true(vox_lut_is_grey(&l));
	l.b[255] = 254;
	assert_false(vox_lut_is_grey(&l));
	l = *vox_lut_builtin(0);
	l.g[0] = 1;
	assert_false(vox_lut_is_grey(&l));
	l = *vox_lut_builtin(0);
	l.r[128] = l.g[128] = l.b[128] = 129; /* still r == g == b, but not identity */
	assert_false(vox_lut_is_grey(&l));
}

/* ---- files -------------------------------------------------------------- */

static void test_lut_save_then_load_round_trips(void **state)
{
	struct vox_lut in = some_lut(), out;
	struct vox_err err = { 0 };
	char path[PATH_LEN];

	fx_path(state, "a.lut", path);
	assert_int_equal(vox_lut_save(path, &in, &err), 0);
	memset(&out, 0, sizeof(out));
	assert_int_equal(vox_lut_load(path, &out, &err), 0);
	assert_memory_equal(&in, &out, sizeof(in));
	for (unsigned n = 0; n < 4; n++) {
		assert_int_equal(vox_lut_save(path, vox_lut_builtin(n), &err), 0);
		assert_int_equal(vox_lut_load(path, &out, &err), 0);
		assert_memory_equal(vox_lut_builtin(n), &out, sizeof(out));
	}
	assert_int_equal(fx_count_files(state), 1);
}

static void test_lut_save_writes_768_bytes_red_then_green_then_blue(void **state)
{
	struct vox_lut in = some_lut();
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	uint8_t buf[1024];
	struct stat st;
	FILE *fp;

	fx_path(state, "layout.lut", path);
	assert_int_equal(vox_lut_save(path, &in, &err), 0);
	assert_int_equal(stat(path, &st), 0);
	assert_int_equal(st.st_size, 768);
	assert_int_equal(st.st_mode & 0777, 0644);
	fp = fopen(path, "rb");
	assert_non_null(fp);
	assert_int_equal(fread(buf, 1, sizeof(buf), fp), 768);
	fclose(fp);
	assert_memory_equal(buf, in.r, 256);
	assert_memory_equal(buf + 256, in.g, 256);
	assert_memory_equal(buf + 512, in.b, 256);
}

static void test_lut_load_reads_a_file_written_elsewhere(void **state)
{
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	uint8_t buf[768];
	struct vox_lut out;

	for (int i = 0; i < 768; i++)
		buf[i] = (uint8_t)(i / 3);
	fx_path(state, "imagej.lut", path);
	fx_write_file(path, buf, sizeof(buf));
	assert_int_equal(vox_lut_load(path, &out, &err), 0);
	assert_int_equal(out.r[0], 0);
	assert_int_equal(out.r[255], 85);
	assert_int_equal(out.g[0], 85);
	assert_int_equal(out.b[255], 255);
}

static void check_wrong_size(void **state, size_t n, const char *size_text)
{
	struct vox_lut out, before;
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	uint8_t buf[2000];

	memset(buf, 7, sizeof(buf));
	fx_path(state, "bad.lut", path);
	fx_write_file(path, buf, n);
	memset(&out, 0xa5, sizeof(out));
	before = out;
	assert_int_equal(vox_lut_load(path, &out, &err), -EPROTO);
	assert_int_equal(err.code, -EPROTO);
	assert_non_null(strstr(err.msg, path));
	assert_non_null(strstr(err.msg, size_text));
	assert_memory_equal(&out, &before, sizeof(out));
}

static void test_lut_load_rejects_a_short_file_naming_file_and_size(void **state)
{
	check_wrong_size(state, 767, "767 bytes");
}

static void test_lut_load_rejects_a_long_file_naming_file_and_size(void **state)
{
	check_wrong_size(state, 769, "769 bytes");
	check_wrong_size(state, 1536, "1536 bytes");
}

static void test_lut_load_rejects_an_empty_file(void **state)
{
	check_wrong_size(state, 0, "0 bytes");
}

static void test_lut_load_of_a_missing_file_is_enoent(void **state)
{
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	struct vox_lut out;

	fx_path(state, "nope.lut", path);
	assert_int_equal(vox_lut_load(path, &out, &err), -ENOENT);
	assert_non_null(strstr(err.msg, path));
}

static void test_lut_load_of_a_directory_fails(void **state)
{
	const struct fx *f = *state;
	struct vox_err err = { 0 };
	struct vox_lut out;

	assert_int_equal(vox_lut_load(f->dir, &out, &err), -EISDIR);
	assert_non_null(strstr(err.msg, f->dir));
}

static void test_lut_save_into_a_missing_directory_fails_cleanly(void **state)
{
	struct vox_err err = { 0 };
	char path[PATH_LEN];

	fx_path(state, "no/such/dir.lut", path);
	assert_int_equal(vox_lut_save(path, vox_lut_builtin(2), &err), -ENOENT);
	assert_non_null(strstr(err.msg, path));
	assert_int_equal(fx_count_files(state), 0);
}

static void test_lut_save_replaces_an_existing_file_atomically(void **state)
{
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	struct vox_lut out;

	fx_path(state, "x.lut", path);
	fx_write_file(path, (const uint8_t *)"old", 3);
	assert_int_equal(vox_lut_save(path, vox_lut_builtin(3), &err), 0);
	assert_int_equal(vox_lut_load(path, &out, &err), 0);
	assert_memory_equal(&out, vox_lut_builtin(3), sizeof(out));
	assert_int_equal(fx_count_files(state), 1);
}

static void test_lut_save_out_of_memory_is_enomem_and_writes_nothing(void **state)
{
	struct vox_err err = { 0 };
	char path[PATH_LEN];

	fx_path(state, "oom.lut", path);
	vox_alloc_fail_after(1);
	assert_int_equal(vox_lut_save(path, vox_lut_builtin(1), &err), -ENOMEM);
	vox_alloc_fail_after(0);
	assert_int_equal(fx_count_files(state), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_lut_builtin_has_four_tables_and_null_beyond),
		cmocka_unit_test(test_lut_builtin_0_is_grey_and_1_is_inverse_grey),
		cmocka_unit_test(test_lut_builtin_2_runs_black_blue_cyan_green_yellow_red_white),
		cmocka_unit_test(test_lut_builtin_3_has_the_seed_16_bands),
		cmocka_unit_test(test_lut_is_grey_rejects_any_changed_entry),
		cmocka_unit_test_setup_teardown(test_lut_save_then_load_round_trips, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_lut_save_writes_768_bytes_red_then_green_then_blue,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_lut_load_reads_a_file_written_elsewhere,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_lut_load_rejects_a_short_file_naming_file_and_size,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_lut_load_rejects_a_long_file_naming_file_and_size,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_lut_load_rejects_an_empty_file, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_lut_load_of_a_missing_file_is_enoent, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_lut_load_of_a_directory_fails, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_lut_save_into_a_missing_directory_fails_cleanly,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_lut_save_replaces_an_existing_file_atomically,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_lut_save_out_of_memory_is_enomem_and_writes_nothing,
						fx_setup, fx_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
