/*
 * tf.c - transfer functions: ramps, table files and the per-sample
 * opacities of a ray (tf.h).
 *
 * Tables hold opacity per unit of depth so that a function means the same
 * picture at any sampling rate: a ray taking S samples per voxel takes
 * a_s = 1 - (1 - a)^(1/S) at each, and S of them through one voxel are
 * 1 - (1 - a_s)^S = a opaque, as one sample of the forward method is.
 */
#include "tf.h"

#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "alloc.h"
#include "args.h"
#include "infile.h"

void vox_tf_default(struct vox_tf *tf)
{
	tf->colour = false;
	for (unsigned v = 0; v < 256; v++)
		tf->r[v] = tf->g[v] = tf->b[v] = tf->a[v] = (uint8_t)v;
}

static uint8_t tf_round(double x)
{
	return x <= 0 ? 0 : x >= 255 ? 255 : (uint8_t)(x + 0.5);
}

/* "RRGGBB" into rgb[3]; false if it is not six hex digits. */
static bool tf_hex(const char *s, uint8_t rgb[3])
{
	unsigned v[6];

	if (strlen(s) != 6)
		return false;
	for (int i = 0; i < 6; i++) {
		if (!isxdigit((unsigned char)s[i]))
			return false;
		v[i] = (unsigned)(isdigit((unsigned char)s[i]) ? s[i] - '0'
							       : tolower((unsigned char)s[i]) - 'a' + 10);
	}
	for (int k = 0; k < 3; k++)
		rgb[k] = (uint8_t)(v[2 * k] << 4 | v[2 * k + 1]);
	return true;
}

/* ramp:LO:HI[:OPACITY][:RRGGBB] (the text after "ramp:") */
static int tf_ramp(const char *spec, const char *arg, struct vox_tf *tf, struct vox_err *err)
{
	unsigned long lo, hi;
	const char *s = arg;
	double op = 1;
	uint8_t rgb[3] = { 255, 255, 255 };
	bool colour = false;
	char buf[64], *field, *next;

	if (!vox_arg_scan_uint(&s, ':', 255, &lo))
		return vox_err_set(err, -EINVAL, "--tf '%s': expected ramp:LO:HI[:OPACITY][:RRGGBB] "
				   "with LO 0..255", spec);
	if (!vox_arg_scan_uint(&s, ':', 255, &hi) && !vox_arg_scan_uint(&s, '\0', 255, &hi))
		return vox_err_set(err, -EINVAL, "--tf '%s': HI: expected a whole number 0..255", spec);
	if (hi <= lo)
		return vox_err_set(err, -EINVAL, "--tf '%s': HI %lu must exceed LO %lu", spec, hi, lo);
	if (s[-1] == ':' && !*s)
		return vox_err_set(err, -EINVAL, "--tf '%s': nothing after the last ':'", spec);
	if (strlen(s) >= sizeof(buf))
		return vox_err_set(err, -EINVAL, "--tf '%s': too long", spec);
	strcpy(buf, s);
	for (field = buf; *field; field = next) {
		next = strchr(field, ':');
		if (next)
			*next++ = '\0';
		else
			next = field + strlen(field);
		/* six hex digits are the colour (no opacity 0..1 is written so), else OPACITY first */
		if (!colour && tf_hex(field, rgb)) {
			colour = true;
			continue;
		}
		if (field != buf || colour || vox_arg_double("tf", field, 0, 1, &op, NULL))
			return vox_err_set(err, -EINVAL, "--tf '%s': '%s': expected OPACITY 0..1 "
					   "then RRGGBB", spec, field);
	}
	for (unsigned v = 0; v < 256; v++) {
		double t = v <= lo ? 0 : v >= hi ? 1 : (double)(v - lo) / (double)(hi - lo);

		tf->a[v] = tf_round(255 * op * t);
		tf->r[v] = tf_round((double)rgb[0] * v / 255);
		tf->g[v] = tf_round((double)rgb[1] * v / 255);
		tf->b[v] = tf_round((double)rgb[2] * v / 255);
	}
	tf->colour = colour && !(rgb[0] == rgb[1] && rgb[1] == rgb[2]);
	return 0;
}

/* One control point: value and the channels r, g, b, a. */
struct tf_point {
	uint8_t v, c[4];
};

/* Parse line @ln (NUL-terminated, comment cut) into @pt; *@nf fields, 0 for a blank line. */
static int tf_line(const char *name, unsigned ln, char *line, struct tf_point *pt, unsigned *nf,
		   struct vox_err *err)
{
	unsigned long f[5];
	unsigned n = 0;
	char *s = line;

	for (;;) {
		char *end;

		while (*s == ' ' || *s == '\t' || *s == '\r')
			s++;
		if (!*s)
			break;
		if (n == 5)
			return vox_err_set(err, -EINVAL, "%s:%u: field %u: more than 5 fields "
					   "(VALUE R G B ALPHA)", name, ln, n + 1);
		if (!isdigit((unsigned char)*s))
			return vox_err_set(err, -EINVAL, "%s:%u: field %u: expected a whole number "
					   "0..255", name, ln, n + 1);
		errno = 0;
		f[n] = strtoul(s, &end, 10);
		if (errno || f[n] > 255 || (*end && *end != ' ' && *end != '\t' && *end != '\r'))
			return vox_err_set(err, -EINVAL, "%s:%u: field %u: expected a whole number "
					   "0..255", name, ln, n + 1);
		n++;
		s = end;
	}
	*nf = n;
	if (n == 0)
		return 0;
	if (n != 3 && n != 5)
		return vox_err_set(err, -EINVAL, "%s:%u: field %u: expected VALUE GREY ALPHA or "
				   "VALUE R G B ALPHA, not %u fields", name, ln, n + 1 > 5 ? 5 : n + 1,
				   n);
	pt->v = (uint8_t)f[0];
	if (n == 3) {
		pt->c[0] = pt->c[1] = pt->c[2] = (uint8_t)f[1];
		pt->c[3] = (uint8_t)f[2];
	} else {
		for (int k = 0; k < 4; k++)
			pt->c[k] = (uint8_t)f[k + 1];
	}
	return 0;
}

int vox_tf_parse_text(const char *name, const char *text, struct vox_tf *tf,
		      struct vox_err *err)
{
	struct tf_point pts[256];
	unsigned npts = 0, form = 0, ln = 0;
	const char *p = text;
	struct vox_tf out;

	while (*p) {
		const char *eol = strchr(p, '\n'), *hash;
		size_t len = eol ? (size_t)(eol - p) : strlen(p);
		char line[256];
		unsigned nf;
		int ret;

		ln++;
		hash = memchr(p, '#', len);
		if (hash)
			len = (size_t)(hash - p);
		if (len >= sizeof(line))
			return vox_err_set(err, -EINVAL, "%s:%u: line longer than %zu characters", name,
					   ln, sizeof(line) - 1);
		memcpy(line, p, len);
		line[len] = '\0';
		p = eol ? eol + 1 : p + strlen(p);
		if ((ret = tf_line(name, ln, line, &pts[npts < 256 ? npts : 255], &nf, err)))
			return ret;
		if (!nf)
			continue;
		if (form && nf != form)
			return vox_err_set(err, -EINVAL, "%s:%u: field %u: %u fields after lines of %u "
					   "(one form per file)", name, ln, nf < form ? nf + 1 : form + 1,
					   nf, form);
		form = nf;
		if (npts && pts[npts].v <= pts[npts - 1].v)
			return vox_err_set(err, -EINVAL, "%s:%u: field 1: value %u not above the "
					   "previous point's %u", name, ln, pts[npts].v, pts[npts - 1].v);
		npts++;
	}
	if (!npts)
		return vox_err_set(err, -EINVAL, "%s: no control points (lines VALUE GREY ALPHA or "
				   "VALUE R G B ALPHA)", name);
	for (unsigned v = 0, i = 0; v < 256; v++) {
		uint8_t c[4];

		while (i + 1 < npts && pts[i + 1].v <= v)
			i++;
		for (int k = 0; k < 4; k++) {
			if (v <= pts[0].v || i + 1 == npts) {
				c[k] = pts[v <= pts[0].v ? 0 : i].c[k];
			} else {
				double t = (double)(v - pts[i].v) / (double)(pts[i + 1].v - pts[i].v);

				c[k] = tf_round(pts[i].c[k] + t * ((double)pts[i + 1].c[k] - pts[i].c[k]));
			}
		}
		out.r[v] = c[0];
		out.g[v] = c[1];
		out.b[v] = c[2];
		out.a[v] = c[3];
	}
	out.colour = false;
	for (unsigned v = 0; v < 256; v++)
		out.colour |= out.r[v] != out.g[v] || out.g[v] != out.b[v];
	*tf = out;
	return 0;
}

int vox_tf_parse(const char *spec, struct vox_tf *tf, struct vox_err *err)
{
	struct vox_tf out;
	char *text;
	size_t len;
	int ret;

	if (strncmp(spec, "ramp:", 5) == 0) {
		ret = tf_ramp(spec, spec + 5, &out, err);
		if (ret == 0)
			*tf = out;
		return ret;
	}
	ret = vox_infile_read(spec, VOX_TF_FILE_MAX, &text, &len, err);
	if (ret == -EFBIG)
		return vox_err_set(err, -EINVAL, "%s: a transfer function table is at most %u bytes",
				   spec, VOX_TF_FILE_MAX);
	if (ret)
		return ret;
	if (memchr(text, '\0', len))
		ret = vox_err_set(err, -EINVAL, "%s: not a text table (a NUL byte)", spec);
	else
		ret = vox_tf_parse_text(spec, text, tf, err);
	vox_free(text);
	return ret;
}

void vox_tf_samples(const struct vox_tf *tf, uint32_t rate, struct vox_tf_samples *s)
{
	const uint8_t *ch[3] = { tf->r, tf->g, tf->b };

	for (unsigned v = 0; v < 256; v++) {
		double a = tf->a[v] / 255.0;
		double as = rate <= 1 ? a : a >= 1 ? 1 : 1 - pow(1 - a, 1.0 / rate);

		s->a[v] = (float)as;
		for (int k = 0; k < 3; k++)
			s->c[k][v] = (float)(ch[k][v] / 255.0 * as);
	}
}

bool vox_tf_clear(const struct vox_tf *tf, uint8_t lo, uint8_t hi)
{
	for (unsigned v = lo; v <= hi; v++)
		if (tf->a[v])
			return false;
	return true;
}
