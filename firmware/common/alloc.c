#include "alloc.h"

#include <errno.h>
#include <stdatomic.h>
#include <stdlib.h>

static atomic_ulong alloc_done;
static atomic_ulong alloc_fail_at; /* 0 = disarmed; else fail when countdown hits 1 */

static atomic_ulong alloc_once_at; /* 0 = disarmed; else fail only when countdown hits 1 */

static int alloc_once(void)
{
	unsigned long n = atomic_load(&alloc_once_at);

	while (n != 0) {
		if (atomic_compare_exchange_weak(&alloc_once_at, &n, n - 1))
			return n == 1;
	}
	return 0;
}

static int alloc_should_fail(void)
{
	unsigned long n = atomic_load(&alloc_fail_at);

	if (alloc_once())
		return 1;
	if (n == 0)
		return 0;
	if (n == 1)
		return 1; /* stay armed: every later allocation fails too */
	atomic_store(&alloc_fail_at, n - 1);
	return 0;
}

static void *alloc_result(void *p)
{
	if (p)
		atomic_fetch_add(&alloc_done, 1);
	else
		errno = ENOMEM;
	return p;
}

void *vox_malloc(size_t size)
{
	if (alloc_should_fail()) {
		errno = ENOMEM;
		return NULL;
	}
	return alloc_result(malloc(size ? size : 1));
}

void *vox_calloc(size_t n, size_t size)
{
	if (alloc_should_fail()) {
		errno = ENOMEM;
		return NULL;
	}
	return alloc_result(calloc(n ? n : 1, size ? size : 1));
}

void *vox_realloc(void *p, size_t size)
{
	if (alloc_should_fail()) {
		errno = ENOMEM;
		return NULL;
	}
	return alloc_result(realloc(p, size ? size : 1));
}

void vox_free(void *p)
{
	free(p);
}

void *vox_zalloc(void *opaque, unsigned items, unsigned size)
{
	(void)opaque;
	return vox_calloc(items, size);
}

void vox_zfree(void *opaque, void *p)
{
	(void)opaque;
	vox_free(p);
}

void vox_alloc_fail_after(unsigned long n)
{
	atomic_store(&alloc_fail_at, n);
	atomic_store(&alloc_once_at, 0);
}

void vox_alloc_fail_once(unsigned long n)
{
	atomic_store(&alloc_once_at, n);
}

unsigned long vox_alloc_count(void)
{
	return atomic_load(&alloc_done);
}
