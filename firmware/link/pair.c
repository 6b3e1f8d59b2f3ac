#include "pair.h"

#include <errno.h>
#include <sys/socket.h>
#include <unistd.h>

#include "fdio.h"

static long pair_read(struct vox_link *l, void *buf, size_t len, int timeout_ms)
{
	return vox_fd_read(vox_link_fd(l), buf, len, timeout_ms, true);
}

static int pair_write(struct vox_link *l, const void *buf, size_t len, int timeout_ms)
{
	return vox_fd_write(vox_link_fd(l), buf, len, timeout_ms, true);
}

static void pair_close(struct vox_link *l)
{
	close(vox_link_fd(l));
}

const struct vox_link_ops vox_pair_ops = {
	.name = "pair",
	.stuffed = false,
	.read = pair_read,
	.write = pair_write,
	.close = pair_close,
};

int vox_pair_new(const struct vox_link_opts *a, const struct vox_link_opts *b,
		 struct vox_link *ends[2])
{
	int fd[2];

	ends[0] = ends[1] = NULL;
	if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fd) < 0)
		return -errno;
	ends[0] = vox_link_new(&vox_pair_ops, fd[0], NULL, a);
	if (!ends[0]) {
		int e = errno;
		close(fd[1]);
		return -e;
	}
	ends[1] = vox_link_new(&vox_pair_ops, fd[1], NULL, b);
	if (!ends[1]) {
		int e = errno;
		vox_link_free(ends[0]);
		ends[0] = NULL;
		return -e;
	}
	return 0;
}
