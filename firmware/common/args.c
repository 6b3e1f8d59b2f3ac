#include "args.h"

#include <ctype.h>
#include <math.h>
#include <stdlib.h>

#include "volume.h"

int vox_arg_uint(const char *opt, const char *s, unsigned long min, unsigned long max,
		 uint32_t *out, struct vox_err *err)
{
	char *end;
	unsigned long v;

	errno = 0;
	v = strtoul(s, &end, 10);
	if (errno || end == s || *end || s[0] < '0' || s[0] > '9' || v < min || v > max ||
	    v > UINT32_MAX)
		return vox_err_set(err, -EINVAL, "--%s '%s': expected an integer %lu..%lu",
				   opt, s, min, max);
	*out = (uint32_t)v;
	return 0;
}

int vox_arg_triple(const char *opt, const char *s, double v[3], struct vox_err *err)
{
	const char *p = s;
	char *end;

	for (int i = 0; i < 3; i++) {
		errno = 0;
		v[i] = strtod(p, &end);
		if (errno || end == p || !isfinite(v[i]) || (i < 2 && *end != ',') ||
		    (i == 2 && *end))
			return vox_err_set(err, -EINVAL, "--%s '%s': expected X,Y,Z", opt, s);
		p = end + 1;
	}
	return 0;
}

int vox_arg_voi(const char *opt, const char *s, struct vox_voi *voi, struct vox_err *err)
{
	unsigned long v[6];
	const char *p = s;
	char *end;

	for (int i = 0; i < 6; i++) {
		char want = i == 5 ? '\0' : (i % 2 == 0 ? ':' : ',');

		errno = 0;
		if (*p < '0' || *p > '9')
			goto bad;
		v[i] = strtoul(p, &end, 10);
		if (errno || end == p || *end != want || v[i] > VOX_DIM_MAX)
			goto bad;
		p = end + 1;
	}
	*voi = (struct vox_voi){ (uint32_t)v[0], (uint32_t)v[1], (uint32_t)v[2],
				 (uint32_t)v[3], (uint32_t)v[4], (uint32_t)v[5] };
	return 0;
bad:
	return vox_err_set(err, -EINVAL, "--%s '%s': expected x0:x1,y0:y1,z0:z1", opt, s);
}

int vox_arg_uint_hex(const char *opt, const char *s, unsigned long min, unsigned long max,
		     uint32_t *out, struct vox_err *err)
{
	char *end;
	unsigned long v;

	if (s[0] != '0' || (s[1] != 'x' && s[1] != 'X'))
		return vox_arg_uint(opt, s, min, max, out, err);
	errno = 0;
	v = strtoul(s + 2, &end, 16);
	if (errno || end == s + 2 || *end || !isxdigit((unsigned char)s[2]) || v < min ||
	    v > max || v > UINT32_MAX)
		return vox_err_set(err, -EINVAL, "--%s '%s': expected an integer %lu..%lu",
				   opt, s, min, max);
	*out = (uint32_t)v;
	return 0;
}
