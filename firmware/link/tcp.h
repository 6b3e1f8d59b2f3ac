/*
 * tcp.h - the TCP transport (links between boards over Ethernet).
 *
 * Every connection gets TCP_NODELAY (a frame goes out at once),
 * TCP_USER_TIMEOUT (unacknowledged data fails the socket after the link's
 * timeout instead of the kernel's ~15 minutes) and keepalive probes (a
 * silent, vanished peer is noticed within about idle + 3 intervals).
 * Writes use MSG_NOSIGNAL.  Descriptors are close-on-exec.
 *
 * Constructors return NULL and set errno; with @err they also say why.
 */
#ifndef VOX_TCP_H
#define VOX_TCP_H

#include <stdint.h>

#include "common/error.h"
#include "link.h"

extern const struct vox_link_ops vox_tcp_ops;

/*
 * Listen on @host:@port (@host NULL: every address; @port 0: the kernel
 * picks one, stored in *@bound if non-NULL).  Returns the listening
 * descriptor (caller closes) or -errno.
 */
int vox_tcp_listen(const char *host, uint16_t port, uint16_t *bound, struct vox_err *err);

/* Accept one connection on @lfd within @timeout_ms (< 0: for ever). */
struct vox_link *vox_tcp_accept(int lfd, const struct vox_link_opts *opts, int timeout_ms,
				struct vox_err *err);

/* How vox_tcp_connect retries a refused or timed-out connection. */
struct vox_tcp_retry {
	unsigned attempts;   /* 0: 1 */
	int base_ms;         /* first back-off (doubled each time, capped at max_ms) */
	int max_ms;
	uint32_t seed;       /* jitter seed (0: from the clock) */
};

/*
 * Connect to @host:@port, each attempt within @timeout_ms, retrying per
 * @retry (NULL: once) with a jittered exponential back-off: each wait is
 * drawn uniformly from [d/2, d] so that nodes restarting together do not
 * retry in step.
 */
struct vox_link *vox_tcp_connect(const char *host, uint16_t port, const struct vox_link_opts *opts,
				 const struct vox_tcp_retry *retry, int timeout_ms,
				 struct vox_err *err);

/* The back-off before retry @attempt (0-based) with jitter state *@seed. */
int vox_tcp_backoff_ms(const struct vox_tcp_retry *retry, unsigned attempt, uint32_t *seed);

#endif
