/*
 * Invariants: the writer lock is held from the first to the last frame of
 * an object; tx holds one encoded frame at a time (VOX_FRAME_MAX, or its
 * stuffed size); the only buffers that grow with an object are the
 * compressed copy on the way out and the reassembled or inflated object on
 * the way in, both checked against their limits before allocation.
 */
#include "link.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include "arq.h"
#include "auth.h"
#include "chunk.h"
#include "common/alloc.h"
#include "compress.h"
#include "crc.h"
#include "fdio.h"
#include "heartbeat.h"

#define RX_BUF 4096

struct vox_link {
	const struct vox_link_ops *ops;
	int fd;
	void *priv;
	struct vox_link_opts opts;
	uint32_t peer_max;
	uint32_t features;          /* negotiated in hello: both ends' VOX_FEATURE_* */

	pthread_mutex_t tx_lock;
	bool broken;
	uint32_t seq, transfer;
	uint8_t *tx;                /* one encoded frame */
	uint8_t *scratch;           /* stuffed: the frame before stuffing */
	uint8_t *piece;             /* one chunk payload */

	bool sealed;                /* vox_link_seal: MACs in place of CRCs */
	uint8_t ktx[32], krx[32];
	uint32_t rx_seq;            /* the seq the next sealed frame must carry */

	struct vox_frame_decoder *dec;
	struct vox_arq *arq;        /* serial lines: reliable delivery (arq.h); NULL on streams */
	struct vox_reasm *reasm;
	uint8_t *obj;               /* the object last returned, if we allocated it */
	size_t rx_pos, rx_len;
	uint8_t rx[RX_BUF];

	struct vox_link_stats st;

	/* liveness (heartbeat.h): armed by hello when both ends announce it */
	struct vox_beat *beat;
	int silence_ms;             /* 0: not armed */
	_Atomic int64_t rx_ms;      /* when the peer's last bytes came */
	_Atomic int64_t tx_ms;      /* when our last frame went */
	int64_t recv_end_ms;        /* when the last receive returned (the reader's own pause) */
};

int vox_link_fd(const struct vox_link *l)
{
	return l->fd;
}

void *vox_link_priv(const struct vox_link *l)
{
	return l->priv;
}

const char *vox_link_kind(const struct vox_link *l)
{
	return l->ops->name;
}

long vox_link_sock_read(struct vox_link *l, void *buf, size_t len, int timeout_ms)
{
	return vox_fd_read(l->fd, buf, len, timeout_ms, true);
}

int vox_link_sock_write(struct vox_link *l, const void *buf, size_t len, int timeout_ms)
{
	return vox_fd_write(l->fd, buf, len, timeout_ms, true);
}

long vox_link_tty_read(struct vox_link *l, void *buf, size_t len, int timeout_ms)
{
	return vox_fd_read(l->fd, buf, len, timeout_ms, false);
}

int vox_link_tty_write(struct vox_link *l, const void *buf, size_t len, int timeout_ms)
{
	return vox_fd_write(l->fd, buf, len, timeout_ms, false);
}

void vox_link_fd_close(struct vox_link *l)
{
	close(l->fd);
}

uint16_t vox_link_node(const struct vox_link *l)
{
	return l->opts.node;
}

uint32_t vox_link_features(const struct vox_link *l)
{
	return l->features;
}

void vox_link_set_peer_max(struct vox_link *l, uint32_t max_payload)
{
	pthread_mutex_lock(&l->tx_lock);
	if (max_payload >= 2 * VOX_CHUNK_HDR && max_payload <= VOX_FRAME_PAYLOAD_MAX)
		l->peer_max = max_payload;
	pthread_mutex_unlock(&l->tx_lock);
}

static long link_arq_read(void *ctx, void *buf, size_t len, int timeout_ms)
{
	struct vox_link *l = ctx;

	return l->ops->read(l, buf, len, timeout_ms);
}

static int link_arq_write(void *ctx, const void *buf, size_t len, int timeout_ms)
{
	struct vox_link *l = ctx;

	return l->ops->write(l, buf, len, timeout_ms);
}

/* A serial line's frames go through an ARQ (arq.h), which from now on alone reads and writes it. */
static int link_arq_start(struct vox_link *l)
{
	struct vox_arq_cfg c = {
		.read = link_arq_read, .write = link_arq_write, .ctx = l, .dec = l->dec,
		.node = l->opts.node, .max_payload = VOX_FRAME_PAYLOAD_MAX,
		.write_timeout_ms = l->opts.timeout_ms, .start = true,
	};

	l->arq = vox_arq_new(&c);
	return l->arq ? 0 : -ENOMEM;
}

/* How long a closing link waits for its last frames' acks: a second at most. */
static int link_drain_ms(const struct vox_link *l)
{
	return l->opts.timeout_ms < 1000 ? l->opts.timeout_ms : 1000;
}

struct vox_link *vox_link_new(const struct vox_link_ops *ops, int fd, void *priv,
			      const struct vox_link_opts *opts)
{
	struct vox_link *l;
	size_t frame;

	if (!ops || !ops->read || !ops->write || !ops->close || fd < 0)
		goto err_inval;
	l = vox_calloc(1, sizeof(*l));
	if (!l)
		goto err_close;
	l->ops = ops;
	l->fd = fd;
	l->priv = priv;
	if (opts)
		l->opts = *opts;
	if (!l->opts.max_payload)
		l->opts.max_payload = VOX_FRAME_PAYLOAD_MAX;
	if (!l->opts.max_object)
		l->opts.max_object = VOX_LINK_OBJECT_DEFAULT;
	if (!l->opts.timeout_ms)
		l->opts.timeout_ms = 5000;
	if (!l->opts.silence_ms)
		l->opts.silence_ms = vox_silence_default_ms();
	if (l->opts.max_payload < 2 * VOX_CHUNK_HDR || l->opts.max_payload > VOX_FRAME_PAYLOAD_MAX ||
	    l->opts.max_object > VOX_MSG_MAX)
		goto err_free_link;
	l->peer_max = l->opts.max_payload;
	if (vox_fd_nonblock(fd))
		goto err_free_link;
	frame = vox_frame_sealed_size(VOX_FRAME_PAYLOAD_MAX, ops->stuffed);
	l->tx = vox_malloc(frame);
	if (!l->tx)
		goto err_nomem;
	if (ops->stuffed) {
		l->scratch = vox_malloc(VOX_FRAME_SEALED_MAX);
		if (!l->scratch)
			goto err_free_tx;
	}
	l->piece = vox_malloc(VOX_FRAME_PAYLOAD_MAX);
	if (!l->piece)
		goto err_free_scratch;
	l->dec = vox_frame_decoder_new(l->opts.max_payload, ops->stuffed);
	if (!l->dec)
		goto err_free_piece;
	l->reasm = vox_reasm_new(l->opts.max_object);
	if (!l->reasm)
		goto err_free_dec;
	if (pthread_mutex_init(&l->tx_lock, NULL))
		goto err_free_reasm;
	if (ops->stuffed && link_arq_start(l))
		goto err_free_lock;
	return l;

err_free_lock:
	pthread_mutex_destroy(&l->tx_lock);
err_free_reasm:
	vox_reasm_free(l->reasm);
err_free_dec:
	vox_frame_decoder_free(l->dec);
err_free_piece:
	vox_free(l->piece);
err_free_scratch:
	vox_free(l->scratch);
err_free_tx:
	vox_free(l->tx);
err_nomem:
	ops->close(l);
	vox_free(l);
	errno = ENOMEM;
	return NULL;
err_free_link:
	ops->close(l);
	vox_free(l);
	errno = EINVAL;
	return NULL;
err_close:
	close(fd);
	errno = ENOMEM;
	return NULL;
err_inval:
	if (fd >= 0)
		close(fd);
	errno = EINVAL;
	return NULL;
}

void vox_link_free(struct vox_link *l)
{
	if (!l)
		return;
	vox_beat_stop(l->beat);   /* it sends on @l: first */
	memset(l->ktx, 0, sizeof(l->ktx));
	memset(l->krx, 0, sizeof(l->krx));
	vox_arq_free(l->arq, link_drain_ms(l));   /* its threads use the descriptor */
	l->ops->close(l);
	pthread_mutex_destroy(&l->tx_lock);
	vox_reasm_free(l->reasm);
	vox_frame_decoder_free(l->dec);
	vox_free(l->obj);
	vox_free(l->piece);
	vox_free(l->scratch);
	vox_free(l->tx);
	vox_free(l);
}

static int link_timeout(const struct vox_link *l, int timeout_ms)
{
	return timeout_ms < 0 ? l->opts.timeout_ms : timeout_ms;
}

static void link_seal_frame(void *ctx, const uint8_t *frame, size_t n, uint8_t *tag)
{
	struct vox_link *l = ctx;

	vox_auth_mac(l->ktx, frame, n, tag);
}

/*
 * A sealed frame is taken if its MAC is right and its seq the next one
 * (streams; on serial lines the ARQ decides on seq); a replayed or
 * reordered frame has another seq.  seq never wraps on a sealed link
 * (link_frame stops at UINT32_MAX), so "later" is a plain comparison.
 */
static bool link_open_frame(void *ctx, const uint8_t *frame, size_t n, const uint8_t *tag)
{
	struct vox_link *l = ctx;
	uint32_t seq = vox_get32(frame + 12);

	if (l->arq)   /* the ARQ applies only the next seq, once (arq.h) */
		return vox_auth_mac_ok(l->krx, frame, n, tag);
	if (seq != l->rx_seq)
		return false;
	if (!vox_auth_mac_ok(l->krx, frame, n, tag))
		return false;
	l->rx_seq = seq + 1;
	return true;
}

void vox_link_seal(struct vox_link *l, const uint8_t tx_key[32], const uint8_t rx_key[32])
{
	pthread_mutex_lock(&l->tx_lock);
	memcpy(l->ktx, tx_key, sizeof(l->ktx));
	memcpy(l->krx, rx_key, sizeof(l->krx));
	l->sealed = true;
	if (l->arq) {   /* seq goes on: the ARQ's numbering spans the handshake */
		vox_arq_seal(l->arq, link_open_frame, link_seal_frame, l);
		pthread_mutex_unlock(&l->tx_lock);
		return;
	}
	l->seq = 0;
	l->rx_seq = 0;
	vox_frame_decoder_seal(l->dec, link_open_frame, l);
	pthread_mutex_unlock(&l->tx_lock);
}

bool vox_link_sealed(const struct vox_link *l)
{
	return l->sealed;
}

/* Encode and write one frame; the writer lock is held. */
static int link_frame(struct vox_link *l, struct vox_frame_hdr *h, const uint8_t *payload,
		      size_t len, int64_t deadline)
{
	size_t cap = vox_frame_sealed_size(VOX_FRAME_PAYLOAD_MAX, l->ops->stuffed);
	long n;
	int rc;

	if (l->sealed && l->seq == UINT32_MAX) {
		l->broken = true;   /* a wrapped seq would let old frames be replayed */
		return -ECONNRESET;
	}
	h->len = (uint32_t)len;
	h->seq = l->seq++;
	if (l->sealed)
		n = vox_frame_encode_sealed(h, payload, len, l->ops->stuffed, l->scratch, l->tx, cap,
					    link_seal_frame, l);
	else
		n = vox_frame_encode(h, payload, len, l->ops->stuffed, l->scratch, l->tx, cap);
	if (n < 0)
		return (int)n;
	if (l->arq)
		rc = vox_arq_send(l->arq, h->seq, l->tx, (size_t)n, deadline);
	else
		rc = l->ops->write(l, l->tx, (size_t)n, vox_left_ms(deadline));
	if (rc) {
		l->broken = true;   /* part of a frame may be on the wire */
		return rc;
	}
	l->st.frames_out++;
	l->st.bytes_out += (uint64_t)n;
	atomic_store(&l->tx_ms, vox_now_ms());
	return 0;
}

static int link_send_locked(struct vox_link *l, const struct vox_link_msg *m, int64_t deadline)
{
	struct vox_frame_hdr h = {
		.tag = (uint8_t)(m->type >> 8), .type = (uint8_t)m->type,
		.ttl = m->ttl ? m->ttl : VOX_TTL_DEFAULT, .src = m->src, .dst = m->dst,
	};
	const uint8_t *obj = m->payload;
	size_t len = m->len, piece;
	uint8_t *packed = NULL;
	uint32_t peer_max = l->arq ? vox_arq_payload(l->arq, l->peer_max) : l->peer_max;
	int rc = 0;

	if (l->broken)
		return -ECONNRESET;
	if (l->opts.compress && len >= VOX_LINK_COMPRESS_MIN) {
		long n = vox_compress(m->payload, len, 1, &packed);
		if (n < 0)
			return (int)n;
		if ((size_t)n <= len - len / 8) {
			obj = packed;
			len = (size_t)n;
			h.flags |= VOX_FLAG_COMPRESSED;
		}
	}
	if (len <= peer_max) {
		rc = link_frame(l, &h, obj, len, deadline);
		goto out;
	}
	piece = peer_max - VOX_CHUNK_HDR;
	struct vox_chunk c = {
		.transfer = ++l->transfer, .total = vox_chunk_count(len, piece),
		.len = (uint32_t)len, .crc = vox_crc32(0, obj, len),
	};
	h.flags |= VOX_FLAG_CHUNK;
	for (size_t off = 0; c.index < c.total; c.index++, off += piece) {
		size_t k = len - off < piece ? len - off : piece;
		vox_chunk_pack(&c, l->piece);
		memcpy(l->piece + VOX_CHUNK_HDR, obj + off, k);
		rc = link_frame(l, &h, l->piece, VOX_CHUNK_HDR + k, deadline);
		if (rc)
			goto out;
	}
out:
	if (!rc)
		l->st.objects_out++;
	vox_free(packed);
	return rc;
}

int vox_link_send(struct vox_link *l, const struct vox_link_msg *m, int timeout_ms)
{
	int64_t deadline = vox_now_ms() + link_timeout(l, timeout_ms);
	int rc;

	if (m->len > VOX_MSG_MAX || (m->len && !m->payload))
		return -EMSGSIZE;
	pthread_mutex_lock(&l->tx_lock);
	rc = link_send_locked(l, m, deadline);
	pthread_mutex_unlock(&l->tx_lock);
	return rc;
}

int vox_link_send_msg(struct vox_link *l, uint16_t dst, const struct vox_msg *msg,
		      int timeout_ms)
{
	size_t n = vox_msg_size(msg);
	struct vox_link_msg m = { .type = msg->type, .src = l->opts.node, .dst = dst };
	uint8_t *buf;
	long len;
	int rc;

	if (!n)
		return -EINVAL;   /* a field out of range or an unknown type */
	if (n > VOX_MSG_MAX)
		return -EMSGSIZE;
	buf = vox_malloc(n);
	if (!buf)
		return -ENOMEM;
	len = vox_msg_encode(msg, buf, n);
	if (len < 0) {
		vox_free(buf);
		return (int)len;
	}
	m.payload = buf;
	m.len = (size_t)len;
	rc = vox_link_send(l, &m, timeout_ms);
	vox_free(buf);
	return rc;
}

int vox_link_forward(struct vox_link *l, const struct vox_link_msg *m, int timeout_ms)
{
	struct vox_link_msg f = *m;

	if (m->ttl <= 1)
		return -ELOOP;
	f.ttl = (uint8_t)(m->ttl - 1);
	return vox_link_send(l, &f, timeout_ms);
}

/*
 * One decoded frame to an object: 1 with *@out filled, 0 if it was a
 * chunk of an unfinished object, or a negative error for a dropped one.
 */
static int link_object(struct vox_link *l, const struct vox_frame *f, struct vox_link_msg *out)
{
	const uint8_t *data = f->payload;
	size_t len = f->hdr.len;
	uint8_t flags = f->hdr.flags;
	uint8_t *whole = NULL;
	int rc;

	if (flags & VOX_FLAG_CHUNK) {
		struct vox_chunk c;
		struct vox_object o;
		rc = vox_chunk_parse(f->payload, f->hdr.len, &c);
		if (rc)
			return rc;
		rc = vox_reasm_add(l->reasm, &f->hdr, &c, &o);
		if (rc <= 0)
			return rc;
		whole = o.data;
		data = o.data;
		len = o.len;
		flags = o.flags;
	}
	if (flags & VOX_FLAG_COMPRESSED) {
		uint8_t *raw;
		long n = vox_decompress(data, len, l->opts.max_object, &raw);
		vox_free(whole);
		if (n < 0)
			return (int)n;
		whole = raw;
		data = raw;
		len = (size_t)n;
	}
	l->obj = whole;
	out->type = (uint16_t)(f->hdr.tag << 8 | f->hdr.type);
	out->src = f->hdr.src;
	out->dst = f->hdr.dst;
	out->ttl = f->hdr.ttl;
	out->seq = f->hdr.seq;
	out->payload = data;
	out->len = len;
	return 1;
}

static bool link_is_idle(const struct vox_frame *f)
{
	return f->hdr.tag == VOX_LINK_IDLE_TAG && f->hdr.type == VOX_LINK_IDLE_TYPE &&
	       f->hdr.len == 0 && !(f->hdr.flags & VOX_FLAG_CHUNK);
}

/*
 * One read of the transport within @deadline, or before the silence bound
 * runs out.  At the bound what is already there is still read (a reader
 * that was busy elsewhere finds the peer's bytes waiting); only if nothing
 * is does the peer count as lost: -EHOSTDOWN.
 */
static long link_read(struct vox_link *l, int64_t deadline)
{
	int left = vox_left_ms(deadline);
	long n;

	if (l->silence_ms > 0) {
		int64_t lost_at = atomic_load(&l->rx_ms) + l->silence_ms;
		int quiet = vox_left_ms(lost_at);

		if (quiet < left)
			left = quiet;
		n = l->ops->read(l, l->rx, sizeof(l->rx), left);
		if (n > 0)
			atomic_store(&l->rx_ms, vox_now_ms());
		else if (n == -ETIMEDOUT && vox_now_ms() >= lost_at)
			n = -EHOSTDOWN;
		return n;
	}
	return l->ops->read(l, l->rx, sizeof(l->rx), left);
}

/*
 * A reader that paused (a root idle at its menu, a reader held back by a
 * full mailbox) gives the peer a whole bound from now: silence is the
 * peer's, never the reader's own.
 */
static void link_recv_begin(struct vox_link *l)
{
	int64_t now = vox_now_ms();

	if (l->silence_ms > 0 && now - l->recv_end_ms > l->silence_ms / 3 &&
	    atomic_load(&l->rx_ms) < now)
		atomic_store(&l->rx_ms, now);
}

static int link_recv_end(struct vox_link *l, int rc)
{
	l->recv_end_ms = vox_now_ms();
	return rc;
}

/*
 * vox_link_recv on a serial line: the frames come from the ARQ, in seq
 * order.  Its receiver thread reads the line whoever reads the link, so
 * the silence bound runs from when it last heard a byte
 * (vox_arq_heard_ms): past it with nothing heard the peer is lost,
 * -EHOSTDOWN; heard meanwhile, the wait goes on.  Idle frames only say
 * the peer lives.
 */
static int link_recv_arq(struct vox_link *l, struct vox_link_msg *out, int64_t deadline)
{
	for (;;) {
		int64_t until = deadline, lost_at = 0;
		struct vox_frame f;
		int rc;

		if (l->silence_ms > 0) {
			lost_at = vox_arq_heard_ms(l->arq) + l->silence_ms;
			if (lost_at < until)
				until = lost_at;
		}
		rc = vox_arq_recv(l->arq, &f, until);
		if (rc == -ETIMEDOUT && until < deadline) {
			if (vox_now_ms() >= vox_arq_heard_ms(l->arq) + l->silence_ms)
				return -EHOSTDOWN;
			continue;
		}
		if (rc < 0)
			return rc;
		if (link_is_idle(&f)) {
			l->st.idle_in++;
			continue;
		}
		l->st.frames_in++;
		rc = link_object(l, &f, out);
		if (rc < 0) {
			l->st.dropped++;
			continue;
		}
		if (rc == 1) {
			l->st.objects_in++;
			return 0;
		}
	}
}

int vox_link_recv(struct vox_link *l, struct vox_link_msg *out, int timeout_ms)
{
	int64_t deadline = vox_now_ms() + link_timeout(l, timeout_ms);

	vox_free(l->obj);
	l->obj = NULL;
	if (l->arq)
		return link_recv_arq(l, out, deadline);
	link_recv_begin(l);
	for (;;) {
		while (l->rx_pos < l->rx_len) {
			struct vox_frame f;
			size_t used;
			int rc = vox_frame_decoder_feed(l->dec, l->rx + l->rx_pos,
							l->rx_len - l->rx_pos, &used, &f);
			l->rx_pos += used;
			if (rc == 0)
				break;
			if (rc == -EACCES && !l->ops->stuffed) {
				l->rx_pos = l->rx_len;   /* unread: the stream is not the peer's */
				l->broken = true;
				return link_recv_end(l, -ECONNRESET);
			}
			if (rc < 0)
				continue;   /* counted by the decoder */
			if (link_is_idle(&f)) {
				l->st.idle_in++;
				continue;
			}
			l->st.frames_in++;
			rc = link_object(l, &f, out);
			if (rc < 0) {
				l->st.dropped++;
				continue;
			}
			if (rc == 1) {
				l->st.objects_in++;
				return link_recv_end(l, 0);
			}
		}
		long n = link_read(l, deadline);
		if (n < 0)
			return link_recv_end(l, (int)n);
		l->rx_pos = 0;
		l->rx_len = (size_t)n;
		l->st.bytes_in += (uint64_t)n;
	}
}

/*
 * vox_link_recv_plain on a serial line: a damaged frame never reaches us
 * (the ARQ drops it and has it sent again), so only what a frame says
 * can refuse it.
 */
static int link_recv_plain_arq(struct vox_link *l, struct vox_link_msg *out, size_t max_len,
			       int64_t deadline)
{
	struct vox_frame f;
	int rc = vox_arq_recv(l->arq, &f, deadline);

	if (rc < 0)
		return rc;
	l->st.frames_in++;
	if (f.hdr.flags || f.hdr.len > max_len)
		return -EACCES;
	*out = (struct vox_link_msg){ .type = (uint16_t)(f.hdr.tag << 8 | f.hdr.type),
				      .src = f.hdr.src, .dst = f.hdr.dst, .ttl = f.hdr.ttl,
				      .seq = f.hdr.seq, .payload = f.payload, .len = f.hdr.len };
	l->st.objects_in++;
	return 0;
}

int vox_link_recv_plain(struct vox_link *l, struct vox_link_msg *out, size_t max_len,
			int timeout_ms)
{
	int64_t deadline = vox_now_ms() + link_timeout(l, timeout_ms);

	vox_free(l->obj);
	l->obj = NULL;
	if (l->arq)
		return link_recv_plain_arq(l, out, max_len, deadline);
	for (;;) {
		while (l->rx_pos < l->rx_len) {
			struct vox_frame f;
			size_t used;
			int rc = vox_frame_decoder_feed(l->dec, l->rx + l->rx_pos,
							l->rx_len - l->rx_pos, &used, &f);
			l->rx_pos += used;
			if (rc == 0)
				break;
			if (rc < 0)
				return -EACCES;
			l->st.frames_in++;
			if (f.hdr.flags || f.hdr.len > max_len)
				return -EACCES;
			*out = (struct vox_link_msg){ .type = (uint16_t)(f.hdr.tag << 8 | f.hdr.type),
						      .src = f.hdr.src, .dst = f.hdr.dst,
						      .ttl = f.hdr.ttl, .seq = f.hdr.seq,
						      .payload = f.payload, .len = f.hdr.len };
			l->st.objects_in++;
			return 0;
		}
		long n = l->ops->read(l, l->rx, sizeof(l->rx), vox_left_ms(deadline));
		if (n < 0)
			return (int)n;
		l->rx_pos = 0;
		l->rx_len = (size_t)n;
		l->st.bytes_in += (uint64_t)n;
	}
}

int vox_link_recv_msg(struct vox_link *l, struct vox_link_msg *raw, struct vox_msg *out,
		      int timeout_ms)
{
	int64_t deadline = vox_now_ms() + link_timeout(l, timeout_ms);

	for (;;) {
		int rc = vox_link_recv(l, raw, vox_left_ms(deadline));
		if (rc)
			return rc;
		if (vox_msg_parse(raw->type, raw->payload, raw->len, out, NULL) == 0)
			return 0;
		l->st.dropped++;
	}
}

static int hello_send(struct vox_link *l, uint8_t role, int64_t deadline, struct vox_err *err)
{
	struct vox_msg m = { .type = VOX_MSG_HELLO };
	int rc;

	m.u.hello = (struct vox_msg_hello){
		.version = VOX_HELLO_VERSION, .node = l->opts.node, .role = role,
		.max_payload = l->opts.max_payload,
		.features = l->opts.silence_ms > 0 ? VOX_FEATURES | VOX_FEATURE_IDLE : VOX_FEATURES,
		.mem_mib = l->opts.mem_mib > 0xffffffu ? 0xffffffu : l->opts.mem_mib,
	};
	rc = vox_link_send_msg(l, VOX_NODE_BROADCAST, &m, vox_left_ms(deadline));
	return rc ? vox_err_set(err, rc, "%s: hello not sent", l->ops->name) : 0;
}

/* Wait for the peer's hello and take what it says (vox_link_hello). */
static int hello_take(struct vox_link *l, int64_t deadline, struct vox_msg_hello *peer,
		      struct vox_err *err)
{
	struct vox_msg m;
	struct vox_link_msg raw;
	int rc;

	rc = vox_link_recv_msg(l, &raw, &m, vox_left_ms(deadline));
	if (rc)
		return vox_err_set(err, rc, "%s: no hello from the peer", l->ops->name);
	if (m.type == VOX_MSG_MESSAGE)   /* a refusal: a serving board busy with another root */
		return vox_err_set(err, -ECONNREFUSED, "%s: refused by %.8s: %.*s", l->ops->name,
				   m.u.text.sender, (int)m.u.text.len, m.u.text.text);
	if (m.type != VOX_MSG_HELLO)
		return vox_err_set(err, -EPROTO, "%s: peer sent %s before hello", l->ops->name,
				   vox_msg_name(m.type));
	if (m.u.hello.version != VOX_HELLO_VERSION)
		return vox_err_set(err, -EPROTO,
				   "%s: peer speaks protocol version %u, this end version %u",
				   l->ops->name, m.u.hello.version, VOX_HELLO_VERSION);
	vox_link_set_peer_max(l, m.u.hello.max_payload);
	l->features = (VOX_FEATURES | VOX_FEATURE_IDLE) & m.u.hello.features;
	if (l->opts.silence_ms <= 0)
		l->features &= ~VOX_FEATURE_IDLE;
	if (!(l->features & VOX_FEATURE_ZLIB)) {
		pthread_mutex_lock(&l->tx_lock);
		l->opts.compress = false;   /* the peer could not inflate it */
		pthread_mutex_unlock(&l->tx_lock);
	}
	if (peer)
		*peer = m.u.hello;
	return 0;
}

/*
 * Both hellos are through: if both ends announced idle frames, start ours
 * and take the peer's silence as its loss from now on.  A heartbeat that
 * cannot start leaves the link as it was before liveness (no bound).
 */
static int hello_done(struct vox_link *l, int rc)
{
	if (rc || !(l->features & VOX_FEATURE_IDLE) || l->beat)
		return rc;
	atomic_store(&l->rx_ms, vox_now_ms());
	l->beat = vox_beat_start(l, l->opts.silence_ms);
	if (l->beat)
		l->silence_ms = l->opts.silence_ms;
	return 0;
}

int vox_link_hello(struct vox_link *l, uint8_t role, int timeout_ms, struct vox_msg_hello *peer,
		   struct vox_err *err)
{
	int64_t deadline = vox_now_ms() + link_timeout(l, timeout_ms);
	int rc = hello_send(l, role, deadline, err);

	return hello_done(l, rc ? rc : hello_take(l, deadline, peer, err));
}

int vox_link_hello_answer(struct vox_link *l, uint8_t role, int timeout_ms,
			  struct vox_msg_hello *peer, struct vox_err *err)
{
	int64_t deadline = vox_now_ms() + link_timeout(l, timeout_ms);
	int rc = hello_take(l, deadline, peer, err);

	return hello_done(l, rc ? rc : hello_send(l, role, deadline, err));
}

int vox_link_idle(struct vox_link *l, int quiet_ms)
{
	struct vox_frame_hdr h = { .tag = VOX_LINK_IDLE_TAG, .type = VOX_LINK_IDLE_TYPE,
				   .ttl = 1, .src = l->opts.node, .dst = VOX_NODE_BROADCAST };
	int rc = 0, queued = 0;

	if (vox_now_ms() - atomic_load(&l->tx_ms) < quiet_ms)
		return 0;
	/*
	 * Bytes still queued (unread or unacknowledged): the line is busy, or
	 * the peer is not reading (a root idle at its menu): another frame
	 * could only fill its buffer and, at last, block us.
	 */
	if (ioctl(l->fd, TIOCOUTQ, &queued) == 0 && queued > 0)
		return 0;
	if (pthread_mutex_trylock(&l->tx_lock))
		return 0;   /* a sender is on the wire */
	if (l->broken) {
		rc = -ECONNRESET;
	} else {
		rc = link_frame(l, &h, (const uint8_t *)"", 0, vox_now_ms() + quiet_ms);
		if (!rc) {
			l->st.frames_out--;
			l->st.idle_out++;
		}
	}
	pthread_mutex_unlock(&l->tx_lock);
	return rc;
}

int vox_link_silence_ms(const struct vox_link *l)
{
	return l->silence_ms;
}

void vox_link_stats(const struct vox_link *l, struct vox_link_stats *st)
{
	*st = l->st;
	st->line_rc = l->ops->line_counters ? l->ops->line_counters((struct vox_link *)l, &st->line)
					    : -EOPNOTSUPP;
	if (l->arq) {
		vox_arq_stats(l->arq, &st->arq, &st->decoder);
		st->bytes_in = st->arq.bytes_in;
		st->bytes_out = st->arq.bytes_out;
		return;
	}
	st->decoder = *vox_frame_decoder_stats(l->dec);
}

int vox_link_stats_text(const char *kind, const struct vox_link_stats *st, char *buf, size_t n)
{
	const struct vox_frame_stats *d = &st->decoder;
	const struct vox_arq_stats *a = &st->arq;
	const struct vox_line_counters *c = &st->line;
	char line[128];

	if (!st->line_rc)
		snprintf(line, sizeof(line), "frame %u overrun %u parity %u brk %u buf_overrun %u",
			 c->frame, c->overrun, c->parity, c->brk, c->buf_overrun);
	else if (st->line_rc == -EOPNOTSUPP)
		snprintf(line, sizeof(line), "none (not a serial line)");
	else
		snprintf(line, sizeof(line), "not available (TIOCGICOUNT: %s)", strerror(-st->line_rc));
	return snprintf(buf, n, "%s: frames in %llu out %llu, caught crc %llu mac %llu header %llu; "
			"serial: retransmits %llu (timeouts %llu, fast %llu) duplicates %llu gaps %llu "
			"payload %u; uart errors: %s", kind,
			(unsigned long long)st->frames_in, (unsigned long long)st->frames_out,
			(unsigned long long)d->bad_crc, (unsigned long long)d->bad_mac,
			(unsigned long long)(d->bad_header + d->bad_flags),
			(unsigned long long)a->retransmits, (unsigned long long)a->timeouts,
			(unsigned long long)a->fast_retransmits, (unsigned long long)a->duplicates,
			(unsigned long long)a->gaps, a->payload, line);
}
