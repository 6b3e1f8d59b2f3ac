#include "error.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

int vox_err_set(struct vox_err *err, int code, const char *fmt, ...)
{
	va_list ap;

	if (!err)
		return code;
	err->code = code;
	va_start(ap, fmt);
	vsnprintf(err->msg, sizeof(err->msg), fmt, ap);
	va_end(ap);
	return code;
}

void vox_err_warn(struct vox_err *err, const char *fmt, ...)
{
	va_list ap;

	if (!err)
		return;
	va_start(ap, fmt);
	vsnprintf(err->warn, sizeof(err->warn), fmt, ap);
	va_end(ap);
}

void vox_err_clear(struct vox_err *err)
{
	if (err)
		memset(err, 0, sizeof(*err));
}
