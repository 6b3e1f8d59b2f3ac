/*
 * lut.c - built-in colour tables and the 768-byte LUT file.
 *
 * The file is read whole into a local buffer one byte larger than a LUT, so
 * a file that is too long is seen without reading all of it, and *out is
 * written only after the size has been checked.
 */
#include "lut.h"

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "alloc.h"
#include "lut_default.h"
#include "outfile.h"

_Static_assert(sizeof(struct vox_lut) == VOX_LUT_FILE_SIZE,
	       "struct vox_lut must be the 768-byte file image");

const struct vox_lut *vox_lut_builtin(unsigned n)
{
	return n < VOX_LUT_BUILTIN_COUNT ? &lut_default[n] : NULL;
}

bool vox_lut_is_grey(const struct vox_lut *lut)
{
	for (unsigned i = 0; i < 256; i++)
		if (lut->r[i] != i || lut->g[i] != i || lut->b[i] != i)
			return false;
	return true;
}

/* Read until @len bytes or end of file; returns the count or -errno. */
static ssize_t lut_read_full(int fd, uint8_t *buf, size_t len)
{
	size_t got = 0;

	while (got < len) {
		ssize_t n = read(fd, buf + got, len - got);

		if (n < 0) {
			if (errno == EINTR)
				continue;
			return -errno;
		}
		if (n == 0)
			break;
		got += (size_t)n;
	}
	return (ssize_t)got;
}

int vox_lut_load(const char *path, struct vox_lut *out, struct vox_err *err)
{
	uint8_t buf[VOX_LUT_FILE_SIZE + 1];
	struct stat st;
	ssize_t got;
	int fd, ret;

	fd = open(path, O_RDONLY | O_CLOEXEC);
	if (fd < 0)
		return vox_err_set(err, -errno, "%s: cannot open LUT file: %s", path,
				   strerror(errno));
	got = lut_read_full(fd, buf, sizeof(buf));
	if (got < 0) {
		ret = vox_err_set(err, (int)got, "%s: cannot read LUT file: %s", path,
				  strerror((int)-got));
		goto err_close_fd;
	}
	if ((size_t)got != VOX_LUT_FILE_SIZE) {
		if ((size_t)got < VOX_LUT_FILE_SIZE)
			ret = vox_err_set(err, -EPROTO,
					  "%s: LUT file is %zd bytes, expected %u (3x256)",
					  path, got, VOX_LUT_FILE_SIZE);
		else if (fstat(fd, &st) == 0 && S_ISREG(st.st_mode))
			ret = vox_err_set(err, -EPROTO,
					  "%s: LUT file is %lld bytes, expected %u (3x256)",
					  path, (long long)st.st_size, VOX_LUT_FILE_SIZE);
		else
			ret = vox_err_set(err, -EPROTO,
					  "%s: LUT file is more than %u bytes, expected %u (3x256)",
					  path, VOX_LUT_FILE_SIZE, VOX_LUT_FILE_SIZE);
		goto err_close_fd;
	}
	close(fd);
	memcpy(out->r, buf, 256);
	memcpy(out->g, buf + 256, 256);
	memcpy(out->b, buf + 512, 256);
	return 0;

err_close_fd:
	close(fd);
	return ret;
}

int vox_lut_save(const char *path, const struct vox_lut *lut, struct vox_err *err)
{
	uint8_t buf[VOX_LUT_FILE_SIZE];
	struct vox_outfile f;
	int ret;

	memcpy(buf, lut->r, 256);
	memcpy(buf + 256, lut->g, 256);
	memcpy(buf + 512, lut->b, 256);
	ret = vox_outfile_open(&f, path, err);
	if (ret)
		return ret;
	ret = vox_outfile_write(&f, buf, sizeof(buf), err);
	if (ret) {
		vox_outfile_abort(&f);
		return ret;
	}
	return vox_outfile_commit(&f, err);
}
