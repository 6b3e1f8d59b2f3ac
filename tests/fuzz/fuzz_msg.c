/*
 * fuzz_msg - one payload parser (the layout FUZZ_KIND, given as a name at
 * build time: -DFUZZ_KIND=\"image\").  The first byte picks a message type
 * of that layout, the rest is the payload.  Whatever parses must re-encode
 * to exactly the same bytes; a merge.image or merge.spans that parses is
 * applied to an image of its size.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "common/image.h"
#include "link/message.h"

#ifndef FUZZ_KIND
#error "build with -DFUZZ_KIND=\"name\""
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static const char *const kind_names[VOX_KIND_COUNT] = {
	[VOX_KIND_HELLO] = "hello", [VOX_KIND_SETUP] = "setup", [VOX_KIND_REQUEST] = "request",
	[VOX_KIND_SLICE] = "slice", [VOX_KIND_RENDER] = "render", [VOX_KIND_HISTREQ] = "histreq",
	[VOX_KIND_FILTER] = "filter", [VOX_KIND_GREY] = "grey", [VOX_KIND_IMAGE] = "image",
	[VOX_KIND_HISTOGRAM] = "histogram", [VOX_KIND_DONE] = "done", [VOX_KIND_LINES] = "lines",
	[VOX_KIND_BYTE] = "byte", [VOX_KIND_BOX] = "box", [VOX_KIND_STRING] = "string",
	[VOX_KIND_LINE] = "line", [VOX_KIND_LUT] = "lut", [VOX_KIND_TEXT] = "text",
	[VOX_KIND_LOST] = "lost", [VOX_KIND_PARAMS] = "params",
	[VOX_KIND_SPANS] = "spans", [VOX_KIND_RENDER_METHOD] = "render_method",
	/* region growing (v2) */
	[VOX_KIND_REGION] = "region", [VOX_KIND_REGION_SUMS] = "region_sums",
	[VOX_KIND_RENDER_EYE] = "render_eye", [VOX_KIND_LINES_RGB] = "lines_rgb",
};

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static uint16_t types[64];
	static size_t ntypes;
	static uint8_t again[1 << 20];
	struct vox_msg m;
	char line[256];

	if (!ntypes) {
		uint16_t all[64];
		size_t n = vox_msg_types(all, 64);
		for (size_t i = 0; i < n; i++) {
			int k = vox_msg_kind(all[i]);
			if (k >= 0 && strcmp(kind_names[k], FUZZ_KIND) == 0)
				types[ntypes++] = all[i];
		}
		if (!ntypes)
			abort();
	}
	if (size < 1)
		return 0;
	uint16_t type = types[data[0] % ntypes];
	if (vox_msg_parse(type, data + 1, size - 1, &m, NULL))
		return 0;
	long n = vox_msg_encode(&m, again, sizeof(again));
	if (n != (long)(size - 1) || memcmp(again, data + 1, size - 1) != 0) {
		/* reserved bytes are ignored on receipt and sent as 0: compare re-parsed values */
		struct vox_msg m2;
		if (n < 0 || vox_msg_parse(type, again, (size_t)n, &m2, NULL))
			abort();
		long n2 = vox_msg_encode(&m2, again + n, sizeof(again) - (size_t)n);
		if (n2 != n || memcmp(again, again + n, (size_t)n) != 0)
			abort();
	}
	vox_msg_format(&m, line, sizeof(line));
	if (m.type == VOX_MSG_MERGE_IMAGE && m.u.image.mode < VOX_MODE_COUNT &&
	    (uint64_t)m.u.image.w * m.u.image.h <= 1 << 16) {
		struct vox_image *img = vox_image_new(m.u.image.w, m.u.image.h,
						      (enum vox_mode)m.u.image.mode);
		if (img) {
			vox_msg_image_apply(&m.u.image, img, NULL);
			vox_image_free(img);
		}
	}
	if (m.type == VOX_MSG_MERGE_SPANS && m.u.spans.mode < VOX_MODE_COUNT &&
	    (uint64_t)m.u.spans.w * m.u.spans.h <= 1 << 16) {
		struct vox_image *img = vox_image_new(m.u.spans.w, m.u.spans.h,
						      (enum vox_mode)m.u.spans.mode);
		struct vox_image_patch patch;

		if (img) {
			vox_msg_spans_patch(&m.u.spans, &patch);
			vox_image_patch_apply(img, &patch, NULL);
			vox_image_free(img);
		}
	}
	return 0;
}
