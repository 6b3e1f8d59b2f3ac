/*
 * sink.c - a writer's destination: an outfile, or standard output (sink.h).
 */
#include "sink.h"

#include <string.h>
#include <unistd.h>

bool vox_sink_is_stdout(const char *path)
{
	return path && strcmp(path, "-") == 0;
}

int vox_sink_open(struct vox_sink *s, const char *path, struct vox_err *err)
{
	memset(s, 0, sizeof(*s));
	s->path = path;
	s->to_stdout = vox_sink_is_stdout(path);
	s->f.fd = -1;
	return s->to_stdout ? 0 : vox_outfile_open(&s->f, path, err);
}

int vox_sink_write(struct vox_sink *s, const void *buf, size_t len, struct vox_err *err)
{
	const unsigned char *p = buf;

	if (!s->to_stdout)
		return vox_outfile_write(&s->f, buf, len, err);
	while (len > 0) {
		ssize_t w = write(STDOUT_FILENO, p, len < (1u << 30) ? len : (1u << 30));

		if (w < 0 && errno == EINTR)
			continue;
		if (w < 0) {
			int e = errno;

			return vox_err_set(err, -e, "standard output: write: %s", strerror(e));
		}
		p += w;
		len -= (size_t)w;
	}
	return 0;
}

int vox_sink_commit(struct vox_sink *s, struct vox_err *err)
{
	return s->to_stdout ? 0 : vox_outfile_commit(&s->f, err);
}

void vox_sink_abort(struct vox_sink *s)
{
	if (!s->to_stdout)
		vox_outfile_abort(&s->f);
}
