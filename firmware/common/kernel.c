#include "kernel.h"

#include <errno.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include "alloc.h"
#include "infile.h"

/*
 * Both formats are "N integers in [min, max]": one scanner reads them,
 * counting lines so a message can point at the bad entry.
 */
struct num_scan {
	const char *p, *end;
	unsigned line;
};

static bool scan_is_space(char c)
{
	return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

/* Skip blanks and comments; true if a token follows. */
static bool scan_next(struct num_scan *s)
{
	while (s->p < s->end) {
		if (*s->p == '#') {
			while (s->p < s->end && *s->p != '\n')
				s->p++;
		} else if (scan_is_space(*s->p)) {
			if (*s->p == '\n')
				s->line++;
			s->p++;
		} else {
			return true;
		}
	}
	return false;
}

/*
 * Read exactly @n integers into @out, each in [min, max].  @what names an
 * entry in messages ("weight", "entry").
 */
static int scan_ints(const char *text, size_t len, const char *name, const char *what,
		     long min, long max, long *out, unsigned n, struct vox_err *err)
{
	struct num_scan s = { text, text + len, 1 };

	for (unsigned i = 0; i < n; i++) {
		char tok[32];
		size_t tl = 0;
		char *end;
		long v;

		if (!scan_next(&s))
			return vox_err_set(err, -EPROTO,
					   "%s: truncated: found %u of %u integers", name, i, n);
		while (s.p < s.end && !scan_is_space(*s.p) && *s.p != '#') {
			if (tl + 1 < sizeof(tok))
				tok[tl] = *s.p;
			tl++;
			s.p++;
		}
		if (tl >= sizeof(tok))
			return vox_err_set(err, -EINVAL, "%s:%u: %s %u: number too long", name,
					   s.line, what, i);
		tok[tl] = '\0';
		errno = 0;
		v = strtol(tok, &end, 10);
		if (errno || end == tok || *end)
			return vox_err_set(err, -EINVAL, "%s:%u: %s %u: '%s' is not an integer",
					   name, s.line, what, i, tok);
		if (v < min || v > max)
			return vox_err_set(err, -EINVAL, "%s:%u: %s %u: %ld outside %ld..%ld",
					   name, s.line, what, i, v, min, max);
		out[i] = v;
	}
	if (scan_next(&s))
		return vox_err_set(err, -EPROTO, "%s:%u: trailing data after %u integers", name,
				   s.line, n);
	return 0;
}

int vox_kernel_parse(const char *text, size_t len, const char *name, struct vox_kernel *k,
		     struct vox_err *err)
{
	long v[28];
	int ret = scan_ints(text, len, name, "weight", -VOX_KERNEL_WEIGHT_MAX,
			    VOX_KERNEL_WEIGHT_MAX, v, 28, err);

	if (ret)
		return ret;
	if (v[27] == 0)
		return vox_err_set(err, -EINVAL, "%s: the divisor (integer 28) is 0", name);
	for (int i = 0; i < 27; i++)
		k->w[i] = (int32_t)v[i];
	k->divisor = (int32_t)v[27];
	return 0;
}

int vox_table_parse(const char *text, size_t len, const char *name, uint8_t table[256],
		    struct vox_err *err)
{
	long v[256];
	int ret = scan_ints(text, len, name, "entry", 0, 255, v, 256, err);

	if (ret)
		return ret;
	for (int i = 0; i < 256; i++)
		table[i] = (uint8_t)v[i];
	return 0;
}

/* Read the file @path and parse it as a kernel into @k, or (@k NULL) as a table into @table. */
static int load_file(const char *path, struct vox_kernel *k, uint8_t *table, struct vox_err *err)
{
	char *text;
	size_t len;
	int ret = vox_infile_read(path, VOX_KERNEL_FILE_MAX, &text, &len, err);

	if (ret)
		return ret;
	ret = k ? vox_kernel_parse(text, len, path, k, err)
		: vox_table_parse(text, len, path, table, err);
	vox_free(text);
	return ret;
}

int vox_kernel_load(const char *path, struct vox_kernel *k, struct vox_err *err)
{
	return load_file(path, k, NULL, err);
}

int vox_table_load(const char *path, uint8_t table[256], struct vox_err *err)
{
	return load_file(path, NULL, table, err);
}
