/*
 * program.h - test helpers: the programs a test starts, from $VOX_BIN
 * (tests/run.sh sets it; default build/host-test/bin), run as
 * "$QEMU_RUN PATH ARGS".  A program that is not there fails the running
 * cmocka test: it is never skipped.
 */
#ifndef VOX_TEST_PROGRAM_H
#define VOX_TEST_PROGRAM_H

#include <stddef.h>

#include "fixture.h"

/* @buf (PATH_LEN bytes) = the path of program @name, which must be executable. */
void program_path(const char *name, char *buf);

/* @buf (@len bytes) = the shell command running program @name with @args. */
void program_command(char *buf, size_t len, const char *name, const char *args);

#endif
