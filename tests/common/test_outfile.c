/* Tests for firmware/common/outfile.c */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/front.h"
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

	mode_t old = umask(022);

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
	umask(old);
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

/* Files in the test directory whose name holds ".tmp.". */
static unsigned count_tmp(void **state)
{
	const struct fx *fx = *state;
	struct dirent *de;
	unsigned n = 0;
	DIR *d = opendir(fx->dir);

	assert_non_null(d);
	while ((de = readdir(d)))
		if (strstr(de->d_name, ".tmp."))
			n++;
	closedir(d);
	return n;
}

static void write_whole(const char *path, const char *text)
{
	struct vox_outfile f;
	struct vox_err err = { 0 };

	if (vox_outfile_open(&f, path, &err))
		fail_msg("open %s: %s", path, err.msg);
	assert_int_equal(vox_outfile_write(&f, text, strlen(text), &err), 0);
	assert_int_equal(vox_outfile_commit(&f, &err), 0);
}

/* As root: a device node made in the test directory (never /dev) stays a device. */
static void test_outfile_writes_a_device_node_in_place(void **state)
{
	char path[PATH_LEN];
	struct stat st;

	fx_path(state, "null", path);
	if (geteuid() != 0)
		skip();   /* mknod needs root; CI runs these as root */
	assert_int_equal(mknod(path, S_IFCHR | 0666, makedev(1, 3)), 0);   /* a /dev/null */
	write_whole(path, "into the void");
	assert_int_equal(lstat(path, &st), 0);
	assert_true(S_ISCHR(st.st_mode));
	assert_int_equal(st.st_rdev, makedev(1, 3));
	assert_int_equal(count_tmp(state), 0);
}

struct fifo_reader {
	const char *path;
	char got[64];
};

static void *fifo_read(void *arg)
{
	struct fifo_reader *r = arg;
	int fd = open(r->path, O_RDONLY);
	size_t n = 0;
	ssize_t k;

	if (fd < 0)
		return NULL;
	while (n < sizeof(r->got) - 1 && (k = read(fd, r->got + n, sizeof(r->got) - 1 - n)) > 0)
		n += (size_t)k;
	close(fd);
	return NULL;
}

static void test_outfile_writes_a_fifo_in_place(void **state)
{
	char path[PATH_LEN];
	struct fifo_reader r = { .path = path };
	pthread_t t;
	struct stat st;

	fx_path(state, "pipe", path);
	assert_int_equal(mkfifo(path, 0600), 0);
	assert_int_equal(pthread_create(&t, NULL, fifo_read, &r), 0);
	write_whole(path, "through the pipe");
	pthread_join(t, NULL);
	assert_string_equal(r.got, "through the pipe");
	assert_int_equal(lstat(path, &st), 0);
	assert_true(S_ISFIFO(st.st_mode));
	assert_int_equal(count_tmp(state), 0);
}

static void test_outfile_writes_dash_to_stdout(void **state)
{
	char path[PATH_LEN];
	int saved = dup(STDOUT_FILENO), fd;

	fx_path(state, "stdout.txt", path);
	fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
	assert_true(saved >= 0 && fd >= 0);
	fflush(stdout);
	dup2(fd, STDOUT_FILENO);
	close(fd);
	write_whole("-", "on stdout");
	dup2(saved, STDOUT_FILENO);
	close(saved);
	read_back(path, "on stdout");
	assert_int_equal(count_tmp(state), 0);
}

static void test_outfile_writes_through_a_symlink_keeping_it(void **state)
{
	char link[PATH_LEN], target[PATH_LEN], dangling[PATH_LEN], made[PATH_LEN];
	char buf[PATH_LEN];
	struct stat st;
	ssize_t n;

	fx_path(state, "target.txt", target);
	fx_path(state, "link.txt", link);
	fx_write_file(target, "old", 3);
	assert_int_equal(symlink("target.txt", link), 0);
	write_whole(link, "new");
	assert_int_equal(lstat(link, &st), 0);
	assert_true(S_ISLNK(st.st_mode));
	n = readlink(link, buf, sizeof(buf) - 1);
	assert_true(n > 0);
	buf[n] = '\0';
	assert_string_equal(buf, "target.txt");
	read_back(target, "new");

	/* a dangling link: its target is made, the link stays */
	fx_path(state, "dangling", dangling);
	fx_path(state, "made.txt", made);
	assert_int_equal(symlink(made, dangling), 0);
	write_whole(dangling, "fresh");
	assert_int_equal(lstat(dangling, &st), 0);
	assert_true(S_ISLNK(st.st_mode));
	read_back(made, "fresh");
	assert_int_equal(count_tmp(state), 0);
}

static void test_outfile_refuses_a_directory_and_an_output_that_is_the_input(void **state)
{
	char dir[PATH_LEN], in[PATH_LEN], hard[PATH_LEN], soft[PATH_LEN], other[PATH_LEN];
	struct vox_outfile f;
	struct vox_err err = { 0 };

	fx_path(state, "sub", dir);
	assert_int_equal(mkdir(dir, 0700), 0);
	assert_int_equal(vox_outfile_open(&f, dir, &err), -EISDIR);
	assert_non_null(strstr(err.msg, "is a directory"));

	fx_path(state, "in.nrrd", in);
	fx_path(state, "hard.nrrd", hard);
	fx_path(state, "soft.nrrd", soft);
	fx_path(state, "other.nrrd", other);
	fx_write_file(in, "volume", 6);
	assert_int_equal(link(in, hard), 0);
	assert_int_equal(symlink(in, soft), 0);
	assert_int_equal(vox_outfile_check_not_input(in, in, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "the output is the input"));
	assert_int_equal(vox_outfile_check_not_input(hard, in, NULL), -EINVAL);
	assert_int_equal(vox_outfile_check_not_input(soft, in, NULL), -EINVAL);
	assert_int_equal(vox_outfile_check_not_input(other, in, NULL), 0);   /* not there yet */
	fx_write_file(other, "x", 1);
	assert_int_equal(vox_outfile_check_not_input(other, in, NULL), 0);
	assert_int_equal(vox_outfile_check_not_input("-", in, NULL), 0);
}

static void test_outfile_permissions_follow_the_umask(void **state)
{
	char path[PATH_LEN], kept[PATH_LEN];
	mode_t old = umask(077);
	struct stat st;

	fx_path(state, "private.txt", path);
	write_whole(path, "p");
	assert_int_equal(stat(path, &st), 0);
	assert_int_equal(st.st_mode & 0777, 0600);
	umask(002);
	fx_path(state, "group.txt", path);
	write_whole(path, "g");
	assert_int_equal(stat(path, &st), 0);
	assert_int_equal(st.st_mode & 0777, 0664);
	/* a file replaced keeps its own bits */
	fx_path(state, "kept.txt", kept);
	fx_write_file(kept, "k", 1);
	assert_int_equal(chmod(kept, 0640), 0);
	write_whole(kept, "k2");
	assert_int_equal(stat(kept, &st), 0);
	assert_int_equal(st.st_mode & 0777, 0640);
	umask(old);
}

static void test_outfile_long_names_fail_with_the_real_cause(void **state)
{
	const struct fx *fx = *state;
	char path[PATH_MAX + 64], name[NAME_MAX + 8];
	struct vox_outfile f;
	struct vox_err err = { 0 };

	/* a name that fits, though NAME.tmp.XXXXXX would not: the temporary is cut short */
	memset(name, 'n', NAME_MAX);
	name[NAME_MAX] = '\0';
	snprintf(path, sizeof(path), "%s/%s", fx->dir, name);
	write_whole(path, "long");
	read_back(path, "long");
	assert_int_equal(count_tmp(state), 0);

	name[NAME_MAX] = 'n';
	name[NAME_MAX + 1] = '\0';
	snprintf(path, sizeof(path), "%s/%s", fx->dir, name);
	assert_int_equal(vox_outfile_open(&f, path, &err), -ENAMETOOLONG);
	assert_non_null(strstr(err.msg, "longer than NAME_MAX"));

	memset(path, 'a', sizeof(path));
	path[PATH_MAX + 1] = '\0';
	assert_int_equal(vox_outfile_open(&f, path, &err), -ENAMETOOLONG);
	assert_non_null(strstr(err.msg, "longer than PATH_MAX"));
}

/* A child holds a temporary open and is ended by @sig: nothing of it may be left. */
static void signal_leaves_no_tmp(void **state, int sig)
{
	char path[PATH_LEN];
	int ready[2], status;
	pid_t pid;
	char c;

	fx_path(state, "out.png", path);
	assert_int_equal(pipe(ready), 0);
	pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		struct vox_outfile f;

		close(ready[0]);
		vox_front_clean_on_signals();
		if (vox_outfile_open(&f, path, NULL) || vox_outfile_write(&f, "half", 4, NULL))
			_exit(2);
		if (write(ready[1], "r", 1) != 1)
			_exit(3);
		for (int i = 0; i < 100; i++)
			usleep(100000);   /* bounded: the signal ends it long before */
		_exit(4);
	}
	close(ready[1]);
	assert_int_equal(read(ready[0], &c, 1), 1);
	close(ready[0]);
	assert_int_equal(count_tmp(state), 1);
	assert_int_equal(kill(pid, sig), 0);
	assert_int_equal(waitpid(pid, &status, 0), pid);
	assert_true(WIFSIGNALED(status));
	assert_int_equal(WTERMSIG(status), sig);
	assert_int_equal(count_tmp(state), 0);
	assert_int_not_equal(access(path, F_OK), 0);
}

static void test_outfile_sigint_sigterm_sighup_leave_no_tmp(void **state)
{
	signal_leaves_no_tmp(state, SIGINT);
	signal_leaves_no_tmp(state, SIGTERM);
	signal_leaves_no_tmp(state, SIGHUP);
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
		cmocka_unit_test_setup_teardown(test_outfile_writes_a_device_node_in_place, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_outfile_writes_a_fifo_in_place, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_outfile_writes_dash_to_stdout, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_outfile_writes_through_a_symlink_keeping_it,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(
			test_outfile_refuses_a_directory_and_an_output_that_is_the_input, fx_setup,
			fx_teardown),
		cmocka_unit_test_setup_teardown(test_outfile_permissions_follow_the_umask, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_outfile_long_names_fail_with_the_real_cause,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_outfile_sigint_sigterm_sighup_leave_no_tmp,
						fx_setup, fx_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
