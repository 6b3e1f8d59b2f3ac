/*
 * kernel.h - the two text files that parameterise an image operation: a
 * 3x3x3 convolution kernel and a 256-entry grey-scale table
 * (docs/filters.md has the formats with examples).
 *
 * Both are plain text: decimal integers separated by white space, '#'
 * starting a comment that runs to the end of the line.
 *   kernel: exactly 28 integers, the 27 weights then the divisor.  The
 *           weights come plane by plane (z-1, z, z+1), each plane row by row
 *           (y-1, y, y+1), each row left to right (x-1, x, x+1); weights
 *           -VOX_KERNEL_WEIGHT_MAX..VOX_KERNEL_WEIGHT_MAX, the divisor non-zero
 *           with the same bound.
 *   table:  exactly 256 integers 0..255, entry v being the new value of v.
 *
 * Errors name the file (or @name for text in memory), the entry and the
 * problem: -EINVAL for a non-number or a value out of range, -EPROTO for a
 * truncated file (fewer entries than required) or trailing data, -EFBIG for
 * a file above 64 KiB, a negative errno of open/read otherwise.  Nothing is
 * allocated that outlives a call.
 */
#ifndef VOX_KERNEL_H
#define VOX_KERNEL_H

#include <stddef.h>
#include <stdint.h>

#include "error.h"

#define VOX_KERNEL_WEIGHT_MAX 1000000
#define VOX_KERNEL_FILE_MAX (64u * 1024u)

/* A 3x3x3 kernel: weight of offset (i, j, k), each -1..1, at w[(k+1)*9 + (j+1)*3 + (i+1)]. */
struct vox_kernel {
	int32_t w[27];
	int32_t divisor;   /* non-zero */
};

/* Parse kernel text @text of @len bytes; @name labels messages.  Returns 0 or a negative errno. */
int vox_kernel_parse(const char *text, size_t len, const char *name, struct vox_kernel *k,
		     struct vox_err *err);

/* Read and parse the kernel file @path.  Returns 0 or a negative errno. */
int vox_kernel_load(const char *path, struct vox_kernel *k, struct vox_err *err);

/* Parse grey table text (256 entries 0..255) into @table.  Returns 0 or a negative errno. */
int vox_table_parse(const char *text, size_t len, const char *name, uint8_t table[256],
		    struct vox_err *err);

/* Read and parse the table file @path.  Returns 0 or a negative errno. */
int vox_table_load(const char *path, uint8_t table[256], struct vox_err *err);

#endif
