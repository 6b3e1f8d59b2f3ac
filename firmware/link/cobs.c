#include "cobs.h"

#include <errno.h>

size_t vox_cobs_encode(const uint8_t *in, size_t len, uint8_t *out)
{
	size_t code_at = 0, o = 1;
	uint8_t code = 1;

	for (size_t i = 0; i < len; i++) {
		if (in[i] == 0) {
			out[code_at] = code;
			code_at = o++;
			code = 1;
			continue;
		}
		out[o++] = in[i];
		if (++code == 0xff) {
			/* a full block: no implied zero; start another unless the input ends here */
			out[code_at] = code;
			code_at = o++;
			code = 1;
		}
	}
	out[code_at] = code;
	return o;
}

int vox_cobs_decode(const uint8_t *in, size_t len, uint8_t *out)
{
	struct vox_cobs c = { 0 };
	size_t o = 0;
	uint8_t tmp[2];

	for (size_t i = 0; i < len; i++) {
		if (in[i] == VOX_COBS_DELIM)
			return -EBADMSG;
		int n = vox_cobs_decode_byte(&c, in[i], tmp);
		for (int k = 0; k < n; k++)
			out[o++] = tmp[k];
	}
	return (int)o;
}
