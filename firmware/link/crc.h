/*
 * crc.h - CRC-32 of zlib (polynomial 0xedb88320 reflected, pre- and
 * post-inverted), the checksum of frames and chunked objects.
 *
 * Where the CPU has CRC-32 instructions for this polynomial (ARMv8's
 * optional crc32 extension: every Raspberry Pi 3/4/5 core has it) they
 * are used; elsewhere zlib's crc32.  The choice is made at run time from
 * the kernel's hardware capabilities, so one aarch64 binary runs on cores
 * with and without the extension.  Both give the same value for the same
 * bytes.  Reentrant.
 */
#ifndef VOX_CRC_H
#define VOX_CRC_H

#include <stddef.h>
#include <stdint.h>

/* zlib's crc32(@crc, @buf, @len): the CRC of @crc's bytes followed by @buf (start with 0). */
uint32_t vox_crc32(uint32_t crc, const void *buf, size_t len);

/* Which implementation vox_crc32 uses here: "armv8-crc32" or "zlib". */
const char *vox_crc32_impl(void);

#endif
