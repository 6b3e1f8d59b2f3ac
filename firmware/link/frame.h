/*
 * frame.h - the frame around every message: header, payload, CRC-32, and
 * the resumable decoder.  docs/protocol.md is the long form.
 *
 * Wire layout, little-endian, protocol version VOX_PROTO_VERSION:
 *
 *   off size field
 *     0    2 magic 'V' 'X' (0x56 0x58)
 *     2    1 version (1)
 *     3    1 flags: bits 0-3 advisory (ignored if unknown), bits 4-7
 *            must-understand (a frame with an unknown one is dropped)
 *     4    1 tag  (enum vox_tag: link, command, message, data, quit)
 *     5    1 type (the message within the tag, message.h)
 *     6    1 ttl  (hops left when routed; a router drops a frame at 0)
 *     7    1 reserved, sent 0, ignored
 *     8    2 src node id
 *    10    2 dst node id (VOX_NODE_BROADCAST: every node)
 *    12    4 seq  (per sender and link, +1 per frame, wraps)
 *    16    4 len  (payload bytes, 0..VOX_FRAME_PAYLOAD_MAX)
 *    20  len payload
 *   20+len 4 CRC-32 (zlib's crc32) over bytes [0, 20+len)
 *
 * On an authenticated link (auth.h) the trailer is a 32-byte MAC over the
 * same bytes instead (a sealed frame): the encoder takes a sealer, the
 * decoder an opener that checks it before anything of the frame is looked
 * at beyond its length.
 *
 * Stream transports (TCP, in-board pair) send frames back to back.  Serial
 * lines stuff each frame with COBS (cobs.h) between 0x00 delimiters
 * (0x00 COBS(frame) 0x00), so the decoder resynchronises at the next
 * delimiter after garbage.
 *
 * The decoder never allocates after vox_frame_decoder_new(): a length above
 * its limit is rejected from the header alone.  Build with -DVOX_FUZZING to
 * skip the CRC check (only for fuzzers, so they reach the parsers).
 *
 * Threading: a decoder belongs to one reader; the encoder is reentrant.
 */
#ifndef VOX_FRAME_H
#define VOX_FRAME_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define VOX_PROTO_VERSION     1
#define VOX_FRAME_MAGIC0      0x56  /* 'V' */
#define VOX_FRAME_MAGIC1      0x58  /* 'X' */
#define VOX_FRAME_HDR         20u
#define VOX_FRAME_CRC         4u
#define VOX_FRAME_PAYLOAD_MAX 65536u  /* largest payload of one frame */
#define VOX_FRAME_MAX         (VOX_FRAME_HDR + VOX_FRAME_PAYLOAD_MAX + VOX_FRAME_CRC)
#define VOX_FRAME_MAC         32u     /* a sealed frame's trailer (auth.h) */
#define VOX_FRAME_SEALED_MAX  (VOX_FRAME_HDR + VOX_FRAME_PAYLOAD_MAX + VOX_FRAME_MAC)

/* Flags.  Low nibble: advisory.  High nibble: must-understand. */
#define VOX_FLAG_ADVISORY_MASK 0x0fu
#define VOX_FLAG_MUST_MASK     0xf0u
#define VOX_FLAG_COMPRESSED    0x10u  /* object is u32 raw length + zlib stream */
#define VOX_FLAG_CHUNK         0x20u  /* payload is one chunk of an object (chunk.h) */
#define VOX_FLAG_KNOWN_MUST    (VOX_FLAG_COMPRESSED | VOX_FLAG_CHUNK)

/* Node ids. */
#define VOX_NODE_ROOT      0x0000u
#define VOX_NODE_DISPLAY   0xfffeu
#define VOX_NODE_BROADCAST 0xffffu
#define VOX_TTL_DEFAULT    16u

struct vox_frame_hdr {
	uint8_t version;
	uint8_t flags;
	uint8_t tag;
	uint8_t type;
	uint8_t ttl;
	uint16_t src, dst;
	uint32_t seq;
	uint32_t len;
};

/* A decoded frame; @payload points into the decoder and is valid until its next feed. */
struct vox_frame {
	struct vox_frame_hdr hdr;
	const uint8_t *payload;
};

/* Most bytes vox_frame_encode writes for a payload of @len (exact for plain streams). */
size_t vox_frame_encoded_size(size_t len, bool stuffed);

/* The same for a sealed frame (a VOX_FRAME_MAC trailer). */
size_t vox_frame_sealed_size(size_t len, bool stuffed);

/*
 * A sealed frame's MAC: the sealer writes @tag for the @n bytes of header
 * and payload at @frame; the opener returns true if @tag is theirs (and
 * may refuse a frame for its header alone, e.g. its seq).  @ctx is the
 * caller's.
 */
typedef void vox_frame_seal_fn(void *ctx, const uint8_t *frame, size_t n, uint8_t *tag);
typedef bool vox_frame_open_fn(void *ctx, const uint8_t *frame, size_t n, const uint8_t *tag);

/*
 * Encode one frame into @out (room for @cap bytes).  @hdr->len must equal
 * @len; the version is written as VOX_PROTO_VERSION whatever @hdr says.
 * Stuffed frames need a scratch buffer of VOX_FRAME_HDR + len + 4 bytes
 * (@scratch; ignored when !stuffed).  Returns the encoded length, or
 * -EMSGSIZE (len above VOX_FRAME_PAYLOAD_MAX or @cap too small) or -EINVAL.
 */
long vox_frame_encode(const struct vox_frame_hdr *hdr, const void *payload, size_t len,
		      bool stuffed, uint8_t *scratch, uint8_t *out, size_t cap);

/*
 * As vox_frame_encode, with the MAC of @seal (called with @ctx) as the
 * trailer in place of the CRC; @scratch (stuffed) needs VOX_FRAME_HDR +
 * len + VOX_FRAME_MAC bytes, @cap vox_frame_sealed_size(len, stuffed).
 */
long vox_frame_encode_sealed(const struct vox_frame_hdr *hdr, const void *payload, size_t len,
			     bool stuffed, uint8_t *scratch, uint8_t *out, size_t cap,
			     vox_frame_seal_fn *seal, void *ctx);

/* Header @b (VOX_FRAME_HDR bytes) to a struct, and back. */
void vox_frame_hdr_pack(const struct vox_frame_hdr *hdr, uint8_t *b);
void vox_frame_hdr_unpack(const uint8_t *b, struct vox_frame_hdr *hdr);

struct vox_frame_decoder;

/* Counters of what a decoder has seen (frames delivered, and what it dropped). */
struct vox_frame_stats {
	uint64_t frames;      /* good frames delivered */
	uint64_t bad_crc;     /* frames whose CRC did not match */
	uint64_t bad_mac;     /* sealed frames the opener refused (MAC, or seq: a replay) */
	uint64_t bad_header;  /* bad magic, version, length above limit, or COBS size mismatch */
	uint64_t bad_flags;   /* unknown must-understand flag */
	uint64_t garbage;     /* bytes skipped while hunting for a frame */
};

/*
 * New decoder for payloads up to @max_payload (1..VOX_FRAME_PAYLOAD_MAX;
 * 0 means VOX_FRAME_PAYLOAD_MAX), for a stuffed (serial) or a plain stream.
 * Its one buffer is allocated here.  Returns NULL with errno EINVAL or
 * ENOMEM.  Free with vox_frame_decoder_free().
 */
struct vox_frame_decoder *vox_frame_decoder_new(uint32_t max_payload, bool stuffed);
void vox_frame_decoder_free(struct vox_frame_decoder *d);

/* Forget any partial frame (after the transport reconnects). */
void vox_frame_decoder_reset(struct vox_frame_decoder *d);

/*
 * From the next frame on, every frame is sealed: its trailer is a
 * VOX_FRAME_MAC checked by @open (with @ctx) before the frame is
 * delivered; one refused is dropped and reported as -EACCES.  Call it
 * between frames (after a feed that returned 1).  Never undone.
 */
void vox_frame_decoder_seal(struct vox_frame_decoder *d, vox_frame_open_fn *open, void *ctx);

/*
 * Feed @len bytes (any chunk of the stream).  Consumes input up to the end
 * of the first complete or rejected frame and stores the count in *@used.
 * Returns
 *   1          a frame is complete in *@out (payload valid until the next call)
 *   0          all input consumed, no frame complete yet
 *   -EBADMSG   a frame failed its CRC (dropped)
 *   -EACCES    a sealed frame failed its opener (dropped unparsed)
 *   -EMSGSIZE  a header announced a payload above the limit (dropped unread)
 *   -EPROTO    bad magic or version, or an unknown must-understand flag (dropped)
 * After a negative return the decoder has resynchronised: call it again
 * with the rest of the input.
 */
int vox_frame_decoder_feed(struct vox_frame_decoder *d, const uint8_t *in, size_t len,
			   size_t *used, struct vox_frame *out);

const struct vox_frame_stats *vox_frame_decoder_stats(const struct vox_frame_decoder *d);

/* Little-endian helpers shared by the link modules. */
static inline void vox_put16(uint8_t *b, uint16_t v)
{
	b[0] = (uint8_t)v;
	b[1] = (uint8_t)(v >> 8);
}

static inline void vox_put32(uint8_t *b, uint32_t v)
{
	b[0] = (uint8_t)v;
	b[1] = (uint8_t)(v >> 8);
	b[2] = (uint8_t)(v >> 16);
	b[3] = (uint8_t)(v >> 24);
}

static inline uint16_t vox_get16(const uint8_t *b)
{
	return (uint16_t)(b[0] | b[1] << 8);
}

static inline uint32_t vox_get32(const uint8_t *b)
{
	return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
}

#endif
