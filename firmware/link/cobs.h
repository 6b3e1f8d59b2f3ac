/*
 * cobs.h - consistent overhead byte stuffing for serial lines.
 *
 * A stuffed frame contains no 0x00 byte, so 0x00 delimits frames on a UART:
 * after line noise the receiver drops what it holds and starts afresh at the
 * next delimiter, losing at most the damaged frame.  Overhead: one byte per
 * started 254 bytes (vox_cobs_max).  The block code is the standard one
 * (Cheshire and Baker, 1999): a code byte n (1..255) is followed by n-1
 * data bytes and, unless n == 255, an implied 0x00; the implied 0x00 after
 * the last block is dropped.
 *
 * The decoder is a resumable state machine fed one byte at a time (the
 * caller handles the delimiter itself), so a frame may arrive in any number
 * of read() calls.
 *
 * Reentrant; no allocation.
 */
#ifndef VOX_COBS_H
#define VOX_COBS_H

#include <stddef.h>
#include <stdint.h>

#define VOX_COBS_DELIM 0x00

/* Largest stuffed size of @len bytes (delimiters not included). */
static inline size_t vox_cobs_max(size_t len)
{
	return len + len / 254 + 1;
}

/* Stuff @len bytes of @in into @out (room for vox_cobs_max(len)); returns the stuffed length. */
size_t vox_cobs_encode(const uint8_t *in, size_t len, uint8_t *out);

/* Decoder state between bytes; zero it (or call vox_cobs_reset) at each delimiter. */
struct vox_cobs {
	uint8_t left;     /* data bytes left in the current block; 0: next byte is a code */
	uint8_t zero;     /* the current block ends in an implied 0x00 */
	uint8_t started;  /* a code byte has been seen since the delimiter */
};

static inline void vox_cobs_reset(struct vox_cobs *c)
{
	c->left = 0;
	c->zero = 0;
	c->started = 0;
}

/*
 * Feed one stuffed byte @b (never the delimiter).  Writes 0, 1 or 2
 * decoded bytes to @out and returns how many.
 */
static inline int vox_cobs_decode_byte(struct vox_cobs *c, uint8_t b, uint8_t out[2])
{
	int n = 0;

	if (c->left) {
		c->left--;
		out[0] = b;
		return 1;
	}
	/* a code byte: the block before it ends in its implied zero, if any */
	if (c->started && c->zero)
		out[n++] = 0;
	c->started = 1;
	c->left = (uint8_t)(b - 1);
	c->zero = b != 0xff;
	return n;
}

/*
 * Unstuff a whole buffer (no delimiters in it) into @out (room for @len
 * bytes).  Returns the decoded length, or -EBADMSG if @in holds 0x00.
 */
int vox_cobs_decode(const uint8_t *in, size_t len, uint8_t *out);

#endif
