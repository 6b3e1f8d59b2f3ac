/* Tests for firmware/root/filter_cli.c and the voxfilter program. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/dataset.h"
#include "common/volume.h"
#include "node/filter.h"
#include "node/histogram.h"
#include "root/filter_cli.h"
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

static int parse(struct vox_filter_cli *cli, struct vox_err *err, const char *line)
{
	char *argv[64];
	int argc = args_split("voxfilter", line, argv, 64);

	return vox_filter_cli_parse(argc, argv, cli, err);
}

/* Parse and run @line; returns the parse error or the run's result. */
static int run_line(struct vox_err *err, const char *line)
{
	struct vox_filter_cli cli;
	int ret = parse(&cli, err, line);

	return ret ? ret : vox_filter_cli_run(&cli, err);
}

static void write_text(const char *path, const char *text)
{
	fx_write_file(path, text, strlen(text));
}

static struct vox_volume *load(const char *spec)
{
	struct vox_volume *v = NULL;
	struct vox_err err = { 0 };

	if (vox_dataset_load(spec, &v, &err))
		fail_msg("%s", err.msg);
	return v;
}

static void test_filter_cli_parses_every_option(void **state)
{
	struct vox_filter_cli cli;
	struct vox_err err = { 0 };
	(void)state;

	assert_int_equal(parse(&cli, &err, "in.nrrd out.nrrd --op median"), 0);
	assert_string_equal(cli.input, "in.nrrd");
	assert_string_equal(cli.output, "out.nrrd");
	assert_int_equal(cli.nops, 1);
	assert_int_equal(cli.ops[0], VOX_FILTER_MEDIAN);
	assert_false(cli.have_voi);
	assert_int_equal(parse(&cli, &err,
			       "--op mean,sobel,conv,gamma,table,equalize --add --kernel k.txt "
			       "--gamma 0.5 --table t.txt --voi 1:5,2:6,0:3 --threshold 9 "
			       "--histogram h.txt in out"), 0);
	assert_int_equal(cli.nops, 6);
	assert_int_equal(cli.ops[1], VOX_FILTER_SOBEL);
	assert_int_equal(cli.ops[3], VOX_EXEC_GAMMA);
	assert_int_equal(cli.ops[5], VOX_EXEC_EQUALISE);
	assert_true(cli.add);
	assert_string_equal(cli.kernel, "k.txt");
	assert_true(cli.gamma == 0.5);
	assert_string_equal(cli.table, "t.txt");
	assert_int_equal(cli.voi.y1, 6);
	assert_int_equal(cli.threshold, 9);
	assert_string_equal(cli.histogram, "h.txt");
	assert_int_equal(parse(&cli, &err, "--help"), 0);
	assert_true(cli.common.help);
	for (int op = 0; op < VOX_EXEC_OP_END; op++)
		assert_non_null(strstr(vox_filter_cli_usage, vox_exec_op_name(op)));
}

static void test_filter_cli_names_the_bad_option(void **state)
{
	static const struct { const char *line, *want; } bad[] = {
		{ "in out --op blur", "--op 'blur': unknown operation" },
		{ "in out --op median,", "--op '': unknown" },
		{ "in out", "no --op" },
		{ "in --op mean", "expected INPUT and OUTPUT" },
		{ "in out extra --op mean", "unexpected argument 'extra'" },
		{ "in out --op median --add", "--add needs an edge operation" },
		{ "in out --op conv", "--op conv needs --kernel" },
		{ "in out --op mean --kernel k", "--kernel is only for --op conv" },
		{ "in out --op gamma", "--op gamma needs --gamma" },
		{ "in out --op gamma --gamma 0", "--gamma '0'" },
		{ "in out --op gamma --gamma x", "--gamma 'x'" },
		{ "in out --op table", "--op table needs --table" },
		{ "in out --op mean --threshold 256", "--threshold '256'" },
		{ "in out --op mean --voi 1:2,3", "--voi '1:2,3'" },
		{ "in out --op mean --nodes 0", "--nodes '0'" },
	};
	(void)state;

	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		struct vox_filter_cli cli;
		struct vox_err err = { 0 };

		assert_int_equal(parse(&cli, &err, bad[i].line), -EINVAL);
		if (!strstr(err.msg, bad[i].want))
			fail_msg("'%s': message '%s' lacks '%s'", bad[i].line, err.msg, bad[i].want);
	}
}

static void test_filter_cli_chain_equals_the_steps_one_by_one(void **state)
{
	struct vox_filter_params med = { .op = VOX_FILTER_MEDIAN, .add = false };
	struct vox_filter_params sob = { .op = VOX_FILTER_SOBEL, .add = true };
	struct vox_err err = { 0 };
	struct vox_volume *want, *got;
	char line[512], spec[256];
	(void)state;

	want = load("phantom:marker");
	assert_int_equal(vox_filter_volume(&med, want, NULL, &err), 0);
	vox_volume_result_as_orig(want);
	assert_int_equal(vox_filter_volume(&sob, want, NULL, &err), 0);
	snprintf(line, sizeof(line), "phantom:marker %s/chain.nrrd --op median,sobel --add",
		 tmpdir);
	assert_int_equal(run_line(&err, line), 0);
	snprintf(spec, sizeof(spec), "%s/chain.nrrd", tmpdir);
	got = load(spec);
	assert_memory_equal(got->src, want->dst, 16 * 12 * 8);
	vox_volume_free(got);
	/* raw output, dimensions given or not */
	snprintf(line, sizeof(line), "phantom:marker raw:16x12x8:%s/c.raw --op median,sobel --add",
		 tmpdir);
	assert_int_equal(run_line(&err, line), 0);
	snprintf(spec, sizeof(spec), "raw:16x12x8:%s/c.raw", tmpdir);
	got = load(spec);
	assert_memory_equal(got->src, want->dst, 16 * 12 * 8);
	vox_volume_free(got);
	snprintf(line, sizeof(line), "phantom:marker raw:16x12x9:%s/c.raw --op mean", tmpdir);
	assert_int_equal(run_line(&err, line), -EINVAL);
	assert_non_null(strstr(err.msg, "the result is 16x12x8"));
	vox_volume_free(want);
}

static void test_filter_cli_conv_reads_the_kernel_file(void **state)
{
	struct vox_err err = { 0 };
	struct vox_volume *v;
	char line[512], path[256], spec[256];
	(void)state;

	/* the identity kernel shifted to offset (+1, 0, 0): out(x) = in(x + 1) */
	snprintf(path, sizeof(path), "%s/shift.txt", tmpdir);
	write_text(path, "# shift left\n0 0 0  0 0 0  0 0 0\n0 0 0  0 0 1  0 0 0\n"
			 "0 0 0  0 0 0  0 0 0\n1\n");
	snprintf(line, sizeof(line), "phantom:marker %s/s.nrrd --op conv --kernel %s", tmpdir,
		 path);
	assert_int_equal(run_line(&err, line), 0);
	snprintf(spec, sizeof(spec), "%s/s.nrrd", tmpdir);
	v = load(spec);
	struct vox_volume *in = load("phantom:marker");
	for (uint32_t z = 0; z < 8; z++)
		for (uint32_t y = 0; y < 12; y++)
			for (uint32_t x = 0; x < 16; x++)
				assert_int_equal(*vox_volume_dst_at(v, x, y, z),
						 *vox_volume_dst_at(in, x < 15 ? x + 1 : 15, y, z));
	vox_volume_free(in);
	vox_volume_free(v);
	/* a truncated kernel is named */
	write_text(path, "1 2 3\n");
	assert_int_equal(run_line(&err, line), -EPROTO);
	assert_non_null(strstr(err.msg, "shift.txt: truncated: found 3 of 28 integers"));
}

static void test_filter_cli_grey_transforms_touch_only_the_voi(void **state)
{
	struct vox_err err = { 0 };
	struct vox_volume *in, *v;
	char line[512], path[256], spec[256], text[2048];
	size_t n = 0;
	(void)state;

	in = load("phantom:marker");
	snprintf(path, sizeof(path), "%s/inv.txt", tmpdir);
	for (int i = 0; i < 256; i++)
		n += (size_t)snprintf(text + n, sizeof(text) - n, "%d%c", 255 - i,
				      i % 16 == 15 ? '\n' : ' ');
	write_text(path, text);
	snprintf(line, sizeof(line),
		 "phantom:marker %s/t.nrrd --op table --table %s --voi 2:10,1:5,3:8", tmpdir, path);
	assert_int_equal(run_line(&err, line), 0);
	snprintf(spec, sizeof(spec), "%s/t.nrrd", tmpdir);
	v = load(spec);
	for (uint32_t z = 0; z < 8; z++)
		for (uint32_t y = 0; y < 12; y++)
			for (uint32_t x = 0; x < 16; x++) {
				bool inside = x >= 2 && x < 10 && y >= 1 && y < 5 && z >= 3 && z < 8;
				uint8_t a = *vox_volume_dst_at(in, x, y, z);

				assert_int_equal(*vox_volume_dst_at(v, x, y, z), inside ? 255 - a : a);
			}
	vox_volume_free(v);
	/* gamma and equalise run, and a short table is named */
	snprintf(line, sizeof(line), "phantom:marker %s/g.nrrd --op gamma,equalise --gamma 2 "
		 "--threshold 3 --voi 0:16,0:12,0:4", tmpdir);
	assert_int_equal(run_line(&err, line), 0);
	write_text(path, "1 2 3");
	snprintf(line, sizeof(line), "phantom:marker %s/t.nrrd --op table --table %s", tmpdir,
		 path);
	assert_int_equal(run_line(&err, line), -EPROTO);
	assert_non_null(strstr(err.msg, "inv.txt: truncated: found 3 of 256"));
	vox_volume_free(in);
}

static void test_filter_cli_writes_the_histogram_of_the_result(void **state)
{
	struct vox_err err = { 0 };
	struct vox_histogram want = { { 0 } };
	struct vox_volume *in;
	struct vox_voi voi = { 1, 9, 0, 12, 2, 6 };
	char line[512], path[256], row[128];
	FILE *f;
	(void)state;

	in = load("phantom:marker");
	struct vox_filter_params p = { .op = VOX_FILTER_MAX, .add = false };
	assert_int_equal(vox_filter_volume(&p, in, NULL, &err), 0);
	assert_int_equal(vox_histogram_count(&want, in->dst, 16, 12, 8, 0, 8, &voi, 5, &err), 0);
	snprintf(path, sizeof(path), "%s/h.txt", tmpdir);
	snprintf(line, sizeof(line), "phantom:marker %s/h.nrrd --op max --histogram %s "
		 "--threshold 5 --voi 1:9,0:12,2:6", tmpdir, path);
	assert_int_equal(run_line(&err, line), 0);
	f = fopen(path, "r");
	assert_non_null(f);
	assert_non_null(fgets(row, sizeof(row), f));
	assert_int_equal(row[0], '#');
	for (int v = 0; v < 256; v++) {
		int val;
		unsigned long long count;

		assert_int_equal(fscanf(f, "%d %llu", &val, &count), 2);
		assert_int_equal(val, v);
		assert_true(count == want.bin[v]);
	}
	assert_int_equal(fscanf(f, "%d", &(int){ 0 }), EOF);
	fclose(f);
	vox_volume_free(in);
}

/* Run the real program; returns its exit status, or -2 if it is not built. */
static int run_voxfilter(const char *args, char *err_out, size_t len)
{
	const char *bin = getenv("VOX_BIN"), *qemu = getenv("QEMU_RUN");
	char cmd[1024], prog[256], errfile[128];
	int st;
	FILE *f;

	snprintf(prog, sizeof(prog), "%s/voxfilter", bin ? bin : "build/host-test/bin");
	if (access(prog, X_OK) != 0)
		return -2;
	snprintf(errfile, sizeof(errfile), "%s/stderr.txt", tmpdir);
	snprintf(cmd, sizeof(cmd), "%s %s %s >/dev/null 2>%s", qemu ? qemu : "", prog, args,
		 errfile);
	st = system(cmd);
	f = fopen(errfile, "r");
	assert_non_null(f);
	size_t n = fread(err_out, 1, len - 1, f);
	err_out[n] = '\0';
	fclose(f);
	return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

static void test_voxfilter_exits_1_with_one_line_naming_the_problem(void **state)
{
	char args[512], msg[1024];
	int st;
	(void)state;

	snprintf(args, sizeof(args), "%s/missing.nrrd %s/o.nrrd --op median", tmpdir, tmpdir);
	st = run_voxfilter(args, msg, sizeof(msg));
	if (st == -2)
		fail_msg("no voxfilter program in $VOX_BIN");
	assert_int_equal(st, 1);
	assert_non_null(strstr(msg, "missing.nrrd"));
	size_t lines = 0;
	for (const char *c = msg; *c; c++)
		lines += *c == '\n';
	assert_int_equal(lines, 1);
	assert_int_equal(run_voxfilter("phantom:marker x.nrrd --op nope", msg, sizeof(msg)), 1);
	assert_non_null(strstr(msg, "--op 'nope'"));
	snprintf(args, sizeof(args), "phantom:marker %s/ok.nrrd --op roberts --add", tmpdir);
	assert_int_equal(run_voxfilter(args, msg, sizeof(msg)), 0);
	assert_int_equal(run_voxfilter("--help", msg, sizeof(msg)), 0);
}

/* --nodes 4 and --cluster write the same file as the run in this process. */
static void test_filter_cli_on_a_cluster_writes_the_same_file(void **state)
{
	static const char *const chains[] = {
		"--op median,sobel,equalise --add --voi 1:19,2:17,1:22 --threshold 5",
		"--op conv,max,gamma,roberts --kernel %s/k.txt --gamma 0.7",
		"--op mean,laplace,min,table --add --table %s/t.txt",
	};
	static const char *const where[] = { "--nodes 4", "--cluster 1x3,pair,tree",
					     "--cluster 1x23,pair" };
	struct vox_volume *v = scene_volume(20, 18, 23);
	struct vox_err err = { 0 };
	char path[256], line[1024], ops[512], table[2048];
	size_t n = 0;
	(void)state;

	scene_fill_random(v, 31, 60);
	snprintf(path, sizeof(path), "raw:%s/in.raw", tmpdir);
	assert_int_equal(vox_dataset_save(v, path, false, &err), 0);
	snprintf(path, sizeof(path), "%s/k.txt", tmpdir);
	write_text(path, "0 1 0 2 -1 0 0 0 3\n1 0 0 0 4 2 0 -1 0\n0 0 1 0 2 0 5 0 0\n9\n");
	for (int i = 0; i < 256; i++)
		n += (size_t)snprintf(table + n, sizeof(table) - n, "%d\n", (i * 7 + 3) % 256);
	snprintf(path, sizeof(path), "%s/t.txt", tmpdir);
	write_text(path, table);
	for (size_t c = 0; c < sizeof(chains) / sizeof(chains[0]); c++) {
		size_t nwant, ngot;
		uint8_t *want, *got;

		snprintf(ops, sizeof(ops), chains[c], tmpdir);
		snprintf(line, sizeof(line), "raw:20x18x23:%s/in.raw raw:%s/want.raw %s", tmpdir,
			 tmpdir, ops);
		if (run_line(&err, line))
			fail_msg("%s: %s", line, err.msg);
		snprintf(path, sizeof(path), "%s/want.raw", tmpdir);
		want = fx_read_file(path, &nwant);
		assert_int_equal(nwant, 20 * 18 * 23);
		for (size_t w = 0; w < sizeof(where) / sizeof(where[0]); w++) {
			snprintf(line, sizeof(line), "raw:20x18x23:%s/in.raw raw:%s/got.raw %s %s",
				 tmpdir, tmpdir, ops, where[w]);
			if (run_line(&err, line))
				fail_msg("%s: %s", line, err.msg);
			snprintf(path, sizeof(path), "%s/got.raw", tmpdir);
			got = fx_read_file(path, &ngot);
			assert_int_equal(ngot, nwant);
			if (memcmp(got, want, nwant))
				fail_msg("%s: differs from the run without a cluster", line);
			free(got);
		}
		free(want);
	}
	vox_volume_free(v);
}

/* The pids of @pid's children (its boards), up to @cap; their count. */
static int children_of(pid_t pid, pid_t *kids, int cap)
{
	char path[64];
	FILE *f;
	int n = 0;
	long k;

	snprintf(path, sizeof(path), "/proc/%d/task/%d/children", (int)pid, (int)pid);
	f = fopen(path, "r");
	if (!f)
		return 0;
	while (n < cap && fscanf(f, "%ld", &k) == 1)
		kids[n++] = (pid_t)k;
	fclose(f);
	return n;
}

static void test_voxfilter_on_a_cluster_quits_in_order_on_sigint(void **state)
{
	const char *bin = getenv("VOX_BIN"), *qemu = getenv("QEMU_RUN");
	const char *scale_s = getenv("VOX_TIME_SCALE");
	int scale = scale_s && atoi(scale_s) > 0 ? atoi(scale_s) : 1;
	char prog[256], out[160], errfile[160], msg[1024];
	char *argv[] = { qemu && *qemu ? (char *)qemu : prog, prog, "phantom:head", out,
			 "--op", "median,mean,median,mean,median,mean,median,mean",
			 "--cluster", "2x2,tcp", NULL };
	pid_t pid, kids[16];
	int status = 0, waited = 0, nkids = 0;
	struct stat st;
	DIR *d;
	struct dirent *de;
	FILE *f;
	(void)state;

	snprintf(prog, sizeof(prog), "%s/voxfilter", bin ? bin : "build/host-test/bin");
	snprintf(out, sizeof(out), "%s/sigint.nrrd", tmpdir);
	snprintf(errfile, sizeof(errfile), "%s/sigint.txt", tmpdir);
	pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		FILE *e = freopen(errfile, "w", stderr);
		(void)e;
		execvp(argv[0], qemu && *qemu ? argv : argv + 1);
		_exit(127);
	}
	/* its boards exist: the signal handlers were set before they were started */
	while ((nkids = children_of(pid, kids, 16)) < 2 && waited < 20000 * scale) {
		usleep(10000);
		waited += 10;
	}
	assert_true(nkids >= 2);
	assert_int_equal(kill(pid, SIGINT), 0);
	for (waited = 0; waitpid(pid, &status, WNOHANG) == 0; waited += 10) {
		if (waited > 60000 * scale) {
			kill(pid, SIGKILL);
			waitpid(pid, &status, 0);
			fail_msg("voxfilter did not stop within %d ms of SIGINT", 60000 * scale);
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
	assert_string_equal(msg, "voxfilter: interrupted\n");
	/* nothing written, no temporary left, and the boards were reaped by voxfilter */
	assert_int_not_equal(stat(out, &st), 0);
	d = opendir(tmpdir);
	assert_non_null(d);
	while ((de = readdir(d)))
		assert_null(strstr(de->d_name, ".tmp."));
	closedir(d);
	for (int i = 0; i < nkids; i++)
		assert_int_not_equal(kill(kids[i], 0), 0);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_filter_cli_parses_every_option),
		cmocka_unit_test(test_filter_cli_names_the_bad_option),
		cmocka_unit_test(test_filter_cli_chain_equals_the_steps_one_by_one),
		cmocka_unit_test(test_filter_cli_conv_reads_the_kernel_file),
		cmocka_unit_test(test_filter_cli_grey_transforms_touch_only_the_voi),
		cmocka_unit_test(test_filter_cli_writes_the_histogram_of_the_result),
		cmocka_unit_test(test_voxfilter_exits_1_with_one_line_naming_the_problem),
		cmocka_unit_test(test_filter_cli_on_a_cluster_writes_the_same_file),
		cmocka_unit_test(test_voxfilter_on_a_cluster_quits_in_order_on_sigint),
	};
	return cmocka_run_group_tests(tests, setup, fx_teardown);
}
