/*
 * roots.h - test helpers: the root's command language and the batch
 * tools, each failing the running cmocka test with the message of what
 * went wrong, and byte-for-byte file comparison.
 */
#ifndef VOX_TEST_ROOTS_H
#define VOX_TEST_ROOTS_H

#include "root/root.h"

/* Run @line ("cmd; cmd") on @r; a failure fails the test, naming the line. */
void root_line(struct vox_root *r, const char *line);

/* voxrender / voxfilter with the options in @line, as their programs would. */
void run_voxrender(const char *line);
void run_voxfilter(const char *line);

/* Files @a and @b hold the same bytes, or the test fails naming both. */
void same_files(const char *a, const char *b);

#endif
