/* Tests for firmware/common/outfile.c */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/outfile.h"
#include "support/fixture.h"


static void read_back(const char *path, const char *want)
{
	char buf[64] = { 0 };
	FILE *f = fopen(path, "r");

	assert_non_null(f);
	assert_true(fread(buf, 1, sizeof(buf) - 1, f) == strlen(want));
	fclose(f);
	assert_string_equal(buf, want);
}

static void test_outfile_commit_replaces_the_file_whole(void **state)
{
	struct vox_outfile f;
	char path[PATH_LEN];
	struct stat st;

	fx_path(state, "a.txt", path);
	assert_int_equal(vox_outfile_open(&f, path, NULL), 0);
	assert_int_equal(vox_outfile_write(&f, "first", 5, NULL), 0);
	assert_int_equal(vox_outfile_commit(&f, NULL), 0);
	read_back(path, "first");
	assert_int_equal(stat(path, &st), 0);
	assert_int_equal(st.st_mode & 0777, 0644);

	assert_int_equal(vox_outfile_open(&f, path, NULL), 0);
	assert_int_equal(vox_outfile_write(&f, "second", 6, NULL), 0);
	read_back(path, "first"); /* not visible before commit */
	assert_int_equal(vox_outfile_commit(&f, NULL), 0);
	read_back(path, "second");
	assert_int_equal((int)fx_count_files(state), 1);
}

static void test_outfile_abort_keeps_the_previous_file(void **state)
{
	struct vox_outfile f;
	char path[PATH_LEN];

	fx_path(state, "b.txt", path);
	assert_int_equal(vox_outfile_open(&f, path, NULL), 0);
	assert_int_equal(vox_outfile_write(&f, "keep", 4, NULL), 0);
	assert_int_equal(vox_outfile_commit(&f, NULL), 0);
	int before = (int)fx_count_files(state);
	assert_int_equal(vox_outfile_open(&f, path, NULL), 0);
	assert_int_equal(vox_outfile_write(&f, "lost", 4, NULL), 0);
	vox_outfile_abort(&f);
	vox_outfile_abort(&f); /* twice is harmless */
	read_back(path, "keep");
	assert_int_equal((int)fx_count_files(state), before);
}

static void test_outfile_errors_name_the_file(void **state)
{
	struct vox_outfile f;
	struct vox_err err = { 0 };
	char path[PATH_LEN];

	fx_path(state, "missing/c.txt", path);
	assert_int_equal(vox_outfile_open(&f, path, &err), -ENOENT);
	assert_non_null(strstr(err.msg, "missing/c.txt"));
	vox_outfile_abort(&f);

	fx_path(state, "d.txt", path);
	assert_int_equal(vox_outfile_open(&f, path, &err), 0);
	int fd = f.fd;
	f.fd = open("/dev/null", O_RDONLY); /* make the write fail */
	assert_int_equal(vox_outfile_write(&f, "x", 1, &err), -EBADF);
	assert_non_null(strstr(err.msg, "d.txt"));
	close(f.fd);
	f.fd = fd;
	vox_outfile_abort(&f);
	assert_int_not_equal(access(path, F_OK), 0);

	vox_alloc_fail_after(1);
	assert_int_equal(vox_outfile_open(&f, path, &err), -ENOMEM);
	vox_alloc_fail_after(0);
	vox_outfile_abort(&f);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_outfile_commit_replaces_the_file_whole, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_outfile_abort_keeps_the_previous_file, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_outfile_errors_name_the_file, fx_setup,
						fx_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
