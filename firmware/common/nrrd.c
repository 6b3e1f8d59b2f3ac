/*
 * nrrd.c - the NRRD header: parsed line by line from the rawvol reader,
 * which is then left at the data for vox_rawvol_read().
 */
#include "nrrd.h"

#include <inttypes.h>
#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rawvol.h"

#define NRRD_LINE_MAX   1024
#define NRRD_HEADER_MAX 65536

static bool is_blank(char c)
{
	return c == ' ' || c == '\t';
}

static const char *skip_blanks(const char *s)
{
	while (is_blank(*s))
		s++;
	return s;
}

/*
 * Decimal digits at @s into *@val, saturating at UINT64_MAX (the range checks
 * that follow reject such values).  Returns the end, or NULL if @s does not
 * start with a digit.  No sign, no base prefix: these are sizes.
 */
static const char *parse_uint(const char *s, uint64_t *val)
{
	uint64_t v = 0;

	if (*s < '0' || *s > '9')
		return NULL;
	for (; *s >= '0' && *s <= '9'; s++) {
		unsigned d = (unsigned)(*s - '0');

		v = v > (UINT64_MAX - d) / 10 ? UINT64_MAX : v * 10 + d;
	}
	*val = v;
	return s;
}

/*
 * The next line, without "\n" or "\r\n", into @line.  Returns 1, 0 if the
 * file ends before the line does, or a negative errno.
 */
static int in_line(struct vox_rawvol_in *in, char *line, size_t cap, unsigned lineno,
		   struct vox_err *err)
{
	size_t n = 0;

	for (;;) {
		ssize_t avail = vox_rawvol_fill(in, 1, err);
		unsigned char c;

		if (avail < 0)
			return (int)avail;
		if (avail == 0)
			return 0;
		c = in->buf[in->pos];
		vox_rawvol_consume(in, 1);
		if (c == '\n')
			break;
		if (c == '\0')
			return vox_err_set(err, -EPROTO, "%s: NRRD header line %u contains a NUL byte",
					   in->path, lineno);
		if (n + 1 >= cap)
			return vox_err_set(err, -EPROTO, "%s: NRRD header line %u longer than %zu bytes",
					   in->path, lineno, cap - 1);
		line[n++] = (char)c;
	}
	if (n > 0 && line[n - 1] == '\r')
		n--;
	line[n] = '\0';
	return 1;
}

/* ---- the header -------------------------------------------------------- */

#define NRRD_MAX_AXES 16
#define NRRD_PATH_MAX 4096

struct nrrd_hdr {
	bool have_type, have_dim, have_sizes, have_enc, have_endian;
	bool gzip, big_endian;
	enum vox_sample type;
	uint64_t dim;
	unsigned nsizes;
	uint64_t sizes[3];
	int64_t byte_skip;             /* -1: the data is the file's last bytes */
	bool have_spacing[3];
	double spacing[3];
	char unit[VOX_UNIT_LEN];
	char space[48];
	char axis_dir[3][8];           /* dominant direction of each axis in 'space' */
	char data_file[NRRD_PATH_MAX]; /* "" when the data is attached */
};

static const struct {
	const char *name;
	enum vox_sample type;
} nrrd_types[] = {
	{ "uchar", VOX_SAMPLE_U8 }, { "unsigned char", VOX_SAMPLE_U8 },
	{ "uint8", VOX_SAMPLE_U8 }, { "uint8_t", VOX_SAMPLE_U8 },
	{ "signed char", VOX_SAMPLE_I8 }, { "int8", VOX_SAMPLE_I8 }, { "int8_t", VOX_SAMPLE_I8 },
	{ "short", VOX_SAMPLE_I16 }, { "short int", VOX_SAMPLE_I16 },
	{ "signed short", VOX_SAMPLE_I16 }, { "signed short int", VOX_SAMPLE_I16 },
	{ "int16", VOX_SAMPLE_I16 }, { "int16_t", VOX_SAMPLE_I16 },
	{ "ushort", VOX_SAMPLE_U16 }, { "unsigned short", VOX_SAMPLE_U16 },
	{ "unsigned short int", VOX_SAMPLE_U16 }, { "uint16", VOX_SAMPLE_U16 },
	{ "uint16_t", VOX_SAMPLE_U16 },
	{ "int", VOX_SAMPLE_I32 }, { "signed int", VOX_SAMPLE_I32 }, { "int32", VOX_SAMPLE_I32 },
	{ "int32_t", VOX_SAMPLE_I32 },
	{ "uint", VOX_SAMPLE_U32 }, { "unsigned int", VOX_SAMPLE_U32 },
	{ "uint32", VOX_SAMPLE_U32 }, { "uint32_t", VOX_SAMPLE_U32 },
	{ "float", VOX_SAMPLE_F32 }, { "double", VOX_SAMPLE_F64 },
};

static bool nrrd_type(const char *t, enum vox_sample *type)
{
	for (size_t i = 0; i < sizeof(nrrd_types) / sizeof(nrrd_types[0]); i++)
		if (strcmp(t, nrrd_types[i].name) == 0) {
			*type = nrrd_types[i].type;
			return true;
		}
	return false;
}

/* "spacings: 1 1 2.5" ("nan": unknown). Returns false for a malformed list. */
static bool nrrd_spacings(const char *s, struct nrrd_hdr *h)
{
	for (unsigned i = 0;; i++) {
		char *end;
		double x;

		s = skip_blanks(s);
		if (!*s)
			return true;
		if (strncmp(s, "nan", 3) == 0 || strncmp(s, "NaN", 3) == 0) {
			s += 3;
			continue;
		}
		x = strtod(s, &end);
		if (end == s || !(x > 0) || x > 1e9)
			return false;
		if (i < 3) {
			h->spacing[i] = x;
			h->have_spacing[i] = true;
		}
		s = end;
	}
}

/* The name of the axis of 'space' that @v points along most (RAS/LPS letters). */
static void nrrd_axis_dir(const struct nrrd_hdr *h, const double v[3], char out[8])
{
	static const char *const lps[3][2] = { { "R", "L" }, { "A", "P" }, { "I", "S" } };
	static const char *const ras[3][2] = { { "L", "R" }, { "P", "A" }, { "I", "S" } };
	const char *const (*t)[2] = strstr(h->space, "right-anterior") || !strcmp(h->space, "RAS")
				    ? ras : lps;
	int best = 0;

	for (int i = 1; i < 3; i++)
		if (fabs(v[i]) > fabs(v[best]))
			best = i;
	snprintf(out, 8, "%s", t[best][v[best] > 0]);
}

/* "space directions: (1,0,0) (0,1,0) (0,0,2)": each vector's length is the spacing. */
static bool nrrd_directions(const char *s, struct nrrd_hdr *h)
{
	for (unsigned axis = 0;; axis++) {
		double v[3] = { 0, 0, 0 }, len2 = 0;
		unsigned k = 0;

		s = skip_blanks(s);
		if (!*s)
			return true;
		if (strncmp(s, "none", 4) == 0) {
			s += 4;
			continue;
		}
		if (*s++ != '(')
			return false;
		for (;; k++) {
			char *end;
			double x = strtod(s, &end);

			if (end == s || !isfinite(x))
				return false;
			if (k < 3)
				v[k] = x;
			len2 += x * x;
			s = skip_blanks(end);
			if (*s == ')')
				break;
			if (*s++ != ',')
				return false;
		}
		s++;
		if (axis < 3 && len2 > 0 && len2 < 1e18) {
			h->spacing[axis] = sqrt(len2);
			h->have_spacing[axis] = true;
			if (h->space[0] && k == 2)
				nrrd_axis_dir(h, v, h->axis_dir[axis]);
		}
	}
}

/* "space units: "mm" "mm" "mm"": the first unit. */
static void nrrd_units(const char *s, struct nrrd_hdr *h)
{
	const char *q;

	s = strchr(s, '"');
	if (!s || !(q = strchr(s + 1, '"')) || q - s - 1 >= VOX_UNIT_LEN)
		return;
	snprintf(h->unit, sizeof(h->unit), "%.*s", (int)(q - s - 1), s + 1);
}

/* "byte skip: N" (N >= 0, or -1: the data is the last bytes of the file). */
static bool nrrd_skip(const char *value, int64_t *skip)
{
	uint64_t n;
	const char *p;

	if (strcmp(value, "-1") == 0) {
		*skip = -1;
		return true;
	}
	p = parse_uint(value, &n);
	if (!p || *p || n > (uint64_t)INT64_MAX)
		return false;
	*skip = (int64_t)n;
	return true;
}

/* One "field: value" line; @value has no leading or trailing blanks. */
static int nrrd_field(const char *path, unsigned lineno, const char *field, const char *value,
		      struct nrrd_hdr *h, struct vox_err *err)
{
	const char *p;
	uint64_t n;

	if (strcmp(field, "type") == 0) {
		if (h->have_type)
			goto err_duplicate;
		if (!nrrd_type(value, &h->type))
			return vox_err_set(err, -EINVAL,
					   "%s: NRRD type '%.64s' not supported (uchar, signed char, "
					   "short, ushort, int, uint, float, double)", path, value);
		h->have_type = true;
	} else if (strcmp(field, "dimension") == 0) {
		if (h->have_dim)
			goto err_duplicate;
		p = parse_uint(value, &h->dim);
		if (!p || *p)
			return vox_err_set(err, -EINVAL, "%s: NRRD line %u: bad dimension '%.64s'",
					   path, lineno, value);
		if (h->dim != 3)
			return vox_err_set(err, -EINVAL,
					   "%s: NRRD dimension %" PRIu64 " not supported (only 3)",
					   path, h->dim);
		h->have_dim = true;
	} else if (strcmp(field, "sizes") == 0) {
		if (h->have_sizes)
			goto err_duplicate;
		for (p = value; *p; p = skip_blanks(p)) {
			p = parse_uint(p, &n);
			if (!p || (*p && !is_blank(*p)) || h->nsizes >= NRRD_MAX_AXES)
				return vox_err_set(err, -EINVAL, "%s: NRRD line %u: bad sizes '%.64s'",
						   path, lineno, value);
			if (h->nsizes < 3)
				h->sizes[h->nsizes] = n;
			h->nsizes++;
		}
		h->have_sizes = true;
	} else if (strcmp(field, "encoding") == 0) {
		if (h->have_enc)
			goto err_duplicate;
		if (strcmp(value, "raw") == 0)
			h->gzip = false;
		else if (strcmp(value, "gzip") == 0 || strcmp(value, "gz") == 0)
			h->gzip = true;
		else
			return vox_err_set(err, -EINVAL,
					   "%s: NRRD encoding '%.64s' not supported (only raw, gzip)",
					   path, value);
		h->have_enc = true;
	} else if (strcmp(field, "data file") == 0 || strcmp(field, "datafile") == 0) {
		if (h->data_file[0])
			goto err_duplicate;
		if (!*value || strncmp(value, "LIST", 4) == 0 || strchr(value, '%') ||
		    strlen(value) >= sizeof(h->data_file))
			return vox_err_set(err, -EINVAL,
					   "%s: NRRD '%s: %.64s' not supported (one data file only)",
					   path, field, value);
		snprintf(h->data_file, sizeof(h->data_file), "%s", value);
	} else if (strcmp(field, "line skip") == 0 || strcmp(field, "lineskip") == 0) {
		if (strcmp(value, "0") != 0)
			return vox_err_set(err, -EINVAL, "%s: NRRD '%s: %.64s' not supported",
					   path, field, value);
	} else if (strcmp(field, "byte skip") == 0 || strcmp(field, "byteskip") == 0) {
		if (!nrrd_skip(value, &h->byte_skip))
			return vox_err_set(err, -EINVAL, "%s: NRRD line %u: bad byte skip '%.64s'",
					   path, lineno, value);
	} else if (strcmp(field, "endian") == 0) {
		if (strcmp(value, "little") && strcmp(value, "big"))
			return vox_err_set(err, -EINVAL, "%s: NRRD endian '%.64s' (little or big)",
					   path, value);
		h->big_endian = strcmp(value, "big") == 0;
		h->have_endian = true;
	} else if (strcmp(field, "spacings") == 0) {
		if (!nrrd_spacings(value, h))
			return vox_err_set(err, -EINVAL, "%s: NRRD line %u: bad spacings '%.64s'",
					   path, lineno, value);
	} else if (strcmp(field, "space") == 0) {
		snprintf(h->space, sizeof(h->space), "%.47s", value);
	} else if (strcmp(field, "space directions") == 0) {
		if (!nrrd_directions(value, h))
			return vox_err_set(err, -EINVAL,
					   "%s: NRRD line %u: bad space directions '%.64s'",
					   path, lineno, value);
	} else if (strcmp(field, "space units") == 0 || strcmp(field, "units") == 0) {
		nrrd_units(value, h);
	}
	/* Anything else (kinds, labels, space origin, ...) does not change the samples. */
	return 0;

err_duplicate:
	return vox_err_set(err, -EINVAL, "%s: NRRD line %u: field '%s' given twice",
			   path, lineno, field);
}

/* Header from the magic line to the blank line; leaves @in at the data. */
static int nrrd_header(struct vox_rawvol_in *in, struct nrrd_hdr *h, struct vox_err *err)
{
	char line[NRRD_LINE_MAX + 1];
	unsigned lineno = 1;
	ssize_t avail;
	int rc;

	avail = vox_rawvol_fill(in, 8, err);
	if (avail < 0)
		return (int)avail;
	if (avail >= 2 && in->buf[in->pos] == 0x1f && in->buf[in->pos + 1] == 0x8b)
		return vox_err_set(err, -EINVAL,
				   "%s: the whole file is gzip-compressed; expected an NRRD header "
				   "(compressed NRRD keeps the header plain, 'encoding: gzip')",
				   in->path);
	if (avail < 8 || memcmp(in->buf + in->pos, "NRRD000", 7) != 0 ||
	    in->buf[in->pos + 7] < '0' || in->buf[in->pos + 7] > '9')
		return vox_err_set(err, -EINVAL, "%s: not an NRRD file (no NRRD000x magic)",
				   in->path);
	if (in->buf[in->pos + 7] < '1' || in->buf[in->pos + 7] > '5')
		return vox_err_set(err, -EINVAL, "%s: NRRD format NRRD000%c not supported (1..5)",
				   in->path, in->buf[in->pos + 7]);
	rc = in_line(in, line, sizeof(line), lineno, err);
	if (rc < 0)
		return rc;
	if (rc == 0)
		return vox_err_set(err, -EPROTO, "%s: NRRD header truncated after the magic",
				   in->path);
	if (strlen(line) != 8)
		return vox_err_set(err, -EPROTO, "%s: bad NRRD magic line", in->path);

	for (;;) {
		char *colon, *value, *end;

		lineno++;
		if (in->offset > NRRD_HEADER_MAX)
			return vox_err_set(err, -EPROTO, "%s: NRRD header longer than %d bytes",
					   in->path, NRRD_HEADER_MAX);
		rc = in_line(in, line, sizeof(line), lineno, err);
		if (rc < 0)
			return rc;
		if (rc == 0)
			return vox_err_set(err, -EPROTO,
					   "%s: NRRD header ends at line %u without the blank line "
					   "before the data (truncated?)", in->path, lineno);
		if (line[0] == '\0')
			return 0;
		if (line[0] == '#')
			continue;
		colon = strchr(line, ':');
		if (!colon || colon == line)
			return vox_err_set(err, -EPROTO,
					   "%s: NRRD header line %u: expected 'field: value'",
					   in->path, lineno);
		if (colon[1] == '=')
			continue; /* "key:=value" pairs carry no geometry */
		*colon = '\0';
		value = (char *)skip_blanks(colon + 1);
		end = value + strlen(value);
		while (end > value && is_blank(end[-1]))
			*--end = '\0';
		rc = nrrd_field(in->path, lineno, line, value, h, err);
		if (rc)
			return rc;
	}
}

/* Required fields present and sizes that make a grid. */
static int nrrd_check(const char *path, const struct nrrd_hdr *h, struct vox_err *err)
{
	const char *missing = !h->have_type ? "type" : !h->have_dim ? "dimension" :
			      !h->have_sizes ? "sizes" : !h->have_enc ? "encoding" : NULL;

	if (missing)
		return vox_err_set(err, -EINVAL, "%s: NRRD header lacks the required field '%s'",
				   path, missing);
	if (h->nsizes != 3)
		return vox_err_set(err, -EINVAL, "%s: NRRD sizes has %u values, dimension is 3",
				   path, h->nsizes);
	if (!h->have_endian && vox_sample_size(h->type) > 1)
		return vox_err_set(err, -EINVAL, "%s: NRRD header lacks 'endian' for %s data",
				   path, vox_sample_name(h->type));
	if (h->byte_skip != 0 && h->gzip)
		return vox_err_set(err, -EINVAL, "%s: NRRD byte skip with gzip data not supported",
				   path);
	return vox_grid_check(h->sizes[0], h->sizes[1], h->sizes[2], h->type, path, err);
}

/* The detached data file's path: as written if absolute, else beside the header. */
static int nrrd_data_path(const char *path, const char *file, char *buf, size_t len,
			  struct vox_err *err)
{
	const char *slash = strrchr(path, '/');
	int n;

	if (file[0] == '/' || !slash)
		n = snprintf(buf, len, "%s", file);
	else
		n = snprintf(buf, len, "%.*s/%s", (int)(slash - path), path, file);
	if (n < 0 || (size_t)n >= len)
		return vox_err_set(err, -ENAMETOOLONG, "%s: NRRD data file name too long", path);
	return 0;
}

/* Skip to the data: @skip bytes, or (-1) to the last @n bytes of the file. */
static int nrrd_byte_skip(struct vox_rawvol_in *in, int64_t skip, size_t n, struct vox_err *err)
{
	if (skip < 0) {
		if (in->size < 0 || (uint64_t)in->size < in->offset + n)
			return vox_err_set(err, -EPROTO, "%s: byte skip -1: the file is shorter "
					   "than the %zu bytes of data", in->path, n);
		skip = in->size - (int64_t)in->offset - (int64_t)n;
	}
	while (skip > 0) {
		ssize_t avail = vox_rawvol_fill(in, 1, err);
		size_t k;

		if (avail < 0)
			return (int)avail;
		if (avail == 0)
			return vox_err_set(err, -EPROTO, "%s: the file ends inside the byte skip",
					   in->path);
		k = (uint64_t)avail < (uint64_t)skip ? (size_t)avail : (size_t)skip;
		vox_rawvol_consume(in, k);
		skip -= (int64_t)k;
	}
	return 0;
}

/* The samples from @in (at the data) into @g, after the size checks. */
static int nrrd_data(struct vox_rawvol_in *in, const struct nrrd_hdr *h, bool attached,
		     struct vox_grid *g, struct vox_err *err)
{
	size_t n = (size_t)(h->sizes[0] * h->sizes[1] * h->sizes[2]) * vox_sample_size(h->type);
	const char *what = attached ? "data after the header is" : "data file size";
	char shape[80];
	int rc;

	snprintf(shape, sizeof(shape), "%" PRIu64 "x%" PRIu64 "x%" PRIu64 " %s", h->sizes[0],
		 h->sizes[1], h->sizes[2], vox_sample_name(h->type));
	rc = nrrd_byte_skip(in, h->byte_skip, n, err);
	if (rc == 0)
		rc = vox_rawvol_check_size(in, n, h->gzip, what, shape, err);
	if (rc == 0)
		rc = vox_grid_alloc(g, h->sizes[0], h->sizes[1], h->sizes[2], h->type, in->path, err);
	if (rc)
		return rc;
	rc = vox_rawvol_read_data(in, g->data, n, h->gzip, what, shape, err);
	if (rc) {
		vox_grid_release(g);
		return rc;
	}
	if (h->big_endian != (__BYTE_ORDER__ == __ORDER_BIG_ENDIAN__))
		vox_grid_swap(g);
	return 0;
}

/* Spacing, unit and orientation of @h into @g. */
static void nrrd_geometry(const struct nrrd_hdr *h, struct vox_grid *g)
{
	for (int i = 0; i < 3; i++) {
		g->have_spacing[i] = h->have_spacing[i];
		g->spacing[i] = h->have_spacing[i] ? h->spacing[i] : 1.0;
	}
	snprintf(g->unit, sizeof(g->unit), "%s", h->unit);
	if (h->space[0] && h->axis_dir[0][0] && h->axis_dir[1][0] && h->axis_dir[2][0])
		snprintf(g->orient, sizeof(g->orient), "x->%s y->%s z->%s (NRRD space %s)",
			 h->axis_dir[0], h->axis_dir[1], h->axis_dir[2], h->space);
	snprintf(g->format, sizeof(g->format), "NRRD");
}

int vox_nrrd_read(const char *path, struct vox_grid *g, struct vox_err *err)
{
	struct vox_rawvol_in in;
	struct nrrd_hdr h;
	char dpath[NRRD_PATH_MAX];
	int rc;

	memset(&h, 0, sizeof(h));
	rc = vox_rawvol_open(&in, path, err);
	if (rc)
		return rc;
	rc = nrrd_header(&in, &h, err);
	if (rc == 0)
		rc = nrrd_check(path, &h, err);
	if (rc == 0 && !h.data_file[0])
		rc = nrrd_data(&in, &h, true, g, err);
	vox_rawvol_close(&in);
	if (rc == 0 && h.data_file[0]) {
		rc = nrrd_data_path(path, h.data_file, dpath, sizeof(dpath), err);
		if (rc == 0)
			rc = vox_rawvol_open(&in, dpath, err);
		if (rc == 0) {
			rc = nrrd_data(&in, &h, false, g, err);
			vox_rawvol_close(&in);
		}
	}
	if (rc == 0)
		nrrd_geometry(&h, g);
	return rc;
}

/* ---- writing ----------------------------------------------------------- */

static const char *nrrd_type_name(enum vox_sample t)
{
	static const char *const names[] = {
		[VOX_SAMPLE_U8] = "uchar", [VOX_SAMPLE_I8] = "signed char",
		[VOX_SAMPLE_U16] = "ushort", [VOX_SAMPLE_I16] = "short",
		[VOX_SAMPLE_U32] = "uint", [VOX_SAMPLE_I32] = "int",
		[VOX_SAMPLE_F32] = "float", [VOX_SAMPLE_F64] = "double",
	};

	return names[t];
}

int vox_nrrd_save_grid(const struct vox_grid *g, const double spacing[3], const char *unit,
		       const char *path, bool gzip, struct vox_err *err)
{
	struct vox_sink f;
	char hdr[512], units[64] = "";
	int len, rc;

	if (!vox_volume_count(g->dim[0], g->dim[1], g->dim[2]))
		return vox_err_set(err, -EINVAL, "%s: volume has bad dimensions %ux%ux%u",
				   path, g->dim[0], g->dim[1], g->dim[2]);
	if (unit[0] && !strchr(unit, '"'))
		snprintf(units, sizeof(units), "units: \"%s\" \"%s\" \"%s\"\n", unit, unit, unit);
	len = snprintf(hdr, sizeof(hdr),
		       "NRRD0004\n"
		       "# written by voxproc\n"
		       "type: %s\n"
		       "dimension: 3\n"
		       "sizes: %" PRIu32 " %" PRIu32 " %" PRIu32 "\n"
		       "spacings: %.9g %.9g %.9g\n"
		       "%s"
		       "endian: little\n"
		       "encoding: %s\n"
		       "\n", nrrd_type_name(g->type), g->dim[0], g->dim[1], g->dim[2],
		       spacing[0], spacing[1], spacing[2], units, gzip ? "gzip" : "raw");
	rc = vox_sink_open(&f, path, err);
	if (rc)
		return rc;
	rc = vox_sink_write(&f, hdr, (size_t)len, err);
	if (rc == 0)
		rc = vox_rawvol_write_bytes(&f, g->data, vox_grid_count(g) * vox_sample_size(g->type),
					    gzip, err);
	if (rc) {
		vox_sink_abort(&f);
		return rc;
	}
	return vox_sink_commit(&f, err);
}

int vox_nrrd_save(const struct vox_volume *v, const char *path, bool gzip, struct vox_err *err)
{
	struct vox_grid g;

	vox_grid_of_volume(&g, v);
	return vox_nrrd_save_grid(&g, v->spacing, v->unit, path, gzip, err);
}
