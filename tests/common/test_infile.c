/*
 * test_infile.c - small files read whole (infile.c): contents and length,
 * the NUL after them, and a message naming the file for each way it fails.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/error.h"
#include "common/infile.h"
#include "support/fixture.h"

static char sentinel[] = "untouched";

static void expect_fail(const char *path, size_t max, int code, const char *says)
{
	struct vox_err err = { 0 };
	char *data = sentinel;
	size_t len = 12345;

	assert_int_equal(vox_infile_read(path, max, &data, &len, &err), code);
	assert_int_equal(err.code, code);
	assert_ptr_equal(data, sentinel);
	if (code != -EFBIG)
		assert_int_equal(len, 12345);
	if (!strstr(err.msg, path))
		fail_msg("message '%s' does not name '%s'", err.msg, path);
	if (says && !strstr(err.msg, says))
		fail_msg("message '%s' does not say '%s'", err.msg, says);
}

static void test_infile_reads_the_whole_file_and_a_nul_after_it(void **state)
{
	static const char bytes[] = "kernel\0with a NUL\n";
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	char *data;
	size_t len;

	fx_path(state, "k.txt", path);
	fx_write_file(path, bytes, sizeof(bytes) - 1);
	assert_int_equal(vox_infile_read(path, 64, &data, &len, &err), 0);
	assert_int_equal(len, sizeof(bytes) - 1);
	assert_memory_equal(data, bytes, len);
	assert_int_equal(data[len], '\0');
	vox_free(data);

	/* exactly the limit is fine */
	assert_int_equal(vox_infile_read(path, sizeof(bytes) - 1, &data, &len, &err), 0);
	assert_int_equal(len, sizeof(bytes) - 1);
	vox_free(data);
	assert_int_equal(err.code, 0);
}

static void test_infile_reads_an_empty_file_as_an_empty_string(void **state)
{
	struct vox_err err = { 0 };
	char path[PATH_LEN];
	char *data;
	size_t len = 7;

	fx_path(state, "empty", path);
	fx_write_file(path, "", 0);
	assert_int_equal(vox_infile_read(path, 16, &data, &len, &err), 0);
	assert_int_equal(len, 0);
	assert_string_equal(data, "");
	vox_free(data);
}

static void test_infile_names_a_missing_file_and_a_directory(void **state)
{
	char path[PATH_LEN];

	fx_path(state, "nope.txt", path);
	expect_fail(path, 16, -ENOENT, "cannot open");
	expect_fail(((struct fx *)*state)->dir, 16, -EISDIR, "is a directory");
}

static void test_infile_refuses_a_large_file_from_its_size_before_allocating(void **state)
{
	struct vox_err err = { 0 };
	char path[PATH_LEN], buf[100];
	unsigned long before;
	char *data = sentinel;
	size_t len = 0;

	memset(buf, 'x', sizeof(buf));
	fx_path(state, "big.txt", path);
	fx_write_file(path, buf, sizeof(buf));
	expect_fail(path, 99, -EFBIG, "100 bytes, more than 99");
	before = vox_alloc_count();
	assert_int_equal(vox_infile_read(path, 10, &data, &len, &err), -EFBIG);
	assert_int_equal(vox_alloc_count(), before);
	assert_int_equal(len, 100);  /* the size, for the caller's own message */
}

static void test_infile_refuses_a_pipe_that_says_too_much(void **state)
{
	struct vox_err err = { 0 };
	char path[64], buf[100];
	char *data;
	size_t len = 5;
	int fds[2];

	(void)state;
	memset(buf, 'y', sizeof(buf));
	assert_int_equal(pipe(fds), 0);
	assert_int_equal(write(fds[1], buf, sizeof(buf)), sizeof(buf));
	close(fds[1]);
	snprintf(path, sizeof(path), "/dev/fd/%d", fds[0]);
	assert_int_equal(vox_infile_read(path, 99, &data, &len, &err), -EFBIG);
	assert_int_equal(len, 0);  /* no size to tell */
	assert_non_null(strstr(err.msg, "more than 99 bytes"));
	close(fds[0]);

	/* a pipe within the limit reads whole */
	assert_int_equal(pipe(fds), 0);
	assert_int_equal(write(fds[1], buf, 10), 10);
	close(fds[1]);
	snprintf(path, sizeof(path), "/dev/fd/%d", fds[0]);
	assert_int_equal(vox_infile_read(path, 99, &data, &len, &err), 0);
	assert_int_equal(len, 10);
	assert_memory_equal(data, buf, 10);
	vox_free(data);
	close(fds[0]);
}

static void test_infile_out_of_memory_is_enomem_naming_the_file(void **state)
{
	char path[PATH_LEN];

	fx_path(state, "k.txt", path);
	fx_write_file(path, "1 2 3", 5);
	vox_alloc_fail_after(1);
	expect_fail(path, 64, -ENOMEM, "out of memory");
	vox_alloc_fail_after(0);
}

#define T(name) cmocka_unit_test_setup_teardown(name, fx_setup, fx_teardown)

int main(void)
{
	const struct CMUnitTest tests[] = {
		T(test_infile_reads_the_whole_file_and_a_nul_after_it),
		T(test_infile_reads_an_empty_file_as_an_empty_string),
		T(test_infile_names_a_missing_file_and_a_directory),
		T(test_infile_refuses_a_large_file_from_its_size_before_allocating),
		T(test_infile_refuses_a_pipe_that_says_too_much),
		T(test_infile_out_of_memory_is_enomem_naming_the_file),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
