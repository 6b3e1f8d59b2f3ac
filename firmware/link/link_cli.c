/*
 * link_cli.c - voxlink's commands (link_cli.h).
 */
#include "link_cli.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <sodium.h>

#include "common/alloc.h"
#include "common/args.h"
#include "auth.h"
#include "chunk.h"
#include "fdio.h"
#include "link.h"

const char vox_link_cli_usage[] =
	"usage: voxlink send   LINK [--src N] [--dst N] [--compress] MESSAGE [ARGS]\n"
	"       voxlink dump   LINK [--count N] [--timeout S]\n"
	"       voxlink decode FILE [--stuffed]\n"
	"       voxlink keygen FILE   a new cluster key (mode 0600; an existing FILE is kept)\n"
	"LINK: --tcp HOST:PORT | --listen [HOST:]PORT | --uart DEV [--baud N] [--rtscts]\n"
	"      [--key FILE]  authenticate with the cluster key first (a keyed board answers\n"
	"                    nothing else; docs/reliability.md)\n"
	"MESSAGE: hello | quit | message TEXT | raw TYPE HEX\n";

/* One option of the command's own (not the link's); returns as vox_linkspec_option. */
static int parse_option(struct vox_link_cli *o, const char *a, const char *next,
			struct vox_err *err)
{
	bool needs = !strcmp(a, "--src") || !strcmp(a, "--dst") || !strcmp(a, "--count") ||
		     !strcmp(a, "--timeout");
	uint32_t v;

	if (needs && !next)
		return vox_err_set(err, -EINVAL, "%s needs a value", a);
	if (!strcmp(a, "--src") || !strcmp(a, "--dst")) {
		if (vox_arg_uint_hex(a + 2, next, 0, 65535, &v, NULL))
			return vox_err_set(err, -EINVAL, "%s %s: not a node id (0..65535)", a, next);
		*(a[2] == 's' ? &o->src : &o->dst) = v;
		return 2;
	}
	if (!strcmp(a, "--count")) {
		if (vox_arg_uint("count", next, 0, 1000000000, &v, NULL))
			return vox_err_set(err, -EINVAL, "--count %s: not a count", next);
		o->count = (long)v;
		return 2;
	}
	if (!strcmp(a, "--timeout")) {
		if (vox_arg_double("timeout", next, 0.001, 1e6, &o->timeout_s, NULL))
			return vox_err_set(err, -EINVAL, "--timeout %s: not a number of seconds", next);
		return 2;
	}
	if (!strcmp(a, "--compress") || !strcmp(a, "--stuffed")) {
		*(a[2] == 'c' ? &o->compress : &o->stuffed) = true;
		return 1;
	}
	return 0;
}

int vox_link_cli_parse(int argc, char **argv, struct vox_link_cli *o, struct vox_err *err)
{
	memset(o, 0, sizeof(*o));
	vox_linkspec_init(&o->link);
	o->dst = VOX_NODE_BROADCAST;
	o->src = VOX_NODE_ROOT;
	o->timeout_s = 5;
	o->count = -1;
	if (argc < 2)
		return vox_err_set(err, -EINVAL, "which command? (see --help)");
	o->cmd = argv[1];
	o->help = !strcmp(o->cmd, "--help") || !strcmp(o->cmd, "-h");
	o->version = !strcmp(o->cmd, "--version");
	if (o->help || o->version)
		return 0;
	for (int i = 2; i < argc; i++) {
		const char *a = argv[i], *next = i + 1 < argc ? argv[i + 1] : NULL;
		int used = vox_linkspec_option(&o->link, a, next, err);

		if (used == 0)
			used = parse_option(o, a, next, err);
		if (used < 0)
			return used;
		if (used > 0) {
			i += used - 1;
		} else if (a[0] == '-' && a[1] == '-') {
			return vox_err_set(err, -EINVAL, "%s: unknown option", a);
		} else {
			if (!o->args)
				o->args = &argv[i];
			o->nargs++;
		}
	}
	return 0;
}

static struct vox_link *open_link(const struct vox_link_cli *o, FILE *out, struct vox_err *err);

static int hexval(int c)
{
	if (c >= '0' && c <= '9')
		return c - '0';
	c |= 0x20;
	return c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
}

/* raw TYPE HEX: the object in @raw, its payload allocated in *@buf (caller frees). */
static int raw_object(const struct vox_link_cli *o, struct vox_link_msg *raw, uint8_t **buf,
		      struct vox_err *err)
{
	const char *hex = o->args[2];
	size_t hl = strlen(hex);
	int type = vox_msg_lookup(o->args[1]);
	uint32_t t;

	if (type < 0 && vox_arg_uint_hex("raw", o->args[1], 0, 0xffff, &t, NULL) == 0)
		type = (int)t;
	if (type < 0)
		return vox_err_set(err, -EINVAL, "raw: %s: unknown message type", o->args[1]);
	if (hl % 2 || hl / 2 > VOX_MSG_MAX)
		return vox_err_set(err, -EINVAL, "raw: %s: not an even number of hex digits", hex);
	*buf = vox_malloc(hl / 2 + 1);
	if (!*buf)
		return vox_err_set(err, -ENOMEM, "out of memory");
	for (size_t i = 0; i < hl / 2; i++) {
		int hi = hexval(hex[2 * i]), lo = hexval(hex[2 * i + 1]);
		if (hi < 0 || lo < 0)
			return vox_err_set(err, -EINVAL, "raw: %s: not hex", hex);
		(*buf)[i] = (uint8_t)(hi << 4 | lo);
	}
	raw->type = (uint16_t)type;
	raw->payload = *buf;
	raw->len = hl / 2;
	return 0;
}

static int cmd_send(const struct vox_link_cli *o, FILE *out, struct vox_err *err)
{
	struct vox_msg m = { 0 };
	struct vox_link_msg raw = { .src = (uint16_t)o->src, .dst = (uint16_t)o->dst };
	struct vox_link *l;
	uint8_t *buf = NULL;
	const char *what = o->nargs ? o->args[0] : NULL;
	int rc = 0;

	if (!what)
		return vox_err_set(err, -EINVAL, "send: which message?");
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
			return vox_err_set(err, -EINVAL, "message: text longer than %u bytes",
					   VOX_TEXT_MAX);
		m.u.text.len = (uint16_t)strlen(o->args[1]);
		m.u.text.text = o->args[1];
	} else if (!strcmp(what, "raw") && o->nargs == 3) {
		rc = raw_object(o, &raw, &buf, err);
	} else {
		return vox_err_set(err, -EINVAL, "send: %s: unknown message or wrong arguments", what);
	}
	l = rc ? NULL : open_link(o, out, err);
	if (l) {
		rc = buf ? vox_link_send(l, &raw, -1) : vox_link_send_msg(l, (uint16_t)o->dst, &m, -1);
		if (rc)
			vox_err_set(err, rc, "send: %s", strerror(-rc));
		vox_link_free(l);
	} else if (!rc) {
		rc = err && err->code ? err->code : -EIO;
	}
	vox_free(buf);
	return rc;
}

static void print_msg(FILE *out, uint32_t seq, uint16_t src, uint16_t dst, uint16_t type,
		      const uint8_t *p, size_t len)
{
	struct vox_msg m;
	struct vox_err err = { 0 };
	char line[512];

	if (vox_msg_parse(type, p, len, &m, &err) == 0)
		vox_msg_format(&m, line, sizeof(line));
	else
		snprintf(line, sizeof(line), "0x%04x (%s)", type, err.msg);
	fprintf(out, "seq=%u src=%u dst=%u len=%zu %s\n", seq, src, dst, len, line);
}

static int cmd_dump(const struct vox_link_cli *o, FILE *out, struct vox_err *err)
{
	struct vox_link *l = open_link(o, out, err);
	struct vox_link_stats st;
	int rc = 0;

	if (!l)
		return err && err->code ? err->code : -EIO;
	for (long n = 0; o->count < 0 || n < o->count; n++) {
		struct vox_link_msg m;
		rc = vox_link_recv(l, &m, -1);
		if (rc)
			break;
		print_msg(out, m.seq, m.src, m.dst, m.type, m.payload, m.len);
		fflush(out);
	}
	vox_link_stats(l, &st);
	vox_link_free(l);
	if (st.decoder.bad_crc + st.decoder.bad_header + st.decoder.bad_flags + st.dropped)
		fprintf(out, "dropped: crc=%llu header=%llu flags=%llu objects=%llu\n",
			(unsigned long long)st.decoder.bad_crc,
			(unsigned long long)st.decoder.bad_header,
			(unsigned long long)st.decoder.bad_flags, (unsigned long long)st.dropped);
	if (rc == -ECONNRESET && o->count < 0)
		return 0;   /* the peer hung up: the end of the dump */
	if (rc)
		return vox_err_set(err, rc, "dump: %s", strerror(-rc));
	return 0;
}

/* One decoded frame of a capture. */
static void show_frame(FILE *out, const struct vox_frame *fr)
{
	uint16_t type = (uint16_t)(fr->hdr.tag << 8 | fr->hdr.type);
	const char *name = vox_msg_name(type) ? vox_msg_name(type) : "?";
	struct vox_chunk c;

	if (fr->hdr.flags & VOX_FLAG_CHUNK) {
		if (vox_chunk_parse(fr->payload, fr->hdr.len, &c) == 0)
			fprintf(out, "seq=%u src=%u dst=%u len=%u %s chunk %u/%u of transfer %u\n",
				fr->hdr.seq, fr->hdr.src, fr->hdr.dst, fr->hdr.len, name, c.index + 1,
				c.total, c.transfer);
		else
			fprintf(out, "dropped: bad chunk header\n");
	} else if (fr->hdr.flags & VOX_FLAG_COMPRESSED) {
		fprintf(out, "seq=%u src=%u dst=%u len=%u %s compressed\n", fr->hdr.seq, fr->hdr.src,
			fr->hdr.dst, fr->hdr.len, name);
	} else {
		print_msg(out, fr->hdr.seq, fr->hdr.src, fr->hdr.dst, type, fr->payload, fr->hdr.len);
	}
}

static int cmd_decode(const struct vox_link_cli *o, FILE *out, struct vox_err *err)
{
	struct vox_frame_decoder *d;
	uint8_t buf[4096];
	size_t n;
	FILE *f;

	if (o->nargs != 1)
		return vox_err_set(err, -EINVAL, "decode: give one FILE");
	f = fopen(o->args[0], "rb");
	if (!f)
		return vox_err_set(err, -errno, "%s: %s", o->args[0], strerror(errno));
	d = vox_frame_decoder_new(0, o->stuffed);
	if (!d) {
		fclose(f);
		return vox_err_set(err, -ENOMEM, "out of memory");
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
			if (rc < 0)
				fprintf(out, "dropped: %s\n", strerror(-rc));
			else
				show_frame(out, &fr);
		}
	}
	fclose(f);
	vox_frame_decoder_free(d);
	return 0;
}

static void say_listening(void *arg, uint16_t port)
{
	FILE *out = arg;

	fprintf(out, "listening on %u\n", port);
	fflush(out);
}

static struct vox_link *open_link(const struct vox_link_cli *o, FILE *out, struct vox_err *err)
{
	struct vox_link_opts lo = { .node = (uint16_t)o->src, .compress = o->compress,
				    .timeout_ms = (int)(o->timeout_s * 1000) };

	return vox_linkspec_open(&o->link, &lo, say_listening, out, err);
}

/* A new random cluster key in FILE, created 0600; never over an existing file. */
static int cmd_keygen(const struct vox_link_cli *o, FILE *out, struct vox_err *err)
{
	struct vox_auth_key key;
	char text[66];
	int fd, ret;

	if (o->nargs != 1)
		return vox_err_set(err, -EINVAL, "keygen: give one FILE");
	if (vox_auth_key_random(&key))
		return vox_err_set(err, -EIO, "keygen: libsodium could not start");
	vox_auth_key_format(&key, text);
	fd = open(o->args[0], O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
	if (fd < 0)
		return vox_err_set(err, -errno, "%s: %s%s", o->args[0], strerror(errno),
				   errno == EEXIST ? " (a key is never overwritten)" : "");
	ret = vox_fd_write(fd, text, strlen(text), 5000, false);
	if (ret == 0 && fsync(fd) != 0)
		ret = -errno;
	if (close(fd) != 0 && ret == 0)
		ret = -errno;
	sodium_memzero(&key, sizeof(key));
	sodium_memzero(text, sizeof(text));
	if (ret) {
		unlink(o->args[0]);
		return vox_err_set(err, ret, "%s: %s", o->args[0], strerror(-ret));
	}
	fprintf(out, "wrote a new cluster key to %s (mode 0600)\n", o->args[0]);
	return 0;
}

int vox_link_cli_run(const struct vox_link_cli *o, FILE *out, struct vox_err *err)
{
	if (!strcmp(o->cmd, "send"))
		return cmd_send(o, out, err);
	if (!strcmp(o->cmd, "dump"))
		return cmd_dump(o, out, err);
	if (!strcmp(o->cmd, "decode"))
		return cmd_decode(o, out, err);
	if (!strcmp(o->cmd, "keygen"))
		return cmd_keygen(o, out, err);
	return vox_err_set(err, -EINVAL, "%s: unknown command (send, dump, decode, keygen)",
			   o->cmd);
}
