/*
 * linkspec.c - a link named on a command line (linkspec.h).
 */
#include "linkspec.h"

#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "auth.h"
#include "common/args.h"
#include "tcp.h"

void vox_linkspec_init(struct vox_linkspec *s)
{
	memset(s, 0, sizeof(*s));
	s->uart.baud = 115200;
}

/* "HOST:PORT" or "PORT" (HOST 127.0.0.1). */
static int split_addr(struct vox_linkspec *s, const char *opt, const char *val,
		      struct vox_err *err)
{
	const char *c = strrchr(val, ':');
	uint32_t port;

	if (vox_arg_uint(opt, c ? c + 1 : val, 0, 65535, &port, NULL) ||
	    (c && c - val >= (long)sizeof(s->host)))
		return vox_err_set(err, -EINVAL, "%s: not HOST:PORT", val);
	s->port = (uint16_t)port;
	if (c)
		snprintf(s->host, sizeof(s->host), "%.*s", (int)(c - val), val);
	else
		snprintf(s->host, sizeof(s->host), "127.0.0.1");
	return 0;
}

int vox_linkspec_option(struct vox_linkspec *s, const char *opt, const char *val,
			struct vox_err *err)
{
	uint32_t baud;
	int rc;

	if (!strcmp(opt, "--rtscts")) {
		s->uart.rtscts = true;
		return 1;
	}
	if (strcmp(opt, "--tcp") && strcmp(opt, "--listen") && strcmp(opt, "--uart") &&
	    strcmp(opt, "--baud") && strcmp(opt, "--key"))
		return 0;
	if (!val)
		return vox_err_set(err, -EINVAL, "%s needs a value", opt);
	if (!strcmp(opt, "--key")) {
		if (strlen(val) >= sizeof(s->key))
			return vox_err_set(err, -EINVAL, "--key %s: name too long", val);
		snprintf(s->key, sizeof(s->key), "%s", val);
		return 2;
	}
	if (!strcmp(opt, "--baud")) {
		if (vox_arg_uint("baud", val, 1, 4000000, &baud, NULL) || !vox_uart_baud_ok(baud))
			return vox_err_set(err, -EINVAL, "--baud %s: not a termios rate", val);
		s->uart.baud = baud;
		return 2;
	}
	s->given++;
	if (!strcmp(opt, "--uart")) {
		if (strlen(val) >= sizeof(s->device))
			return vox_err_set(err, -EINVAL, "--uart %s: name too long", val);
		s->kind = VOX_LINKSPEC_UART;
		snprintf(s->device, sizeof(s->device), "%s", val);
		return 2;
	}
	s->kind = opt[2] == 't' ? VOX_LINKSPEC_TCP : VOX_LINKSPEC_LISTEN;
	rc = split_addr(s, opt + 2, val, err);
	return rc ? rc : 2;
}

int vox_linkspec_check(const struct vox_linkspec *s, struct vox_err *err)
{
	if (s->given != 1 || s->kind == VOX_LINKSPEC_NONE)
		return vox_err_set(err, -EINVAL, "give one of --tcp, --listen, --uart");
	return 0;
}

static struct vox_link *linkspec_make(const struct vox_linkspec *s,
				      const struct vox_link_opts *o,
				      vox_linkspec_listening_fn on_listen, void *arg,
				      struct vox_err *err);

struct vox_link *vox_linkspec_open(const struct vox_linkspec *s, const struct vox_link_opts *o,
				   vox_linkspec_listening_fn on_listen, void *arg,
				   struct vox_err *err)
{
	struct vox_auth_key key;
	struct vox_link *l;
	int rc;

	if (s->key[0] && vox_auth_key_load(s->key, &key, err)) {
		errno = err && err->code ? -err->code : EACCES;
		return NULL;
	}
	l = linkspec_make(s, o, on_listen, arg, err);
	if (!l || !s->key[0])
		return l;
	rc = vox_auth_handshake(l, &key, s->kind == VOX_LINKSPEC_LISTEN ? VOX_AUTH_DOWN : VOX_AUTH_UP,
				o->timeout_ms, err);
	memset(&key, 0, sizeof(key));
	if (rc) {
		vox_link_free(l);
		errno = -rc;
		return NULL;
	}
	return l;
}

static struct vox_link *linkspec_make(const struct vox_linkspec *s,
				      const struct vox_link_opts *o,
				      vox_linkspec_listening_fn on_listen, void *arg,
				      struct vox_err *err)
{
	struct vox_tcp_retry r = { .attempts = 5, .base_ms = 100, .max_ms = 1000 };
	struct vox_link *l;
	uint16_t port;
	int lfd;

	if (vox_linkspec_check(s, err)) {
		errno = EINVAL;
		return NULL;
	}
	switch (s->kind) {
	case VOX_LINKSPEC_UART:
		return vox_uart_open(s->device, &s->uart, o, err);
	case VOX_LINKSPEC_TCP:
		return vox_tcp_connect(s->host, s->port, o, &r, o->timeout_ms, err);
	case VOX_LINKSPEC_LISTEN:
	case VOX_LINKSPEC_NONE:
		break;
	}
	lfd = vox_tcp_listen(s->host, s->port, &port, err);
	if (lfd < 0) {
		errno = -lfd;
		return NULL;
	}
	if (on_listen)
		on_listen(arg, port);
	l = vox_tcp_accept(lfd, o, -1, err);
	close(lfd);
	return l;
}
