#include "compress.h"

#include <errno.h>
#include <zlib.h>

#include "common/alloc.h"
#include "frame.h"

long vox_compress(const uint8_t *in, size_t len, int level, uint8_t **out)
{
	z_stream z = { .zalloc = vox_zalloc, .zfree = vox_zfree };
	uLong bound;
	uint8_t *buf;
	int zrc;

	if (len > 0xffffffffu || level < 1 || level > 9)
		return -EINVAL;
	if (deflateInit(&z, level) != Z_OK)
		return -ENOMEM;
	bound = deflateBound(&z, (uLong)len);
	buf = vox_malloc(4 + (size_t)bound);
	if (!buf) {
		deflateEnd(&z);
		return -ENOMEM;
	}
	vox_put32(buf, (uint32_t)len);
	z.next_in = (Bytef *)in;
	z.avail_in = (uInt)len;
	z.next_out = buf + 4;
	z.avail_out = (uInt)bound;
	zrc = deflate(&z, Z_FINISH);
	deflateEnd(&z);
	if (zrc != Z_STREAM_END) {
		vox_free(buf);
		return -ENOMEM;   /* only a failed allocation inside zlib stops a bounded deflate */
	}
	*out = buf;
	return (long)(4 + z.total_out);
}

long vox_decompress(const uint8_t *in, size_t len, size_t max, uint8_t **out)
{
	z_stream z = { .zalloc = vox_zalloc, .zfree = vox_zfree };
	uint32_t raw;
	uint8_t *buf;
	int zrc;

	if (len < 4 || len - 4 > 0xffffffffu)
		return -EBADMSG;
	raw = vox_get32(in);
	if (raw > max)
		return -EMSGSIZE;
	buf = vox_malloc(raw);
	if (!buf)
		return -ENOMEM;
	if (inflateInit(&z) != Z_OK) {
		vox_free(buf);
		return -ENOMEM;
	}
	z.next_in = (Bytef *)(in + 4);
	z.avail_in = (uInt)(len - 4);
	z.next_out = buf;
	z.avail_out = raw;
	zrc = inflate(&z, Z_FINISH);
	/* exactly @raw bytes, and the stream ends where the object does */
	if (zrc != Z_STREAM_END || z.total_out != raw || z.avail_in != 0) {
		inflateEnd(&z);
		vox_free(buf);
		return zrc == Z_MEM_ERROR ? -ENOMEM : -EBADMSG;
	}
	inflateEnd(&z);
	*out = buf;
	return (long)raw;
}
