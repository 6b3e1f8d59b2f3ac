#include "pair.h"

#include <errno.h>
#include <sys/socket.h>
#include <unistd.h>


const struct vox_link_ops vox_pair_ops = {
	.name = "pair",
	.stuffed = false,
	.read = vox_link_sock_read,
	.write = vox_link_sock_write,
	.close = vox_link_fd_close,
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
