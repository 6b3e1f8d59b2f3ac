/*
 * dataset.c - spec strings to volumes and back, above the formats (nrrd.c,
 * tiff.c, nifti.c, slices.c, rawvol.c) and the phantoms (phantom.c).
 *
 * Parsing is kept apart from reading and writing so a front end can refuse
 * a bad output spec before it loads or computes anything.  A file's format
 * is found from its first bytes, not its name (a .tif may be anything);
 * an output's from its name, since there is no content yet.
 */
#include "dataset.h"

#include <fcntl.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "alloc.h"
#include "dicom.h"
#include "nifti.h"
#include "nrrd.h"
#include "rawvol.h"
#include "resample.h"
#include "sink.h"
#include "slices.h"
#include "tiff.h"

static bool ends_with(const char *s, const char *suffix)
{
	size_t n = strlen(s), k = strlen(suffix);

	return n >= k && strcasecmp(s + n - k, suffix) == 0;
}

/*
 * Decimal digits at @s into *@val, saturating at UINT64_MAX (the range
 * checks that follow reject such values).  Returns the end, or NULL if @s
 * does not start with a digit: no sign, no blanks, no base prefix.
 */
static const char *spec_uint(const char *s, uint64_t *val)
{
	unsigned long long v;
	char *end;

	if (*s < '0' || *s > '9')
		return NULL;
	errno = 0;
	v = strtoull(s, &end, 10);
	*val = errno == ERANGE ? UINT64_MAX : (uint64_t)v;
	return end;
}

/* "WxHxD:" at @p; returns what follows the colon, or NULL. */
static const char *spec_dims(const char *p, uint64_t d[3])
{
	for (int i = 0; i < 3; i++) {
		p = spec_uint(p, &d[i]);
		if (!p || *p != (i < 2 ? 'x' : ':'))
			return NULL;
		p++;
	}
	return p;
}

static int parse_raw(struct vox_dataset *ds, enum vox_dataset_dir dir, struct vox_err *err)
{
	const char *p = ds->spec + strlen("raw:"), *path;
	int rc;

	path = spec_dims(p, ds->dims);
	if (dir == VOX_DATASET_IN) {
		if (!path)
			return vox_err_set(err, -EINVAL, "%s: bad spec, expected raw:WxHxD:PATH",
					   ds->spec);
		if (!*path)
			return vox_err_set(err, -EINVAL, "%s: bad spec, no PATH in raw:WxHxD:PATH",
					   ds->spec);
		rc = vox_volume_check_dims(ds->dims[0], ds->dims[1], ds->dims[2], path, err);
		if (rc)
			return rc;
	}
	/* Saving, a PATH that merely starts like "12x3" is a name. */
	ds->have_dims = path != NULL;
	ds->path = path ? path : p;
	if (!*ds->path)
		return vox_err_set(err, -EINVAL, "%s: no PATH to save to", ds->spec);
	ds->gzip = ends_with(ds->path, ".gz");
	return 0;
}

static int parse_phantom(struct vox_dataset *ds, struct vox_err *err)
{
	const char *spec = ds->spec, *p = spec + strlen("phantom:");
	size_t len = strcspn(p, ",");
	uint64_t val;

	if (len == 0 || len >= sizeof(ds->name))
		return vox_err_set(err, -EINVAL,
				   "%s: bad spec, expected phantom:NAME[,noise=N][,seed=S]", spec);
	memcpy(ds->name, p, len);
	ds->name[len] = '\0';
	for (p += len; *p == ','; ) {
		const char *q;

		p++;
		if (strncmp(p, "noise=", 6) == 0) {
			q = spec_uint(p + 6, &val);
			if (!q || val > 255 || (*q && *q != ','))
				return vox_err_set(err, -EINVAL, "%s: noise must be 0..255", spec);
			ds->phantom.noise = (unsigned)val;
		} else if (strncmp(p, "seed=", 5) == 0) {
			q = spec_uint(p + 5, &val);
			if (!q || val > UINT32_MAX || (*q && *q != ','))
				return vox_err_set(err, -EINVAL, "%s: seed must be 0..%" PRIu32,
						   spec, UINT32_MAX);
			ds->phantom.seed = (uint32_t)val;
		} else {
			return vox_err_set(err, -EINVAL,
					   "%s: unknown phantom option '%.*s' (noise=N, seed=S)",
					   spec, (int)strcspn(p, ","), p);
		}
		p = q;
	}
	return 0;
}

/* The writer an output name asks for. */
static int parse_out_name(struct vox_dataset *ds, struct vox_err *err)
{
	static const struct {
		const char *suffix;
		enum vox_dataset_kind kind;
		bool gzip;
	} names[] = {
		{ ".nrrd", VOX_DATASET_NRRD, false }, { ".nrrd.gz", VOX_DATASET_NRRD, true },
		{ ".tif", VOX_DATASET_TIFF, false }, { ".tiff", VOX_DATASET_TIFF, false },
		{ ".nii", VOX_DATASET_NIFTI, false }, { ".nii.gz", VOX_DATASET_NIFTI, true },
	};
	const char *p = ds->path, *slash = strrchr(p, '/'), *base = slash ? slash + 1 : p;

	if (vox_sink_is_stdout(p)) {
		ds->kind = VOX_DATASET_NRRD;
		return 0;
	}
	for (size_t i = 0; i < sizeof(names) / sizeof(names[0]); i++)
		if (ends_with(base, names[i].suffix) && strlen(base) > strlen(names[i].suffix)) {
			ds->kind = names[i].kind;
			ds->gzip = names[i].gzip;
			return 0;
		}
	return vox_err_set(err, -EINVAL, "%s: cannot write a volume under this name: the format "
			   "follows the name (.nrrd, .nrrd.gz, .tif, .tiff, .nii, .nii.gz, - for "
			   "NRRD on stdout, raw:FILE)", ds->spec);
}

int vox_dataset_parse(const char *spec, enum vox_dataset_dir dir, struct vox_dataset *ds,
		      struct vox_err *err)
{
	memset(ds, 0, sizeof(*ds));
	ds->spec = spec;
	if (!spec)
		return vox_err_set(err, -EINVAL, dir == VOX_DATASET_IN ? "volume load: no input given"
								   : "volume save: no output given");
	if (strncmp(spec, "raw:", 4) == 0) {
		ds->kind = VOX_DATASET_RAW;
		return parse_raw(ds, dir, err);
	}
	if (strncmp(spec, "phantom:", 8) == 0) {
		ds->kind = VOX_DATASET_PHANTOM;
		if (dir == VOX_DATASET_OUT)
			return vox_err_set(err, -EINVAL,
					   "%s: a phantom is an input only; save to FILE.nrrd or raw:FILE",
					   spec);
		return parse_phantom(ds, err);
	}
	if (strncmp(spec, "dicom:", 6) == 0) {
		ds->kind = VOX_DATASET_DICOM;
		ds->path = spec + 6;
		if (dir == VOX_DATASET_OUT)
			return vox_err_set(err, -EINVAL, "%s: DICOM is an input only", spec);
		if (!*ds->path)
			return vox_err_set(err, -EINVAL, "%s: bad spec, expected dicom:DIR, dicom:GLOB "
					   "or dicom:FILE", spec);
		return 0;
	}
	if (strncmp(spec, "slices:", 7) == 0) {
		ds->kind = VOX_DATASET_SLICES;
		ds->path = spec + 7;
		if (dir == VOX_DATASET_OUT)
			return vox_err_set(err, -EINVAL, "%s: slices are an input only", spec);
		if (!*ds->path)
			return vox_err_set(err, -EINVAL, "%s: bad spec, expected slices:DIR or "
					   "slices:GLOB", spec);
		return 0;
	}
	ds->path = spec;
	if (!*spec)
		return vox_err_set(err, -EINVAL, dir == VOX_DATASET_IN ? "volume load: no input given"
								   : "%s: no PATH to save to", spec);
	if (dir == VOX_DATASET_IN) {
		ds->kind = VOX_DATASET_FILE;
		return 0;
	}
	return parse_out_name(ds, err);
}

/* ---- reading ---------------------------------------------------------- */

/* NIfTI-1's magic at offset 344 of a 348-byte header ("ni1": a .hdr/.img pair). */
static bool nifti_magic(const unsigned char *h, size_t n)
{
	return n >= 348 && (memcmp(h + 344, "n+1", 4) == 0 || memcmp(h + 344, "ni1", 4) == 0);
}

/*
 * The first bytes of @path (inflated when gzip) into @head; *@n how many.
 * Anything but a regular file (a pipe, a device) reads as "NRRD": the
 * bytes looked at would be gone for the reader.
 */
static int sniff_head(const char *path, unsigned char *head, size_t cap, size_t *n,
		      bool *gz, struct vox_err *err)
{
	int fd = open(path, O_RDONLY | O_CLOEXEC), e;
	ssize_t r;
	gzFile z;

	struct stat st;

	if (fd < 0) {
		e = errno;
		return vox_err_set(err, -e, "%s: cannot open: %s", path, strerror(e));
	}
	/* a pipe cannot be read twice: it can only be the streaming format, NRRD */
	if (fstat(fd, &st) == 0 && !S_ISREG(st.st_mode)) {
		close(fd);
		*n = 0;
		*gz = false;
		memcpy(head, "NRRD", 4);
		*n = 4;
		return 0;
	}
	do
		r = read(fd, head, cap);
	while (r < 0 && errno == EINTR);
	if (r < 0) {
		e = errno;
		close(fd);
		return vox_err_set(err, -e, "%s: read: %s", path, strerror(e));
	}
	*n = (size_t)r;
	*gz = *n >= 2 && head[0] == 0x1f && head[1] == 0x8b;
	if (!*gz || lseek(fd, 0, SEEK_SET) != 0) {
		close(fd);
		return 0;
	}
	z = gzdopen(fd, "rb");
	if (!z) {
		close(fd);
		return 0;
	}
	r = gzread(z, head, (unsigned)cap);
	*n = r > 0 ? (size_t)r : 0;
	gzclose(z);
	return 0;
}

/* The format of the input file @ds->path, from its content. */
static int sniff(const struct vox_dataset *ds, enum vox_dataset_kind *kind, struct vox_err *err)
{
	unsigned char head[352];
	size_t n = 0;
	bool gz = false;
	struct stat st;
	int rc;

	if (stat(ds->path, &st) == 0 && S_ISDIR(st.st_mode)) {
		*kind = VOX_DATASET_DICOM; /* a folder: a DICOM series */
		return 0;
	}
	rc = sniff_head(ds->path, head, sizeof(head), &n, &gz, err);
	if (rc)
		return rc;
	if (!gz && n >= 132 && memcmp(head + 128, "DICM", 4) == 0)
		*kind = VOX_DATASET_DICOM;
	else if (n >= 4 && memcmp(head, "NRRD", 4) == 0)
		*kind = VOX_DATASET_NRRD;
	else if (!gz && n >= 4 && (memcmp(head, "II*\0", 4) == 0 || memcmp(head, "MM\0*", 4) == 0 ||
				   memcmp(head, "II+\0", 4) == 0 || memcmp(head, "MM\0+", 4) == 0))
		*kind = VOX_DATASET_TIFF;
	else if (nifti_magic(head, n))
		*kind = VOX_DATASET_NIFTI;
	else if (ends_with(ds->path, ".nrrd") || ends_with(ds->path, ".nhdr") ||
		 ends_with(ds->path, ".nrrd.gz"))
		*kind = VOX_DATASET_NRRD; /* its reader names what is wrong */
	else if (ends_with(ds->path, ".nii") || ends_with(ds->path, ".nii.gz"))
		*kind = VOX_DATASET_NIFTI;
	else if (ends_with(ds->path, ".tif") || ends_with(ds->path, ".tiff"))
		*kind = VOX_DATASET_TIFF;
	else
		return vox_err_set(err, -EINVAL, "%s: not a volume file we read (no NRRD, TIFF or "
				   "NIfTI-1 magic%s)", ds->path, gz ? " inside the gzip data" : "");
	return 0;
}

static int read_grid(const struct vox_dataset *ds, struct vox_grid *g, struct vox_err *err)
{
	enum vox_dataset_kind kind = ds->kind;
	int rc = kind == VOX_DATASET_FILE ? sniff(ds, &kind, err) : 0;

	if (rc)
		return rc;
	switch (kind) {
	case VOX_DATASET_TIFF: return vox_tiff_read(ds->path, g, err);
	case VOX_DATASET_NIFTI: return vox_nifti_read(ds->path, g, err);
	case VOX_DATASET_SLICES: return vox_slices_read(ds->path, g, err);
	case VOX_DATASET_DICOM: return vox_dicom_read(ds->path, g, err);
	default: return vox_nrrd_read(ds->path, g, err);
	}
}

/* The spacing the voxels get: --spacing, else the file's, an unknown axis taking x's. */
static void pick_spacing(const struct vox_grid *g, const struct vox_dataset_opts *o,
			 struct vox_dataset_info *info)
{
	for (int i = 0; i < 3; i++) {
		info->spacing_from_file[i] = g->have_spacing[i];
		info->spacing[i] = g->have_spacing[i] ? g->spacing[i] :
				   g->have_spacing[0] ? g->spacing[0] : 1.0;
		if (o->have_spacing)
			info->spacing[i] = o->spacing[i];
	}
	info->spacing_given = o->have_spacing;
}

/* 8-bit voxels of @g (the samples themselves, or a new windowed copy in *@own). */
static int grid_bytes(const struct vox_grid *g, const struct vox_dataset_opts *o,
		      struct vox_dataset_info *info, const uint8_t **bytes, uint8_t **own,
		      const char *what, struct vox_err *err)
{
	int rc;

	*own = NULL;
	info->windowed = o->have_window || !vox_window_identity(g);
	if (!info->windowed) {
		*bytes = g->data;
		return 0;
	}
	info->window = o->window;
	if (!o->have_window) {
		rc = vox_window_auto(g, &info->window, err);
		if (rc)
			return rc;
	}
	*own = vox_malloc(vox_grid_count(g));
	if (!*own)
		return vox_err_set(err, -ENOMEM, "%s: out of memory for the 8-bit voxels", what);
	vox_window_apply(g, &info->window, *own);
	*bytes = *own;
	return 0;
}

/* 8-bit voxels @bytes of @dim and the info's spacing into a new cubic volume. */
static int make_volume(const uint8_t *bytes, const uint32_t dim[3], struct vox_dataset_info *info,
		       struct vox_volume **out, const char *what, struct vox_err *err)
{
	struct vox_volume *v;
	int rc;

	info->resampled = !vox_resample_is_cubic(info->spacing);
	if (info->resampled) {
		rc = vox_resample_cubic(bytes, dim, info->spacing, &v, what, err);
		if (rc)
			return rc;
	} else {
		v = vox_volume_new(dim[0], dim[1], dim[2]);
		if (!v)
			return vox_err_set(err, -ENOMEM, "%s: out of memory for %ux%ux%u voxels",
					   what, dim[0], dim[1], dim[2]);
		memcpy(v->src, bytes, vox_volume_count(dim[0], dim[1], dim[2]));
		vox_volume_reload_orig(v);
		for (int i = 0; i < 3; i++)
			v->spacing[i] = info->spacing[i];
	}
	snprintf(v->unit, sizeof(v->unit), "%s", info->unit);
	*out = v;
	return 0;
}

static int read_file(const struct vox_dataset *ds, const struct vox_dataset_opts *o,
		     struct vox_volume **out, struct vox_dataset_info *info, struct vox_grid *keep,
		     struct vox_err *err)
{
	struct vox_grid g;
	const uint8_t *bytes = NULL;
	uint8_t *own = NULL;
	int rc;

	vox_grid_init(&g);
	rc = read_grid(ds, &g, err);
	if (rc)
		return rc;
	snprintf(info->format, sizeof(info->format), "%s", g.format);
	info->type = g.type;
	memcpy(info->file_dim, g.dim, sizeof(g.dim));
	snprintf(info->unit, sizeof(info->unit), "%s", g.unit);
	snprintf(info->orient, sizeof(info->orient), "%s", g.orient);
	pick_spacing(&g, o, info);
	rc = grid_bytes(&g, o, info, &bytes, &own, ds->path, err);
	if (rc == 0)
		rc = make_volume(bytes, g.dim, info, out, ds->path, err);
	vox_free(own);
	if (rc == 0 && keep && info->windowed) {
		*keep = g;      /* the samples go to the caller */
		return 0;
	}
	vox_grid_release(&g);
	return rc;
}

/* Raw bytes and phantoms: 8-bit already; resampled only for a --spacing that asks. */
static int read_bytes(const struct vox_dataset *ds, const struct vox_dataset_opts *o,
		      struct vox_volume **out, struct vox_dataset_info *info, struct vox_err *err)
{
	struct vox_volume *v = NULL;
	int rc;

	if (ds->kind == VOX_DATASET_RAW)
		rc = vox_rawvol_load(ds->path, (uint32_t)ds->dims[0], (uint32_t)ds->dims[1],
				     (uint32_t)ds->dims[2], ds->gzip, &v, err);
	else
		rc = vox_phantom_new(ds->name, &ds->phantom, &v, err);
	if (rc)
		return rc;
	snprintf(info->format, sizeof(info->format), ds->kind == VOX_DATASET_RAW ? "raw" : "phantom");
	info->type = VOX_SAMPLE_U8;
	info->file_dim[0] = v->dx;
	info->file_dim[1] = v->dy;
	info->file_dim[2] = v->dz;
	for (int i = 0; i < 3; i++)
		info->spacing[i] = o->have_spacing ? o->spacing[i] : 1.0;
	info->spacing_given = o->have_spacing;
	if (o->have_window) {
		struct vox_grid g;
		size_t n = vox_volume_count(v->dx, v->dy, v->dz);

		vox_grid_init(&g);
		memcpy(g.dim, info->file_dim, sizeof(g.dim));
		g.data = v->src;
		info->windowed = true;
		info->window = o->window;
		vox_window_apply(&g, &o->window, v->dst);
		memcpy(v->src, v->dst, n);
	}
	if (vox_resample_is_cubic(info->spacing)) {
		/* the loaded volume as it is: no second copy of a large phantom */
		if (info->windowed)
			vox_volume_reload_orig(v);
		for (int i = 0; i < 3; i++)
			v->spacing[i] = info->spacing[i];
		*out = v;
		return 0;
	}
	rc = make_volume(v->src, info->file_dim, info, out, ds->spec, err);
	vox_volume_free(v);
	return rc;
}

int vox_dataset_read_keep(const struct vox_dataset *ds, const struct vox_dataset_opts *opts,
			  struct vox_volume **out, struct vox_dataset_info *info,
			  struct vox_grid *keep, struct vox_err *err)
{
	static const struct vox_dataset_opts none;
	struct vox_dataset_info local;

	if (!opts)
		opts = &none;
	if (!info)
		info = &local;
	memset(info, 0, sizeof(*info));
	if (opts->have_spacing)
		for (int i = 0; i < 3; i++)
			if (!(opts->spacing[i] > 0) || !isfinite(opts->spacing[i]))
				return vox_err_set(err, -EINVAL, "%s: --spacing must be three "
						   "positive numbers", ds->spec);
	if (keep)
		vox_grid_init(keep);
	if (ds->kind == VOX_DATASET_RAW || ds->kind == VOX_DATASET_PHANTOM)
		return read_bytes(ds, opts, out, info, err);
	return read_file(ds, opts, out, info, keep, err);
}

int vox_dataset_read_opts(const struct vox_dataset *ds, const struct vox_dataset_opts *opts,
			  struct vox_volume **out, struct vox_dataset_info *info,
			  struct vox_err *err)
{
	return vox_dataset_read_keep(ds, opts, out, info, NULL, err);
}

int vox_dataset_rewindow(const struct vox_grid *orig, const struct vox_window *w,
			 struct vox_dataset_info *info, struct vox_volume **out,
			 struct vox_err *err)
{
	struct vox_dataset_opts o = { .have_window = w != NULL };
	struct vox_dataset_info next = *info;
	const uint8_t *bytes = NULL;
	uint8_t *own = NULL;
	int rc;

	if (!orig->data)
		return vox_err_set(err, -EINVAL, "no original samples to window (8-bit voxels are "
				   "their own values)");
	if (w)
		o.window = *w;
	rc = grid_bytes(orig, &o, &next, &bytes, &own, "window", err);
	if (rc == 0)
		rc = make_volume(bytes, orig->dim, &next, out, "window", err);
	vox_free(own);
	if (rc == 0)
		*info = next;
	return rc;
}

int vox_dataset_read(const struct vox_dataset *ds, struct vox_volume **out,
		     struct vox_err *err)
{
	return vox_dataset_read_opts(ds, NULL, out, NULL, err);
}

char *vox_dataset_describe(const char *spec, const struct vox_dataset_info *info,
			   const struct vox_volume *v, char *buf, size_t len)
{
	const char *u = info->unit[0] ? info->unit : "";
	size_t n = 0;

#define ADD(...) do { \
		int k_ = snprintf(buf + n, n < len ? len - n : 0, __VA_ARGS__); \
		if (k_ > 0) n += (size_t)k_; \
	} while (0)
	if (!len)
		return buf;
	buf[0] = '\0';
	ADD("%s: %s %s %ux%ux%u, voxel %gx%gx%g%s%s%s", spec, info->format,
	    vox_sample_name(info->type), info->file_dim[0], info->file_dim[1], info->file_dim[2],
	    info->spacing[0], info->spacing[1], info->spacing[2], u[0] ? " " : "", u,
	    info->spacing_given ? " (--spacing)" :
	    !info->spacing_from_file[2] && info->spacing_from_file[0] ? " (z not in the file: as x)" : "");
	if (info->windowed)
		ADD(", window %g:%g%s", info->window.lo, info->window.hi,
		    info->window.automatic ? " (auto 0.5/99.5%)" : "");
	if (info->resampled)
		ADD(", resampled to %ux%ux%u cubic voxels of %g%s%s", v->dx, v->dy, v->dz,
		    v->spacing[0], u[0] ? " " : "", u);
	if (info->orient[0])
		ADD(", orientation %s", info->orient);
#undef ADD
	if (n >= len && len > 4)
		memcpy(buf + len - 4, "...", 4);
	return buf;
}

int vox_dataset_check(const struct vox_dataset *ds, const struct vox_volume *v,
		      struct vox_err *err)
{
	if (ds->kind == VOX_DATASET_PHANTOM || ds->kind == VOX_DATASET_SLICES ||
	    ds->kind == VOX_DATASET_DICOM || ds->kind == VOX_DATASET_FILE)
		return vox_err_set(err, -EINVAL, "%s: not an output spec", ds->spec);
	if (ds->have_dims &&
	    (ds->dims[0] != v->dx || ds->dims[1] != v->dy || ds->dims[2] != v->dz))
		return vox_err_set(err, -EINVAL,
				   "%s: the result is %ux%ux%u, not %" PRIu64 "x%" PRIu64 "x%" PRIu64,
				   ds->spec, v->dx, v->dy, v->dz, ds->dims[0], ds->dims[1],
				   ds->dims[2]);
	return 0;
}

int vox_dataset_write(const struct vox_dataset *ds, const struct vox_volume *v,
		      struct vox_err *err)
{
	int rc = vox_dataset_check(ds, v, err);

	if (rc)
		return rc;
	switch (ds->kind) {
	case VOX_DATASET_RAW: return vox_rawvol_save(v, ds->path, ds->gzip, err);
	case VOX_DATASET_TIFF: return vox_tiff_save(v, ds->path, err);
	case VOX_DATASET_NIFTI: return vox_nifti_save(v, ds->path, ds->gzip, err);
	default: return vox_nrrd_save(v, ds->path, ds->gzip, err);
	}
}

/* The values of @g (slope times sample plus intercept) as float32 into *@vals. */
static int grid_values(const struct vox_grid *g, struct vox_grid *vals, const char *what,
		       struct vox_err *err)
{
	size_t n = vox_grid_count(g);
	float *f;
	int rc;

	vox_grid_init(vals);
	rc = vox_grid_alloc(vals, g->dim[0], g->dim[1], g->dim[2], VOX_SAMPLE_F32, what, err);
	if (rc)
		return rc;
	f = vals->data;
	for (size_t i = 0; i < n; i++)
		f[i] = (float)(g->slope * vox_grid_sample(g, i) + g->inter);
	return 0;
}

int vox_dataset_write_grid(const struct vox_dataset *ds, const struct vox_grid *g,
			   const double spacing[3], const char *unit, struct vox_err *err)
{
	struct vox_grid vals;
	const struct vox_grid *w = g;
	int rc = 0;

	if (ds->kind == VOX_DATASET_RAW || ds->kind == VOX_DATASET_PHANTOM ||
	    ds->kind == VOX_DATASET_SLICES || ds->kind == VOX_DATASET_DICOM ||
	    ds->kind == VOX_DATASET_FILE)
		return vox_err_set(err, -EINVAL, "%s: the original values are written as .nrrd, "
				   ".nrrd.gz, .tif, .tiff, .nii or .nii.gz", ds->spec);
	vox_grid_init(&vals);
	/* NIfTI keeps a scaling; NRRD and TIFF have none, so they get the values */
	if (ds->kind != VOX_DATASET_NIFTI && (g->slope != 1 || g->inter != 0)) {
		rc = grid_values(g, &vals, ds->path, err);
		w = &vals;
	}
	if (rc == 0) {
		switch (ds->kind) {
		case VOX_DATASET_TIFF:
			rc = vox_tiff_save_grid(w, spacing, unit, ds->path, err);
			break;
		case VOX_DATASET_NIFTI:
			rc = vox_nifti_save_grid(w, spacing, unit, ds->path, ds->gzip, err);
			break;
		default:
			rc = vox_nrrd_save_grid(w, spacing, unit, ds->path, ds->gzip, err);
			break;
		}
	}
	vox_grid_release(&vals);
	return rc;
}

int vox_dataset_load_opts(const char *spec, const struct vox_dataset_opts *opts,
			  struct vox_volume **out, struct vox_dataset_info *info,
			  struct vox_err *err)
{
	struct vox_dataset ds;
	int rc;

	if (!out)
		return vox_err_set(err, -EINVAL, "volume load: no input given");
	rc = vox_dataset_parse(spec, VOX_DATASET_IN, &ds, err);
	if (rc)
		return rc;
	return vox_dataset_read_opts(&ds, opts, out, info, err);
}

int vox_dataset_load(const char *spec, struct vox_volume **out, struct vox_err *err)
{
	return vox_dataset_load_opts(spec, NULL, out, NULL, err);
}

int vox_dataset_save(const struct vox_volume *v, const char *spec, bool gzip,
		     struct vox_err *err)
{
	struct vox_dataset ds;
	int rc;

	if (!v || !spec)
		return vox_err_set(err, -EINVAL, "volume save: no volume or no output given");
	rc = vox_dataset_parse(spec, VOX_DATASET_OUT, &ds, err);
	if (rc)
		return rc;
	if (gzip && ds.kind == VOX_DATASET_RAW && !ds.gzip)
		return vox_err_set(err, -EINVAL,
				   "%s: gzip asked for but the name does not end in .gz "
				   "(raw loads decide by the suffix)", ds.path);
	if (gzip && ds.kind == VOX_DATASET_TIFF)
		return vox_err_set(err, -EINVAL, "%s: gzip asked for a TIFF stack", ds.path);
	ds.gzip |= gzip;
	return vox_dataset_write(&ds, v, err);
}

int vox_dataset_parse_spacing(const char *opt, const char *s, struct vox_dataset_opts *opts,
			      struct vox_err *err)
{
	const char *p = s;
	double sp[3];

	for (int i = 0; i < 3; i++) {
		char *end;

		errno = 0;
		sp[i] = strtod(p, &end);
		if (end == p || errno || !isfinite(sp[i]) || !(sp[i] > 0) || sp[i] > 1e9 ||
		    *end != (i < 2 ? ',' : '\0'))
			return vox_err_set(err, -EINVAL, "--%s '%s': expected X,Y,Z (three "
					   "positive numbers)", opt, s);
		p = end + 1;
	}
	memcpy(opts->spacing, sp, sizeof(sp));
	opts->have_spacing = true;
	return 0;
}
