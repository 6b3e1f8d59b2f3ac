#include "program.h"

#include <setjmp.h>
#include <stdarg.h>
#include <cmocka.h>

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

void program_path(const char *name, char *buf)
{
	const char *bin = getenv("VOX_BIN");
	int n = snprintf(buf, PATH_LEN, "%s/%s", bin && *bin ? bin : "build/host-test/bin", name);

	assert_true(n > 0 && n < PATH_LEN);
	if (access(buf, X_OK))
		fail_msg("%s: not built (make test-build, or set VOX_BIN)", buf);
}

void program_command(char *buf, size_t len, const char *name, const char *args)
{
	const char *qemu = getenv("QEMU_RUN");
	char path[PATH_LEN];
	int n;

	program_path(name, path);
	n = snprintf(buf, len, "%s %s %s", qemu ? qemu : "", path, args);
	assert_true(n > 0 && (size_t)n < len);
}

pid_t program_serve_board(const struct board_serve *b)
{
	char path[PATH_LEN], board[16], fdarg[16], timeout[16];
	int p[2] = { -1, -1 };
	pid_t pid;

	program_path("voxnode", path);
	if (b->report_fd)
		assert_int_equal(pipe(p), 0);
	snprintf(board, sizeof(board), "%d", b->board);
	snprintf(fdarg, sizeof(fdarg), "%d", p[1]);
	snprintf(timeout, sizeof(timeout), "%d", b->timeout_ms);
	pid = fork();
	assert_true(pid >= 0);
	if (pid == 0) {
		const char *qemu = getenv("QEMU_RUN");
		const char *argv[20];
		int n = 0;

		if (b->errfile) {
			int fd = open(b->errfile, O_WRONLY | O_CREAT | O_TRUNC, 0600);

			if (fd < 0 || dup2(fd, 2) < 0)
				_exit(126);
		}
		if (p[0] >= 0)
			close(p[0]);
		if (b->netns) {
			argv[n++] = "ip";
			argv[n++] = "netns";
			argv[n++] = "exec";
			argv[n++] = b->netns;
		}
		if (qemu && qemu[0])
			argv[n++] = qemu;
		argv[n++] = path;
		argv[n++] = "--serve";
		argv[n++] = "--config";
		argv[n++] = b->conf;
		argv[n++] = "--board";
		argv[n++] = board;
		if (b->timeout_ms) {
			argv[n++] = "--timeout";
			argv[n++] = timeout;
		}
		if (b->report_fd) {
			argv[n++] = "--port-fd";
			argv[n++] = fdarg;
		}
		argv[n] = NULL;
		execvp(argv[0], (char **)argv);
		_exit(127);
	}
	if (b->report_fd) {
		close(p[1]);
		*b->report_fd = p[0];
	}
	return pid;
}
