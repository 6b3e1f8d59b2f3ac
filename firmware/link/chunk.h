/*
 * chunk.h - large objects as a run of bounded frames, and their reassembly.
 *
 * An object (a message payload, possibly compressed) longer than one
 * frame's payload travels as chunks: frames with VOX_FLAG_CHUNK whose
 * payload is a 20-byte chunk header and a piece of the object:
 *
 *   off size field
 *     0    4 transfer id (per sender, new for each object)
 *     4    4 index (0 .. total-1, sent in order)
 *     8    4 total (number of chunks, >= 1)
 *    12    4 object length (bytes, <= the receiver's object limit)
 *    16    4 object CRC-32 (zlib's crc32 over the whole object)
 *    20    . piece: every piece but the last has the length of piece 0;
 *            the last holds the rest
 *
 * All frames of one transfer carry the same tag, type, flags and src.
 * The reassembler checks chunk 0 against its limits before it allocates
 * the object; a later chunk that does not continue the transfer exactly
 * (wrong index, piece length or header) drops the transfer.
 *
 * Threading: a reassembler belongs to one reader.
 */
#ifndef VOX_CHUNK_H
#define VOX_CHUNK_H

#include <stddef.h>
#include <stdint.h>

#include "frame.h"

#define VOX_CHUNK_HDR        20u
#define VOX_CHUNK_PIECE_MAX  (VOX_FRAME_PAYLOAD_MAX - VOX_CHUNK_HDR)
#define VOX_CHUNK_SLOTS      4u        /* transfers in flight per reassembler */

struct vox_chunk {
	uint32_t transfer;
	uint32_t index;
	uint32_t total;
	uint32_t len;           /* object length */
	uint32_t crc;           /* object CRC-32 */
	const uint8_t *piece;   /* points into the frame payload */
	uint32_t piece_len;
};

/* Parse a chunk frame's payload.  Returns 0 or -EBADMSG (shorter than the header, index >= total). */
int vox_chunk_parse(const uint8_t *p, size_t len, struct vox_chunk *c);

/* Write @c's header (VOX_CHUNK_HDR bytes) to @hdr. */
void vox_chunk_pack(const struct vox_chunk *c, uint8_t *hdr);

/* Chunks needed for an object of @len bytes in pieces of @piece (>= 1) bytes. */
static inline uint32_t vox_chunk_count(size_t len, size_t piece)
{
	return len ? (uint32_t)((len + piece - 1) / piece) : 1;
}

struct vox_reasm;

/* A reassembled object; caller frees @data with vox_free(). */
struct vox_object {
	uint16_t src;
	uint8_t tag, type, flags;   /* of the chunk frames, VOX_FLAG_CHUNK cleared */
	uint8_t *data;
	size_t len;
};

/*
 * New reassembler for objects up to @max_object bytes (also the limit of
 * all transfers in flight together).  Returns NULL with errno ENOMEM or
 * EINVAL (@max_object 0).  Free with vox_reasm_free().
 */
struct vox_reasm *vox_reasm_new(size_t max_object);
void vox_reasm_free(struct vox_reasm *r);

/*
 * Add the chunk @c of a frame with header @hdr.  Returns
 *   1          the object is complete in *@out (caller owns out->data)
 *   0          more chunks needed
 *   -EMSGSIZE  the object is larger than the limit (nothing allocated)
 *   -EBADMSG   the chunk does not fit its transfer, or the object CRC failed
 *   -ENOMEM    no memory for the object
 * A transfer that fails is dropped; a new chunk 0 with every slot busy
 * evicts the oldest transfer (its sender has given up on it).
 */
int vox_reasm_add(struct vox_reasm *r, const struct vox_frame_hdr *hdr, const struct vox_chunk *c,
		  struct vox_object *out);

/* Transfers in flight and the bytes they hold. */
size_t vox_reasm_pending(const struct vox_reasm *r, size_t *bytes);

#endif
