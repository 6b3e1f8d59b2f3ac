/* args.c - command-line values, parsed strictly (args.h). */
#include "args.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "topology.h"
#include "volume.h"

/* strtoul for whole unsigned numbers: no sign, no space, nothing after. */
static bool whole_uint(const char *s, int base, unsigned long *out)
{
	char *end;
	unsigned long v;

	if (s[0] < '0' || s[0] > '9')
		return false;
	errno = 0;
	v = strtoul(s, &end, base);
	if (errno || end == s || *end)
		return false;
	*out = v;
	return true;
}

static int arg_uint(const char *opt, const char *s, int base, unsigned long min,
		    unsigned long max, uint32_t *out, struct vox_err *err)
{
	unsigned long v;

	if (!whole_uint(s, base, &v) || v < min || v > max || v > UINT32_MAX)
		return vox_err_set(err, -EINVAL, "--%s '%s': expected an integer %lu..%lu",
				   opt, s, min, max);
	*out = (uint32_t)v;
	return 0;
}

int vox_arg_uint(const char *opt, const char *s, unsigned long min, unsigned long max,
		 uint32_t *out, struct vox_err *err)
{
	return arg_uint(opt, s, 10, min, max, out, err);
}

int vox_arg_double(const char *opt, const char *s, double min, double max, double *out,
		   struct vox_err *err)
{
	char *end;
	double v;

	errno = 0;
	v = strtod(s, &end);
	if (errno || end == s || *end || !isfinite(v) || v < min || v > max)
		return vox_err_set(err, -EINVAL, "--%s '%s': expected a number %g..%g", opt, s,
				   min, max);
	*out = v;
	return 0;
}

bool vox_arg_scan_uint(const char **s, char stop, unsigned long max, unsigned long *out)
{
	const char *p = *s;
	char *end;
	unsigned long v;

	if (*p < '0' || *p > '9')
		return false;
	errno = 0;
	v = strtoul(p, &end, 10);
	if (errno || *end != stop || v > max)
		return false;
	*out = v;
	*s = stop ? end + 1 : end;
	return true;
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

	for (int i = 0; i < 6; i++) {
		char want = i == 5 ? '\0' : (i % 2 == 0 ? ':' : ',');

		if (!vox_arg_scan_uint(&p, want, VOX_DIM_MAX, &v[i]))
			return vox_err_set(err, -EINVAL, "--%s '%s': expected x0:x1,y0:y1,z0:z1",
					   opt, s);
	}
	*voi = (struct vox_voi){ (uint32_t)v[0], (uint32_t)v[1], (uint32_t)v[2],
				 (uint32_t)v[3], (uint32_t)v[4], (uint32_t)v[5] };
	return 0;
}

bool vox_arg_is_common(int c)
{
	return c == 'h' || (c >= VOX_ARG_CLUSTER && c <= VOX_ARG_HELP);
}

int vox_arg_common(int c, const char *arg, struct vox_arg_common *a, struct vox_err *err)
{
	uint32_t n;
	int ret;

	switch (c) {
	case VOX_ARG_CLUSTER:
		a->cluster = arg;
		return 0;
	case VOX_ARG_CLUSTER_FILE:
		if (strlen(arg) + 6 > sizeof(a->spec))
			return vox_err_set(err, -EINVAL, "--cluster-file: name too long");
		snprintf(a->spec, sizeof(a->spec), "file:%s", arg);
		a->cluster = a->spec;
		return 0;
	case VOX_ARG_NODES:
		ret = vox_arg_uint("nodes", arg, 1, VOX_TOPO_NODES_MAX, &n, err);
		if (ret)
			return ret;
		snprintf(a->spec, sizeof(a->spec), "1x%u,pair,pipeline", n);
		a->cluster = a->spec;
		return 0;
	case VOX_ARG_VERSION:
		a->version = true;
		return 0;
	case 'h':
	case VOX_ARG_HELP:
		a->help = true;
		return 0;
	default:
		return vox_err_set(err, -EINVAL, "option %d is not a common one", c);
	}
}

int vox_arg_unknown(char **argv, struct vox_err *err)
{
	if (optopt && optopt < 256)
		return vox_err_set(err, -EINVAL, "unknown or incomplete option '-%c' (see --help)",
				   optopt);
	return vox_err_set(err, -EINVAL, "unknown or incomplete option '%s' (see --help)",
			   argv[optind - 1]);
}

int vox_arg_parse(int argc, char **argv, const char *shorts, const struct option *longs,
		  vox_arg_option_fn own, void *ctx, struct vox_arg_common *common,
		  struct vox_err *err)
{
	int c, ret = 0;

	optind = 0; /* GNU: full re-initialisation, so parse can run again */
	opterr = 0;
	while (ret == 0 && (c = getopt_long(argc, argv, shorts, longs, NULL)) != -1) {
		if (vox_arg_is_common(c))
			ret = vox_arg_common(c, optarg, common, err);
		else if ((ret = own(c, optarg, ctx, err)) == -ENOENT)
			return vox_arg_unknown(argv, err);
		if (common->help || common->version)
			return 0;
	}
	return ret;
}

int vox_arg_uint_hex(const char *opt, const char *s, unsigned long min, unsigned long max,
		     uint32_t *out, struct vox_err *err)
{
	bool hex = s[0] == '0' && (s[1] == 'x' || s[1] == 'X') && isxdigit((unsigned char)s[2]);

	return arg_uint(opt, s, hex ? 16 : 10, min, max, out, err);
}
