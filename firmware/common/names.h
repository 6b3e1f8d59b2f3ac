/*
 * names.h - an enum's names, one table per enum indexed by value, looked
 * up both ways (modes, render methods, filter operations).  Reentrant.
 */
#ifndef VOX_NAMES_H
#define VOX_NAMES_H

#include <stddef.h>

/* The name of value @v in @names (@count entries); NULL outside them. */
const char *vox_name_of(const char *const *names, size_t count, unsigned v);

/* The value whose name in @names (@count entries) is @name, or -EINVAL. */
int vox_name_find(const char *const *names, size_t count, const char *name);

#endif
