/*
 * fuzz_nrrd - the NRRD reader (common/nrrd.c) on arbitrary files: any
 * header, any attached data, raw or gzip, any sample type.  A grid it
 * returns must be as its dimensions and type say; anything else must be a
 * clean error.  The input goes
 * through an in-memory file, since the reader takes a path.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <unistd.h>

#include "common/grid.h"
#include "common/nrrd.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	static int fd = -1;
	static char path[64];
	struct vox_grid g;
	struct vox_err err = { 0 };

	if (fd < 0) {
		fd = memfd_create("fuzz.nrrd", 0);
		if (fd < 0)
			abort();
		snprintf(path, sizeof(path), "/proc/self/fd/%d", fd);
	}
	if (ftruncate(fd, 0) || (size && pwrite(fd, data, size, 0) != (ssize_t)size))
		abort();
	vox_grid_init(&g);
	if (vox_nrrd_read(path, &g, &err) == 0) {
		size_t n = vox_grid_count(&g), bytes = n * vox_sample_size(g.type);

		if (n == 0 || !g.data)
			abort();
		/* every byte is readable: ASan catches a short buffer */
		volatile uint8_t sum = 0;
		for (size_t i = 0; i < bytes; i += 4093)
			sum = (uint8_t)(sum + ((const uint8_t *)g.data)[i]);
		sum = (uint8_t)(sum + ((const uint8_t *)g.data)[bytes - 1]);
		(void)sum;
		vox_grid_release(&g);
	} else if (!err.msg[0]) {
		abort();   /* an error always says what was wrong */
	}
	return 0;
}
