/*
 * volfile.h - helpers for the tests of volume files and specs (test_volume,
 * test_nrrd, test_rawvol, test_dataset).  Every helper fails the running
 * cmocka test on error.
 */
#ifndef VOX_TEST_VOLFILE_H
#define VOX_TEST_VOLFILE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "common/error.h"
#include "common/volume.h"

/* The start of a valid 4x4x3 NRRD header, without its blank line. */
#define VF_HDR_443 "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 3\n"

/* Write @na bytes of @a then @nb bytes of @b as the whole file @path. */
void vf_write_file(const char *path, const void *a, size_t na, const void *b, size_t nb);

/* One gzip member holding @data, *@len bytes; caller frees with free(). */
uint8_t *vf_gzip_bytes(const uint8_t *data, size_t n, size_t *len);

/* Rows of every kind the row summary must handle (see volfile.c). */
void vf_fill_pattern(uint8_t *p, uint32_t dx, uint32_t dy, uint32_t dz, unsigned seed);

/* @n pseudo-random bytes from @seed. */
void vf_random_bytes(uint8_t *p, size_t n, uint32_t seed);

/* The row summary of @v is that of a plain scan of .dst. */
void vf_assert_spans(const struct vox_volume *v);

/* @err->msg contains @name. */
void vf_assert_msg_names(const struct vox_err *err, const char *name);

/* Load @spec, expect @code, no volume, a message naming @name, and (if @no_alloc) no allocation. */
void vf_expect_load_error(const char *spec, int code, const char *name, bool no_alloc);

/* A @dx x @dy x @dz volume with vf_fill_pattern in .dst; free with vox_volume_free. */
struct vox_volume *vf_pattern_volume(uint32_t dx, uint32_t dy, uint32_t dz, unsigned seed);

/* Load @spec, which must succeed (@err cleared first). */
struct vox_volume *vf_load_ok(const char *spec, struct vox_err *err);

/* Write "<header>\n" then @data to @path. */
void vf_write_nrrd(const char *path, const char *header, const void *data, size_t n);

#endif
