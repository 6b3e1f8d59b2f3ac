/* Tests for firmware/root/render_cli.c and the voxrender program. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/png.h"
#include "common/dataset.h"
#include "common/nrrd.h"
#include "common/volume.h"
#include "root/render_cli.h"
#include "support/args.h"
#include "support/fixture.h"
#include "support/scene.h"

/* The test directory (tests/support/fixture.h), one for the whole group. */
static const char *tmpdir;

static int setup(void **state)
{
	int rc = fx_setup(state);

	if (rc == 0)
		tmpdir = ((struct fx *)*state)->dir;
	return rc;
}

static int parse(struct vox_render_cli *cli, struct vox_err *err, const char *line)
{
	char *argv[64];
	int argc = args_split("voxrender", line, argv, 64);

	return vox_render_cli_parse(argc, argv, cli, err);
}

static void test_cli_parses_every_option(void **state)
{
	struct vox_render_cli cli;
	struct vox_err err = { 0 };
	(void)state;

	assert_int_equal(parse(&cli, &err, "in.nrrd -o out.png"), 0);
	assert_string_equal(cli.input, "in.nrrd");
	assert_int_equal(cli.mode, VOX_MODE_VIEW);
	assert_int_equal(cli.slabs, 1);
	assert_int_equal(cli.frames, 1);
	assert_true(cli.skip_empty);
	assert_int_equal(cli.method, VOX_METHOD_FORWARD);
	assert_int_equal(cli.cue, 100);
	assert_int_equal(parse(&cli, &err, "in -o o --mode cue --cue 40 --method reference-linear"), 0);
	assert_int_equal(cli.mode, VOX_MODE_CUE);
	assert_int_equal(cli.cue, 40);
	assert_int_equal(cli.method, VOX_METHOD_REFERENCE_LINEAR);
	assert_int_equal(parse(&cli, &err, "in -o o --mode minip --method reference"), 0);
	assert_int_equal(cli.mode, VOX_MODE_MINIP);
	assert_int_equal(cli.method, VOX_METHOD_REFERENCE);
	assert_int_equal(cli.rate, 0);
	assert_false(cli.method_auto);
	assert_int_equal(parse(&cli, &err, "in -o o --method auto --min-psnr 40 --chart c.csv"), 0);
	assert_true(cli.method_auto);
	assert_true(cli.min_psnr == 40);
	assert_string_equal(cli.chart, "c.csv");
	assert_int_equal(parse(&cli, &err, "in -o o --method raycast-linear --rate 5"), 0);
	assert_int_equal(cli.method, VOX_METHOD_RAYCAST_LINEAR);
	assert_int_equal(cli.rate, 5);
	assert_int_equal(parse(&cli, &err, "in -o o --method splat"), 0);
	assert_int_equal(cli.method, VOX_METHOD_SPLAT);
	assert_int_equal(parse(&cli, &err, "in -o o --mode mean --method forward --cue 0"), 0);
	assert_int_equal(cli.mode, VOX_MODE_MEAN);
	assert_int_equal(cli.cue, 0);
	assert_int_equal(parse(&cli, &err,
			       "--mode mip --rot 10,-20.5,30 --threshold 40 --zcut 7 "
			       "--voi 1:5,2:6,0:3 --slabs 4 --size 99 --lut 2 --raw --frames 3 "
			       "--step 0,5,1 --no-skip phantom:head -o x.raw"), 0);
	assert_int_equal(cli.mode, VOX_MODE_MIP);
	assert_true(cli.rot[1] == -20.5);
	assert_int_equal(cli.threshold, 40);
	assert_int_equal(cli.zcut, 7);
	assert_true(cli.have_voi);
	assert_int_equal(cli.voi.x0, 1);
	assert_int_equal(cli.voi.y1, 6);
	assert_int_equal(cli.voi.z1, 3);
	assert_int_equal(cli.slabs, 4);
	assert_int_equal(cli.size, 99);
	assert_string_equal(cli.lut, "2");
	assert_true(cli.raw);
	assert_int_equal(cli.frames, 3);
	assert_true(cli.step[2] == 1);
	assert_false(cli.skip_empty);
	assert_int_equal(parse(&cli, &err, "--help"), 0);
	assert_true(cli.common.help);
	assert_int_equal(parse(&cli, &err, "--version"), 0);
	assert_true(cli.common.version);
}

static void test_cli_names_the_bad_option(void **state)
{
	static const struct { const char *line, *needle; } bad[] = {
		{ "in -o o --mode foo", "--mode" },
		{ "in -o o --method nosuch", "--method" },
		{ "in -o o --rate 0", "--rate" },
		{ "in -o o --rate 65", "--rate" },
		{ "in -o o --cue 101", "--cue" },
		{ "in -o o --cue x", "--cue" },
		{ "in -o o --rot 1,2", "--rot" },
		{ "in -o o --rot 1,2,x", "--rot" },
		{ "in -o o --threshold 256", "--threshold" },
		{ "in -o o --threshold -1", "--threshold" },
		{ "in -o o --slabs 0", "--slabs" },
		{ "in -o o --size 1", "--size" },
		{ "in -o o --voi 1:2,3:4", "--voi" },
		{ "in -o o --voi 1:2,3:4,5:x", "--voi" },
		{ "in -o o --frames 0", "--frames" },
		{ "in -o o --bogus", "--bogus" },
		{ "-o o", "INPUT" },
		{ "in", "-o" },
		{ "in extra -o o", "extra" },
	};
	(void)state;

	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		struct vox_render_cli cli;
		struct vox_err err = { 0 };
		assert_int_equal(parse(&cli, &err, bad[i].line), -EINVAL);
		if (!strstr(err.msg, bad[i].needle))
			fail_msg("'%s': message '%s' does not name '%s'", bad[i].line, err.msg,
				 bad[i].needle);
	}
}

static void test_cli_frame_names_number_a_series(void **state)
{
	struct vox_render_cli cli = { .output = "dir.v1/turn.png", .frames = 1 };
	char buf[64];
	(void)state;

	assert_int_equal(vox_render_cli_frame_path(&cli, 0, buf, sizeof(buf)), 0);
	assert_string_equal(buf, "dir.v1/turn.png");
	cli.frames = 12;
	assert_int_equal(vox_render_cli_frame_path(&cli, 7, buf, sizeof(buf)), 0);
	assert_string_equal(buf, "dir.v1/turn-0007.png");
	cli.output = "dir.v1/turn";
	assert_int_equal(vox_render_cli_frame_path(&cli, 11, buf, sizeof(buf)), 0);
	assert_string_equal(buf, "dir.v1/turn-0011");
	assert_int_equal(vox_render_cli_frame_path(&cli, 11, buf, 8), -ENAMETOOLONG);
}

static void test_cli_run_writes_the_rendered_pixels(void **state)
{
	struct vox_volume *v = scene_volume(20, 14, 9);
	char vol[128], out[128], line[512], buf[64];
	struct vox_render_cli cli;
	struct vox_err err = { 0 };
	uint32_t w, h, pw, ph;
	unsigned ch;
	uint8_t *want, *got, *png;
	size_t len;
	FILE *o;
	(void)state;

	scene_fill_random(v, 3, 30);
	snprintf(vol, sizeof(vol), "%s/v.nrrd", tmpdir);
	assert_int_equal(vox_dataset_save(v, vol, true, &err), 0);
	want = scene_render(v, &(struct scene){ .mode = VOX_MODE_SHADE, .rot = { 10, 20, 30 },
						.threshold = 60 }, 3, &w, &h);

	snprintf(out, sizeof(out), "%s/img.raw", tmpdir);
	snprintf(line, sizeof(line), "%s -o %s --mode shade --rot 10,20,30 --threshold 60 "
		 "--slabs 3 --raw", vol, out);
	assert_int_equal(parse(&cli, &err, line), 0);
	o = fmemopen(buf, sizeof(buf), "w");
	assert_int_equal(vox_render_cli_run(&cli, o, &err), 0);
	fclose(o);
	char dims[32];
	snprintf(dims, sizeof(dims), "%ux%u\n", w, h);
	assert_string_equal(buf, dims);
	got = fx_read_file(out, &len);
	assert_int_equal(len, (size_t)w * h);
	assert_memory_equal(got, want, len);
	free(got);

	snprintf(out, sizeof(out), "%s/img.png", tmpdir);
	snprintf(line, sizeof(line), "%s -o %s --mode shade --rot 10,20,30 --threshold 60", vol, out);
	assert_int_equal(parse(&cli, &err, line), 0);
	assert_int_equal(vox_render_cli_run(&cli, stdout, &err), 0);
	assert_int_equal(vox_png_read(out, &png, &pw, &ph, &ch, &err), 0);
	assert_int_equal(pw, w);
	assert_int_equal(ch, 1);
	assert_memory_equal(png, want, (size_t)w * h);
	vox_free(png);

	/* colour LUT: RGB */
	snprintf(line, sizeof(line), "%s -o %s --lut 3", vol, out);
	assert_int_equal(parse(&cli, &err, line), 0);
	assert_int_equal(vox_render_cli_run(&cli, stdout, &err), 0);
	assert_int_equal(vox_png_read(out, &png, &pw, &ph, &ch, &err), 0);
	assert_int_equal(ch, 3);
	vox_free(png);
	free(want);
	vox_volume_free(v);
}

static void test_cli_run_writes_a_turntable_series(void **state)
{
	char out[128], line[512], path[160];
	struct vox_render_cli cli;
	struct vox_err err = { 0 };
	struct stat st;
	uint32_t w, h;
	(void)state;

	snprintf(out, sizeof(out), "%s/turn.raw", tmpdir);
	snprintf(line, sizeof(line), "phantom:marker -o %s --frames 4 --step 0,90,0 --raw", out);
	assert_int_equal(parse(&cli, &err, line), 0);
	assert_int_equal(vox_render_cli_run(&cli, stdout, &err), 0);
	for (int k = 0; k < 4; k++) {
		snprintf(path, sizeof(path), "%s/turn-%04d.raw", tmpdir, k);
		assert_int_equal(stat(path, &st), 0);
	}
	snprintf(path, sizeof(path), "%s/turn-0004.raw", tmpdir);
	assert_int_not_equal(stat(path, &st), 0);
	/* frame 1 is the (0,90,0) view */
	struct vox_volume *v = NULL;
	assert_int_equal(vox_dataset_load("phantom:marker", &v, &err), 0);
	uint8_t *want = scene_render(v, &(struct scene){ .rot = { 0, 90, 0 } }, 1, &w, &h);
	size_t len;
	snprintf(path, sizeof(path), "%s/turn-0001.raw", tmpdir);
	uint8_t *got = fx_read_file(path, &len);
	assert_int_equal(len, (size_t)w * h);
	assert_memory_equal(got, want, len);
	free(got);
	free(want);
	vox_volume_free(v);
}

/*
 * --method reference at a quarter turn gives the forward pixels
 * (reference.h), in every mode; --cue reaches the render.
 */
static void test_cli_run_renders_with_the_chosen_method(void **state)
{
	char out[128], line[512];
	struct vox_render_cli cli;
	struct vox_err err = { 0 };
	struct vox_volume *v = NULL;
	uint32_t w, h;
	size_t len;
	(void)state;

	assert_int_equal(vox_dataset_load("phantom:marker", &v, &err), 0);
	snprintf(out, sizeof(out), "%s/ref.raw", tmpdir);
	for (int m = 0; m < VOX_MODE_COUNT; m++) {
		if (m == VOX_MODE_ALPHA)
			continue;       /* the reference has no alpha mode */
		uint8_t *want = scene_render(v, &(struct scene){ .mode = (enum vox_mode)m,
								 .rot = { 0, 90, 0 }, .cue = 30 },
					     1, &w, &h);
		snprintf(line, sizeof(line), "phantom:marker -o %s --mode %s --rot 0,90,0 --cue 30 "
			 "--method reference --slabs 3 --raw", out, vox_mode_name((enum vox_mode)m));
		assert_int_equal(parse(&cli, &err, line), 0);
		assert_int_equal(vox_render_cli_run(&cli, stdout, &err), 0);
		uint8_t *got = fx_read_file(out, &len);
		assert_int_equal(len, (size_t)w * h);
		assert_memory_equal(got, want, len);
		free(got);
		free(want);
	}
	/* the linear reference runs too (its pixels are tested in tests/node/test_reference.c) */
	snprintf(line, sizeof(line), "phantom:marker -o %s --rot 10,20,30 --method reference-linear --raw",
		 out);
	assert_int_equal(parse(&cli, &err, line), 0);
	assert_int_equal(vox_render_cli_run(&cli, stdout, &err), 0);
	/*
	 * --method raycast --rate 8 is the nearest reference (raycast.h), on a noisy marker where
	 * the default rate 2 differs from it: the rate reaches the render
	 */
	vox_volume_free(v);
	assert_int_equal(vox_dataset_load("phantom:marker,noise=40", &v, &err), 0);
	uint8_t *want = scene_render_ref(v, &(struct scene){ .mode = VOX_MODE_MIP, .rot = { 10, 20, 30 } },
					 0, 1, &w, &h);
	snprintf(line, sizeof(line), "phantom:marker,noise=40 -o %s --mode mip --rot 10,20,30 "
		 "--method raycast --rate 8 --slabs 2 --raw", out);
	assert_int_equal(parse(&cli, &err, line), 0);
	assert_int_equal(vox_render_cli_run(&cli, stdout, &err), 0);
	uint8_t *got = fx_read_file(out, &len);
	assert_int_equal(len, (size_t)w * h);
	assert_memory_equal(got, want, len);
	free(got);
	free(want);
	vox_volume_free(v);
}

static void test_cli_run_reports_bad_input_by_name(void **state)
{
	char line[512], out[128], bad[128];
	struct vox_render_cli cli;
	struct vox_err err = { 0 };
	FILE *f;
	(void)state;

	snprintf(out, sizeof(out), "%s/o.png", tmpdir);
	snprintf(bad, sizeof(bad), "%s/short.raw", tmpdir);
	f = fopen(bad, "wb");
	fputs("abc", f);
	fclose(f);
	snprintf(line, sizeof(line), "raw:4x4x4:%s -o %s", bad, out);
	assert_int_equal(parse(&cli, &err, line), 0);
	assert_int_not_equal(vox_render_cli_run(&cli, stdout, &err), 0);
	assert_non_null(strstr(err.msg, "short.raw"));

	snprintf(line, sizeof(line), "phantom:marker -o %s --voi 0:17,0:12,0:8", out);
	assert_int_equal(parse(&cli, &err, line), 0);
	assert_int_equal(vox_render_cli_run(&cli, stdout, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "x range"));

	snprintf(line, sizeof(line), "phantom:marker -o %s --slabs 9", out);
	assert_int_equal(parse(&cli, &err, line), 0);
	assert_int_equal(vox_render_cli_run(&cli, stdout, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "--slabs"));

	snprintf(line, sizeof(line), "phantom:marker -o %s --lut %s", out, bad);
	assert_int_equal(parse(&cli, &err, line), 0);
	assert_int_not_equal(vox_render_cli_run(&cli, stdout, &err), 0);
	assert_non_null(strstr(err.msg, "short.raw"));
}

static void test_cli_refuses_an_output_that_is_the_input_before_any_work(void **state)
{
	struct vox_render_cli cli;
	char in[512], link[512], line[1200];
	struct vox_err err = { 0 };
	struct vox_volume *v = NULL;
	uint8_t *before, *after;
	size_t nb, na;
	(void)state;

	snprintf(in, sizeof(in), "%s/in.nrrd", tmpdir);
	snprintf(link, sizeof(link), "%s/alias.png", tmpdir);
	assert_int_equal(vox_dataset_load("phantom:marker", &v, &err), 0);
	assert_int_equal(vox_nrrd_save(v, in, false, &err), 0);
	vox_volume_free(v);
	before = fx_read_file(in, &nb);
	snprintf(line, sizeof(line), "%s -o %s", in, in);
	assert_int_equal(parse(&cli, &err, line), 0);
	assert_int_equal(vox_render_cli_run(&cli, stdout, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "the output is the input"));
	/* a symlink to the input is the input, and so is one frame of several */
	assert_int_equal(symlink(in, link), 0);
	snprintf(line, sizeof(line), "%s -o %s", in, link);
	assert_int_equal(parse(&cli, &err, line), 0);
	assert_int_equal(vox_render_cli_run(&cli, stdout, &err), -EINVAL);
	after = fx_read_file(in, &na);
	assert_int_equal(na, nb);
	assert_memory_equal(after, before, nb);
	free(before);
	free(after);
	unlink(link);
	unlink(in);
}

static void test_cli_parses_cluster_and_nodes(void **state)
{
	struct vox_render_cli cli;
	struct vox_err err = { 0 };
	(void)state;

	assert_int_equal(parse(&cli, &err, "in.nrrd -o o.png"), 0);
	assert_null(cli.common.cluster);
	assert_int_equal(parse(&cli, &err, "in.nrrd -o o.png --cluster 2x2,tcp,tree"), 0);
	assert_string_equal(cli.common.cluster, "2x2,tcp,tree");
	assert_int_equal(parse(&cli, &err, "in.nrrd -o o.png --nodes 3"), 0);
	assert_string_equal(cli.common.cluster, "1x3,pair,pipeline");
	assert_int_equal(parse(&cli, &err, "in.nrrd -o o.png --nodes 0"), -EINVAL);
	assert_non_null(strstr(err.msg, "--nodes"));
	assert_int_equal(parse(&cli, &err, "in.nrrd -o o.png --cluster 2x2 --slabs 2"), -EINVAL);
	assert_non_null(strstr(err.msg, "--slabs"));
}

/* The same pixels as one process, in this process (pair) and as board processes (tcp, uart). */
static void test_cli_run_on_a_cluster_writes_the_single_process_pixels(void **state)
{
	static const char *const how[] = { "--cluster 2x2,tcp", "--cluster 3x1,uart,tree",
					   "--cluster 1x3,pair,tree", "--nodes 4" };
	struct vox_volume *v;
	char vol[128], out[128], line[512], buf[64];
	struct vox_err err = { 0 };
	struct vox_render_cli cli;
	uint32_t w, h;
	uint8_t *want;
	(void)state;

	v = scene_volume(18, 13, 10);
	scene_fill_random(v, 4, 30);
	snprintf(vol, sizeof(vol), "%s/c.nrrd", tmpdir);
	snprintf(out, sizeof(out), "%s/c.raw", tmpdir);
	assert_int_equal(vox_dataset_save(v, vol, true, &err), 0);
	want = scene_render(v, &(struct scene){ .mode = VOX_MODE_LAYER, .rot = { 30, 20, 10 },
						.threshold = 50 }, 1, &w, &h);
	for (size_t i = 0; i < sizeof(how) / sizeof(how[0]); i++) {
		uint8_t *got;
		size_t len;
		FILE *o = fmemopen(buf, sizeof(buf), "w");

		snprintf(line, sizeof(line), "%s -o %s --mode layer --rot 30,20,10 --threshold 50 "
			 "--raw %s", vol, out, how[i]);
		assert_int_equal(parse(&cli, &err, line), 0);
		if (vox_render_cli_run(&cli, o, &err))
			fail_msg("%s: %s", how[i], err.msg);
		fclose(o);
		got = fx_read_file(out, &len);
		assert_int_equal(len, (size_t)w * h);
		if (memcmp(got, want, len))
			fail_msg("%s: pixels differ from the single-process render", how[i]);
		free(got);
	}
	free(want);
	vox_volume_free(v);
}

/* --method and --rate on a cluster (pe.render.method with the render halo): the local bytes. */
static void test_cli_run_on_a_cluster_renders_with_the_chosen_method(void **state)
{
	static const char *const how[] = { "--method raycast-linear --rate 3 --mode mip",
					   "--method splat --mode view", "--method reference --mode cue" };
	struct vox_volume *v;
	char vol[128], out[128], line[512], buf[64];
	struct vox_err err = { 0 };
	struct vox_render_cli cli;
	(void)state;

	v = scene_volume(14, 13, 11);
	scene_fill_random(v, 6, 30);
	snprintf(vol, sizeof(vol), "%s/m.nrrd", tmpdir);
	snprintf(out, sizeof(out), "%s/m.raw", tmpdir);
	assert_int_equal(vox_dataset_save(v, vol, true, &err), 0);
	for (size_t i = 0; i < sizeof(how) / sizeof(how[0]); i++) {
		uint8_t *want, *got;
		size_t wlen, glen;

		for (int k = 0; k < 2; k++) {
			FILE *o = fmemopen(buf, sizeof(buf), "w");

			snprintf(line, sizeof(line), "%s -o %s --rot 25,40,65 --threshold 30 --raw %s%s",
				 vol, out, how[i], k ? " --cluster 1x3,pair,tree" : "");
			assert_int_equal(parse(&cli, &err, line), 0);
			if (vox_render_cli_run(&cli, o, &err))
				fail_msg("%s: %s", line, err.msg);
			fclose(o);
			if (k)
				got = fx_read_file(out, &glen);
			else
				want = fx_read_file(out, &wlen);
		}
		assert_int_equal(wlen, glen);
		if (memcmp(got, want, wlen))
			fail_msg("%s: cluster pixels differ from the single-process render", how[i]);
		free(got);
		free(want);
	}
	vox_volume_free(v);
}

/* --method auto renders with what the chart says: here shear-warp, the fastest above 30 dB. */
static void test_cli_method_auto_renders_with_the_chosen_method(void **state)
{
	static const char chart[] =
		"scene,dx,dy,dz,mode,method,ax,ay,az,axis,angle,ms,psnr,mean_abs,max_abs,within1,"
		"holes,extra\n"
		"head,16,16,16,mip,forward,0,30,0,y,30,1,20,1,9,0.5,9,0\n"
		"head,16,16,16,mip,shear-warp,0,30,0,y,30,5,31,1,9,0.5,9,0\n"
		"head,16,16,16,mip,raycast-linear r2,0,30,0,y,30,50,40,1,9,0.5,9,0\n";
	char vol[128], csv[128], out[128], line[512], note[256];
	struct vox_volume *v = scene_volume(14, 13, 11);
	struct vox_err err = { 0 };
	struct vox_render_cli cli;
	uint8_t *a = NULL, *b = NULL;
	size_t na = 0, nb = 0;
	(void)state;

	scene_fill_random(v, 2, 30);
	snprintf(vol, sizeof(vol), "%s/auto.nrrd", tmpdir);
	snprintf(csv, sizeof(csv), "%s/chart.csv", tmpdir);
	snprintf(out, sizeof(out), "%s/auto.raw", tmpdir);
	assert_int_equal(vox_dataset_save(v, vol, true, &err), 0);
	fx_write_file(csv, chart, strlen(chart));
	for (int k = 0; k < 2; k++) {
		FILE *o = fmemopen(line, sizeof(line), "w"), *n = fmemopen(note, sizeof(note), "w");
		char cmd[512];

		snprintf(cmd, sizeof(cmd), "%s -o %s --raw --mode mip --rot 0,28,0 %s", vol, out,
			 k ? "--method shear-warp" : "--method auto --min-psnr 30 --chart ");
		if (!k)
			strncat(cmd, csv, sizeof(cmd) - strlen(cmd) - 1);
		assert_int_equal(parse(&cli, &err, cmd), 0);
		cli.note = n;
		if (vox_render_cli_run(&cli, o, &err))
			fail_msg("%s: %s", cmd, err.msg);
		fclose(o);
		fclose(n);
		if (!k)
			assert_non_null(strstr(note, "method auto: shear-warp"));
		if (k)
			b = fx_read_file(out, &nb);
		else
			a = fx_read_file(out, &na);
	}
	assert_int_equal(na, nb);
	assert_memory_equal(a, b, na);
	free(a);
	free(b);
	vox_volume_free(v);
}

static void test_cli_run_on_a_cluster_names_the_missing_voxnode(void **state)
{
	const char *bin = getenv("VOX_BIN");
	char saved[256] = "", out[128], line[512];
	struct vox_err err = { 0 };
	struct vox_render_cli cli;
	int rc;
	(void)state;

	if (bin)
		snprintf(saved, sizeof(saved), "%s", bin);
	setenv("VOX_BIN", "/nonexistent", 1);
	snprintf(out, sizeof(out), "%s/n.png", tmpdir);
	snprintf(line, sizeof(line), "phantom:marker -o %s --cluster 2x1,tcp", out);
	assert_int_equal(parse(&cli, &err, line), 0);
	rc = vox_render_cli_run(&cli, stdout, &err);
	if (bin)
		setenv("VOX_BIN", saved, 1);
	else
		unsetenv("VOX_BIN");
	assert_true(rc < 0);
	assert_non_null(strstr(err.msg, "/nonexistent/voxnode"));
}

/* Run the real program (as $QEMU_RUN $VOX_BIN/voxrender ...); return its exit status. */
static int run_voxrender(const char *args, char *err_out, size_t len)
{
	const char *bin = getenv("VOX_BIN"), *qemu = getenv("QEMU_RUN");
	char cmd[1024], errfile[128];
	int st;
	FILE *f;

	snprintf(errfile, sizeof(errfile), "%s/stderr.txt", tmpdir);
	snprintf(cmd, sizeof(cmd), "%s %s/voxrender %s >/dev/null 2>%s", qemu ? qemu : "",
		 bin ? bin : "build/host-test/bin", args, errfile);
	st = system(cmd);
	f = fopen(errfile, "r");
	assert_non_null(f);
	size_t n = fread(err_out, 1, len - 1, f);
	err_out[n] = '\0';
	fclose(f);
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void test_voxrender_exits_1_with_one_line_naming_the_problem(void **state)
{
	char args[512], msg[1024];
	(void)state;

	snprintf(args, sizeof(args), "%s/missing.nrrd -o %s/o.png", tmpdir, tmpdir);
	assert_int_equal(run_voxrender(args, msg, sizeof(msg)), 1);
	assert_non_null(strstr(msg, "missing.nrrd"));
	size_t lines = 0;
	for (const char *c = msg; *c; c++)
		lines += *c == '\n';
	assert_int_equal(lines, 1);
	assert_int_equal(run_voxrender("--mode nope phantom:marker -o x.png", msg, sizeof(msg)), 1);
	assert_non_null(strstr(msg, "--mode"));
	snprintf(args, sizeof(args), "phantom:marker -o %s/ok.png --rot 30,45,60", tmpdir);
	assert_int_equal(run_voxrender(args, msg, sizeof(msg)), 0);
	assert_int_equal(run_voxrender("--help", msg, sizeof(msg)), 0);
}

/*
 * Ctrl-C during a cluster run: the frame in hand finishes, the cluster
 * quits in order (a board that did not would add a warning line), exit 1.
 */
static void test_voxrender_on_a_cluster_stops_in_order_on_sigint(void **state)
{
	const char *bin = getenv("VOX_BIN"), *qemu = getenv("QEMU_RUN");
	const char *scale_s = getenv("VOX_TIME_SCALE");
	int scale = scale_s && atoi(scale_s) > 0 ? atoi(scale_s) : 1;
	char prog[256], out[128], first[160], errfile[128], msg[1024];
	char *argv[] = { qemu && *qemu ? (char *)qemu : prog, prog, "phantom:marker", "-o", out,
			 "--cluster", "2x2,tcp", "--frames", "100000", NULL };
	struct stat st;
	int status = 0, waited = 0;
	pid_t pid;
	FILE *f;
	(void)state;

	snprintf(prog, sizeof(prog), "%s/voxrender", bin ? bin : "build/host-test/bin");
	snprintf(out, sizeof(out), "%s/spin.png", tmpdir);
	snprintf(first, sizeof(first), "%s/spin-0000.png", tmpdir);
	snprintf(errfile, sizeof(errfile), "%s/sigint.txt", tmpdir);
	pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		FILE *e = freopen(errfile, "w", stderr);
		(void)e;
		execvp(argv[0], qemu && *qemu ? argv : argv + 1);
		_exit(127);
	}
	while (stat(first, &st) != 0 && waited < 10000 * scale) {
		usleep(10000);
		waited += 10;
	}
	assert_int_equal(stat(first, &st), 0);
	assert_int_equal(kill(pid, SIGINT), 0);
	for (waited = 0; waitpid(pid, &status, WNOHANG) == 0; waited += 10) {
		if (waited > 10000 * scale) {
			kill(pid, SIGKILL);
			waitpid(pid, &status, 0);
			fail_msg("voxrender did not stop within %d ms of SIGINT", 10000 * scale);
		}
		usleep(10000);
	}
	assert_true(WIFEXITED(status));
	assert_int_equal(WEXITSTATUS(status), 1);
	f = fopen(errfile, "r");
	assert_non_null(f);
	size_t n = fread(msg, 1, sizeof(msg) - 1, f);
	msg[n] = '\0';
	fclose(f);
	assert_string_equal(msg, "voxrender: interrupted\n");
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_cli_parses_every_option),
		cmocka_unit_test(test_cli_names_the_bad_option),
		cmocka_unit_test(test_cli_frame_names_number_a_series),
		cmocka_unit_test(test_cli_run_writes_the_rendered_pixels),
		cmocka_unit_test(test_cli_run_writes_a_turntable_series),
		cmocka_unit_test(test_cli_run_renders_with_the_chosen_method),
		cmocka_unit_test(test_cli_run_reports_bad_input_by_name),
		cmocka_unit_test(test_cli_parses_cluster_and_nodes),
		cmocka_unit_test(test_cli_run_on_a_cluster_writes_the_single_process_pixels),
		cmocka_unit_test(test_cli_run_on_a_cluster_renders_with_the_chosen_method),
		cmocka_unit_test(test_cli_method_auto_renders_with_the_chosen_method),
		cmocka_unit_test(test_cli_run_on_a_cluster_names_the_missing_voxnode),
		cmocka_unit_test(test_cli_refuses_an_output_that_is_the_input_before_any_work),
		cmocka_unit_test(test_voxrender_exits_1_with_one_line_naming_the_problem),
		cmocka_unit_test(test_voxrender_on_a_cluster_stops_in_order_on_sigint),
	};
	return cmocka_run_group_tests(tests, setup, fx_teardown);
}
