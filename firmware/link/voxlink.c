/*
 * voxlink - send a frame, or show what crosses a link, for people.
 *
 *   voxlink send   LINK [--src N] [--dst N] [--compress] MESSAGE [ARGS]
 *   voxlink dump   LINK [--count N] [--timeout S]
 *   voxlink decode FILE [--stuffed]
 *
 * LINK: --tcp HOST:PORT (connect), --listen [HOST:]PORT (accept one;
 * prints "listening on PORT"), or --uart DEV [--baud N] [--rtscts].
 * MESSAGE: hello, quit, message TEXT, or raw TYPE HEX (TYPE a message name
 * such as pe.render or a number tag<<8|type; HEX the payload).
 * Exit status 0, or 1 with one line on stderr.
 */
#include <errno.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/version.h"
#include "link/chunk.h"
#include "link/link.h"
#include "link/tcp.h"
#include "link/uart.h"

struct opts {
	const char *cmd;
	const char *tcp, *listen, *uart;
	struct vox_uart_cfg uart_cfg;
	unsigned src, dst;
	bool compress, stuffed;
	long count;
	double timeout_s;
	const char *file;
	char **args;
	int nargs;
};

static int usage(FILE *f, int rc)
{
	fprintf(f,
		"usage: voxlink send   LINK [--src N] [--dst N] [--compress] MESSAGE [ARGS]\n"
		"       voxlink dump   LINK [--count N] [--timeout S]\n"
		"       voxlink decode FILE [--stuffed]\n"
		"LINK: --tcp HOST:PORT | --listen [HOST:]PORT | --uart DEV [--baud N] [--rtscts]\n"
		"MESSAGE: hello | quit | message TEXT | raw TYPE HEX\n");
	return rc;
}

/* One line on stderr; returns the exit status 1. */
static int fail(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
static int fail(const char *fmt, ...)
{
	va_list ap;

	fprintf(stderr, "voxlink: ");
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fputc('\n', stderr);
	return 1;
}

static bool parse_num(const char *s, unsigned long max, unsigned long *v)
{
	char *end;

	errno = 0;
	*v = strtoul(s, &end, 0);
	return s[0] && !*end && !errno && *v <= max;
}

/* "HOST:PORT" or "PORT" */
static bool split_addr(const char *s, char *host, size_t hl, uint16_t *port)
{
	const char *c = strrchr(s, ':');
	unsigned long p;

	if (!parse_num(c ? c + 1 : s, 65535, &p))
		return false;
	*port = (uint16_t)p;
	if (!c) {
		snprintf(host, hl, "127.0.0.1");
		return true;
	}
	snprintf(host, hl, "%.*s", (int)(c - s), s);
	return true;
}

static int parse_args(int argc, char **argv, struct opts *o)
{
	unsigned long v;

	o->uart_cfg.baud = 115200;
	o->dst = VOX_NODE_BROADCAST;
	o->src = VOX_NODE_ROOT;
	o->timeout_s = 5;
	o->count = -1;
	o->cmd = argv[1];
	for (int i = 2; i < argc; i++) {
		const char *a = argv[i];
		const char *next = i + 1 < argc ? argv[i + 1] : NULL;
		bool needs = !strcmp(a, "--tcp") || !strcmp(a, "--listen") || !strcmp(a, "--uart") ||
			     !strcmp(a, "--baud") || !strcmp(a, "--src") || !strcmp(a, "--dst") ||
			     !strcmp(a, "--count") || !strcmp(a, "--timeout");
		if (needs && !next)
			return fail("%s needs a value", a);
		if (!strcmp(a, "--tcp")) {
			o->tcp = argv[++i];
		} else if (!strcmp(a, "--listen")) {
			o->listen = argv[++i];
		} else if (!strcmp(a, "--uart")) {
			o->uart = argv[++i];
		} else if (!strcmp(a, "--baud")) {
			if (!parse_num(next, 4000000, &v) || !vox_uart_baud_ok((uint32_t)v))
				return fail("--baud %s: not a termios rate", next);
			o->uart_cfg.baud = (uint32_t)v;
			i++;
		} else if (!strcmp(a, "--rtscts")) {
			o->uart_cfg.rtscts = true;
		} else if (!strcmp(a, "--src") || !strcmp(a, "--dst")) {
			if (!parse_num(next, 65535, &v))
				return fail("%s %s: not a node id (0..65535)", a, next);
			*(a[2] == 's' ? &o->src : &o->dst) = (unsigned)v;
			i++;
		} else if (!strcmp(a, "--count")) {
			if (!parse_num(next, 1000000000, &v))
				return fail("--count %s: not a count", next);
			o->count = (long)v;
			i++;
		} else if (!strcmp(a, "--timeout")) {
			char *end;
			o->timeout_s = strtod(next, &end);
			if (*end || o->timeout_s <= 0 || o->timeout_s > 1e6)
				return fail("--timeout %s: not a number of seconds", next);
			i++;
		} else if (!strcmp(a, "--compress")) {
			o->compress = true;
		} else if (!strcmp(a, "--stuffed")) {
			o->stuffed = true;
		} else if (a[0] == '-' && a[1] == '-') {
			return fail("%s: unknown option", a);
		} else {
			if (!o->args)
				o->args = &argv[i];
			o->nargs++;
		}
	}
	return 0;
}

static struct vox_link *open_link(const struct opts *o, struct vox_err *err)
{
	struct vox_link_opts lo = { .node = (uint16_t)o->src, .compress = o->compress,
				    .timeout_ms = (int)(o->timeout_s * 1000) };
	char host[256];
	uint16_t port;

	if (!!o->tcp + !!o->listen + !!o->uart != 1) {
		vox_err_set(err, -EINVAL, "give one of --tcp, --listen, --uart");
		return NULL;
	}
	if (o->uart)
		return vox_uart_open(o->uart, &o->uart_cfg, &lo, err);
	if (!split_addr(o->tcp ? o->tcp : o->listen, host, sizeof(host), &port)) {
		vox_err_set(err, -EINVAL, "%s: not HOST:PORT", o->tcp ? o->tcp : o->listen);
		return NULL;
	}
	if (o->tcp) {
		struct vox_tcp_retry r = { .attempts = 5, .base_ms = 100, .max_ms = 1000 };
		return vox_tcp_connect(host, port, &lo, &r, lo.timeout_ms, err);
	}
	int lfd = vox_tcp_listen(host, port, &port, err);
	if (lfd < 0)
		return NULL;
	printf("listening on %u\n", port);
	fflush(stdout);
	struct vox_link *l = vox_tcp_accept(lfd, &lo, -1, err);
	close(lfd);
	return l;
}

static int hexval(int c)
{
	if (c >= '0' && c <= '9')
		return c - '0';
	c |= 0x20;
	return c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
}

static int cmd_send(const struct opts *o)
{
	struct vox_msg m = { 0 };
	struct vox_link_msg raw = { .src = (uint16_t)o->src, .dst = (uint16_t)o->dst };
	struct vox_err err = { 0 };
	uint8_t *buf = NULL;
	const char *what = o->nargs ? o->args[0] : NULL;
	int rc;

	if (!what)
		return fail("send: which message?");
	if (!strcmp(what, "hello")) {
		m.type = VOX_MSG_HELLO;
		m.u.hello = (struct vox_msg_hello){ .version = VOX_HELLO_VERSION,
						    .node = (uint16_t)o->src, .role = VOX_ROLE_TOOL,
						    .max_payload = VOX_FRAME_PAYLOAD_MAX,
						    .features = VOX_FEATURE_ZLIB };
	} else if (!strcmp(what, "quit")) {
		m.type = VOX_MSG_QUIT;
	} else if (!strcmp(what, "message") && o->nargs == 2) {
		m.type = VOX_MSG_MESSAGE;
		memcpy(m.u.text.sender, "voxlink", 7);
		if (strlen(o->args[1]) > VOX_TEXT_MAX)
			return fail("message: text longer than %u bytes", VOX_TEXT_MAX);
		m.u.text.len = (uint16_t)strlen(o->args[1]);
		m.u.text.text = o->args[1];
	} else if (!strcmp(what, "raw") && o->nargs == 3) {
		unsigned long t;
		int type = vox_msg_lookup(o->args[1]);
		if (type < 0 && parse_num(o->args[1], 0xffff, &t))
			type = (int)t;
		if (type < 0)
			return fail("raw: %s: unknown message type", o->args[1]);
		size_t hl = strlen(o->args[2]);
		if (hl % 2 || hl / 2 > VOX_MSG_MAX)
			return fail("raw: %s: not an even number of hex digits", o->args[2]);
		buf = vox_malloc(hl / 2);
		if (!buf)
			return fail("out of memory");
		for (size_t i = 0; i < hl / 2; i++) {
			int hi = hexval(o->args[2][2 * i]), lo = hexval(o->args[2][2 * i + 1]);
			if (hi < 0 || lo < 0) {
				vox_free(buf);
				return fail("raw: %s: not hex", o->args[2]);
			}
			buf[i] = (uint8_t)(hi << 4 | lo);
		}
		raw.type = (uint16_t)type;
		raw.payload = buf;
		raw.len = hl / 2;
	} else {
		return fail("send: %s: unknown message or wrong arguments", what);
	}
	struct vox_link *l = open_link(o, &err);
	if (!l) {
		vox_free(buf);
		return fail("%s", err.msg);
	}
	if (buf)
		rc = vox_link_send(l, &raw, -1);
	else
		rc = vox_link_send_msg(l, (uint16_t)o->dst, &m, -1);
	vox_free(buf);
	vox_link_free(l);
	if (rc)
		return fail("send: %s", strerror(-rc));
	return 0;
}

static void print_msg(uint32_t seq, uint16_t src, uint16_t dst, uint16_t type, const uint8_t *p,
		      size_t len, const char *extra)
{
	struct vox_msg m;
	struct vox_err err = { 0 };
	char line[512];

	if (vox_msg_parse(type, p, len, &m, &err) == 0)
		vox_msg_format(&m, line, sizeof(line));
	else
		snprintf(line, sizeof(line), "0x%04x (%s)", type, err.msg);
	printf("seq=%u src=%u dst=%u len=%zu%s %s\n", seq, src, dst, len, extra, line);
}

static int cmd_dump(const struct opts *o)
{
	struct vox_err err = { 0 };
	struct vox_link *l = open_link(o, &err);
	int rc = 0;

	if (!l)
		return fail("%s", err.msg);
	for (long n = 0; o->count < 0 || n < o->count; n++) {
		struct vox_link_msg m;
		rc = vox_link_recv(l, &m, -1);
		if (rc)
			break;
		print_msg(m.seq, m.src, m.dst, m.type, m.payload, m.len, "");
		fflush(stdout);
	}
	struct vox_link_stats st;
	vox_link_stats(l, &st);
	vox_link_free(l);
	if (st.decoder.bad_crc + st.decoder.bad_header + st.decoder.bad_flags + st.dropped)
		printf("dropped: crc=%llu header=%llu flags=%llu objects=%llu\n",
		       (unsigned long long)st.decoder.bad_crc,
		       (unsigned long long)st.decoder.bad_header,
		       (unsigned long long)st.decoder.bad_flags, (unsigned long long)st.dropped);
	if (rc == -ECONNRESET && o->count < 0)
		return 0;   /* the peer hung up: the end of the dump */
	if (rc)
		return fail("dump: %s", strerror(-rc));
	return 0;
}

static int cmd_decode(const struct opts *o)
{
	FILE *f = fopen(o->file, "rb");
	struct vox_frame_decoder *d;
	uint8_t buf[4096];
	size_t n;

	if (!f)
		return fail("%s: %s", o->file, strerror(errno));
	d = vox_frame_decoder_new(0, o->stuffed);
	if (!d) {
		fclose(f);
		return fail("out of memory");
	}
	while ((n = fread(buf, 1, sizeof(buf), f)) > 0) {
		size_t at = 0;
		while (at < n) {
			struct vox_frame fr;
			size_t used;
			int rc = vox_frame_decoder_feed(d, buf + at, n - at, &used, &fr);
			at += used;
			if (rc == 0)
				break;
			if (rc < 0) {
				printf("dropped: %s\n", strerror(-rc));
				continue;
			}
			uint16_t type = (uint16_t)(fr.hdr.tag << 8 | fr.hdr.type);
			struct vox_chunk c;
			if (fr.hdr.flags & VOX_FLAG_CHUNK) {
				if (vox_chunk_parse(fr.payload, fr.hdr.len, &c) == 0)
					printf("seq=%u src=%u dst=%u len=%u %s chunk %u/%u of transfer %u\n",
					       fr.hdr.seq, fr.hdr.src, fr.hdr.dst, fr.hdr.len,
					       vox_msg_name(type) ? vox_msg_name(type) : "?",
					       c.index + 1, c.total, c.transfer);
				else
					printf("dropped: bad chunk header\n");
			} else if (fr.hdr.flags & VOX_FLAG_COMPRESSED) {
				printf("seq=%u src=%u dst=%u len=%u %s compressed\n", fr.hdr.seq,
				       fr.hdr.src, fr.hdr.dst, fr.hdr.len,
				       vox_msg_name(type) ? vox_msg_name(type) : "?");
			} else {
				print_msg(fr.hdr.seq, fr.hdr.src, fr.hdr.dst, type, fr.payload,
					  fr.hdr.len, "");
			}
		}
	}
	fclose(f);
	vox_frame_decoder_free(d);
	return 0;
}

int main(int argc, char **argv)
{
	struct opts o = { 0 };

	signal(SIGPIPE, SIG_IGN);   /* belt and braces: the link already uses MSG_NOSIGNAL */
	if (argc < 2)
		return usage(stderr, 1);
	if (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))
		return usage(stdout, 0);
	if (!strcmp(argv[1], "--version")) {
		printf("voxlink %s (protocol %d)\n", VOX_VERSION, VOX_HELLO_VERSION);
		return 0;
	}
	if (parse_args(argc, argv, &o))
		return 1;
	if (!strcmp(o.cmd, "send"))
		return cmd_send(&o);
	if (!strcmp(o.cmd, "dump"))
		return cmd_dump(&o);
	if (!strcmp(o.cmd, "decode")) {
		if (o.nargs != 1)
			return fail("decode: give one FILE");
		o.file = o.args[0];
		return cmd_decode(&o);
	}
	return fail("%s: unknown command (send, dump, decode)", o.cmd);
}
