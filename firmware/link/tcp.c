#include "tcp.h"

#include <errno.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdio.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "fdio.h"

#define KEEP_IDLE_S  5
#define KEEP_INTVL_S 2
#define KEEP_CNT     3

const struct vox_link_ops vox_tcp_ops = {
	.name = "tcp",
	.stuffed = false,
	.read = vox_link_sock_read,
	.write = vox_link_sock_write,
	.close = vox_link_fd_close,
};

static int tcp_tune(int fd, int timeout_ms)
{
	int one = 1, idle = KEEP_IDLE_S, intvl = KEEP_INTVL_S, cnt = KEEP_CNT;
	unsigned ut = timeout_ms > 0 ? (unsigned)timeout_ms : 5000;

	if (setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one)) ||
	    setsockopt(fd, IPPROTO_TCP, TCP_USER_TIMEOUT, &ut, sizeof(ut)) ||
	    setsockopt(fd, SOL_SOCKET, SO_KEEPALIVE, &one, sizeof(one)) ||
	    setsockopt(fd, IPPROTO_TCP, TCP_KEEPIDLE, &idle, sizeof(idle)) ||
	    setsockopt(fd, IPPROTO_TCP, TCP_KEEPINTVL, &intvl, sizeof(intvl)) ||
	    setsockopt(fd, IPPROTO_TCP, TCP_KEEPCNT, &cnt, sizeof(cnt)))
		return -errno;
	return 0;
}

static int tcp_resolve(const char *host, uint16_t port, bool passive, struct addrinfo **res,
		       struct vox_err *err)
{
	struct addrinfo hints = { .ai_family = AF_UNSPEC, .ai_socktype = SOCK_STREAM,
				  .ai_flags = passive ? AI_PASSIVE : 0 };
	char ps[8];
	int g;

	snprintf(ps, sizeof(ps), "%u", port);
	g = getaddrinfo(host, ps, &hints, res);
	if (g)
		return vox_err_set(err, -EHOSTUNREACH, "%s:%u: %s", host ? host : "*", port,
				   gai_strerror(g));
	return 0;
}

int vox_tcp_listen(const char *host, uint16_t port, uint16_t *bound, struct vox_err *err)
{
	struct addrinfo *res, *ai;
	int fd = -1, rc, e = EADDRNOTAVAIL;

	rc = tcp_resolve(host, port, true, &res, err);
	if (rc)
		return rc;
	for (ai = res; ai; ai = ai->ai_next) {
		int one = 1;
		fd = socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC, ai->ai_protocol);
		if (fd < 0) {
			e = errno;
			continue;
		}
		setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
		if (bind(fd, ai->ai_addr, ai->ai_addrlen) == 0 && listen(fd, 16) == 0)
			break;
		e = errno;
		close(fd);
		fd = -1;
	}
	freeaddrinfo(res);
	if (fd < 0)
		return vox_err_set(err, -e, "listen %s:%u: %s", host ? host : "*", port, strerror(e));
	if (bound) {
		struct sockaddr_storage ss;
		socklen_t sl = sizeof(ss);
		getsockname(fd, (struct sockaddr *)&ss, &sl);
		*bound = ntohs(ss.ss_family == AF_INET6 ? ((struct sockaddr_in6 *)&ss)->sin6_port
							: ((struct sockaddr_in *)&ss)->sin_port);
	}
	return fd;
}

struct vox_link *vox_tcp_accept(int lfd, const struct vox_link_opts *opts, int timeout_ms,
				struct vox_err *err)
{
	int64_t deadline = vox_now_ms() + timeout_ms;
	int fd, rc;

	for (;;) {
		struct pollfd p = { .fd = lfd, .events = POLLIN };
		int n = poll(&p, 1, timeout_ms < 0 ? -1 : vox_left_ms(deadline));
		if (n < 0 && errno == EINTR)
			continue;
		if (n < 0) {
			rc = vox_err_set(err, -errno, "accept: %s", strerror(errno));
			goto err_out;
		}
		if (n == 0) {
			rc = vox_err_set(err, -ETIMEDOUT, "accept: nobody connected");
			goto err_out;
		}
		fd = accept4(lfd, NULL, NULL, SOCK_CLOEXEC);
		if (fd >= 0)
			break;
		if (errno != EINTR && errno != EAGAIN && errno != ECONNABORTED) {
			rc = vox_err_set(err, -errno, "accept: %s", strerror(errno));
			goto err_out;
		}
	}
	rc = tcp_tune(fd, opts ? opts->timeout_ms : 0);
	if (rc) {
		close(fd);
		vox_err_set(err, rc, "accept: socket options: %s", strerror(-rc));
		goto err_out;
	}
	struct vox_link *l = vox_link_new(&vox_tcp_ops, fd, NULL, opts);
	if (!l)
		vox_err_set(err, -errno, "accept: %s", strerror(errno));
	return l;

err_out:
	errno = -rc;
	return NULL;
}

int vox_tcp_backoff_ms(const struct vox_tcp_retry *retry, unsigned attempt, uint32_t *seed)
{
	int64_t d = retry->base_ms > 0 ? retry->base_ms : 1;

	for (unsigned i = 0; i < attempt && d < retry->max_ms; i++)
		d *= 2;
	if (retry->max_ms > 0 && d > retry->max_ms)
		d = retry->max_ms;
	/* xorshift32: enough to spread nodes apart, no global state */
	uint32_t x = *seed ? *seed : 0x9e3779b9u;
	x ^= x << 13;
	x ^= x >> 17;
	x ^= x << 5;
	*seed = x;
	return (int)(d / 2 + x % (uint32_t)(d - d / 2 + 1));
}

/* One attempt: 0 with *@fdp connected, or -errno. */
static int tcp_try(const struct addrinfo *ai, int timeout_ms, int *fdp)
{
	int fd = socket(ai->ai_family, ai->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK,
			ai->ai_protocol);
	int64_t deadline = vox_now_ms() + timeout_ms;
	int e = 0;
	socklen_t el = sizeof(e);

	if (fd < 0)
		return -errno;
	if (connect(fd, ai->ai_addr, ai->ai_addrlen) < 0) {
		if (errno != EINPROGRESS) {
			e = errno;
			goto err_close;
		}
		for (;;) {
			struct pollfd p = { .fd = fd, .events = POLLOUT };
			int n = poll(&p, 1, vox_left_ms(deadline));
			if (n < 0 && errno == EINTR)
				continue;
			if (n <= 0) {
				e = n == 0 ? ETIMEDOUT : errno;
				goto err_close;
			}
			break;
		}
		if (getsockopt(fd, SOL_SOCKET, SO_ERROR, &e, &el) < 0)
			e = errno;
		if (e)
			goto err_close;
	}
	*fdp = fd;
	return 0;

err_close:
	close(fd);
	return -e;
}

struct vox_link *vox_tcp_connect(const char *host, uint16_t port, const struct vox_link_opts *opts,
				 const struct vox_tcp_retry *retry, int timeout_ms,
				 struct vox_err *err)
{
	struct vox_tcp_retry once = { .attempts = 1 };
	struct addrinfo *res;
	unsigned attempts;
	uint32_t seed;
	int fd = -1, rc;

	if (!retry)
		retry = &once;
	attempts = retry->attempts ? retry->attempts : 1;
	seed = retry->seed ? retry->seed : (uint32_t)vox_now_ms() ^ (uint32_t)getpid() << 16;
	rc = tcp_resolve(host, port, false, &res, err);
	if (rc) {
		errno = -rc;
		return NULL;
	}
	for (unsigned a = 0; a < attempts; a++) {
		if (a) {
			struct timespec ts;
			int ms = vox_tcp_backoff_ms(retry, a - 1, &seed);
			ts.tv_sec = ms / 1000;
			ts.tv_nsec = (long)(ms % 1000) * 1000000;
			while (nanosleep(&ts, &ts) < 0 && errno == EINTR)
				;
		}
		for (struct addrinfo *ai = res; ai; ai = ai->ai_next) {
			rc = tcp_try(ai, timeout_ms, &fd);
			if (!rc)
				break;
		}
		if (!rc)
			break;
	}
	freeaddrinfo(res);
	if (rc) {
		vox_err_set(err, rc, "connect %s:%u: %s", host, port, strerror(-rc));
		errno = -rc;
		return NULL;
	}
	rc = tcp_tune(fd, opts ? opts->timeout_ms : 0);
	if (rc) {
		close(fd);
		vox_err_set(err, rc, "connect %s:%u: socket options: %s", host, port, strerror(-rc));
		errno = -rc;
		return NULL;
	}
	struct vox_link *l = vox_link_new(&vox_tcp_ops, fd, NULL, opts);
	if (!l)
		vox_err_set(err, -errno, "connect %s:%u: %s", host, port, strerror(errno));
	return l;
}
