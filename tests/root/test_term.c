/*
 * test_term.c - the root's console over a pty: raw mode on, the settings
 * found put back on close, on exit() and on a killing signal; reads with
 * a timeout; the window size; bad devices and rates named.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdbool.h>
#include <stdint.h>

#include <cmocka.h>

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include "root/term.h"
#include "support/fixture.h"

struct pty {
	int master;
	int slave;            /* kept open so the settings survive between opens */
	char path[64];
};

static void pty_open(struct pty *p)
{
	p->master = posix_openpt(O_RDWR | O_NOCTTY);
	assert_true(p->master >= 0);
	assert_int_equal(grantpt(p->master), 0);
	assert_int_equal(unlockpt(p->master), 0);
	assert_int_equal(ptsname_r(p->master, p->path, sizeof(p->path)), 0);
	p->slave = open(p->path, O_RDWR | O_NOCTTY);
	assert_true(p->slave >= 0);
}

static void pty_close(struct pty *p)
{
	close(p->slave);
	close(p->master);
}

static bool is_raw(int fd)
{
	struct termios t;

	assert_int_equal(tcgetattr(fd, &t), 0);
	return !(t.c_lflag & (ICANON | ECHO | ISIG)) && !(t.c_oflag & OPOST) &&
	       !(t.c_iflag & ICRNL) && (t.c_cflag & CSIZE) == CS8;
}

static void test_term_sets_raw_mode_and_restores_on_close(void **state)
{
	struct vox_err err = { 0 };
	struct termios before, after;
	struct vox_term *t;
	struct pty p;

	(void)state;
	pty_open(&p);
	assert_int_equal(tcgetattr(p.slave, &before), 0);
	assert_false(is_raw(p.slave));
	t = vox_term_open(p.path, 0, &err);
	assert_non_null(t);
	assert_true(is_raw(p.slave));
	vox_term_close(t);
	assert_int_equal(tcgetattr(p.slave, &after), 0);
	assert_int_equal(after.c_lflag, before.c_lflag);
	assert_int_equal(after.c_iflag, before.c_iflag);
	assert_int_equal(after.c_oflag, before.c_oflag);
	assert_int_equal(after.c_cflag, before.c_cflag);
	pty_close(&p);
}

static void test_term_sets_the_rate_of_a_serial_line(void **state)
{
	struct vox_err err = { 0 };
	struct termios before, t;
	struct vox_term *c;
	struct pty p;

	(void)state;
	pty_open(&p);
	assert_int_equal(tcgetattr(p.slave, &before), 0);
	c = vox_term_open(p.path, 115200, &err);
	assert_non_null(c);
	assert_int_equal(tcgetattr(p.slave, &t), 0);
	assert_int_equal(cfgetospeed(&t), B115200);
	assert_true(t.c_cflag & CLOCAL);
	vox_term_close(c);
	assert_int_equal(tcgetattr(p.slave, &t), 0);
	assert_int_equal(cfgetospeed(&t), cfgetospeed(&before));
	/* a rate termios has not: named, and the line untouched */
	assert_null(vox_term_open(p.path, 12345, &err));
	assert_non_null(strstr(err.msg, "12345 baud"));
	assert_false(is_raw(p.slave));
	pty_close(&p);
}

static void test_term_names_what_is_not_a_terminal(void **state)
{
	char path[PATH_LEN];
	struct vox_err err = { 0 };

	fx_path(state, "plain", path);
	fx_write_file(path, "x", 1);
	assert_null(vox_term_open(path, 0, &err));
	assert_int_equal(err.code, -ENOTTY);
	assert_non_null(strstr(err.msg, path));
	assert_non_null(strstr(err.msg, "not a terminal"));
	fx_path(state, "missing", path);
	assert_null(vox_term_open(path, 0, &err));
	assert_int_equal(err.code, -ENOENT);
	assert_non_null(strstr(err.msg, path));
}

static void test_term_reads_what_arrives_and_times_out(void **state)
{
	struct vox_err err = { 0 };
	struct vox_term *t;
	uint8_t buf[16];
	struct pty p;
	long n;

	(void)state;
	pty_open(&p);
	t = vox_term_adopt(p.slave, 0, &err);
	assert_non_null(t);
	assert_int_equal(vox_term_read(t, buf, sizeof(buf), 20), 0);
	assert_int_equal(write(p.master, "\x1b[A\r", 4), 4);
	n = vox_term_read(t, buf, sizeof(buf), 2000);
	assert_int_equal(n, 4);
	/* raw: no CR -> LF translation, ESC passes */
	assert_memory_equal(buf, "\x1b[A\r", 4);
	assert_int_equal(vox_term_write(t, "ok\n", 3), 0);
	n = read(p.master, buf, sizeof(buf));
	assert_int_equal(n, 3);  /* no OPOST: "\n" stays one byte */
	assert_memory_equal(buf, "ok\n", 3);
	vox_term_close(t);
	/* adopted: still open after close */
	assert_true(fcntl(p.slave, F_GETFD) >= 0);
	pty_close(&p);
}

static void test_term_reports_the_window_size(void **state)
{
	struct winsize ws = { .ws_row = 30, .ws_col = 100 };
	struct vox_err err = { 0 };
	unsigned rows, cols;
	struct vox_term *t;
	struct pty p;

	(void)state;
	pty_open(&p);
	t = vox_term_adopt(p.slave, 0, &err);
	assert_non_null(t);
	vox_term_size(t, &rows, &cols);
	assert_int_equal(rows, 24);   /* a fresh pty reports 0x0: the serial default */
	assert_int_equal(cols, 80);
	assert_int_equal(ioctl(p.master, TIOCSWINSZ, &ws), 0);
	vox_term_size(t, &rows, &cols);
	assert_int_equal(rows, 30);
	assert_int_equal(cols, 100);
	vox_term_close(t);
	pty_close(&p);
}

/* The child's console, reachable to the end: exit() without close is not a leak. */
static struct vox_term *volatile child_term;

/*
 * A child opens the console and then ends by @how: 0 exit() without
 * closing, else killed by signal @how.  The settings must be back.
 */
static void child_ends_with(int how)
{
	struct termios before, after;
	int ready[2], status;
	struct pty p;
	char c;
	pid_t pid;

	pty_open(&p);
	assert_int_equal(tcgetattr(p.slave, &before), 0);
	assert_int_equal(pipe(ready), 0);
	pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		struct vox_err err = { 0 };
		child_term = vox_term_open(p.path, 0, &err);
		if (!child_term)
			_exit(3);
		if (write(ready[1], "r", 1) != 1)
			_exit(4);
		if (how == 0)
			exit(0);
		for (int i = 0; i < 100; i++)
			usleep(100000);   /* bounded: 10 s */
		_exit(5);
	}
	close(ready[1]);
	assert_int_equal(read(ready[0], &c, 1), 1);
	close(ready[0]);
	if (how) {
		assert_true(is_raw(p.slave));
		assert_int_equal(kill(pid, how), 0);
	}
	assert_int_equal(waitpid(pid, &status, 0), pid);
	if (how) {
		assert_true(WIFSIGNALED(status));
		assert_int_equal(WTERMSIG(status), how);
	} else {
		assert_true(WIFEXITED(status));
		assert_int_equal(WEXITSTATUS(status), 0);
	}
	assert_int_equal(tcgetattr(p.slave, &after), 0);
	assert_int_equal(after.c_lflag, before.c_lflag);
	assert_int_equal(after.c_iflag, before.c_iflag);
	assert_int_equal(after.c_oflag, before.c_oflag);
	pty_close(&p);
}

static void test_term_restores_on_exit_and_on_killing_signals(void **state)
{
	(void)state;
	child_ends_with(0);
	child_ends_with(SIGTERM);
	child_ends_with(SIGHUP);
	child_ends_with(SIGINT);
	child_ends_with(SIGQUIT);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_term_sets_raw_mode_and_restores_on_close),
		cmocka_unit_test(test_term_sets_the_rate_of_a_serial_line),
		cmocka_unit_test_setup_teardown(test_term_names_what_is_not_a_terminal, fx_setup,
						fx_teardown),
		cmocka_unit_test(test_term_reads_what_arrives_and_times_out),
		cmocka_unit_test(test_term_reports_the_window_size),
		cmocka_unit_test(test_term_restores_on_exit_and_on_killing_signals),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
