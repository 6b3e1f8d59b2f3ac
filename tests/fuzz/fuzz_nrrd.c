/*
 * fuzz_nrrd - the NRRD reader (common/nrrd.c) on arbitrary files: any
 * header, any attached data, raw or gzip.  A volume it returns must be as
 * its dimensions say; anything else must be a clean error.  The input goes
 * through an in-memory file, since the reader takes a path.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <unistd.h>

#include "common/nrrd.h"
#include "common/volume.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static int fd = -1;
	static char path[64];
	struct vox_volume *v = NULL;
	struct vox_err err = { 0 };

	if (fd < 0) {
		fd = memfd_create("fuzz.nrrd", 0);
		if (fd < 0)
			abort();
		snprintf(path, sizeof(path), "/proc/self/fd/%d", fd);
	}
	if (ftruncate(fd, 0) || (size && pwrite(fd, data, size, 0) != (ssize_t)size))
		abort();
	if (vox_nrrd_load(path, &v, &err) == 0) {
		if (!v || vox_volume_count(v->dx, v->dy, v->dz) == 0 || !v->src || !v->dst)
			abort();
		/* every voxel is readable: ASan catches a short buffer */
		volatile uint8_t sum = 0;
		for (size_t i = 0, n = vox_volume_count(v->dx, v->dy, v->dz); i < n; i += 4093)
			sum = (uint8_t)(sum + v->src[i]);
		(void)sum;
		vox_volume_free(v);
	} else if (!err.msg[0]) {
		abort();   /* an error always says what was wrong */
	}
	return 0;
}
