/*
 * fixture.h - a temporary directory per test, and whole-file helpers.
 *
 * Use fx_setup/fx_teardown as a cmocka test's setup and teardown: each
 * test gets a fresh directory under /tmp, removed (with its files) after
 * the test, which also disarms any allocation-failure hook left armed.
 * Every helper fails the running test on error.
 */
#ifndef VOX_TEST_FIXTURE_H
#define VOX_TEST_FIXTURE_H

#include <stddef.h>
#include <stdint.h>

#define PATH_LEN 320

struct fx {
	char dir[64];
};

int fx_setup(void **state);
int fx_teardown(void **state);

/* @buf (PATH_LEN bytes) = the test directory / @name. */
void fx_path(void **state, const char *name, char *buf);

/* Files in the test directory. */
unsigned fx_count_files(void **state);

/* Write @n bytes of @buf as the whole file @path. */
void fx_write_file(const char *path, const void *buf, size_t n);

/* The whole of @path (free with free()), its length in *@n. */
uint8_t *fx_read_file(const char *path, size_t *n);

#endif
