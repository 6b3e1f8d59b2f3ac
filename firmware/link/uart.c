#include "uart.h"

#include <errno.h>
#include <fcntl.h>
#include <linux/serial.h>
#include <string.h>
#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>


static const struct { uint32_t baud; speed_t code; } uart_rates[] = {
	{ 50, B50 }, { 75, B75 }, { 110, B110 }, { 134, B134 }, { 150, B150 },
	{ 200, B200 }, { 300, B300 }, { 600, B600 }, { 1200, B1200 }, { 1800, B1800 },
	{ 2400, B2400 }, { 4800, B4800 }, { 9600, B9600 }, { 19200, B19200 },
	{ 38400, B38400 }, { 57600, B57600 }, { 115200, B115200 }, { 230400, B230400 },
	{ 460800, B460800 }, { 500000, B500000 }, { 576000, B576000 }, { 921600, B921600 },
	{ 1000000, B1000000 }, { 1152000, B1152000 }, { 1500000, B1500000 },
	{ 2000000, B2000000 }, { 2500000, B2500000 }, { 3000000, B3000000 },
	{ 3500000, B3500000 }, { 4000000, B4000000 },
};

#define RATES (sizeof(uart_rates) / sizeof(uart_rates[0]))

static bool uart_code(uint32_t baud, speed_t *code)
{
	for (size_t i = 0; i < RATES; i++)
		if (uart_rates[i].baud == baud) {
			*code = uart_rates[i].code;
			return true;
		}
	return false;
}

bool vox_uart_baud_ok(uint32_t baud)
{
	speed_t c;

	return uart_code(baud, &c);
}

int vox_uart_counters(int fd, struct vox_line_counters *c)
{
	struct serial_icounter_struct ic;

	memset(&ic, 0, sizeof(ic));
	if (ioctl(fd, TIOCGICOUNT, &ic) < 0)
		return -errno;   /* a pty: ENOTTY; a driver without counters: EINVAL */
	c->frame = (uint32_t)ic.frame;
	c->overrun = (uint32_t)ic.overrun;
	c->parity = (uint32_t)ic.parity;
	c->brk = (uint32_t)ic.brk;
	c->buf_overrun = (uint32_t)ic.buf_overrun;
	return 0;
}

static int uart_line_counters(struct vox_link *l, struct vox_line_counters *c)
{
	return vox_uart_counters(vox_link_fd(l), c);
}

const struct vox_link_ops vox_uart_ops = {
	.name = "uart",
	.stuffed = true,
	.read = vox_link_tty_read,
	.write = vox_link_tty_write,
	.close = vox_link_fd_close,
	.line_counters = uart_line_counters,
};

int vox_uart_configure(int fd, const struct vox_uart_cfg *cfg, struct vox_err *err)
{
	struct termios t;
	speed_t code;

	if (!uart_code(cfg->baud, &code))
		return vox_err_set(err, -EINVAL, "uart: %u baud is not a termios rate", cfg->baud);
	if (tcgetattr(fd, &t) < 0)
		return vox_err_set(err, -errno, "uart: tcgetattr: %s", strerror(errno));
	cfmakeraw(&t);
	t.c_cflag |= CLOCAL | CREAD;
	t.c_cflag &= ~(tcflag_t)(CSTOPB | PARENB);
	if (cfg->rtscts)
		t.c_cflag |= CRTSCTS;
	else
		t.c_cflag &= ~(tcflag_t)CRTSCTS;
	t.c_cc[VMIN] = 1;    /* reads are paced by poll() in fdio, not by the driver */
	t.c_cc[VTIME] = 0;
	if (cfsetispeed(&t, code) < 0 || cfsetospeed(&t, code) < 0)
		return vox_err_set(err, -EINVAL, "uart: %u baud refused", cfg->baud);
	if (tcsetattr(fd, TCSANOW, &t) < 0)
		return vox_err_set(err, -errno, "uart: tcsetattr: %s", strerror(errno));
	return 0;
}

int vox_uart_read_cfg(int fd, struct vox_uart_cfg *cfg)
{
	struct termios t;
	speed_t code;

	if (tcgetattr(fd, &t) < 0)
		return -errno;
	code = cfgetospeed(&t);
	cfg->rtscts = (t.c_cflag & CRTSCTS) != 0;
	for (size_t i = 0; i < RATES; i++)
		if (uart_rates[i].code == code) {
			cfg->baud = uart_rates[i].baud;
			return 0;
		}
	return -EINVAL;
}

struct vox_link *vox_uart_link(int fd, const struct vox_link_opts *opts)
{
	return vox_link_new(&vox_uart_ops, fd, NULL, opts);
}

struct vox_link *vox_uart_open(const char *path, const struct vox_uart_cfg *cfg,
			       const struct vox_link_opts *opts, struct vox_err *err)
{
	int fd = open(path, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
	int rc;

	if (fd < 0) {
		int e = errno;
		vox_err_set(err, -e, "%s: %s", path, strerror(e));
		errno = e;
		return NULL;
	}
	rc = vox_uart_configure(fd, cfg, err);
	if (rc) {
		close(fd);
		errno = -rc;
		return NULL;
	}
	tcflush(fd, TCIOFLUSH);   /* what the line held before we owned it is noise */
	struct vox_link *l = vox_uart_link(fd, opts);
	if (!l)
		vox_err_set(err, -errno, "%s: %s", path, strerror(errno));
	return l;
}
