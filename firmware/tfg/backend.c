/*
 * backend.c - the display spec ("fbdev:PATH" | "png:FILE[,WxH]") and the
 * dispatch to a backend's opener.
 */
#include "tfg/backend.h"

#include <stdbool.h>
#include <string.h>

#include "common/args.h"

/* A final ",WxH" of @s (length @n): true with the size and *@n cut before the comma. */
static bool spec_size(const char *s, size_t *n, uint32_t *w, uint32_t *h)
{
	const char *comma = memrchr(s, ',', *n);
	unsigned long a, b;
	const char *p;

	if (!comma)
		return false;
	p = comma + 1;
	if (!vox_arg_scan_uint(&p, 'x', 1000000, &a) || !vox_arg_scan_uint(&p, '\0', 1000000, &b))
		return false;
	*w = (uint32_t)a;
	*h = (uint32_t)b;
	*n = (size_t)(comma - s);
	return true;
}

int vox_backend_spec_parse(const char *spec, struct vox_backend_spec *out, struct vox_err *err)
{
	struct vox_backend_spec s = { .w = VOX_BACKEND_DEFAULT_W, .h = VOX_BACKEND_DEFAULT_H };
	const char *rest;
	size_t n;

	if (!strncmp(spec, "fbdev:", 6)) {
		s.kind = VOX_BACKEND_FBDEV;
		rest = spec + 6;
	} else if (!strncmp(spec, "png:", 4)) {
		s.kind = VOX_BACKEND_PNG;
		rest = spec + 4;
	} else {
		return vox_err_set(err, -EINVAL,
				   "display '%s': expected fbdev:PATH or png:FILE[,WxH]", spec);
	}
	n = strlen(rest);
	if (s.kind == VOX_BACKEND_PNG && spec_size(rest, &n, &s.w, &s.h) &&
	    (s.w == 0 || s.h == 0 || s.w > VOX_BACKEND_DIM_MAX || s.h > VOX_BACKEND_DIM_MAX))
		return vox_err_set(err, -EINVAL, "display '%s': size %ux%u outside 1..%u each", spec,
				   s.w, s.h, VOX_BACKEND_DIM_MAX);
	if (n == 0)
		return vox_err_set(err, -EINVAL, "display '%s': no %s", spec,
				   s.kind == VOX_BACKEND_PNG ? "file name" : "device path");
	if (n >= sizeof(s.path))
		return vox_err_set(err, -EINVAL, "display: path of %zu bytes is too long", n);
	memcpy(s.path, rest, n);
	s.path[n] = '\0';
	*out = s;
	return 0;
}

struct vox_backend *vox_backend_open(const char *spec, struct vox_err *err)
{
	struct vox_backend_spec s;
	int rc = vox_backend_spec_parse(spec, &s, err);

	if (rc) {
		errno = -rc;
		return NULL;
	}
	if (s.kind == VOX_BACKEND_FBDEV)
		return vox_fb_open(s.path, err);
	return vox_png_backend_new(s.path, s.w, s.h, err);
}

void vox_backend_close(struct vox_backend *be)
{
	if (be)
		be->ops->close(be);
}
