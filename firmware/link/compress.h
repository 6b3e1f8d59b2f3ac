/*
 * compress.h - the optional zlib compression of an object.
 *
 * A compressed object (frame flag VOX_FLAG_COMPRESSED) is the u32
 * little-endian length of the original followed by one zlib stream
 * (RFC 1950).  The receiver checks that length against its limit before it
 * allocates, and that the stream inflates to exactly that many bytes.
 * zlib's own memory comes from vox_malloc too.
 *
 * Reentrant.
 */
#ifndef VOX_COMPRESS_H
#define VOX_COMPRESS_H

#include <stddef.h>
#include <stdint.h>

/*
 * Compress @len bytes at zlib @level (1 fastest .. 9).  On success *@out
 * (caller frees with vox_free) holds the compressed object and its length
 * is returned; -ENOMEM or -EINVAL otherwise.
 */
long vox_compress(const uint8_t *in, size_t len, int level, uint8_t **out);

/*
 * Inflate a compressed object of @len bytes whose original is at most
 * @max bytes.  On success *@out (caller frees with vox_free) holds the
 * original and its length is returned; -EMSGSIZE (original above @max,
 * nothing allocated), -EBADMSG (corrupt or wrong length) or -ENOMEM.
 */
long vox_decompress(const uint8_t *in, size_t len, size_t max, uint8_t **out);

#endif
