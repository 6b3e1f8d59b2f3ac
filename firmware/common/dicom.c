/*
 * dicom.c - a DICOM series as one volume (dicom.h), over one file at a time
 * from the backend (dicom_file.h).
 *
 * Two passes: every header first (cheap: the library stops at the pixel
 * data), so the series is checked, ordered and sized before the grid is
 * allocated; then each file's pixels straight into its plane.  The order is
 * the position along the slice normal n = row x column: a series' file
 * names say nothing reliable (scanners number by acquisition, PACS by UID).
 * The z spacing is the mean gap between successive positions, and every gap
 * must be that within 1 %, because a lost slice would otherwise squeeze the
 * volume silently.
 */
#include "dicom.h"

#include <dirent.h>
#include <fcntl.h>
#include <glob.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "alloc.h"
#include "dicom_file.h"
#include "slices.h"

/* Largest file taken as one slice (a 16-bit 4096 x 4096 image and its header, generously). */
#define DC_FILE_MAX (64ull << 20)

struct dc_slice {
	char *path;
	struct vox_dicom_file h;
	double at;                 /* position along the slice normal, mm */
};

struct dc_series {
	struct dc_slice *s;
	size_t n, cap;
};

bool vox_dicom_is_file(const char *path)
{
	unsigned char head[132];
	struct stat st;
	ssize_t r;
	int fd = open(path, O_RDONLY | O_CLOEXEC);

	if (fd < 0)
		return false;
	if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
		close(fd);
		return false;
	}
	do
		r = pread(fd, head, sizeof(head), 0);
	while (r < 0 && errno == EINTR);
	close(fd);
	return r == (ssize_t)sizeof(head) && memcmp(head + 128, "DICM", 4) == 0;
}

/* ---- the element layout, checked before the library sees a file ---------
 *
 * Debian's GDCM is built with its assertions on, and it asserts (aborts the
 * program) on a file that ends inside an element.  So every file is walked
 * here first: each element's header and value must lie inside the file (and
 * inside its sequence or item), nested at most DW_DEPTH deep.  Explicit or
 * implicit VR, little or big endian, as the meta group's transfer syntax
 * says; undefined lengths (sequences, encapsulated pixel data) end at their
 * delimiters.
 */
#define DW_DEPTH 16
#define DW_UNDEF 0xffffffffu

struct dw {
	const uint8_t *b;
	size_t n;
	bool implicit, big;
	const char *path;
	struct vox_err *err;
	char ts[65];               /* TransferSyntaxUID (0002,0010), set by the meta walk */
};

static uint32_t dw_u16(const struct dw *w, size_t at, bool big)
{
	return big ? (uint32_t)w->b[at] << 8 | w->b[at + 1] : (uint32_t)w->b[at + 1] << 8 | w->b[at];
}

static uint32_t dw_u32(const struct dw *w, size_t at, bool big)
{
	return big ? dw_u16(w, at, true) << 16 | dw_u16(w, at + 2, true)
		   : dw_u16(w, at + 2, false) << 16 | dw_u16(w, at, false);
}

static int dw_short(const struct dw *w, size_t at)
{
	return vox_err_set(w->err, -EINVAL, "%s: truncated or corrupt: an element at byte %zu "
			   "runs past the end of %s (%zu bytes)", w->path, at,
			   at < w->n ? "its sequence" : "the file", w->n);
}

static int dw_elements(struct dw *w, size_t *pos, size_t end, int depth, bool meta);

/*
 * The items of a sequence (or the fragments of encapsulated pixel data) at
 * *@pos: to the sequence delimiter when @delimited (an undefined length),
 * else to @end.
 */
static int dw_items(struct dw *w, size_t *pos, size_t end, int depth, bool fragments,
		    bool delimited)
{
	bool big = w->big;

	for (;;) {
		size_t at = *pos;
		uint32_t g, e, len;

		if (!delimited && at >= end)
			return 0;
		if (end - at < 8)
			return dw_short(w, at);
		g = dw_u16(w, at, big);
		e = dw_u16(w, at + 2, big);
		len = dw_u32(w, at + 4, big);
		*pos = at + 8;
		if (g == 0xfffe && e == 0xe0dd && delimited)
			return 0;
		if (g != 0xfffe || e != 0xe000)
			return vox_err_set(w->err, -EINVAL, "%s: corrupt: (%04X,%04X) at byte %zu where "
					   "a sequence item belongs", w->path, g, e, at);
		if (len == DW_UNDEF) {
			int rc = fragments ? -1 : dw_elements(w, pos, end, depth + 1, false);

			if (rc)
				return rc < 0 && fragments ? vox_err_set(w->err, -EINVAL, "%s: corrupt: "
						"a pixel data fragment of undefined length", w->path) : rc;
			continue;
		}
		if (len > end - *pos)
			return dw_short(w, at);
		if (!fragments) {
			size_t in = *pos;
			int rc = dw_elements(w, &in, *pos + len, depth + 1, false);

			if (rc)
				return rc;
		}
		*pos += len;
	}
}

/* Is @vr one with a reserved pair of bytes and a 32-bit length (PS3.5 7.1.2)? */
static bool dw_long_vr(const uint8_t *vr)
{
	static const char *const longs[] = { "OB", "OD", "OF", "OL", "OV", "OW", "SQ", "SV",
					     "UC", "UN", "UR", "UT", "UV" };

	for (size_t i = 0; i < sizeof(longs) / sizeof(longs[0]); i++)
		if (vr[0] == longs[i][0] && vr[1] == longs[i][1])
			return true;
	return false;
}

/* Is @vr one of the VRs of PS3.5 6.2? */
static bool dw_valid_vr(const uint8_t *vr)
{
	static const char all[] = "AEASATCSDADSDTFLFDISLOLTOBODOFOLOVOWPNSHSLSQSSSTSVTMUCUIULUNUR"
				  "USUTUV";

	for (size_t i = 0; i + 1 < sizeof(all); i += 2)
		if (vr[0] == all[i] && vr[1] == all[i + 1])
			return true;
	return false;
}

/*
 * The VR each tag GDCM's image code interprets must have: it asserts when a
 * file gives another (explicit VR files only; implicit ones take the
 * dictionary's).
 */
static bool dw_vr_fits(uint32_t g, uint32_t e, const uint8_t *vr)
{
	static const struct { uint16_t g, e; char vr[3]; } want[] = {
		{ 0x0008, 0x0016, "UI" }, { 0x0008, 0x0060, "CS" }, { 0x0018, 0x0050, "DS" },
		{ 0x0018, 0x0088, "DS" }, { 0x0018, 0x1164, "DS" }, { 0x0018, 0x2010, "DS" },
		{ 0x0020, 0x0013, "IS" }, { 0x0020, 0x0030, "DS" }, { 0x0020, 0x0032, "DS" },
		{ 0x0020, 0x0035, "DS" }, { 0x0020, 0x0037, "DS" }, { 0x0028, 0x0002, "US" },
		{ 0x0028, 0x0004, "CS" }, { 0x0028, 0x0006, "US" }, { 0x0028, 0x0008, "IS" },
		{ 0x0028, 0x0009, "AT" }, { 0x0028, 0x0010, "US" }, { 0x0028, 0x0011, "US" },
		{ 0x0028, 0x0030, "DS" }, { 0x0028, 0x0034, "IS" }, { 0x0028, 0x0100, "US" },
		{ 0x0028, 0x0101, "US" }, { 0x0028, 0x0102, "US" }, { 0x0028, 0x0103, "US" },
		{ 0x0028, 0x1050, "DS" }, { 0x0028, 0x1051, "DS" }, { 0x0028, 0x1052, "DS" },
		{ 0x0028, 0x1053, "DS" }, { 0x0028, 0x1054, "LO" }, { 0x0054, 0x0081, "US" },
		{ 0x3004, 0x000c, "DS" },
	};

	for (size_t i = 0; i < sizeof(want) / sizeof(want[0]); i++)
		if (want[i].g == g && want[i].e == e)
			return vr[0] == want[i].vr[0] && vr[1] == want[i].vr[1];
	return true;
}

/*
 * The elements from *@pos to @end (or to an item delimiter); @meta: the
 * group 2 elements only, explicit little endian, stopping before the first
 * other group.
 */
static int dw_elements(struct dw *w, size_t *pos, size_t end, int depth, bool meta)
{
	bool implicit = meta ? false : w->implicit, big = meta ? false : w->big;

	if (depth > DW_DEPTH)
		return vox_err_set(w->err, -EINVAL, "%s: corrupt: sequences nested deeper than %d",
				   w->path, DW_DEPTH);
	while (*pos < end) {
		size_t at = *pos, hdr = 8;
		uint32_t g, e, len;
		bool sq = false;

		if (end - at < 8)
			return dw_short(w, at);
		g = dw_u16(w, at, meta ? false : big);
		e = dw_u16(w, at + 2, meta ? false : big);
		if (meta && g != 2)
			return 0;
		if (g == 0xfffe) {
			*pos = at + 8;
			if (e == 0xe00d && depth > 0)
				return 0;
			return vox_err_set(w->err, -EINVAL, "%s: corrupt: a stray delimiter "
					   "(FFFE,%04X) at byte %zu", w->path, e, at);
		}
		if (!implicit && (!dw_valid_vr(w->b + at + 4) ||
				  (meta && w->b[at + 4] == 'S' && w->b[at + 5] == 'Q')))
			return vox_err_set(w->err, -EINVAL, "%s: corrupt: element (%04X,%04X) at "
					   "byte %zu has no valid VR", w->path, g, e, at);
		if (!implicit && depth == 0 && !dw_vr_fits(g, e, w->b + at + 4))
			return vox_err_set(w->err, -EINVAL, "%s: element (%04X,%04X) has VR %.2s, "
					   "not the standard's", w->path, g, e,
					   (const char *)w->b + at + 4);
		if (implicit) {
			len = dw_u32(w, at + 4, big);
		} else if (dw_long_vr(w->b + at + 4)) {
			if (end - at < 12)
				return dw_short(w, at);
			len = dw_u32(w, at + 8, big);
			hdr = 12;
			sq = w->b[at + 4] == 'S' && w->b[at + 5] == 'Q';
		} else {
			len = dw_u16(w, at + 6, big);
		}
		*pos = at + hdr;
		if (len == DW_UNDEF && meta)
			return vox_err_set(w->err, -EINVAL, "%s: corrupt meta information: element "
					   "(0002,%04X) of undefined length", w->path, e);
		if (len == DW_UNDEF) {
			int rc = dw_items(w, pos, end, depth, g == 0x7fe0 && e == 0x0010, true);

			if (rc)
				return rc;
			continue;
		}
		if (len > end - *pos)
			return dw_short(w, at);
		if (meta && e == 0x0010) {
			size_t k = len < sizeof(w->ts) ? len : sizeof(w->ts) - 1;

			memcpy(w->ts, w->b + *pos, k);
			while (k > 0 && (w->ts[k - 1] == '\0' || w->ts[k - 1] == ' '))
				k--;
			w->ts[k] = '\0';
		}
		if (sq) {
			size_t in = *pos;
			int rc = dw_items(w, &in, *pos + len, depth, false, false);

			if (rc)
				return rc;
		}
		*pos += len;
	}
	return 0;
}

/* The layout of the @n bytes at @b (a whole DICOM file) is one GDCM can read safely. */
static int dw_check(const uint8_t *b, size_t n, const char *path, struct vox_err *err)
{
	struct dw w = { .b = b, .n = n, .path = path, .err = err };
	size_t pos = 132;
	int rc;

	if (n < 132 || memcmp(b + 128, "DICM", 4) != 0)
		return vox_err_set(err, -EINVAL, "%s: not a DICOM file (no 'DICM' at offset 128)",
				   path);
	rc = dw_elements(&w, &pos, n, 0, true);
	if (rc)
		return rc;
	/*
	 * GDCM falls back on the group length when the meta information puzzles
	 * it, and asserts when that length is wrong: it must be (0002,0000) UL
	 * and count exactly the elements after it.
	 */
	if (pos < 144 || dw_u16(&w, 132, false) != 2 || dw_u16(&w, 134, false) != 0 ||
	    memcmp(b + 136, "UL", 2) != 0 || dw_u16(&w, 138, false) != 4 ||
	    dw_u32(&w, 140, false) != pos - 144)
		return vox_err_set(err, -EINVAL, "%s: corrupt meta information: its group length "
				   "(0002,0000) is not the %zu bytes that follow it", path,
				   pos < 144 ? (size_t)0 : pos - 144);
	if (!w.ts[0])
		return vox_err_set(err, -EINVAL, "%s: no TransferSyntaxUID (0002,0010) in the meta "
				   "information", path);
	if (strcmp(w.ts, "1.2.840.10008.1.2.1.99") == 0)
		return vox_err_set(err, -EINVAL, "%s: a deflated data set (transfer syntax %s) is "
				   "not read", path, w.ts);
	w.implicit = strcmp(w.ts, "1.2.840.10008.1.2") == 0;
	w.big = strcmp(w.ts, "1.2.840.10008.1.2.2") == 0;
	if (pos >= n)
		return vox_err_set(err, -EINVAL, "%s: truncated: nothing after the meta information",
				   path);
	return dw_elements(&w, &pos, n, 0, false);
}

/* The whole file @path into *@buf (caller frees), its layout checked (dw_check). */
static int dc_slurp(const char *path, uint8_t **buf, size_t *len, struct vox_err *err)
{
	int fd = open(path, O_RDONLY | O_CLOEXEC), rc = 0;
	struct stat st;
	size_t got = 0;

	*buf = NULL;
	if (fd < 0 || fstat(fd, &st) != 0) {
		int en = errno;

		if (fd >= 0)
			close(fd);
		return vox_err_set(err, -en, "%s: cannot open: %s", path, strerror(en));
	}
	if (st.st_size <= 0 || (uint64_t)st.st_size > DC_FILE_MAX) {
		close(fd);
		return vox_err_set(err, -EINVAL, "%s: %lld bytes: not a DICOM slice (at most %llu)",
				   path, (long long)st.st_size, (unsigned long long)DC_FILE_MAX);
	}
	*len = (size_t)st.st_size;
	*buf = vox_malloc(*len);
	if (!*buf) {
		close(fd);
		return vox_err_set(err, -ENOMEM, "%s: out of memory for %zu bytes", path, *len);
	}
	while (rc == 0 && got < *len) {
		ssize_t r = read(fd, *buf + got, *len - got);

		if (r < 0 && errno == EINTR)
			continue;
		if (r <= 0)
			rc = vox_err_set(err, r < 0 ? -errno : -EIO, "%s: read: %s", path,
					 r < 0 ? strerror(errno) : "file shrank");
		else
			got += (size_t)r;
	}
	close(fd);
	if (rc == 0)
		rc = dw_check(*buf, *len, path, err);
	if (rc) {
		vox_free(*buf);
		*buf = NULL;
	}
	return rc;
}

static int dc_header(const char *path, struct vox_dicom_file *h, struct vox_err *err)
{
	uint8_t *b;
	size_t n;
	int rc = dc_slurp(path, &b, &n, err);

	if (rc == 0)
		rc = vox_dicom_file_header(path, b, n, h, err);
	vox_free(b);
	return rc;
}

static int dc_add(struct dc_series *l, const char *dir, const char *name, struct vox_err *err)
{
	size_t len = (dir ? strlen(dir) + 1 : 0) + strlen(name) + 1;
	char *p;

	if (l->n >= VOX_DICOM_FILES_MAX)
		return vox_err_set(err, -EINVAL, "%s: more than %u DICOM files", dir ? dir : name,
				   VOX_DICOM_FILES_MAX);
	if (l->n == l->cap) {
		size_t cap = l->cap ? l->cap * 2 : 64;
		struct dc_slice *s = vox_realloc(l->s, cap * sizeof(*s));

		if (!s)
			return vox_err_set(err, -ENOMEM, "DICOM: out of memory");
		l->s = s;
		l->cap = cap;
	}
	p = vox_malloc(len);
	if (!p)
		return vox_err_set(err, -ENOMEM, "DICOM: out of memory");
	snprintf(p, len, "%s%s%s", dir ? dir : "", dir ? "/" : "", name);
	memset(&l->s[l->n], 0, sizeof(l->s[l->n]));
	l->s[l->n++].path = p;
	return 0;
}

static void dc_free(struct dc_series *l)
{
	for (size_t i = 0; i < l->n; i++)
		vox_free(l->s[i].path);
	vox_free(l->s);
	l->s = NULL;
	l->n = l->cap = 0;
}

static int dc_cmp_name(const void *a, const void *b)
{
	return vox_slices_natcmp(((const struct dc_slice *)a)->path,
				 ((const struct dc_slice *)b)->path);
}

/* The DICOM files of folder @dir (in name order, for stable messages). */
static int dc_list_dir(const char *dir, struct dc_series *l, struct vox_err *err)
{
	DIR *d = opendir(dir);
	struct dirent *e;
	int rc = 0;

	if (!d) {
		int en = errno;

		return vox_err_set(err, -en, "%s: cannot open: %s", dir, strerror(en));
	}
	while (rc == 0 && (e = readdir(d))) {
		char path[4096];

		if (e->d_name[0] == '.')
			continue;
		snprintf(path, sizeof(path), "%s/%s", dir, e->d_name);
		if (vox_dicom_is_file(path))
			rc = dc_add(l, dir, e->d_name, err);
	}
	closedir(d);
	return rc;
}

/* The files @where names; *@only the series a single file belongs to ("" for any). */
static int dc_list(const char *where, struct dc_series *l, char *dir_of, size_t dlen,
		   struct vox_err *err)
{
	struct stat st;
	int rc = 0;

	dir_of[0] = '\0';
	if (stat(where, &st) == 0 && S_ISDIR(st.st_mode)) {
		rc = dc_list_dir(where, l, err);
		if (rc == 0 && l->n == 0)
			return vox_err_set(err, -EISDIR, "%s: a folder without DICOM files (none has "
					   "'DICM' at offset 128; PNG, PGM or TIFF slices: "
					   "slices:DIR)", where);
	} else if (stat(where, &st) == 0 && S_ISREG(st.st_mode)) {
		const char *slash = strrchr(where, '/');

		if (!vox_dicom_is_file(where))
			return vox_err_set(err, -EINVAL, "%s: not a DICOM file (no 'DICM' at offset "
					   "128)", where);
		snprintf(dir_of, dlen, "%.*s", slash ? (int)(slash - where) : 1,
			 slash ? where : ".");
		rc = dc_list_dir(dir_of[0] ? dir_of : "/", l, err);
	} else {
		glob_t gl;

		if (glob(where, 0, NULL, &gl) == 0)
			for (size_t i = 0; rc == 0 && i < gl.gl_pathc; i++) {
				if (!vox_dicom_is_file(gl.gl_pathv[i]))
					rc = vox_err_set(err, -EINVAL, "%s: not a DICOM file (no "
							 "'DICM' at offset 128)", gl.gl_pathv[i]);
				else
					rc = dc_add(l, NULL, gl.gl_pathv[i], err);
			}
		globfree(&gl);
	}
	if (rc == 0 && l->n == 0)
		rc = vox_err_set(err, -ENOENT, "%s: no DICOM files found (files with 'DICM' at "
				 "offset 128)", where);
	if (rc == 0)
		qsort(l->s, l->n, sizeof(*l->s), dc_cmp_name);
	return rc;
}

/* What one slice must be for us to read it. */
static int dc_check_one(const struct dc_slice *s, struct vox_err *err)
{
	const struct vox_dicom_file *h = &s->h;

	if (h->samples != 1 || (strcmp(h->photometric, "MONOCHROME1") != 0 &&
				strcmp(h->photometric, "MONOCHROME2") != 0 && h->photometric[0]))
		return vox_err_set(err, -EINVAL, "%s: a colour image (%u samples, %s); only grey "
				   "(MONOCHROME1/2) is read", s->path, h->samples,
				   h->photometric[0] ? h->photometric : "no photometric");
	if (h->frames != 1)
		return vox_err_set(err, -EINVAL, "%s: %u frames in one file; one slice per file "
				   "is read", s->path, h->frames);
	if (h->bits_alloc != 8 && h->bits_alloc != 16)
		return vox_err_set(err, -EINVAL, "%s: %u bits allocated per pixel; 8 or 16 are read",
				   s->path, h->bits_alloc);
	/* GDCM asserts on 8 allocated and fewer stored (gdcmImageCodec.cxx) */
	if (h->bits_stored < 1 || h->bits_stored > h->bits_alloc ||
	    (h->bits_alloc == 8 && h->bits_stored != 8))
		return vox_err_set(err, -EINVAL, "%s: %u bits stored in %u allocated", s->path,
				   h->bits_stored, h->bits_alloc);
	if (!h->have_pixel_data)
		return vox_err_set(err, -EINVAL, "%s: no pixel data (7FE0,0010)", s->path);
	if (!(isfinite(h->slope) && isfinite(h->inter)) || h->slope == 0)
		return vox_err_set(err, -EINVAL, "%s: RescaleSlope %g / RescaleIntercept %g are not "
				   "usable", s->path, h->slope, h->inter);
	return vox_grid_check(h->cols, h->rows, 1, h->bits_alloc == 8 ? VOX_SAMPLE_U8 :
			      VOX_SAMPLE_U16, s->path, err);
}

static bool dc_near(double a, double b, double tol)
{
	return fabs(a - b) <= tol;
}

/* Slice @s agrees with the first, @f, on everything a grid shares. */
static int dc_check_same(const struct dc_slice *f, const struct dc_slice *s, struct vox_err *err)
{
	const struct vox_dicom_file *a = &f->h, *b = &s->h;

	if (a->rows != b->rows || a->cols != b->cols || a->bits_alloc != b->bits_alloc ||
	    a->bits_stored != b->bits_stored || a->is_signed != b->is_signed)
		return vox_err_set(err, -EINVAL, "%s: %ux%u, %u bits %s; %s is %ux%u, %u bits %s: "
				   "not one series", s->path, b->cols, b->rows, b->bits_stored,
				   b->is_signed ? "signed" : "unsigned", f->path, a->cols, a->rows,
				   a->bits_stored, a->is_signed ? "signed" : "unsigned");
	if (a->have_orient != b->have_orient ||
	    (a->have_orient && !(dc_near(a->orient[0], b->orient[0], 1e-4) &&
				 dc_near(a->orient[1], b->orient[1], 1e-4) &&
				 dc_near(a->orient[2], b->orient[2], 1e-4) &&
				 dc_near(a->orient[3], b->orient[3], 1e-4) &&
				 dc_near(a->orient[4], b->orient[4], 1e-4) &&
				 dc_near(a->orient[5], b->orient[5], 1e-4))))
		return vox_err_set(err, -EINVAL, "%s: ImageOrientationPatient differs from %s's: "
				   "not one stack of parallel slices", s->path, f->path);
	if (a->have_pixel_spacing != b->have_pixel_spacing ||
	    (a->have_pixel_spacing &&
	     !(dc_near(a->pixel_spacing[0], b->pixel_spacing[0], 1e-6 * a->pixel_spacing[0]) &&
	       dc_near(a->pixel_spacing[1], b->pixel_spacing[1], 1e-6 * a->pixel_spacing[1]))))
		return vox_err_set(err, -EINVAL, "%s: PixelSpacing differs from %s's", s->path,
				   f->path);
	if (!b->have_pixel_data)
		return vox_err_set(err, -EINVAL, "%s: no pixel data (7FE0,0010)", s->path);
	if (!b->have_pos && a->have_pos)
		return vox_err_set(err, -EINVAL, "%s: no ImagePositionPatient (0020,0032) to order "
				   "the series by", s->path);
	return 0;
}

/* The row and column directions of @h (the DICOM default: x, y) and their normal. */
static void dc_axes(const struct vox_dicom_file *h, double row[3], double col[3], double n[3])
{
	static const double def[6] = { 1, 0, 0, 0, 1, 0 };
	const double *o = h->have_orient ? h->orient : def;

	memcpy(row, o, 3 * sizeof(double));
	memcpy(col, o + 3, 3 * sizeof(double));
	n[0] = row[1] * col[2] - row[2] * col[1];
	n[1] = row[2] * col[0] - row[0] * col[2];
	n[2] = row[0] * col[1] - row[1] * col[0];
}

static int dc_cmp_at(const void *a, const void *b)
{
	double x = ((const struct dc_slice *)a)->at, y = ((const struct dc_slice *)b)->at;

	return x < y ? -1 : x > y;
}

/* Order @l along the normal and find the z spacing (0: one slice). */
static int dc_order(struct dc_series *l, double *dz, struct vox_err *err)
{
	double row[3], col[3], n[3], mean;

	dc_axes(&l->s[0].h, row, col, n);
	if (!(fabs(n[0]) + fabs(n[1]) + fabs(n[2]) > 0.5))
		return vox_err_set(err, -EINVAL, "%s: ImageOrientationPatient's directions are not "
				   "two unit vectors at right angles", l->s[0].path);
	*dz = 0;
	if (l->n == 1)
		return 0;
	if (!l->s[0].h.have_pos)
		return vox_err_set(err, -EINVAL, "%s: no ImagePositionPatient (0020,0032) to order "
				   "the series by", l->s[0].path);
	for (size_t i = 0; i < l->n; i++)
		l->s[i].at = l->s[i].h.pos[0] * n[0] + l->s[i].h.pos[1] * n[1] +
			     l->s[i].h.pos[2] * n[2];
	qsort(l->s, l->n, sizeof(*l->s), dc_cmp_at);
	for (size_t i = 1; i < l->n; i++)
		if (!(l->s[i].at - l->s[i - 1].at > 1e-6))
			return vox_err_set(err, -EINVAL, "%s and %s: two slices at one position "
					   "(%g mm along the normal)", l->s[i - 1].path,
					   l->s[i].path, l->s[i].at);
	mean = (l->s[l->n - 1].at - l->s[0].at) / (double)(l->n - 1);
	for (size_t i = 1; i < l->n; i++) {
		double gap = l->s[i].at - l->s[i - 1].at;

		if (!dc_near(gap, mean, 0.01 * mean))
			return vox_err_set(err, -EINVAL, "%s to %s: a gap of %g mm, %g mm on average: "
					   "the slices are not evenly spaced (one missing?)",
					   l->s[i - 1].path, l->s[i].path, gap, mean);
	}
	*dz = mean;
	return 0;
}

/* The patient direction (L, P, S positive) nearest to @v. */
static char dc_letter(const double v[3])
{
	int best = 0;

	for (int i = 1; i < 3; i++)
		if (fabs(v[i]) > fabs(v[best]))
			best = i;
	return v[best] > 0 ? "LPS"[best] : "RAI"[best];
}

/* Headers of every file of @l, checked; those of another series dropped when @only is set. */
static int dc_headers(struct dc_series *l, const char *only_of, struct vox_err *err)
{
	char series[VOX_DICOM_UID_LEN] = "";
	size_t keep = 0;
	int rc;

	if (only_of) {
		struct vox_dicom_file f;

		rc = dc_header(only_of, &f, err);
		if (rc)
			return rc;
		snprintf(series, sizeof(series), "%s", f.series);
	}
	rc = 0;
	for (size_t i = 0; rc == 0 && i < l->n; i++) {
		struct dc_slice cur = l->s[i];

		l->s[i].path = NULL;
		rc = dc_header(cur.path, &cur.h, err);
		if (rc == 0 && only_of && strcmp(cur.h.series, series) != 0) {
			vox_free(cur.path);
			continue;
		}
		if (rc == 0 && keep > 0 && strcmp(cur.h.series, l->s[0].h.series) != 0)
			rc = vox_err_set(err, -EINVAL, "%s and %s: two series (SeriesInstanceUID "
					 "%s, %s); give one file of the series, or dicom:GLOB",
					 l->s[0].path, cur.path, l->s[0].h.series, cur.h.series);
		l->s[keep++] = cur;
	}
	for (size_t i = keep; i < l->n; i++)
		vox_free(l->s[i].path);
	l->n = keep;
	for (size_t i = 0; rc == 0 && i < l->n; i++)
		rc = i == 0 ? dc_check_one(&l->s[0], err) : dc_check_same(&l->s[0], &l->s[i], err);
	return rc;
}

/*
 * Keep the @bits stored bits of the @n samples at @p (8 or 16 allocated),
 * sign-extended when signed: what lies above them may be overlay bits.
 */
static void dc_mask(void *p, size_t n, const struct vox_dicom_file *h)
{
	unsigned bits = h->bits_stored;

	if (bits == h->bits_alloc)
		return;
	for (size_t i = 0; i < n; i++) {
		uint32_t v = h->bits_alloc == 8 ? ((uint8_t *)p)[i] : ((uint16_t *)p)[i];

		v &= (1u << bits) - 1;
		if (h->is_signed && (v >> (bits - 1)))
			v |= ~((1u << bits) - 1);
		if (h->bits_alloc == 8)
			((uint8_t *)p)[i] = (uint8_t)v;
		else
			((uint16_t *)p)[i] = (uint16_t)v;
	}
}

static enum vox_sample dc_type(const struct vox_dicom_file *h)
{
	if (h->bits_alloc == 8)
		return h->is_signed ? VOX_SAMPLE_I8 : VOX_SAMPLE_U8;
	return h->is_signed ? VOX_SAMPLE_I16 : VOX_SAMPLE_U16;
}

/* One slice's rescaled values as float (a series whose slices scale differently). */
static void dc_to_float(const struct vox_grid *plane, const struct vox_dicom_file *h, float *out)
{
	size_t n = vox_grid_count(plane);

	for (size_t i = 0; i < n; i++)
		out[i] = (float)(h->slope * vox_grid_sample(plane, i) + h->inter);
}

/* Pass two: every file's pixels into its plane of @g (sized and typed already). */
static int dc_pixels(const struct dc_series *l, const void *buf, size_t len, bool as_float,
		     struct vox_grid *g, struct vox_err *err)
{
	const struct vox_dicom_file *h0 = &l->s[0].h;
	size_t count = (size_t)h0->rows * h0->cols, bytes = count * (h0->bits_alloc / 8);
	struct vox_grid plane;
	int rc = 0;

	vox_grid_init(&plane);
	plane.dim[0] = h0->cols;
	plane.dim[1] = h0->rows;
	plane.dim[2] = 1;
	plane.type = dc_type(h0);
	if (as_float) {
		plane.data = vox_malloc(bytes);
		if (!plane.data)
			return vox_err_set(err, -ENOMEM, "DICOM: out of memory for a slice");
	}
	for (size_t z = 0; rc == 0 && z < l->n; z++) {
		void *dst = as_float ? plane.data : (uint8_t *)g->data + z * bytes;

		uint8_t *own = NULL;
		size_t n = len;

		rc = buf ? 0 : dc_slurp(l->s[z].path, &own, &n, err);
		if (rc == 0)
			rc = vox_dicom_file_pixels(l->s[z].path, buf ? buf : own, n, &l->s[z].h, dst,
						   bytes, err);
		vox_free(own);
		if (rc)
			break;
		dc_mask(dst, count, &l->s[z].h);
		if (as_float) {
			dc_to_float(&plane, &l->s[z].h, (float *)g->data + z * count);
		}
	}
	if (as_float)
		vox_free(plane.data);
	return rc;
}

/* The sorted, checked series @l (of @dz between slices) into *@g. */
static int dc_build(const struct dc_series *l, const void *buf, size_t len, double dz,
		    struct vox_grid *g, const char *what, struct vox_err *err)
{
	const struct vox_dicom_file *h0 = &l->s[0].h;
	bool as_float = false;
	double row[3], col[3], n[3];
	struct vox_grid out;
	int rc;

	for (size_t i = 1; i < l->n; i++)
		as_float |= l->s[i].h.slope != h0->slope || l->s[i].h.inter != h0->inter;
	vox_grid_init(&out);
	rc = vox_grid_alloc(&out, h0->cols, h0->rows, l->n, as_float ? VOX_SAMPLE_F32 :
			    dc_type(h0), what, err);
	if (rc)
		return rc;
	rc = dc_pixels(l, buf, len, as_float, &out, err);
	if (rc) {
		vox_grid_release(&out);
		return rc;
	}
	if (!as_float) {
		out.slope = h0->slope;
		out.inter = h0->inter;
	}
	if (h0->have_pixel_spacing && h0->pixel_spacing[0] > 0 && h0->pixel_spacing[1] > 0) {
		out.spacing[0] = h0->pixel_spacing[1];
		out.spacing[1] = h0->pixel_spacing[0];
		out.have_spacing[0] = out.have_spacing[1] = true;
	}
	if (dz > 0) {
		out.spacing[2] = dz;
		out.have_spacing[2] = true;
	}
	snprintf(out.unit, sizeof(out.unit), "mm");
	dc_axes(h0, row, col, n);
	if (h0->have_orient)
		snprintf(out.orient, sizeof(out.orient), "x->%c y->%c z->%c (DICOM patient)",
			 dc_letter(row), dc_letter(col), dc_letter(n));
	snprintf(out.format, sizeof(out.format), "DICOM");
	*g = out;
	return 0;
}

int vox_dicom_read(const char *where, struct vox_grid *g, struct vox_err *err)
{
	struct dc_series l = { 0 };
	char dir_of[4096];
	double dz = 0;
	int rc;

	/* the listing is ours (the 'DICM' magic): a folder without DICOM files is
	   -EISDIR whether or not this build has a backend to read them */
	rc = dc_list(where, &l, dir_of, sizeof(dir_of), err);
	if (rc == 0 && !vox_dicom_backend())
		rc = vox_err_set(err, -ENOTSUP, "%s: %s", where, vox_dicom_unavailable());
	if (rc == 0)
		rc = dc_headers(&l, dir_of[0] ? where : NULL, err);
	if (rc == 0)
		rc = dc_order(&l, &dz, err);
	if (rc == 0)
		rc = dc_build(&l, NULL, 0, dz, g, where, err);
	dc_free(&l);
	return rc;
}

int vox_dicom_read_mem(const void *buf, size_t len, struct vox_grid *g, struct vox_err *err)
{
	struct dc_slice one = { .path = (char *)"DICOM data" };
	struct dc_series l = { .s = &one, .n = 1, .cap = 1 };
	double dz = 0;
	int rc = vox_dicom_backend() ? dw_check(buf, len, one.path, err) :
		 vox_err_set(err, -ENOTSUP, "%s", vox_dicom_unavailable());

	if (rc == 0)
		rc = vox_dicom_file_header(one.path, buf, len, &one.h, err);
	if (rc == 0)
		rc = dc_check_one(&one, err);
	if (rc == 0)
		rc = dc_order(&l, &dz, err);
	if (rc == 0)
		rc = dc_build(&l, buf, len, dz, g, one.path, err);
	return rc;
}
