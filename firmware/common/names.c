/* names.c - an enum's names, looked up both ways (names.h). */
#include "names.h"

#include <errno.h>
#include <string.h>

const char *vox_name_of(const char *const *names, size_t count, unsigned v)
{
	return v < count ? names[v] : NULL;
}

int vox_name_find(const char *const *names, size_t count, const char *name)
{
	for (size_t i = 0; i < count; i++)
		if (names[i] && strcmp(name, names[i]) == 0)
			return (int)i;
	return -EINVAL;
}
