/*
 * The ARMv8 crc32b/crc32x instructions compute exactly zlib's CRC-32 step
 * (same reflected polynomial), without zlib's pre- and post-inversion, so
 * the hardware path inverts around the loop.  Whether the core has them is
 * asked once from the auxiliary vector (HWCAP_CRC32) and kept: the answer
 * cannot change while the process runs, so the cached value is a constant
 * computed late, not state (a race only computes it twice).
 */
#include "crc.h"

#include <string.h>
#include <zlib.h>

#if defined(__aarch64__)
#include <arm_acle.h>
#include <sys/auxv.h>

#ifndef HWCAP_CRC32
#define HWCAP_CRC32 (1 << 7)
#endif

__attribute__((target("+crc")))
static uint32_t crc_armv8(uint32_t crc, const uint8_t *p, size_t len)
{
	crc = ~crc;
	while (len && ((uintptr_t)p & 7)) {
		crc = __crc32b(crc, *p++);
		len--;
	}
	for (; len >= 32; len -= 32, p += 32) {
		uint64_t a, b, c, d;

		memcpy(&a, p, 8);
		memcpy(&b, p + 8, 8);
		memcpy(&c, p + 16, 8);
		memcpy(&d, p + 24, 8);
		crc = __crc32d(crc, a);
		crc = __crc32d(crc, b);
		crc = __crc32d(crc, c);
		crc = __crc32d(crc, d);
	}
	for (; len >= 8; len -= 8, p += 8) {
		uint64_t a;

		memcpy(&a, p, 8);
		crc = __crc32d(crc, a);
	}
	while (len--)
		crc = __crc32b(crc, *p++);
	return ~crc;
}

static int crc_hw(void)
{
	static int have = -1;   /* -1: not asked yet */
	int h = __atomic_load_n(&have, __ATOMIC_RELAXED);

	if (h < 0) {
		h = (getauxval(AT_HWCAP) & HWCAP_CRC32) != 0;
		__atomic_store_n(&have, h, __ATOMIC_RELAXED);
	}
	return h;
}
#else
static int crc_hw(void)
{
	return 0;
}
#endif

/* zlib takes uInt lengths: feed it in pieces that fit. */
static uint32_t crc_zlib(uint32_t crc, const uint8_t *p, size_t len)
{
	while (len) {
		uInt k = len > 0x40000000u ? 0x40000000u : (uInt)len;

		crc = (uint32_t)crc32(crc, p, k);
		p += k;
		len -= k;
	}
	return crc;
}

uint32_t vox_crc32(uint32_t crc, const void *buf, size_t len)
{
#if defined(__aarch64__)
	if (crc_hw())
		return crc_armv8(crc, buf, len);
#endif
	return crc_zlib(crc, buf, len);
}

const char *vox_crc32_impl(void)
{
	return crc_hw() ? "armv8-crc32" : "zlib";
}
