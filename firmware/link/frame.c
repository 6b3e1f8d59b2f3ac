/*
 * The decoder is one state machine over both framings.  Plain streams:
 * hunt for the magic, read the header, check it, read payload and CRC.
 * Stuffed streams: unstuff into the buffer up to the next delimiter,
 * checking the header as soon as it is complete so that a lying length is
 * refused before any more of the frame is read.  Bytes that never looked
 * like a frame (no magic) are counted as garbage and skipped silently;
 * anything that did look like one and fails is reported once.
 */
#include "frame.h"

#include <errno.h>
#include <string.h>

#include "cobs.h"
#include "common/alloc.h"
#include "crc.h"

struct vox_frame_decoder {
	bool stuffed;
	bool discard;          /* stuffed: skip to the next delimiter */
	bool hdr_ok;           /* header checked */
	uint32_t max_payload;
	size_t trailer;        /* VOX_FRAME_CRC, or VOX_FRAME_MAC once sealed */
	vox_frame_open_fn *open;
	void *open_ctx;
	size_t n;              /* bytes in buf */
	size_t need;           /* plain: total bytes of the current frame once the header is known */
	struct vox_cobs cobs;
	struct vox_frame_stats stats;
	uint8_t *buf;          /* VOX_FRAME_HDR + max_payload + VOX_FRAME_MAC */
};

void vox_frame_hdr_pack(const struct vox_frame_hdr *hdr, uint8_t *b)
{
	b[0] = VOX_FRAME_MAGIC0;
	b[1] = VOX_FRAME_MAGIC1;
	b[2] = VOX_PROTO_VERSION;
	b[3] = hdr->flags;
	b[4] = hdr->tag;
	b[5] = hdr->type;
	b[6] = hdr->ttl;
	b[7] = 0;
	vox_put16(b + 8, hdr->src);
	vox_put16(b + 10, hdr->dst);
	vox_put32(b + 12, hdr->seq);
	vox_put32(b + 16, hdr->len);
}

void vox_frame_hdr_unpack(const uint8_t *b, struct vox_frame_hdr *hdr)
{
	hdr->version = b[2];
	hdr->flags = b[3];
	hdr->tag = b[4];
	hdr->type = b[5];
	hdr->ttl = b[6];
	hdr->src = vox_get16(b + 8);
	hdr->dst = vox_get16(b + 10);
	hdr->seq = vox_get32(b + 12);
	hdr->len = vox_get32(b + 16);
}

size_t vox_frame_encoded_size(size_t len, bool stuffed)
{
	size_t raw = VOX_FRAME_HDR + len + VOX_FRAME_CRC;

	return stuffed ? vox_cobs_max(raw) + 2 : raw;
}

size_t vox_frame_sealed_size(size_t len, bool stuffed)
{
	size_t raw = VOX_FRAME_HDR + len + VOX_FRAME_MAC;

	return stuffed ? vox_cobs_max(raw) + 2 : raw;
}

static long frame_encode(const struct vox_frame_hdr *hdr, const void *payload, size_t len,
			 bool stuffed, uint8_t *scratch, uint8_t *out, size_t cap,
			 vox_frame_seal_fn *seal, void *ctx)
{
	uint8_t *raw = stuffed ? scratch : out;
	size_t n = VOX_FRAME_HDR + len;
	size_t need = seal ? vox_frame_sealed_size(len, stuffed) : vox_frame_encoded_size(len, stuffed);

	if (!hdr || (len && !payload) || hdr->len != len || (stuffed && !scratch))
		return -EINVAL;
	if (len > VOX_FRAME_PAYLOAD_MAX || cap < need)
		return -EMSGSIZE;
	vox_frame_hdr_pack(hdr, raw);
	if (len)
		memcpy(raw + VOX_FRAME_HDR, payload, len);
	if (seal) {
		seal(ctx, raw, n, raw + n);
		n += VOX_FRAME_MAC;
	} else {
		vox_put32(raw + n, vox_crc32(0, raw, n));
		n += VOX_FRAME_CRC;
	}
	if (!stuffed)
		return (long)n;
	out[0] = VOX_COBS_DELIM;
	n = vox_cobs_encode(raw, n, out + 1) + 1;
	out[n++] = VOX_COBS_DELIM;
	return (long)n;
}

long vox_frame_encode(const struct vox_frame_hdr *hdr, const void *payload, size_t len,
		      bool stuffed, uint8_t *scratch, uint8_t *out, size_t cap)
{
	return frame_encode(hdr, payload, len, stuffed, scratch, out, cap, NULL, NULL);
}

long vox_frame_encode_sealed(const struct vox_frame_hdr *hdr, const void *payload, size_t len,
			     bool stuffed, uint8_t *scratch, uint8_t *out, size_t cap,
			     vox_frame_seal_fn *seal, void *ctx)
{
	if (!seal)
		return -EINVAL;
	return frame_encode(hdr, payload, len, stuffed, scratch, out, cap, seal, ctx);
}

struct vox_frame_decoder *vox_frame_decoder_new(uint32_t max_payload, bool stuffed)
{
	struct vox_frame_decoder *d;

	if (max_payload == 0)
		max_payload = VOX_FRAME_PAYLOAD_MAX;
	if (max_payload > VOX_FRAME_PAYLOAD_MAX) {
		errno = EINVAL;
		return NULL;
	}
	d = vox_calloc(1, sizeof(*d));
	if (!d)
		return NULL;
	d->buf = vox_malloc(VOX_FRAME_HDR + (size_t)max_payload + VOX_FRAME_MAC);
	if (!d->buf) {
		vox_free(d);
		errno = ENOMEM;
		return NULL;
	}
	d->stuffed = stuffed;
	d->max_payload = max_payload;
	d->trailer = VOX_FRAME_CRC;
	return d;
}

void vox_frame_decoder_free(struct vox_frame_decoder *d)
{
	if (!d)
		return;
	vox_free(d->buf);
	vox_free(d);
}

static void dec_restart(struct vox_frame_decoder *d)
{
	d->n = 0;
	d->need = 0;
	d->hdr_ok = false;
	vox_cobs_reset(&d->cobs);
}

void vox_frame_decoder_reset(struct vox_frame_decoder *d)
{
	dec_restart(d);
	d->discard = false;
}

void vox_frame_decoder_seal(struct vox_frame_decoder *d, vox_frame_open_fn *open, void *ctx)
{
	d->open = open;
	d->open_ctx = ctx;
	d->trailer = VOX_FRAME_MAC;
}

const struct vox_frame_stats *vox_frame_decoder_stats(const struct vox_frame_decoder *d)
{
	return &d->stats;
}

/* The header in buf is complete: 0 if it may start a frame, else the error to report. */
static int dec_check_header(struct vox_frame_decoder *d)
{
	struct vox_frame_hdr h;

	vox_frame_hdr_unpack(d->buf, &h);
	if (h.version != VOX_PROTO_VERSION) {
		d->stats.bad_header++;
		return -EPROTO;
	}
	if (h.len > d->max_payload) {
		d->stats.bad_header++;
		return -EMSGSIZE;
	}
	d->need = VOX_FRAME_HDR + (size_t)h.len + d->trailer;
	d->hdr_ok = true;
	return 0;
}

/* A whole frame of d->n bytes is in buf: 1 with *out filled, or the error. */
static int dec_finish(struct vox_frame_decoder *d, struct vox_frame *out)
{
	size_t body = d->n - d->trailer;
	uint32_t crc = vox_get32(d->buf + body);

	/* sealed: the MAC first, so nothing an unauthenticated sender wrote is looked at */
	if (d->open) {
		if (!d->open(d->open_ctx, d->buf, body, d->buf + body)) {
			d->stats.bad_mac++;
			return -EACCES;
		}
		goto opened;
	}
#ifndef VOX_FUZZING
	if (crc != vox_crc32(0, d->buf, body)) {
		d->stats.bad_crc++;
		return -EBADMSG;
	}
#else
	(void)crc;
#endif
opened:
	vox_frame_hdr_unpack(d->buf, &out->hdr);
	if (out->hdr.flags & VOX_FLAG_MUST_MASK & ~VOX_FLAG_KNOWN_MUST) {
		d->stats.bad_flags++;
		return -EPROTO;
	}
	out->payload = d->buf + VOX_FRAME_HDR;
	d->stats.frames++;
	return 1;
}

/* Plain stream: the magic must start the buffer; returns false if @b was garbage. */
static bool dec_magic(struct vox_frame_decoder *d, uint8_t b)
{
	if (d->n == 0 && b == VOX_FRAME_MAGIC0)
		return true;
	if (d->n == 1 && b == VOX_FRAME_MAGIC1)
		return true;
	if (d->n == 1 && b == VOX_FRAME_MAGIC0) {
		d->stats.garbage++;   /* the earlier 'V' was noise; this one may start a frame */
		return false;
	}
	d->stats.garbage += d->n + 1;
	d->n = 0;
	return false;
}

/*
 * Plain stream, after a header was refused: the 'V' 'X' that started it
 * may have been noise and a real frame may begin inside those 20 bytes, so
 * keep them from the next 'V' on instead of dropping them all.
 */
static void dec_rescan(struct vox_frame_decoder *d)
{
	size_t k = 1;

	while (k < d->n && !(d->buf[k] == VOX_FRAME_MAGIC0 &&
			     (k + 1 == d->n || d->buf[k + 1] == VOX_FRAME_MAGIC1)))
		k++;
	d->stats.garbage += k;
	memmove(d->buf, d->buf + k, d->n - k);
	d->n -= k;
	d->need = 0;
	d->hdr_ok = false;
}

static int dec_feed_plain(struct vox_frame_decoder *d, const uint8_t *in, size_t len,
			  size_t *used, struct vox_frame *out)
{
	size_t i = 0;
	int rc;

	while (i < len) {
		if (d->n < 2) {
			uint8_t b = in[i++];
			if (dec_magic(d, b))
				d->buf[d->n++] = b;
			continue;
		}
		size_t want = (d->hdr_ok ? d->need : VOX_FRAME_HDR) - d->n;
		size_t take = len - i < want ? len - i : want;
		memcpy(d->buf + d->n, in + i, take);
		d->n += take;
		i += take;
		if (!d->hdr_ok) {
			if (d->n < VOX_FRAME_HDR)
				continue;
			rc = dec_check_header(d);
			if (rc) {
				dec_rescan(d);
				*used = i;
				return rc;
			}
		}
		if (d->n == d->need) {
			rc = dec_finish(d, out);
			dec_restart(d);
			*used = i;
			return rc;
		}
	}
	*used = i;
	return 0;
}

static int dec_feed_stuffed(struct vox_frame_decoder *d, const uint8_t *in, size_t len,
			    size_t *used, struct vox_frame *out)
{
	size_t cap = VOX_FRAME_HDR + (size_t)d->max_payload + d->trailer;
	uint8_t dec[2];
	int rc;

	for (size_t i = 0; i < len; i++) {
		uint8_t b = in[i];

		if (b == VOX_COBS_DELIM) {
			bool had = d->n > 0 && !d->discard;
			d->discard = false;
			if (!had) {
				dec_restart(d);
				continue;
			}
			*used = i + 1;
			if (!d->hdr_ok || d->n != d->need || d->cobs.left) {
				d->stats.bad_header++;
				rc = -EBADMSG;     /* a half frame, a fake delimiter, a cut block */
			} else {
				rc = dec_finish(d, out);
			}
			dec_restart(d);
			return rc;
		}
		if (d->discard) {
			d->stats.garbage++;
			continue;
		}
		int k = vox_cobs_decode_byte(&d->cobs, b, dec);
		for (int j = 0; j < k; j++) {
			if (d->n < 2 && dec[j] != (d->n ? VOX_FRAME_MAGIC1 : VOX_FRAME_MAGIC0)) {
				d->stats.garbage += d->n + 1;
				d->discard = true;
				break;
			}
			if (d->n == cap) {
				d->stats.bad_header++;
				d->discard = true;
				*used = i + 1;
				return -EMSGSIZE;
			}
			d->buf[d->n++] = dec[j];
			if (d->n == VOX_FRAME_HDR) {
				rc = dec_check_header(d);
				if (rc) {
					d->discard = true;
					*used = i + 1;
					return rc;
				}
			}
			if (d->hdr_ok && d->n > d->need) {
				d->stats.bad_header++;
				d->discard = true;
				*used = i + 1;
				return -EMSGSIZE;
			}
		}
	}
	*used = len;
	return 0;
}

int vox_frame_decoder_feed(struct vox_frame_decoder *d, const uint8_t *in, size_t len,
			   size_t *used, struct vox_frame *out)
{
	if (d->stuffed)
		return dec_feed_stuffed(d, in, len, used, out);
	return dec_feed_plain(d, in, len, used, out);
}
