/*
 * term.c - the root's console in raw mode (term.h).
 *
 * Restoring on signals: a handler gets no pointer, so the open consoles
 * sit in a fixed table of slots (fd, settings found, raw settings) that
 * open fills before it switches the line to raw and close empties after it
 * has switched it back.  A handler only calls tcsetattr (async-signal-safe)
 * for the used slots, then hands the signal on: to the handler that was
 * there before us, or to the default action by re-raising it.
 */
#include "term.h"

#include <fcntl.h>
#include <signal.h>
#include <stdbool.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include "common/alloc.h"
#include "link/fdio.h"
#include "link/uart.h"

struct vox_term {
	int fd;
	bool owned;
	unsigned slot;
	int fl;               /* the descriptor's status flags found (adopted) */
};

struct slot {
	volatile sig_atomic_t used;
	int fd;
	struct termios saved, raw;
};

static struct slot slots[VOX_TERM_MAX];
static const int fatal_signals[] = { SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGPIPE, SIGABRT };
#define NFATAL (sizeof(fatal_signals) / sizeof(fatal_signals[0]))
static struct sigaction old_fatal[NFATAL], old_tstp, old_cont;
static bool handlers_installed;

static void restore_all(void)
{
	for (unsigned i = 0; i < VOX_TERM_MAX; i++)
		if (slots[i].used)
			tcsetattr(slots[i].fd, TCSANOW, &slots[i].saved);
}

static void raw_all(void)
{
	for (unsigned i = 0; i < VOX_TERM_MAX; i++)
		if (slots[i].used)
			tcsetattr(slots[i].fd, TCSANOW, &slots[i].raw);
}

static void on_fatal(int sig)
{
	restore_all();
	for (unsigned i = 0; i < NFATAL; i++) {
		if (fatal_signals[i] != sig)
			continue;
		if (old_fatal[i].sa_handler == SIG_IGN)
			return;
		if (old_fatal[i].sa_handler != SIG_DFL && !(old_fatal[i].sa_flags & SA_SIGINFO)) {
			/* the program's own handler (e.g. an orderly quit): raw mode again after it */
			old_fatal[i].sa_handler(sig);
			raw_all();
			return;
		}
	}
	signal(sig, SIG_DFL);
	raise(sig);
}

static void on_tstp(int sig)
{
	struct sigaction dfl = { .sa_handler = SIG_DFL };

	(void)sig;
	restore_all();
	sigaction(SIGTSTP, &dfl, NULL);
	raise(SIGTSTP);        /* blocked until we return, then it stops the process */
}

static void on_cont(int sig)
{
	struct sigaction sa = { .sa_handler = on_tstp };

	(void)sig;
	sigemptyset(&sa.sa_mask);
	sigaction(SIGTSTP, &sa, NULL);
	raw_all();
}

static void install_handlers(void)
{
	struct sigaction sa = { .sa_handler = on_fatal };

	if (handlers_installed)
		return;
	handlers_installed = true;
	sigemptyset(&sa.sa_mask);
	for (unsigned i = 0; i < NFATAL; i++)
		sigaction(fatal_signals[i], &sa, &old_fatal[i]);
	sa.sa_handler = on_tstp;
	sigaction(SIGTSTP, &sa, &old_tstp);
	sa.sa_handler = on_cont;
	sigaction(SIGCONT, &sa, &old_cont);
	atexit(restore_all);
}

static int raw_settings(int fd, uint32_t baud, struct termios *raw, struct vox_err *err)
{
	if (baud) {
		struct vox_uart_cfg cfg = { .baud = baud, .rtscts = false };
		int rc = vox_uart_configure(fd, &cfg, err);
		if (rc)
			return rc;
		return tcgetattr(fd, raw) ? vox_err_set(err, -errno, "tcgetattr: %s",
							 strerror(errno)) : 0;
	}
	if (tcgetattr(fd, raw))
		return vox_err_set(err, -errno, "tcgetattr: %s", strerror(errno));
	cfmakeraw(raw);
	raw->c_cc[VMIN] = 1;
	raw->c_cc[VTIME] = 0;
	if (tcsetattr(fd, TCSANOW, raw))
		return vox_err_set(err, -errno, "tcsetattr: %s", strerror(errno));
	return 0;
}

static struct vox_term *term_start(int fd, bool owned, uint32_t baud, const char *name,
				   struct vox_err *err)
{
	struct vox_term *t;
	struct termios saved, raw;
	unsigned i;
	int rc;

	if (!isatty(fd)) {
		vox_err_set(err, -ENOTTY, "%s: not a terminal", name);
		errno = ENOTTY;
		return NULL;
	}
	if (baud && !vox_uart_baud_ok(baud)) {
		vox_err_set(err, -EINVAL, "%s: %u baud is not a termios rate", name, baud);
		errno = EINVAL;
		return NULL;
	}
	for (i = 0; i < VOX_TERM_MAX && slots[i].used; i++)
		;
	t = i < VOX_TERM_MAX ? vox_calloc(1, sizeof(*t)) : NULL;
	if (!t || tcgetattr(fd, &saved)) {
		rc = !t ? (i < VOX_TERM_MAX ? -ENOMEM : -EMFILE) : -errno;
		vox_err_set(err, rc, "%s: %s", name,
			    rc == -EMFILE ? "too many consoles open" : strerror(-rc));
		vox_free(t);
		errno = -rc;
		return NULL;
	}
	install_handlers();
	slots[i].fd = fd;
	slots[i].saved = saved;
	slots[i].raw = saved;
	slots[i].used = 1;
	rc = raw_settings(fd, baud, &raw, err);
	if (rc) {
		slots[i].used = 0;
		tcsetattr(fd, TCSANOW, &saved);
		vox_free(t);
		errno = -rc;
		return NULL;
	}
	slots[i].raw = raw;
	*t = (struct vox_term){ fd, owned, i, fcntl(fd, F_GETFL) };
	/* reads are paced by poll(); a blocking read() would stall the ESC timeout */
	if (t->fl >= 0 && !(t->fl & O_NONBLOCK))
		fcntl(fd, F_SETFL, t->fl | O_NONBLOCK);
	return t;
}

struct vox_term *vox_term_open(const char *path, uint32_t baud, struct vox_err *err)
{
	const char *name = path ? path : "/dev/tty";
	int fd = open(name, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
	struct vox_term *t;

	if (fd < 0) {
		int e = errno;
		vox_err_set(err, -e, "%s: %s", name, strerror(e));
		errno = e;
		return NULL;
	}
	t = term_start(fd, true, baud, name, err);
	if (!t) {
		int e = errno;
		close(fd);
		errno = e;
	}
	return t;
}

struct vox_term *vox_term_adopt(int fd, uint32_t baud, struct vox_err *err)
{
	return term_start(fd, false, baud, "console", err);
}

void vox_term_close(struct vox_term *t)
{
	if (!t)
		return;
	tcdrain(t->fd);
	tcsetattr(t->fd, TCSANOW, &slots[t->slot].saved);
	slots[t->slot].used = 0;
	if (t->owned)
		close(t->fd);
	else if (t->fl >= 0)
		fcntl(t->fd, F_SETFL, t->fl);
	vox_free(t);
}

int vox_term_suspend(struct vox_term *t)
{
	int fl = fcntl(t->fd, F_GETFL);

	tcdrain(t->fd);
	/* unused first, so a SIGCONT meanwhile does not set raw mode again */
	slots[t->slot].used = 0;
	if (tcsetattr(t->fd, TCSANOW, &slots[t->slot].saved))
		return -errno;
	/* an adopted descriptor may be the shell's own stdin: blocking for it */
	if (fl >= 0 && (fl & O_NONBLOCK))
		fcntl(t->fd, F_SETFL, fl & ~O_NONBLOCK);
	return 0;
}

int vox_term_resume(struct vox_term *t)
{
	int fl = fcntl(t->fd, F_GETFL);

	if (fl >= 0 && !(fl & O_NONBLOCK))
		fcntl(t->fd, F_SETFL, fl | O_NONBLOCK);
	if (tcsetattr(t->fd, TCSANOW, &slots[t->slot].raw))
		return -errno;
	slots[t->slot].used = 1;
	return 0;
}

int vox_term_fd(const struct vox_term *t)
{
	return t->fd;
}

long vox_term_read(struct vox_term *t, uint8_t *buf, size_t len, int timeout_ms)
{
	long n = vox_fd_read(t->fd, buf, len, timeout_ms, false);

	return n == -ETIMEDOUT ? 0 : n;
}

int vox_term_write(struct vox_term *t, const void *buf, size_t len)
{
	/* 1 ms a byte is 10000 baud: twice that, plus a second of slack */
	size_t ms = 1000 + 2 * len;

	return vox_fd_write(t->fd, buf, len, ms > 600000 ? 600000 : (int)ms, false);
}

void vox_term_size(const struct vox_term *t, unsigned *rows, unsigned *cols)
{
	struct winsize ws;

	if (ioctl(t->fd, TIOCGWINSZ, &ws) == 0 && ws.ws_row && ws.ws_col) {
		*rows = ws.ws_row;
		*cols = ws.ws_col;
		return;
	}
	*rows = 24;
	*cols = 80;
}
