/*
 * alloc.h - every heap allocation of the firmware goes through here, so a
 * test can make the N-th allocation fail and walk each error path, and can
 * count allocations (a lying length must be rejected without allocating).
 *
 * Thread safety: the counters are atomic; the failure hook is meant to be
 * armed by a single-threaded test before the code under test runs.
 */
#ifndef VOX_ALLOC_H
#define VOX_ALLOC_H

#include <stddef.h>

/* As malloc/calloc/realloc/free; a NULL return sets errno = ENOMEM. */
void *vox_malloc(size_t size);
void *vox_calloc(size_t n, size_t size);
void *vox_realloc(void *p, size_t size);
void vox_free(void *p);

/*
 * zlib's allocation hooks (z_stream.zalloc and .zfree; zlib's alloc_func
 * and free_func, whose voidpf and uInt are void * and unsigned), so zlib's
 * own allocations fail with the N-th one as well.  @opaque is unused.
 */
void *vox_zalloc(void *opaque, unsigned items, unsigned size);
void vox_zfree(void *opaque, void *p);

/*
 * Test hook: the @n-th allocation from now on (1 = the next one) and every
 * later one fail until vox_alloc_fail_after(0) disarms it.
 */
void vox_alloc_fail_after(unsigned long n);

/*
 * Test hook: only the @n-th allocation from now on (1 = the next one)
 * fails; the others succeed (a node that ran out once can still report
 * it).  vox_alloc_fail_after() (any n, 0 too) disarms it.
 */
void vox_alloc_fail_once(unsigned long n);

/* Number of successful allocations since start (monotonic). */
unsigned long vox_alloc_count(void);

#endif
