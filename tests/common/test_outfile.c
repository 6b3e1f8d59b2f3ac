/* Tests for firmware/common/outfile.c */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/outfile.h"

static char dir[64];

static int setup(void **state)
{
	(void)state;
	strcpy(dir, "/tmp/voxout.XXXXXX");
	return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
	char cmd[128];

	(void)state;
	snprintf(cmd, sizeof(cmd), "rm -rf '%s'", dir);
	return system(cmd) == 0 ? 0 : -1;
}

static int entries(void)
{
	DIR *d = opendir(dir);
	struct dirent *e;
	int n = 0;

	assert_non_null(d);
	while ((e = readdir(d)))
		n += e->d_name[0] != '.';
	closedir(d);
	return n;
}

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
	char path[128];
	struct stat st;
	(void)state;

	snprintf(path, sizeof(path), "%s/a.txt", dir);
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
	assert_int_equal(entries(), 1);
}

static void test_outfile_abort_keeps_the_previous_file(void **state)
{
	struct vox_outfile f;
	char path[128];
	(void)state;

	snprintf(path, sizeof(path), "%s/b.txt", dir);
	assert_int_equal(vox_outfile_open(&f, path, NULL), 0);
	assert_int_equal(vox_outfile_write(&f, "keep", 4, NULL), 0);
	assert_int_equal(vox_outfile_commit(&f, NULL), 0);
	int before = entries();
	assert_int_equal(vox_outfile_open(&f, path, NULL), 0);
	assert_int_equal(vox_outfile_write(&f, "lost", 4, NULL), 0);
	vox_outfile_abort(&f);
	vox_outfile_abort(&f); /* twice is harmless */
	read_back(path, "keep");
	assert_int_equal(entries(), before);
}

static void test_outfile_errors_name_the_file(void **state)
{
	struct vox_outfile f;
	struct vox_err err = { 0 };
	char path[128];
	(void)state;

	snprintf(path, sizeof(path), "%s/missing/c.txt", dir);
	assert_int_equal(vox_outfile_open(&f, path, &err), -ENOENT);
	assert_non_null(strstr(err.msg, "missing/c.txt"));
	vox_outfile_abort(&f);

	snprintf(path, sizeof(path), "%s/d.txt", dir);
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
		cmocka_unit_test(test_outfile_commit_replaces_the_file_whole),
		cmocka_unit_test(test_outfile_abort_keeps_the_previous_file),
		cmocka_unit_test(test_outfile_errors_name_the_file),
	};
	return cmocka_run_group_tests(tests, setup, teardown);
}
