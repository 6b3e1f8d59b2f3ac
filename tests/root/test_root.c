/*
 * test_root.c - the root controller's command language: the histogram;
 * scripts named by line; quoting; a failed command keeps the state;
 * recorded sessions and displays replay; progress and link counters; the
 * LUT editor; the voxroot program's exit status.  Renders and filters
 * against voxrender and voxfilter: test_root_render.c, test_root_filter.c.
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
#include <sys/wait.h>

#include "common/dataset.h"
#include "common/lut.h"
#include "common/volume.h"
#include "root/filter_cli.h"
#include "root/render_cli.h"
#include "link/link.h"
#include "root/root.h"
#include "support/args.h"
#include "support/fixture.h"
#include "support/program.h"
#include "support/roots.h"

static void test_root_histogram_is_voxfilters(void **state)
{
	char a[PATH_LEN], b[PATH_LEN], out[PATH_LEN], line[3 * PATH_LEN];
	struct vox_root *r = vox_root_new();

	fx_path(state, "root.hist", a);
	fx_path(state, "filter.hist", b);
	fx_path(state, "filter.nrrd", out);
	snprintf(line, sizeof(line), "load phantom:ic; threshold 5; filter mean; histogram %s", a);
	root_line(r, line);
	snprintf(line, sizeof(line), "phantom:ic %s --op mean --threshold 5 --histogram %s", out, b);
	run_voxfilter(line);
	same_files(a, b);
	vox_root_free(r);
}

static void test_root_failed_commands_keep_the_state(void **state)
{
	char bad[PATH_LEN], line[2 * PATH_LEN];
	struct vox_root *r = vox_root_new();
	struct vox_err err = { 0 };
	const uint8_t *pix;
	uint8_t *before;
	uint32_t w, h;

	root_line(r, "load phantom:marker; rot 10,20,30; render");
	pix = vox_root_image(r, &w, &h);
	assert_non_null(pix);
	before = malloc((size_t)w * h);
	memcpy(before, pix, (size_t)w * h);
	/* a truncated NRRD: refused, the object held */
	fx_path(state, "cut.nrrd", bad);
	{
		static const char cut[] =
			"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 16 12 8\nencoding: raw\n\nxx";
		fx_write_file(bad, cut, sizeof(cut) - 1);
	}
	snprintf(line, sizeof(line), "load %s", bad);
	assert_true(vox_root_run(r, line, &err) < 0);
	assert_non_null(strstr(err.msg, "load: "));
	assert_non_null(strstr(err.msg, "cut.nrrd"));
	assert_string_equal(vox_root_settings(r)->object, "phantom:marker");
	/* bad values: nothing changes */
	assert_int_equal(vox_root_run(r, "threshold 256", &err), -EINVAL);
	assert_int_equal(vox_root_settings(r)->threshold, 0);
	assert_int_equal(vox_root_run(r, "render nosuchmode 1,2,3", &err), -EINVAL);
	assert_true(vox_root_settings(r)->rot[0] == 10);
	assert_int_equal(vox_root_run(r, "voi 0:99,0:1,0:1; render", &err), -EINVAL);
	root_line(r, "voi all; render");
	pix = vox_root_image(r, &w, &h);
	assert_memory_equal(pix, before, (size_t)w * h);
	/* the language's own errors */
	assert_int_equal(vox_root_run(r, "frobnicate", &err), -EINVAL);
	assert_non_null(strstr(err.msg, "unknown command"));
	assert_int_equal(vox_root_run(r, "load", &err), -EINVAL);
	assert_non_null(strstr(err.msg, "load: takes 1 to 5 arguments, not 0"));
	assert_int_equal(vox_root_run(r, "load \"phantom:head", &err), -EINVAL);
	assert_non_null(strstr(err.msg, "unterminated quote"));
	assert_int_equal(vox_root_run(r, "filter conv", &err), -EINVAL);
	assert_non_null(strstr(err.msg, "kernel FILE"));
	free(before);
	vox_root_free(r);
}

static void test_root_quotes_comments_and_turns(void **state)
{
	char path[PATH_LEN], line[3 * PATH_LEN];
	struct vox_root *r = vox_root_new();
	const struct vox_root_settings *s = vox_root_settings(r);
	struct vox_volume *v = NULL;

	fx_path(state, "my \"odd\" name.nrrd", path);
	assert_int_equal(vox_dataset_load("phantom:marker", &v, NULL), 0);
	assert_int_equal(vox_dataset_save(v, path, false, NULL), 0);
	vox_volume_free(v);
	snprintf(line, sizeof(line), "  load \"%s/my \\\"odd\\\" name.nrrd\" ;; # a comment; quit",
		 ((struct fx *)*state)->dir);
	root_line(r, line);
	assert_false(vox_root_quitting(r));
	assert_int_equal(s->dx, 16);
	root_line(r, "rot 0,0,0; step 15; turn 0,15,0; turn 0,15,0; turn 1,0,-2");
	assert_true(s->rot[0] == 1 && s->rot[1] == 30 && s->rot[2] == -2);
	root_line(r, "quit; load phantom:head");
	assert_true(vox_root_quitting(r));
	assert_int_equal(s->dx, 16);   /* nothing after quit ran */
	vox_root_free(r);
}

static void test_root_scripts_stop_at_the_first_error_named_by_line(void **state)
{
	char script[PATH_LEN], out[PATH_LEN], text[3 * PATH_LEN];
	struct vox_root *r = vox_root_new();
	struct vox_err err = { 0 };

	fx_path(state, "demo.vox", script);
	fx_path(state, "first.png", out);
	snprintf(text, sizeof(text),
		 "# a demo\nload phantom:marker\n\nrender mip 0,30,0; save %s\nrender sideways\nsave never.png\n",
		 out);
	fx_write_file(script, text, strlen(text));
	assert_int_equal(vox_root_run_file(r, script, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "demo.vox:5: render: 'sideways'"));
	free(fx_read_file(out, &(size_t){ 0 }));
	assert_int_equal(fx_count_files(state), 2);   /* the script and first.png only */
	vox_root_free(r);
}

static void test_root_records_a_session_that_replays_to_the_same_files(void **state)
{
	char script[PATH_LEN], png[PATH_LEN], nrrd[PATH_LEN], keep[PATH_LEN], line[4 * PATH_LEN];
	struct vox_root *r = vox_root_new();
	struct vox_err err = { 0 };
	size_t n1, n2;
	uint8_t *a, *b;

	fx_path(state, "session.vox", script);
	fx_path(state, "out image.png", png);
	fx_path(state, "out.nrrd", nrrd);
	assert_int_equal(vox_root_record(r, script, &err), 0);
	snprintf(line, sizeof(line),
		 "load phantom:pollen; threshold 12; turn 0,30,0; turn 10,0,0; mode shade; render;"
		 " lut 3; save \"%s\"; bogus; filter median; save-object %s", png, nrrd);
	assert_int_equal(vox_root_run(r, line, &err), -EINVAL);   /* stops at bogus */
	root_line(r, "filter median");
	snprintf(line, sizeof(line), "save-object %s", nrrd);
	root_line(r, line);
	vox_root_free(r);
	a = fx_read_file(png, &n1);
	fx_path(state, "keep.png", keep);
	fx_write_file(keep, a, n1);
	free(a);
	remove(png);
	remove(nrrd);
	/* the replay writes the same files again (the failed command was not recorded) */
	r = vox_root_new();
	if (vox_root_run_file(r, script, &err))
		fail_msg("replay: %s", err.msg);
	vox_root_free(r);
	same_files(png, keep);
	a = fx_read_file(nrrd, &n1);
	r = vox_root_new();
	snprintf(line, sizeof(line),
		 "load phantom:pollen; filter median; save-object %s.2.nrrd", nrrd);
	root_line(r, line);
	vox_root_free(r);
	snprintf(line, sizeof(line), "%s.2.nrrd", nrrd);
	b = fx_read_file(line, &n2);
	assert_true(n1 == n2 && memcmp(a, b, n1) == 0);
	free(a);
	free(b);
}

struct heard {
	unsigned calls;
	uint32_t last_done, last_total;
	char what[16];
};

static void hear(void *arg, const char *what, uint32_t done, uint32_t total)
{
	struct heard *h = arg;

	assert_true(done >= 1 && done <= total);
	assert_true(done > h->last_done || strcmp(h->what, what));
	h->calls++;
	h->last_done = done;
	h->last_total = total;
	snprintf(h->what, sizeof(h->what), "%s", what);
}

static void test_root_reports_progress_histogram_and_link_counters(void **state)
{
	char out[PATH_LEN], line[2 * PATH_LEN];
	struct vox_root *r = vox_root_new();
	struct vox_link_stats st;
	struct heard h = { 0 };
	const uint64_t *bins;
	uint64_t total = 0;

	fx_path(state, "o.nrrd", out);
	vox_root_on_progress(r, hear, &h);
	assert_null(vox_root_histogram(r));
	root_line(r, "load phantom:marker; histogram");
	assert_int_equal(h.calls, 0);                  /* here: nothing is sent */
	assert_int_equal(vox_root_link_stats(r, &st), -ENOENT);
	bins = vox_root_histogram(r);
	assert_non_null(bins);
	for (int v = 1; v < 256; v++)
		total += bins[v];
	assert_true(total > 0 && bins[0] == 0);       /* values > threshold 0 only */
	root_line(r, "cluster 1x2,pair");
	assert_int_equal(h.calls, 8);                  /* the 8 slices loaded, one call each */
	assert_string_equal(h.what, "load");
	assert_int_equal(h.last_total, 8);
	snprintf(line, sizeof(line), "save-object %s", out);
	root_line(r, line);
	assert_string_equal(h.what, "fetch");
	assert_int_equal(h.last_done, 8);
	assert_int_equal(vox_root_link_stats(r, &st), 0);
	assert_true(st.frames_out >= 8 && st.frames_in >= 8);
	vox_root_free(r);
}

static void test_root_edits_the_lut_and_loads_an_image(void **state)
{
	char a[PATH_LEN], b[PATH_LEN], line[3 * PATH_LEN];
	struct vox_root *r = vox_root_new();
	struct vox_err err = { 0 };
	const struct vox_lut *lut = vox_root_lut(r);

	fx_path(state, "a.png", a);
	fx_path(state, "b.png", b);
	root_line(r, "lut 2; lut-entry 7 1,2,3");
	assert_true(lut->r[7] == 1 && lut->g[7] == 2 && lut->b[7] == 3);
	assert_int_equal(vox_root_settings(r)->lut, 4);
	assert_true(lut->r[8] == vox_lut_builtin(2)->r[8]);
	assert_int_equal(vox_root_run(r, "lut-entry 256 0,0,0", &err), -EINVAL);
	assert_int_equal(vox_root_run(r, "lut-entry 7 1,2", &err), -EINVAL);
	assert_non_null(strstr(err.msg, "R,G,B"));
	assert_true(lut->r[7] == 1);
	/* an image saved grey, loaded back, saved through the edited LUT: as rendering it would */
	snprintf(line, sizeof(line), "load phantom:ic; lut 0; render mip 10,0,0; save %s", a);
	root_line(r, line);
	snprintf(line, sizeof(line), "lut 3; save %s", b);
	root_line(r, line);
	snprintf(line, sizeof(line), "load-image %s; lut 3; save %s.2", a, b);
	vox_root_free(r);
	r = vox_root_new();
	root_line(r, line);
	snprintf(line, sizeof(line), "%s.2", b);
	same_files(b, line);
	snprintf(line, sizeof(line), "load-image %s", b);   /* b is RGB: refused, image kept */
	assert_int_equal(vox_root_run(r, line, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "RGB"));
	vox_root_free(r);
}

static void test_voxroot_program_exit_status_and_words(void **state)
{
	char cmd[4 * PATH_LEN], a[PATH_LEN], b[PATH_LEN], args[3 * PATH_LEN];
	int st;

	fx_path(state, "a.png", a);
	fx_path(state, "b.png", b);
	snprintf(args, sizeof(args), "-c 'load phantom:head; render mip 30,45,0; save %s; quit'", a);
	program_command(cmd, sizeof(cmd), "voxroot", args);
	st = system(cmd);
	assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
	snprintf(args, sizeof(args), "phantom:head --mode mip --rot 30,45,0 -o %s", b);
	program_command(cmd, sizeof(cmd), "voxrender", args);
	st = system(cmd);
	assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
	same_files(a, b);
	program_command(cmd, sizeof(cmd), "voxroot", "-c 'render' 2>/dev/null");
	st = system(cmd);
	assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 1);
	program_command(cmd, sizeof(cmd), "voxroot", "--script /nonexistent/x.vox 2>/dev/null");
	st = system(cmd);
	assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 1);
}

/*
 * The display is part of the session: `display png:F` is recorded with the
 * rest, the replay leaves the same screen, and a display that cannot be
 * opened fails its command and changes nothing.
 */
static void test_root_display_is_recorded_and_replays_to_the_same_screen(void **state)
{
	char script[PATH_LEN], screen[PATH_LEN], keep[PATH_LEN], line[2 * PATH_LEN];
	struct vox_root *r = vox_root_new();
	struct vox_err err = { 0 };
	size_t n;
	uint8_t *a;

	fx_path(state, "s.vox", script);
	fx_path(state, "screen.png", screen);
	fx_path(state, "keep.png", keep);
	assert_int_equal(vox_root_record(r, script, &err), 0);
	assert_int_equal(vox_root_run(r, "display udp:nowhere", &err), -EINVAL);
	assert_string_equal(vox_root_settings(r)->display, "");
	snprintf(line, sizeof(line),
		 "display png:%s; load phantom:head; threshold 30; histogram; render mip 0,40,0; "
		 "lut 1; lut-entry 255 0,255,0; quit", screen);
	root_line(r, line);
	assert_true(vox_root_quitting(r));
	vox_root_free(r);
	a = fx_read_file(screen, &n);
	fx_write_file(keep, a, n);
	free(a);
	remove(screen);
	r = vox_root_new();
	if (vox_root_run_file(r, script, &err))
		fail_msg("replay: %s", err.msg);
	vox_root_free(r);
	same_files(screen, keep);
	a = fx_read_file(script, &n);
	a = realloc(a, n + 1);
	a[n] = '\0';
	assert_non_null(strstr((char *)a, "display png:"));
	assert_null(strstr((char *)a, "udp:"));
	free(a);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_root_histogram_is_voxfilters, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_root_failed_commands_keep_the_state, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_root_quotes_comments_and_turns, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_root_scripts_stop_at_the_first_error_named_by_line,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_root_display_is_recorded_and_replays_to_the_same_screen,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_root_records_a_session_that_replays_to_the_same_files,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_root_reports_progress_histogram_and_link_counters,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_root_edits_the_lut_and_loads_an_image, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_voxroot_program_exit_status_and_words, fx_setup,
						fx_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
