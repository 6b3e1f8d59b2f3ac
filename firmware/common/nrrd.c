/*
 * nrrd.c - the NRRD header: parsed line by line from the rawvol reader,
 * which is then left at the data for vox_rawvol_read().
 */
#include "nrrd.h"

#include <inttypes.h>
#include <stdio.h>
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

struct nrrd_hdr {
	bool have_type, have_dim, have_sizes, have_enc;
	bool gzip;
	bool odd_spacing;
	uint64_t dim;
	unsigned nsizes;
	uint64_t sizes[3];
};

static bool nrrd_type_is_uchar(const char *t)
{
	static const char *const names[] = { "uchar", "unsigned char", "uint8", "uint8_t" };

	for (size_t i = 0; i < sizeof(names) / sizeof(names[0]); i++)
		if (strcmp(t, names[i]) == 0)
			return true;
	return false;
}

static bool near_one(double x)
{
	return x > 1.0 - 1e-6 && x < 1.0 + 1e-6;
}

/* "spacings: 1 1 2": any number other than 1 ("nan" means unknown, fine). */
static bool nrrd_spacings_odd(const char *s)
{
	for (;;) {
		char *end;
		double x;

		s = skip_blanks(s);
		if (!*s)
			return false;
		if (strncmp(s, "nan", 3) == 0 || strncmp(s, "NaN", 3) == 0) {
			s += 3;
			continue;
		}
		x = strtod(s, &end);
		if (end == s)
			return false; /* not numbers: nothing we would use anyway */
		if (!near_one(x))
			return true;
		s = end;
	}
}

/* "space directions: (1,0,0) (0,1,0) (0,0,2)": any vector not of length 1. */
static bool nrrd_directions_odd(const char *s)
{
	for (;;) {
		double len2 = 0;

		s = skip_blanks(s);
		if (!*s)
			return false;
		if (strncmp(s, "none", 4) == 0) {
			s += 4;
			continue;
		}
		if (*s++ != '(')
			return false;
		for (;;) {
			char *end;
			double x = strtod(s, &end);

			if (end == s)
				return false;
			len2 += x * x;
			s = skip_blanks(end);
			if (*s == ')')
				break;
			if (*s++ != ',')
				return false;
		}
		s++;
		if (!near_one(len2))
			return true;
	}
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
		if (!nrrd_type_is_uchar(value))
			return vox_err_set(err, -EINVAL,
					   "%s: NRRD type '%.64s' not supported (only uchar)",
					   path, value);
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
		return vox_err_set(err, -EINVAL,
				   "%s: detached NRRD data ('%s: %.64s') not supported; "
				   "the data must follow the header", path, field, value);
	} else if (strcmp(field, "line skip") == 0 || strcmp(field, "lineskip") == 0 ||
		   strcmp(field, "byte skip") == 0 || strcmp(field, "byteskip") == 0) {
		if (strcmp(value, "0") != 0)
			return vox_err_set(err, -EINVAL, "%s: NRRD '%s: %.64s' not supported",
					   path, field, value);
	} else if (strcmp(field, "spacings") == 0) {
		h->odd_spacing |= nrrd_spacings_odd(value);
	} else if (strcmp(field, "space directions") == 0) {
		h->odd_spacing |= nrrd_directions_odd(value);
	}
	/* Anything else (endian, kinds, space, labels, ...) does not change uchar data. */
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

int vox_nrrd_load(const char *path, struct vox_volume **out, struct vox_err *err)
{
	struct vox_rawvol_in in;
	struct nrrd_hdr h;
	const char *missing;
	int rc;

	memset(&h, 0, sizeof(h));
	rc = vox_rawvol_open(&in, path, err);
	if (rc)
		return rc;
	rc = nrrd_header(&in, &h, err);
	if (rc)
		goto out_close;

	missing = !h.have_type ? "type" : !h.have_dim ? "dimension" :
		  !h.have_sizes ? "sizes" : !h.have_enc ? "encoding" : NULL;
	if (missing) {
		rc = vox_err_set(err, -EINVAL, "%s: NRRD header lacks the required field '%s'",
				 path, missing);
		goto out_close;
	}
	if (h.nsizes != 3) {
		rc = vox_err_set(err, -EINVAL, "%s: NRRD sizes has %u values, dimension is 3",
				 path, h.nsizes);
		goto out_close;
	}
	rc = vox_volume_check_dims(h.sizes[0], h.sizes[1], h.sizes[2], path, err);
	if (rc)
		goto out_close;

	rc = vox_rawvol_read(&in, (uint32_t)h.sizes[0], (uint32_t)h.sizes[1], (uint32_t)h.sizes[2],
			     h.gzip, true, out, err);
	if (!rc && h.odd_spacing)
		vox_err_warn(err, "%s: NRRD voxel spacing other than 1 ignored; voxels are "
			     "treated as cubic", path);
out_close:
	vox_rawvol_close(&in);
	return rc;
}

/* ---- writing ----------------------------------------------------------- */

int vox_nrrd_save(const struct vox_volume *v, const char *path, bool gzip, struct vox_err *err)
{
	struct vox_outfile f;
	char hdr[256];
	int len, rc;

	if (!vox_volume_count(v->dx, v->dy, v->dz))
		return vox_err_set(err, -EINVAL, "%s: volume has bad dimensions %ux%ux%u",
				   path, v->dx, v->dy, v->dz);
	len = snprintf(hdr, sizeof(hdr),
		       "NRRD0004\n"
		       "# written by voxproc\n"
		       "type: uchar\n"
		       "dimension: 3\n"
		       "sizes: %" PRIu32 " %" PRIu32 " %" PRIu32 "\n"
		       "spacings: 1 1 1\n"
		       "endian: little\n"
		       "encoding: %s\n"
		       "\n", v->dx, v->dy, v->dz, gzip ? "gzip" : "raw");
	rc = vox_outfile_open(&f, path, err);
	if (rc)
		return rc;
	rc = vox_outfile_write(&f, hdr, (size_t)len, err);
	if (rc == 0)
		rc = vox_rawvol_write(&f, v, gzip, err);
	if (rc) {
		vox_outfile_abort(&f);
		return rc;
	}
	return vox_outfile_commit(&f, err);
}
