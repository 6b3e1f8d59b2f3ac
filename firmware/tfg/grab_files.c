/*
 * grab_files.c - the file grab source (grab.h): the 8-bit slices of a
 * folder (slices.h), one per frame in natural order, then again from the
 * first.  Read once, at open: a frame is a copy.
 */
#include "grab.h"

#include <errno.h>
#include <string.h>

#include "common/alloc.h"
#include "common/grid.h"
#include "common/slices.h"

struct files {
	struct vox_grid g;
	uint32_t next;
};

static int files_start(void *priv, struct vox_err *err)
{
	(void)priv;
	(void)err;
	return 0;
}

static int files_frame(void *priv, uint8_t *out, struct vox_err *err)
{
	struct files *f = priv;
	size_t px = (size_t)f->g.dim[0] * f->g.dim[1];

	(void)err;
	memcpy(out, (const uint8_t *)f->g.data + px * f->next, px);
	f->next = (f->next + 1) % f->g.dim[2];
	return 0;
}

static void files_stop(void *priv)
{
	(void)priv;
}

static void files_close(void *priv)
{
	struct files *f = priv;

	if (f)
		vox_grid_release(&f->g);
	vox_free(f);
}

static const struct vox_grab_ops files_ops = {
	.name = "files", .start = files_start, .frame = files_frame, .stop = files_stop,
	.close = files_close,
};

struct vox_grab *vox_grab_files_open(const char *dir, struct vox_err *err)
{
	struct files *f = vox_calloc(1, sizeof(*f));
	int rc;

	if (!f) {
		vox_err_set(err, -ENOMEM, "files: no memory");
		errno = ENOMEM;
		return NULL;
	}
	if (!dir[0]) {
		rc = vox_err_set(err, -EINVAL, "files: give the folder, files:DIR");
		goto err_free;
	}
	rc = vox_slices_read(dir, &f->g, err);
	if (rc)
		goto err_free;
	if (f->g.type != VOX_SAMPLE_U8) {
		rc = vox_err_set(err, -EINVAL, "files:%s: %s slices, the grabber takes 8-bit grey",
				 dir, vox_sample_name(f->g.type));
		goto err_free;
	}
	return vox_grab_new(&files_ops, f, f->g.dim[0], f->g.dim[1], err);

err_free:
	files_close(f);
	errno = -rc;
	return NULL;
}
