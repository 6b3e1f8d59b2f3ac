/*
 * test_insecure.c - a lab cluster (`insecure` in the cluster file) is
 * warned about on stderr at every start of every program that can start
 * on one: the serving board (voxnode), and each root on it (voxrender,
 * voxfilter, voxroot --cluster-file), said when the root connects, once,
 * and again at each new connection (voxroot's second `cluster file:F`).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "link/portreport.h"
#include "support/cluster.h"
#include "support/fixture.h"
#include "support/program.h"

static pid_t board;

static int teardown(void **state)
{
	if (board > 0) {
		kill(board, SIGKILL);
		waitpid(board, NULL, 0);
		board = 0;
	}
	return fx_teardown(state);
}

/* `voxnode --serve --config @conf --board 0`, its stderr into @errfile; its port. */
static uint16_t serve(const char *conf, const char *errfile)
{
	struct vox_port_report r = { 0 };
	struct vox_err err = { 0 };
	int fd;

	board = program_serve_board(&(struct board_serve){
		.conf = conf, .timeout_ms = 3000 * cluster_time_scale(), .errfile = errfile,
		.report_fd = &fd });
	assert_int_equal(vox_portreport_read(fd, 10000 * cluster_time_scale(), &r, &err), 0);
	close(fd);
	if (!r.ready) {
		size_t n;
		char *said = (char *)fx_read_file(errfile, &n);

		fail_msg("voxnode --serve did not start: %.*s", (int)n, said);   /* said leaks: failing */
	}
	return r.port[0];
}

/* How often @needle occurs in @hay. */
static int occurs(const char *hay, const char *needle)
{
	int n = 0;

	for (const char *p = hay; (p = strstr(p, needle)); p += strlen(needle))
		n++;
	return n;
}

/* Run @prog @args with stderr into @errfile; its exit status and its stderr (caller frees). */
static char *run(const char *prog, const char *args, const char *errfile)
{
	char cmd[4 * PATH_LEN], full[5 * PATH_LEN];
	size_t n;
	char *text;
	int st;

	program_command(cmd, sizeof(cmd), prog, args);
	snprintf(full, sizeof(full), "%s >/dev/null 2>%s", cmd, errfile);
	st = system(full);
	text = (char *)fx_read_file(errfile, &n);
	if (!WIFEXITED(st) || WEXITSTATUS(st) != 0)
		fail_msg("%s %s: status %#x: %.*s", prog, args, st, (int)n, text);
	text = realloc(text, n + 1);
	text[n] = '\0';
	return text;
}

static void test_insecure_cluster_is_warned_at_every_start_of_every_program(void **state)
{
	char conf[PATH_LEN], rconf[PATH_LEN], berr[PATH_LEN], perr[PATH_LEN], out[PATH_LEN];
	char text[PATH_LEN + 128], args[3 * PATH_LEN], warn[PATH_LEN + 128];
	const char *why = ": insecure (the cluster file says so): its links are not authenticated";
	uint16_t port;
	size_t n;
	char *said;
	int st;

	fx_path(state, "board.conf", conf);
	fx_path(state, "root.conf", rconf);
	fx_path(state, "board.err", berr);
	fx_path(state, "prog.err", perr);
	snprintf(text, sizeof(text), "insecure\nboard 0 cores 2 link tcp 127.0.0.1:0\n");
	fx_write_file(conf, text, strlen(text));
	port = serve(conf, berr);
	snprintf(text, sizeof(text), "insecure\nboard 0 cores 2 link tcp 127.0.0.1:%u\n", port);
	fx_write_file(rconf, text, strlen(text));
	snprintf(warn, sizeof(warn), "cluster file:%s%s", rconf, why);

	fx_path(state, "r.png", out);
	snprintf(args, sizeof(args), "phantom:head --cluster-file %s -o %s", rconf, out);
	said = run("voxrender", args, perr);
	assert_int_equal(occurs(said, "voxrender: warning: "), 1);
	assert_int_equal(occurs(said, warn), 1);
	assert_true(strncmp(said, "voxrender: warning: cluster file:", 33) == 0);
	free(said);

	fx_path(state, "f.nrrd", out);
	snprintf(args, sizeof(args), "phantom:head %s --op median --cluster-file %s", out, rconf);
	said = run("voxfilter", args, perr);
	assert_int_equal(occurs(said, "voxfilter: warning: "), 1);
	assert_int_equal(occurs(said, warn), 1);
	free(said);

	/* two connections in one voxroot: two warnings, each when it connects */
	snprintf(args, sizeof(args), "--cluster-file %s -c 'load phantom:head; render view 0,0,0; "
		 "cluster none; cluster file:%s; render view 10,0,0'", rconf, rconf);
	said = run("voxroot", args, perr);
	assert_int_equal(occurs(said, "voxroot: warning: "), 2);
	assert_int_equal(occurs(said, warn), 2);
	free(said);

	/* the serving board: once at its start, whatever number of roots it served */
	assert_int_equal(kill(board, SIGTERM), 0);
	assert_int_equal(waitpid(board, &st, 0), board);
	board = 0;
	assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
	said = (char *)fx_read_file(berr, &n);
	said = realloc(said, n + 1);
	said[n] = '\0';
	assert_true(strncmp(said, "voxnode: warning: board 0: insecure (the cluster file says so): "
			    "its links are not authenticated", 95) == 0);
	assert_int_equal(occurs(said, "warning: board 0: insecure"), 1);
	free(said);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_insecure_cluster_is_warned_at_every_start_of_every_program,
						fx_setup, teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
