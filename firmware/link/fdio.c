#include "fdio.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

int64_t vox_now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000 + ts.tv_nsec / 1000000;
}

int vox_left_ms(int64_t deadline_ms)
{
	int64_t left = deadline_ms - vox_now_ms();

	if (left < 0)
		return 0;
	return left > 0x7fffffff ? 0x7fffffff : (int)left;
}

int vox_fd_nonblock(int fd)
{
	int fl = fcntl(fd, F_GETFL);

	if (fl < 0 || fcntl(fd, F_SETFL, fl | O_NONBLOCK) < 0)
		return -errno;
	return 0;
}

static int peer_gone(int e)
{
	return e == ECONNRESET || e == EPIPE || e == ENOTCONN || e == ECONNABORTED ||
	       e == EIO || e == EHOSTUNREACH || e == ENETUNREACH;
}

static int io_error(int e)
{
	if (peer_gone(e))
		return -ECONNRESET;
	return -e;
}

/* Wait for @events on @fd until @deadline (-1: none).  0 ready, -ETIMEDOUT, or -errno. */
static int fd_wait(int fd, short events, int64_t deadline, short *revents)
{
	for (;;) {
		struct pollfd p = { .fd = fd, .events = events };
		int t = deadline < 0 ? -1 : vox_left_ms(deadline);
		int n = poll(&p, 1, t);

		if (n < 0) {
			if (errno == EINTR)
				continue;
			return -errno;
		}
		if (n == 0)
			return -ETIMEDOUT;
		*revents = p.revents;
		return 0;
	}
}

long vox_fd_read(int fd, void *buf, size_t len, int timeout_ms, bool sock)
{
	int64_t deadline = timeout_ms < 0 ? -1 : vox_now_ms() + timeout_ms;

	for (;;) {
		ssize_t n = sock ? recv(fd, buf, len, MSG_DONTWAIT) : read(fd, buf, len);
		short rev;
		int rc;

		if (n > 0)
			return (long)n;
		if (n == 0)
			return -ECONNRESET;   /* orderly shutdown: the peer is gone */
		if (errno == EINTR)
			continue;
		if (errno != EAGAIN && errno != EWOULDBLOCK)
			return io_error(errno);
		rc = fd_wait(fd, POLLIN, deadline, &rev);
		if (rc)
			return rc;
		if ((rev & (POLLERR | POLLNVAL)) && !(rev & POLLIN)) {
			int e = 0;
			socklen_t l = sizeof(e);
			if (sock && getsockopt(fd, SOL_SOCKET, SO_ERROR, &e, &l) == 0 && e == ETIMEDOUT)
				return -ETIMEDOUT;
			return -ECONNRESET;
		}
		/* POLLIN or POLLHUP: the next read says which */
	}
}

int vox_fd_write(int fd, const void *buf, size_t len, int timeout_ms, bool sock)
{
	int64_t deadline = timeout_ms < 0 ? -1 : vox_now_ms() + timeout_ms;
	const uint8_t *p = buf;

	while (len) {
		ssize_t n = sock ? send(fd, p, len, MSG_NOSIGNAL | MSG_DONTWAIT) : write(fd, p, len);
		short rev;
		int rc;

		if (n > 0) {
			p += n;
			len -= (size_t)n;
			continue;
		}
		if (n < 0 && errno == EINTR)
			continue;
		if (n < 0 && errno == ETIMEDOUT)
			return -ETIMEDOUT;    /* TCP_USER_TIMEOUT expired */
		if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK)
			return io_error(errno);
		rc = fd_wait(fd, POLLOUT, deadline, &rev);
		if (rc)
			return rc;
		if (rev & (POLLERR | POLLHUP | POLLNVAL)) {
			int e = 0;
			socklen_t l = sizeof(e);
			if (sock && getsockopt(fd, SOL_SOCKET, SO_ERROR, &e, &l) == 0 && e == ETIMEDOUT)
				return -ETIMEDOUT;
			return -ECONNRESET;
		}
	}
	return 0;
}
