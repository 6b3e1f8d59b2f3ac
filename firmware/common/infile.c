/*
 * infile.c - read a small file whole.
 *
 * The buffer is one byte larger than the file claims to be (its size, or
 * the limit for a pipe), so a file that grows while it is read, or a pipe
 * that says too much, is seen without reading all of it; the same spare
 * byte carries the NUL.
 */
#include "infile.h"

#include <fcntl.h>
#include <stdint.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "alloc.h"

/* Read until @cap bytes or end of file; *@n says how many came. */
static int infile_fill(int fd, const char *path, char *buf, size_t cap, size_t *n,
		       struct vox_err *err)
{
	*n = 0;
	while (*n < cap) {
		ssize_t r = read(fd, buf + *n, cap - *n);

		if (r == 0)
			break;
		if (r < 0 && errno == EINTR)
			continue;
		if (r < 0) {
			int e = errno;

			return vox_err_set(err, -e, "%s: cannot read: %s", path, strerror(e));
		}
		*n += (size_t)r;
	}
	return 0;
}

int vox_infile_read(const char *path, size_t max, char **data, size_t *len,
		    struct vox_err *err)
{
	struct stat st;
	size_t cap, n;
	char *buf;
	int fd, rc, e;

	fd = open(path, O_RDONLY | O_CLOEXEC);
	if (fd < 0) {
		e = errno;
		return vox_err_set(err, -e, "%s: cannot open: %s", path, strerror(e));
	}
	if (fstat(fd, &st) < 0) {
		e = errno;
		rc = vox_err_set(err, -e, "%s: cannot stat: %s", path, strerror(e));
		goto err_close;
	}
	if (S_ISDIR(st.st_mode)) {
		rc = vox_err_set(err, -EISDIR, "%s: is a directory", path);
		goto err_close;
	}
	if (S_ISREG(st.st_mode) && (uint64_t)st.st_size > max) {
		*len = (size_t)st.st_size;
		rc = vox_err_set(err, -EFBIG, "%s: %lld bytes, more than %zu", path,
				 (long long)st.st_size, max);
		goto err_close;
	}
	cap = (S_ISREG(st.st_mode) ? (size_t)st.st_size : max) + 1;
	buf = vox_malloc(cap);
	if (!buf) {
		rc = vox_err_set(err, -ENOMEM, "%s: out of memory", path);
		goto err_close;
	}
	rc = infile_fill(fd, path, buf, cap, &n, err);
	if (rc)
		goto err_free;
	if (n == cap && !S_ISREG(st.st_mode)) {
		*len = 0;
		rc = vox_err_set(err, -EFBIG, "%s: more than %zu bytes", path, max);
		goto err_free;
	}
	if (n == cap) {
		rc = vox_err_set(err, -EAGAIN, "%s: changed while being read", path);
		goto err_free;
	}
	close(fd);
	buf[n] = '\0';
	*data = buf;
	*len = n;
	return 0;

err_free:
	vox_free(buf);
err_close:
	close(fd);
	return rc;
}
