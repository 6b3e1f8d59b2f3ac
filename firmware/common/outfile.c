#include "outfile.h"

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "alloc.h"

int vox_outfile_open(struct vox_outfile *f, const char *path, struct vox_err *err)
{
	static const char suffix[] = ".tmp.XXXXXX";
	size_t len = strlen(path) + sizeof(suffix);
	int e;

	f->path = path;
	f->fd = -1;
	f->tmp = vox_malloc(len);
	if (!f->tmp)
		return vox_err_set(err, -ENOMEM, "%s: out of memory", path);
	snprintf(f->tmp, len, "%s%s", path, suffix);
	f->fd = mkostemp(f->tmp, O_CLOEXEC);
	if (f->fd < 0) {
		e = errno;
		vox_free(f->tmp);
		f->tmp = NULL;
		return vox_err_set(err, -e, "%s: cannot create a temporary file: %s", path,
				   strerror(e));
	}
	/* mkstemp makes the file 0600; give it the mode of an ordinary output. */
	if (fchmod(f->fd, 0644) < 0) {
		e = errno;
		vox_outfile_abort(f);
		return vox_err_set(err, -e, "%s: chmod: %s", path, strerror(e));
	}
	return 0;
}

int vox_outfile_write(struct vox_outfile *f, const void *buf, size_t len, struct vox_err *err)
{
	const char *p = buf;

	while (len > 0) {
		ssize_t n = write(f->fd, p, len);

		if (n < 0) {
			if (errno == EINTR)
				continue;
			return vox_err_set(err, -errno, "%s: write failed: %s", f->path,
					   strerror(errno));
		}
		if (n == 0)
			return vox_err_set(err, -EIO, "%s: write wrote nothing", f->path);
		p += n;
		len -= (size_t)n;
	}
	return 0;
}

/*
 * Make the rename itself durable.  Best effort: the new file is in place
 * already, and some file systems refuse fsync on a directory.
 */
static void outfile_sync_dir(const char *path)
{
	const char *slash = strrchr(path, '/');
	char dir[4096];
	int fd;

	if (!slash)
		snprintf(dir, sizeof(dir), ".");
	else if (slash == path)
		snprintf(dir, sizeof(dir), "/");
	else
		snprintf(dir, sizeof(dir), "%.*s", (int)(slash - path), path);
	fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	if (fd < 0)
		return;
	fsync(fd);
	close(fd);
}

int vox_outfile_commit(struct vox_outfile *f, struct vox_err *err)
{
	int e, ret = 0;

	if (fsync(f->fd) < 0) {
		e = errno;
		ret = vox_err_set(err, -e, "%s: fsync: %s", f->path, strerror(e));
		goto err_abort;
	}
	e = close(f->fd) < 0 ? errno : 0;
	f->fd = -1;
	if (e) {
		ret = vox_err_set(err, -e, "%s: close: %s", f->path, strerror(e));
		goto err_abort;
	}
	if (rename(f->tmp, f->path) < 0) {
		e = errno;
		ret = vox_err_set(err, -e, "%s: cannot replace it with %s: %s", f->path, f->tmp,
				  strerror(e));
		goto err_abort;
	}
	outfile_sync_dir(f->path);
	vox_free(f->tmp);
	f->tmp = NULL;
	return 0;

err_abort:
	vox_outfile_abort(f);
	return ret;
}

void vox_outfile_abort(struct vox_outfile *f)
{
	if (f->fd >= 0)
		close(f->fd);
	f->fd = -1;
	if (f->tmp) {
		unlink(f->tmp);
		vox_free(f->tmp);
		f->tmp = NULL;
	}
}
