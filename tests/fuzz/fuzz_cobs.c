/*
 * fuzz_cobs - unstuffing arbitrary bytes, and stuffing then unstuffing
 * them, which must give the input back.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "link/cobs.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	uint8_t *st = malloc(vox_cobs_max(size)), *back = malloc(size + 1);
	size_t n = vox_cobs_encode(data, size, st);

	if (n > vox_cobs_max(size) || memchr(st, 0, n))
		abort();
	if (vox_cobs_decode(st, n, back) != (int)size || memcmp(back, data, size))
		abort();
	vox_cobs_decode(data, size, back);
	free(st);
	free(back);
	return 0;
}
