/*
 * hop.c - cluster-file hops made into links (hop.h).
 */
#include "hop.h"

#include <fcntl.h>
#include <pty.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "auth.h"
#include "pair.h"
#include "tcp.h"
#include "uart.h"

#define HOP_PORT_TRIES 64

bool vox_hop_is_launchers(const struct vox_cluster_hop *hop)
{
	return hop->kind == VOX_HOP_PAIR || (hop->kind == VOX_HOP_UART && !hop->device[0]);
}

int vox_hop_fds(const struct vox_cluster_hop *hop, int fd[2], struct vox_err *err)
{
	struct vox_uart_cfg u = { .baud = hop->baud, .rtscts = false };
	int rc;

	fd[0] = fd[1] = -1;
	if (!vox_hop_is_launchers(hop))
		return vox_err_set(err, -EINVAL, "a %s hop with named ends has no launcher's descriptors",
				   hop->kind == VOX_HOP_TCP ? "tcp" : "uart");
	if (hop->kind == VOX_HOP_PAIR) {
		if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, fd) < 0) {
			fd[0] = fd[1] = -1;
			return vox_err_set(err, -errno, "socketpair: %s", strerror(errno));
		}
		return 0;
	}
	if (openpty(&fd[0], &fd[1], NULL, NULL, NULL) < 0) {
		fd[0] = fd[1] = -1;
		return vox_err_set(err, -errno, "openpty: %s", strerror(errno));
	}
	fcntl(fd[0], F_SETFD, FD_CLOEXEC);
	fcntl(fd[1], F_SETFD, FD_CLOEXEC);
	rc = vox_uart_configure(fd[0], &u, err);
	rc = rc ? rc : vox_uart_configure(fd[1], &u, err);
	if (rc) {
		close(fd[0]);
		close(fd[1]);
		fd[0] = fd[1] = -1;
	}
	return rc;
}

int vox_hop_listen(const struct vox_cluster_hop *hop, int first, const int *core, int n,
		   int *lfd, uint16_t *port, struct vox_err *err)
{
	const bool chosen = hop->port == 0;

	if (hop->kind != VOX_HOP_TCP)
		return vox_err_set(err, -EINVAL, "only a tcp hop listens");
	for (int attempt = 0; attempt < HOP_PORT_TRIES; attempt++) {
		long base = hop->port;
		int k, rc = 0;

		for (k = 0; k < n; k++) {
			long want = chosen && k == 0 ? 0 : base + core[k];

			if (want > 65535) {
				rc = chosen ? -EADDRINUSE
					    : vox_err_set(err, -EINVAL, "node %d: port %ld is out of range",
							  first + core[k] + 1, want);
				break;
			}
			rc = vox_tcp_listen(hop->host, (uint16_t)want, &port[k], err);
			if (rc < 0)
				break;
			lfd[k] = rc;
			if (chosen && k == 0)
				base = (long)port[0] - core[0];
			rc = 0;
		}
		if (k == n)
			return 0;
		for (int j = 0; j < k; j++) {
			close(lfd[j]);
			lfd[j] = -1;
		}
		/* with a kernel-chosen base, a taken neighbour means: try another base */
		if (!chosen || rc != -EADDRINUSE)
			return rc;
	}
	return vox_err_set(err, -EADDRINUSE, "no free run of %d ports for the cores", n);
}

/*
 * A UART hop compresses what it sends (zlib level 1, kept only where it
 * saves an eighth; the peer must announce zlib): on real renders it
 * halves an image band, which a 3 Mbaud line needs ~4 ms per kB to carry,
 * for well under a millisecond of CPU (docs/bench.md, "Compression").
 */
static struct vox_link_opts hop_uart_opts(const struct vox_link_opts *o)
{
	struct vox_link_opts u = *o;

	u.compress = true;
	return u;
}

/* @fd, a launcher's descriptor of @hop, as a link (owning it). */
static struct vox_link *hop_fd_link(const struct vox_cluster_hop *hop, int fd,
				    const struct vox_link_opts *o, struct vox_err *err)
{
	struct vox_link *l;

	if (fd < 0) {
		if (hop->kind == VOX_HOP_PAIR)
			vox_err_set(err, -EINVAL, "link pair: the other end runs in this process, "
				    "and no descriptor was given for it (use tcp or uart)");
		else
			vox_err_set(err, -EINVAL,
				    "uart device '-' is the launcher's: no descriptor given for it");
		errno = EINVAL;
		return NULL;
	}
	struct vox_link_opts u = hop_uart_opts(o);

	l = hop->kind == VOX_HOP_PAIR ? vox_link_new(&vox_pair_ops, fd, NULL, o)
				      : vox_uart_link(fd, &u);
	if (!l)
		vox_err_set(err, -errno, "cannot make a %s link: %s",
			    hop->kind == VOX_HOP_PAIR ? "pair" : "uart", strerror(errno));
	return l;
}

struct vox_link *vox_hop_down(const struct vox_cluster_hop *hop, int fd,
			      const struct vox_link_opts *o, struct vox_err *err)
{
	struct vox_uart_cfg u = { .baud = hop->baud, .rtscts = hop->rtscts };

	if (hop->kind == VOX_HOP_TCP) {
		if (fd >= 0)
			close(fd);
		vox_err_set(err, -EINVAL, "a tcp hop's downstream end listens and accepts");
		errno = EINVAL;
		return NULL;
	}
	if (hop->kind == VOX_HOP_UART && hop->device[0]) {
		if (fd >= 0)
			close(fd);
		struct vox_link_opts uo = hop_uart_opts(o);

		return vox_uart_open(hop->device, &u, &uo, err);
	}
	return hop_fd_link(hop, fd, o, err);
}

static struct vox_link *hop_connect(const struct vox_cluster_hop *hop, int core, int fd,
				    const struct vox_link_opts *o, int timeout_ms,
				    struct vox_err *err)
{
	struct vox_uart_cfg u = { .baud = hop->baud, .rtscts = hop->rtscts };

	if (hop->kind == VOX_HOP_TCP) {
		int total = timeout_ms > 0 ? timeout_ms : 10000;
		/* enough attempts to cover @total at the capped back-off */
		struct vox_tcp_retry retry = { .attempts = (unsigned)(total / 1000 + 6), .base_ms = 50,
					       .max_ms = 1000 };

		if (fd >= 0)
			close(fd);
		if (hop->port == 0 || (long)hop->port + core > 65535) {
			vox_err_set(err, -EINVAL, "no port for core %d", core);
			errno = EINVAL;
			return NULL;
		}
		return vox_tcp_connect(hop->host, (uint16_t)(hop->port + core), o, &retry,
				       total < 2000 ? total : 2000, err);
	}
	if (hop->kind == VOX_HOP_UART && hop->peer[0]) {
		if (fd >= 0)
			close(fd);
		struct vox_link_opts uo = hop_uart_opts(o);

		return vox_uart_open(hop->peer, &u, &uo, err);
	}
	return hop_fd_link(hop, fd, o, err);
}

struct vox_link *vox_hop_up(const struct vox_cluster_hop *hop, int core, int fd,
			    const struct vox_link_opts *o, int timeout_ms, struct vox_err *err)
{
	struct vox_link *l = hop_connect(hop, core, fd, o, timeout_ms, err);
	struct vox_err e = { 0 };
	int rc;

	if (!l || !o || !o->key || hop->kind == VOX_HOP_PAIR)
		return l;
	/* the peer answers at once: it waits in accept or on its line (board.c) */
	rc = vox_auth_handshake(l, o->key, VOX_AUTH_UP, o->timeout_ms > 0 ? o->timeout_ms : 5000,
				&e);
	if (rc) {
		vox_link_free(l);
		vox_err_set(err, rc, "%s", e.msg);
		errno = -rc;
		return NULL;
	}
	return l;
}
