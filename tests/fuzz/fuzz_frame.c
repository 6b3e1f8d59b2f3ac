/*
 * fuzz_frame - the receive path end to end: the decoder (plain or stuffed,
 * chosen by the first byte) fed the input in pieces, then for every frame
 * the chunk reassembler, the inflater and the message parser, as
 * vox_link_recv would.  Built with -DVOX_FUZZING, so CRCs are not checked
 * and the fuzzer reaches the parsers.
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "common/alloc.h"
#include "link/chunk.h"
#include "link/compress.h"
#include "link/frame.h"
#include "link/message.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void object(uint16_t type, const uint8_t *p, size_t len, uint8_t flags)
{
	struct vox_msg m;
	uint8_t *raw = NULL;
	char line[256];

	if (flags & VOX_FLAG_COMPRESSED) {
		long n = vox_decompress(p, len, 1 << 20, &raw);
		if (n < 0)
			return;
		p = raw;
		len = (size_t)n;
	}
	if (vox_msg_parse(type, p, len, &m, NULL) == 0)
		vox_msg_format(&m, line, sizeof(line));
	vox_free(raw);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	if (size < 2)
		return 0;
	bool stuffed = data[0] & 1;
	size_t step = 1 + data[1] % 64;
	struct vox_frame_decoder *d = vox_frame_decoder_new(4096, stuffed);
	struct vox_reasm *r = vox_reasm_new(1 << 16);

	data += 2;
	size -= 2;
	for (size_t at = 0; at < size;) {
		size_t k = size - at < step ? size - at : step, off = 0;
		while (off < k) {
			struct vox_frame f;
			size_t used;
			int rc = vox_frame_decoder_feed(d, data + at + off, k - off, &used, &f);
			off += used;
			if (rc == 0)
				break;
			if (rc < 0)
				continue;
			uint16_t type = (uint16_t)(f.hdr.tag << 8 | f.hdr.type);
			if (f.hdr.flags & VOX_FLAG_CHUNK) {
				struct vox_chunk c;
				struct vox_object o;
				if (vox_chunk_parse(f.payload, f.hdr.len, &c) == 0 &&
				    vox_reasm_add(r, &f.hdr, &c, &o) == 1) {
					object(type, o.data, o.len, o.flags);
					vox_free(o.data);
				}
			} else {
				object(type, f.payload, f.hdr.len, f.hdr.flags);
			}
		}
		at += k;
	}
	vox_reasm_free(r);
	vox_frame_decoder_free(d);
	return 0;
}
