/*
 * fuzz_reader - one volume file reader (FUZZ_READER: tiff, nifti, pgm) on
 * arbitrary bytes.  The readers take a path, so the input is put in a
 * memory file and read through /proc/self/fd.  Whatever they accept must be
 * a consistent grid; whatever they refuse must leave none.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <unistd.h>

#include "common/grid.h"
#include "common/nifti.h"
#include "common/pgm.h"
#include "common/tiff.h"

#ifndef FUZZ_READER
#error "build with -DFUZZ_READER='\"tiff\"' (or nifti, pgm)"
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	int fd = memfd_create("fuzz", MFD_CLOEXEC);
	struct vox_err err = { 0 };
	struct vox_grid g;
	char path[64];
	int rc;

	if (fd < 0 || write(fd, data, size) != (ssize_t)size)
		abort();
	snprintf(path, sizeof(path), "/proc/self/fd/%d", fd);
	vox_grid_init(&g);
	if (strcmp(FUZZ_READER, "tiff") == 0)
		rc = vox_tiff_read(path, &g, &err);
	else if (strcmp(FUZZ_READER, "nifti") == 0)
		rc = vox_nifti_read(path, &g, &err);
	else
		rc = vox_pgm_read(path, &g, &err);
	if (rc == 0) {
		size_t n = vox_grid_count(&g) * vox_sample_size(g.type);
		volatile uint8_t sum = 0;

		if (!g.data || !n)
			abort();
		for (size_t i = 0; i < n; i += 97)  /* every sample's memory is there */
			sum ^= ((const uint8_t *)g.data)[i];
		(void)sum;
	} else if (g.data || rc > 0 || !err.msg[0]) {
		abort();
	}
	vox_grid_release(&g);
	close(fd);
	return 0;
}
