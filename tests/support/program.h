/*
 * program.h - test helpers: the programs a test starts, from $VOX_BIN
 * (tests/run.sh sets it; default build/host-test/bin), run as
 * "$QEMU_RUN PATH ARGS".  A program that is not there fails the running
 * cmocka test: it is never skipped.
 */
#ifndef VOX_TEST_PROGRAM_H
#define VOX_TEST_PROGRAM_H

#include <stddef.h>
#include <sys/types.h>

#include "fixture.h"

/* @buf (PATH_LEN bytes) = the path of program @name, which must be executable. */
void program_path(const char *name, char *buf);

/* @buf (@len bytes) = the shell command running program @name with @args. */
void program_command(char *buf, size_t len, const char *name, const char *args);

/*
 * A board serving roots: `[ip netns exec NETNS] [$QEMU_RUN] voxnode --serve
 * --config CONF --board N [--timeout MS] [--port-fd FD]`.
 */
struct board_serve {
	const char *conf;
	int board;
	int timeout_ms;          /* 0: voxnode's own */
	const char *netns;       /* NULL: this namespace */
	const char *errfile;     /* NULL: the test's stderr */
	int *report_fd;          /* not NULL: the read end of its --port-fd pipe into it */
};

/* Fork and exec @b's board; its pid (the caller waits for it). */
pid_t program_serve_board(const struct board_serve *b);

#endif
