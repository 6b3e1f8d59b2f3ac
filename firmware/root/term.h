/*
 * term.h - the root's console: the controlling terminal or a serial
 * device (a Pi's /dev/ttyAMA0, a USB adapter), in raw mode for the menu.
 *
 * Raw mode: no echo, no line discipline, no signals from keys (Ctrl-C is
 * a byte for the menu), no output translation; on a serial device also
 * 8N1 at the chosen rate with the modem lines ignored (link/uart.h).  The
 * settings found at open are put back on every way out: vox_term_close,
 * exit() (an atexit handler), and the signals that end a process
 * (SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGABRT: restored, then the
 * signal's default action).  SIGTSTP restores and stops; SIGCONT sets raw
 * mode again.  That needs one piece of process state, a small table of
 * open consoles for the handlers, which are the only code that reads it
 * without the caller's pointer.
 *
 * Threading: one thread at a time per console; open and close are not
 * to be called from several threads at once.
 */
#ifndef VOX_TERM_H
#define VOX_TERM_H

#include <stddef.h>
#include <stdint.h>

#include "common/error.h"

struct vox_term;

/* At most this many consoles are open at once in one process. */
#define VOX_TERM_MAX 4

/*
 * Open @path (NULL: the controlling terminal, /dev/tty) in raw mode; @baud
 * 0 keeps the line's rate, else it must be a termios rate (115200 ...).
 * Returns NULL with a message: not a terminal, no such device, a rate
 * termios cannot set, too many consoles.
 */
struct vox_term *vox_term_open(const char *path, uint32_t baud, struct vox_err *err);

/*
 * The same over an already open terminal descriptor @fd (not owned: left
 * open by vox_term_close), e.g. one end of a pty in a test.
 */
struct vox_term *vox_term_adopt(int fd, uint32_t baud, struct vox_err *err);

/* Restore the settings found at open, close the device; NULL is a no-op. */
void vox_term_close(struct vox_term *t);

/*
 * Hand the line back for a while (a shell from the menu): the settings
 * found at open and blocking reads, as vox_term_close leaves them, but @t
 * stays open; a signal meanwhile restores nothing more.  vox_term_resume
 * sets raw mode again.  Both return 0 or a negative errno.
 */
int vox_term_suspend(struct vox_term *t);
int vox_term_resume(struct vox_term *t);

int vox_term_fd(const struct vox_term *t);

/*
 * Up to @len bytes within @timeout_ms (0: what is there, < 0: for ever).
 * Returns the count, 0 on timeout, -ECONNRESET when the line hung up, or
 * another -errno.
 */
long vox_term_read(struct vox_term *t, uint8_t *buf, size_t len, int timeout_ms);

/* All @len bytes (a 9600-baud line takes ~1 ms a byte: the bound is generous). */
int vox_term_write(struct vox_term *t, const void *buf, size_t len);

/* The window size (TIOCGWINSZ); a serial line that reports none is 24x80. */
void vox_term_size(const struct vox_term *t, unsigned *rows, unsigned *cols);

#endif
