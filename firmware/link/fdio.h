/*
 * fdio.h - reading and writing a non-blocking descriptor against a
 * deadline: the loops every transport shares.
 *
 * EINTR and EAGAIN are retried until the deadline; short reads return what
 * arrived, short writes continue.  A peer that has gone (EOF, ECONNRESET,
 * EPIPE, POLLHUP/POLLERR on a write) gives -ECONNRESET; sockets are written
 * with MSG_NOSIGNAL, so no call raises SIGPIPE.
 *
 * Reentrant.
 */
#ifndef VOX_FDIO_H
#define VOX_FDIO_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* Milliseconds on the monotonic clock. */
int64_t vox_now_ms(void);

/* Milliseconds left until @deadline_ms (>= 0). */
int vox_left_ms(int64_t deadline_ms);

/* Make @fd non-blocking.  Returns 0 or -errno. */
int vox_fd_nonblock(int fd);

/*
 * Read up to @len bytes from @fd within @timeout_ms (0: only what is
 * there; < 0: wait for ever).  Returns the count (> 0), -ETIMEDOUT,
 * -ECONNRESET or another -errno.
 */
long vox_fd_read(int fd, void *buf, size_t len, int timeout_ms, bool sock);

/*
 * Write all @len bytes within @timeout_ms.  Returns 0, -ETIMEDOUT (some
 * bytes may have been written), -ECONNRESET or another -errno.
 */
int vox_fd_write(int fd, const void *buf, size_t len, int timeout_ms, bool sock);

#endif
