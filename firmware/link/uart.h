/*
 * uart.h - the serial transport: a UART (a Pi's PL011 up to 3 Mbaud, or
 * a USB adapter) in raw 8N1 mode, optionally with RTS/CTS flow control.
 * Frames are COBS-stuffed (frame.h), so the receiver resynchronises at the
 * next 0x00 after line noise.
 *
 * Constructors return NULL and set errno; with @err they also say why.
 */
#ifndef VOX_UART_H
#define VOX_UART_H

#include <stdbool.h>
#include <stdint.h>

#include "common/error.h"
#include "link.h"

extern const struct vox_link_ops vox_uart_ops;

struct vox_uart_cfg {
	uint32_t baud;      /* one of the standard rates, 50 .. 4000000 */
	bool rtscts;        /* hardware flow control */
};

/* True if @baud is a rate termios can set. */
bool vox_uart_baud_ok(uint32_t baud);

/*
 * Put the terminal @fd in raw mode (no echo, no line discipline, no
 * translation, 8 data bits, no parity, 1 stop bit, receiver on, modem
 * lines ignored) at @cfg's rate and flow control.  Returns 0, -EINVAL
 * (rate not supported) or -errno.
 */
int vox_uart_configure(int fd, const struct vox_uart_cfg *cfg, struct vox_err *err);

/* Read back @fd's rate and flow control.  Returns 0 or -errno (-EINVAL: a rate we do not know). */
int vox_uart_read_cfg(int fd, struct vox_uart_cfg *cfg);

/*
 * The UART's error counters (TIOCGICOUNT): framing, overrun, parity,
 * breaks, and the tty layer's buffer overruns.  Returns 0, or -ENOTTY (a
 * pty has none) or another -errno (a driver without them).  Also in
 * vox_link_stats (line, line_rc) of a uart link.
 */
int vox_uart_counters(int fd, struct vox_line_counters *c);

/* Open and configure the device @path. */
struct vox_link *vox_uart_open(const char *path, const struct vox_uart_cfg *cfg,
			       const struct vox_link_opts *opts, struct vox_err *err);

/* A link over an already configured terminal @fd (the link owns it). */
struct vox_link *vox_uart_link(int fd, const struct vox_link_opts *opts);

#endif
