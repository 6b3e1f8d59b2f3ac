/*
 * dataset.c - spec strings to volumes and back, above the formats (nrrd.c,
 * rawvol.c) and the phantoms (phantom.c).
 *
 * Parsing is kept apart from reading and writing so a front end can refuse
 * a bad output spec before it loads or computes anything.
 */
#include "dataset.h"

#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

#include "nrrd.h"
#include "rawvol.h"

static bool ends_with(const char *s, const char *suffix)
{
	size_t n = strlen(s), k = strlen(suffix);

	return n >= k && strcmp(s + n - k, suffix) == 0;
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
	ds->kind = VOX_DATASET_NRRD;
	ds->path = spec;
	if (!*spec)
		return vox_err_set(err, -EINVAL, dir == VOX_DATASET_IN ? "volume load: no input given"
								   : "%s: no PATH to save to", spec);
	ds->gzip = dir == VOX_DATASET_OUT && ends_with(spec, ".nrrd.gz");
	return 0;
}

int vox_dataset_read(const struct vox_dataset *ds, struct vox_volume **out,
		     struct vox_err *err)
{
	switch (ds->kind) {
	case VOX_DATASET_RAW:
		return vox_rawvol_load(ds->path, (uint32_t)ds->dims[0], (uint32_t)ds->dims[1],
				       (uint32_t)ds->dims[2], ds->gzip, out, err);
	case VOX_DATASET_PHANTOM:
		return vox_phantom_new(ds->name, &ds->phantom, out, err);
	case VOX_DATASET_NRRD:
		break;
	}
	return vox_nrrd_load(ds->path, out, err);
}

int vox_dataset_check(const struct vox_dataset *ds, const struct vox_volume *v,
		      struct vox_err *err)
{
	if (ds->kind == VOX_DATASET_PHANTOM)
		return vox_err_set(err, -EINVAL, "%s: a phantom is an input only", ds->spec);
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
	if (ds->kind == VOX_DATASET_RAW)
		return vox_rawvol_save(v, ds->path, ds->gzip, err);
	return vox_nrrd_save(v, ds->path, ds->gzip, err);
}

int vox_dataset_load(const char *spec, struct vox_volume **out, struct vox_err *err)
{
	struct vox_dataset ds;
	int rc;

	if (!out)
		return vox_err_set(err, -EINVAL, "volume load: no input given");
	rc = vox_dataset_parse(spec, VOX_DATASET_IN, &ds, err);
	if (rc)
		return rc;
	return vox_dataset_read(&ds, out, err);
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
	ds.gzip |= gzip;
	return vox_dataset_write(&ds, v, err);
}
