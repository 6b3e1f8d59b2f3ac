/*
 * slices.c - a folder of numbered slice images as one volume (slices.h).
 *
 * The names are gathered first (one allocation each, freed at the end), put
 * in natural order, and the first slice read tells the size and type the
 * whole grid must have; it is checked against the limits before the grid is
 * allocated, and every later slice must match it.
 */
#include "slices.h"

#include <dirent.h>
#include <glob.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include "alloc.h"
#include "pgm.h"
#include "png.h"
#include "tiff.h"

struct sl_list {
	char **name;
	size_t n, cap;
};

int vox_slices_natcmp(const char *a, const char *b)
{
	while (*a && *b) {
		if (*a >= '0' && *a <= '9' && *b >= '0' && *b <= '9') {
			const char *ea = a, *eb = b;

			while (*a == '0')
				a++;
			while (*b == '0')
				b++;
			for (ea = a; *ea >= '0' && *ea <= '9'; ea++)
				;
			for (eb = b; *eb >= '0' && *eb <= '9'; eb++)
				;
			if (ea - a != eb - b)
				return ea - a < eb - b ? -1 : 1;
			for (; a < ea; a++, b++)
				if (*a != *b)
					return *a < *b ? -1 : 1;
			continue;
		}
		if (*a != *b)
			return (unsigned char)*a < (unsigned char)*b ? -1 : 1;
		a++;
		b++;
	}
	return *a ? 1 : *b ? -1 : 0;
}

static int sl_cmp(const void *a, const void *b)
{
	return vox_slices_natcmp(*(char *const *)a, *(char *const *)b);
}

static bool sl_is_image(const char *name)
{
	static const char *const ext[] = { ".png", ".pgm", ".tif", ".tiff" };
	size_t n = strlen(name);

	for (size_t i = 0; i < sizeof(ext) / sizeof(ext[0]); i++)
		if (n > strlen(ext[i]) && strcasecmp(name + n - strlen(ext[i]), ext[i]) == 0)
			return true;
	return false;
}

static int sl_add(struct sl_list *l, const char *dir, const char *name, struct vox_err *err)
{
	size_t len = (dir ? strlen(dir) + 1 : 0) + strlen(name) + 1;
	char *s;

	if (l->n >= VOX_DIM_MAX)
		return vox_err_set(err, -EINVAL, "%s: more than %u slices", dir ? dir : name,
				   VOX_DIM_MAX);
	if (l->n == l->cap) {
		size_t cap = l->cap ? l->cap * 2 : 64;
		char **p = vox_realloc(l->name, cap * sizeof(*p));

		if (!p)
			return vox_err_set(err, -ENOMEM, "slices: out of memory");
		l->name = p;
		l->cap = cap;
	}
	s = vox_malloc(len);
	if (!s)
		return vox_err_set(err, -ENOMEM, "slices: out of memory");
	snprintf(s, len, "%s%s%s", dir ? dir : "", dir ? "/" : "", name);
	l->name[l->n++] = s;
	return 0;
}

static void sl_free(struct sl_list *l)
{
	for (size_t i = 0; i < l->n; i++)
		vox_free(l->name[i]);
	vox_free(l->name);
}

/* The slice files of @where: a folder's images, or a pattern's matches. */
static int sl_list(const char *where, struct sl_list *l, struct vox_err *err)
{
	struct stat st;
	int rc = 0;

	if (stat(where, &st) == 0 && S_ISDIR(st.st_mode)) {
		DIR *d = opendir(where);
		struct dirent *e;

		if (!d) {
			int en = errno;

			return vox_err_set(err, -en, "%s: cannot open: %s", where, strerror(en));
		}
		while (rc == 0 && (e = readdir(d)))
			if (e->d_name[0] != '.' && sl_is_image(e->d_name))
				rc = sl_add(l, where, e->d_name, err);
		closedir(d);
	} else {
		glob_t gl;

		if (glob(where, 0, NULL, &gl) == 0)
			for (size_t i = 0; rc == 0 && i < gl.gl_pathc; i++)
				rc = sl_add(l, NULL, gl.gl_pathv[i], err);
		globfree(&gl);
	}
	if (rc == 0 && l->n == 0)
		rc = vox_err_set(err, -ENOENT, "slices:%s: no slice images found (.png, .pgm, "
				 ".tif, .tiff)", where);
	if (rc == 0)
		qsort(l->name, l->n, sizeof(*l->name), sl_cmp);
	return rc;
}

/* One slice into @s (a W x H x 1 grid). */
static int sl_read_one(const char *path, struct vox_grid *s, struct vox_err *err)
{
	size_t n = strlen(path);
	uint8_t *pix;
	uint32_t w, h;
	unsigned ch;
	int rc;

	vox_grid_init(s);
	if (n > 4 && strcasecmp(path + n - 4, ".pgm") == 0)
		return vox_pgm_read(path, s, err);
	if (n > 4 && strcasecmp(path + n - 4, ".png") == 0) {
		rc = vox_png_read(path, &pix, &w, &h, &ch, err);
		if (rc)
			return rc;
		if (ch != 1) {
			vox_free(pix);
			return vox_err_set(err, -EINVAL, "%s: an RGB PNG; slices must be grey", path);
		}
		s->dim[0] = w;
		s->dim[1] = h;
		s->dim[2] = 1;
		s->data = pix;
		return 0;
	}
	rc = vox_tiff_read(path, s, err);
	if (rc == 0 && s->dim[2] != 1) {
		vox_grid_release(s);
		return vox_err_set(err, -EINVAL, "%s: a TIFF of several pages; slices are single "
				   "pages", path);
	}
	return rc;
}

int vox_slices_read(const char *where, struct vox_grid *g, struct vox_err *err)
{
	struct sl_list l = { 0 };
	struct vox_grid s, out;
	size_t plane = 0;
	int rc = sl_list(where, &l, err);

	vox_grid_init(&out);
	for (size_t i = 0; rc == 0 && i < l.n; i++) {
		rc = sl_read_one(l.name[i], &s, err);
		if (rc)
			break;
		if (i == 0) {
			out = s;
			out.data = NULL;
			plane = vox_grid_count(&s) * vox_sample_size(s.type);
			rc = vox_grid_alloc(&out, s.dim[0], s.dim[1], l.n, s.type, where, err);
		} else if (s.dim[0] != out.dim[0] || s.dim[1] != out.dim[1] || s.type != out.type) {
			rc = vox_err_set(err, -EINVAL, "%s: %ux%u %s, the first slice %s is %ux%u %s",
					 l.name[i], s.dim[0], s.dim[1], vox_sample_name(s.type),
					 l.name[0], out.dim[0], out.dim[1], vox_sample_name(out.type));
		}
		if (rc == 0)
			memcpy((uint8_t *)out.data + i * plane, s.data, plane);
		vox_grid_release(&s);
	}
	sl_free(&l);
	if (rc) {
		vox_grid_release(&out);
		return rc;
	}
	out.have_spacing[2] = false;
	out.spacing[2] = 1.0;
	snprintf(out.format, sizeof(out.format), "slices");
	*g = out;
	return 0;
}
