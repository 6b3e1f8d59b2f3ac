/* Tests for firmware/link/portreport.c: the board's port report, written and read over a pipe. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <string.h>
#include <unistd.h>

#include "link/portreport.h"

/* Read what @text says, written whole to a pipe and closed. */
static int read_text(const char *text, struct vox_port_report *r, struct vox_err *err)
{
	int p[2], rc;

	assert_int_equal(pipe(p), 0);
	assert_int_equal(write(p[1], text, strlen(text)), (ssize_t)strlen(text));
	close(p[1]);
	rc = vox_portreport_read(p[0], 1000, r, err);
	close(p[0]);
	return rc;
}

static void test_a_report_written_reads_back_the_same(void **state)
{
	struct vox_port_report w = { .count = 3, .node = { 5, 6, 8 },
				     .port = { 40000, 40001, 40003 } }, r;
	char text[128];
	int p[2];
	ssize_t n;
	(void)state;

	assert_int_equal(pipe(p), 0);
	assert_int_equal(vox_portreport_write(p[1], &w, 1000), 0);
	close(p[1]);
	n = read(p[0], text, sizeof(text) - 1);
	close(p[0]);
	text[n > 0 ? n : 0] = '\0';
	assert_string_equal(text, "port 5 40000\nport 6 40001\nport 8 40003\nready\n");
	assert_int_equal(read_text(text, &r, NULL), 0);
	assert_true(r.ready);
	assert_int_equal(r.count, 3);
	assert_memory_equal(r.node, w.node, sizeof(w.node[0]) * 3);
	assert_memory_equal(r.port, w.port, sizeof(w.port[0]) * 3);
	/* a board with no tcp hop reports nothing but that it is ready */
	assert_int_equal(read_text("ready\n", &r, NULL), 0);
	assert_true(r.ready);
	assert_int_equal(r.count, 0);
}

static void test_a_report_without_ready_is_a_board_that_did_not_start(void **state)
{
	struct vox_port_report r;
	(void)state;

	assert_int_equal(read_text("", &r, NULL), 0);
	assert_false(r.ready);
	assert_int_equal(read_text("port 1 5000\n", &r, NULL), 0);
	assert_false(r.ready);
}

static void test_a_report_that_is_not_one_is_refused(void **state)
{
	static const char *const bad[] = {
		"port 1\nready\n", "port 0 5000\nready\n", "port 1 70000\nready\n",
		"port 1 -5\nready\n", "port x 5\nready\n", "ready\nport 1 5000\n",
		"hello\n", "ready\nready\n",
	};
	struct vox_port_report r;
	struct vox_err err = { 0 };
	(void)state;

	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		assert_int_equal(read_text(bad[i], &r, &err), -EPROTO);
		assert_non_null(strstr(err.msg, "port report"));
	}
}

static void test_a_writer_that_never_finishes_times_out(void **state)
{
	struct vox_port_report r;
	int p[2];
	(void)state;

	assert_int_equal(pipe(p), 0);
	assert_int_equal(write(p[1], "port 1 5000\n", 12), 12);
	assert_int_equal(vox_portreport_read(p[0], 50, &r, NULL), -ETIMEDOUT);
	close(p[0]);
	close(p[1]);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_a_report_written_reads_back_the_same),
		cmocka_unit_test(test_a_report_without_ready_is_a_board_that_did_not_start),
		cmocka_unit_test(test_a_report_that_is_not_one_is_refused),
		cmocka_unit_test(test_a_writer_that_never_finishes_times_out),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
