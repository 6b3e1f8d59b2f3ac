/*
 * linkspec.h - a link named on a command line, for the tools:
 *     --tcp HOST:PORT                    connect (HOST defaults to 127.0.0.1)
 *     --listen [HOST:]PORT               accept one connection (PORT 0: the kernel's)
 *     --uart DEV [--baud N] [--rtscts]   default 115200 baud
 *     --key FILE                         authenticate with the cluster key (auth.h): as
 *                                        the upstream end (--tcp, --uart) or the downstream
 *                                        end (--listen), as a root or a board would
 * exactly one of the first three.  A plain value type: nothing is opened
 * until vox_linkspec_open().
 */
#ifndef VOX_LINKSPEC_H
#define VOX_LINKSPEC_H

#include <stdint.h>

#include "common/error.h"
#include "link.h"
#include "uart.h"

#define VOX_LINKSPEC_NAME_MAX 256

enum vox_linkspec_kind {
	VOX_LINKSPEC_NONE = 0,
	VOX_LINKSPEC_TCP,       /* connect */
	VOX_LINKSPEC_LISTEN,    /* accept one */
	VOX_LINKSPEC_UART,
};

struct vox_linkspec {
	enum vox_linkspec_kind kind;
	int given;                          /* how many of --tcp, --listen, --uart */
	char host[VOX_LINKSPEC_NAME_MAX];   /* tcp, listen */
	uint16_t port;
	char device[VOX_LINKSPEC_NAME_MAX]; /* uart */
	struct vox_uart_cfg uart;
	char key[VOX_LINKSPEC_NAME_MAX];    /* --key FILE; "" none */
};

/* No link yet; the uart at 115200 baud without flow control. */
void vox_linkspec_init(struct vox_linkspec *s);

/*
 * Take @opt (with @val, the next argument or NULL) if it is one of the
 * link's options.  Returns how many arguments it used (1 or 2), 0 when
 * @opt is not a link option, or -EINVAL with a message (a value missing
 * or malformed: "--baud 7: not a termios rate").
 */
int vox_linkspec_option(struct vox_linkspec *s, const char *opt, const char *val,
			struct vox_err *err);

/* 0 if exactly one link was named, else -EINVAL with a message. */
int vox_linkspec_check(const struct vox_linkspec *s, struct vox_err *err);

/* Told the port a --listen link listens on, before it waits for the peer. */
typedef void (*vox_linkspec_listening_fn)(void *arg, uint16_t port);

/*
 * Open the link with the options @o: connect (retried a few times, each
 * within @o's timeout), listen and accept one peer (for ever), or open
 * and configure the uart.  Returns NULL with errno and a message.
 */
struct vox_link *vox_linkspec_open(const struct vox_linkspec *s, const struct vox_link_opts *o,
				   vox_linkspec_listening_fn on_listen, void *arg,
				   struct vox_err *err);

#endif
