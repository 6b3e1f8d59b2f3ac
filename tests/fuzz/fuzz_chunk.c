/*
 * fuzz_chunk - the reassembler fed a sequence of chunk frames: the input
 * is split at 0xff 0xff markers; each piece's first byte is the frame's
 * src, the rest its payload.  Objects that complete are freed; the limit is
 * small so the budget and eviction paths run.
 */
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "common/alloc.h"
#include "link/chunk.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct vox_reasm *r = vox_reasm_new(4096);
	size_t at = 0;

	if (!r)
		return 0;
	while (at < size) {
		size_t end = at;
		while (end + 1 < size && !(data[end] == 0xff && data[end + 1] == 0xff))
			end++;
		if (end + 1 >= size)
			end = size;
		if (end > at) {
			struct vox_frame_hdr h = { .tag = 2, .type = 0x30, .flags = VOX_FLAG_CHUNK,
						   .src = data[at] };
			struct vox_chunk c;
			struct vox_object o;
			if (vox_chunk_parse(data + at + 1, end - at - 1, &c) == 0 &&
			    vox_reasm_add(r, &h, &c, &o) == 1)
				vox_free(o.data);
		}
		at = end + 2;
	}
	vox_reasm_free(r);
	return 0;
}
