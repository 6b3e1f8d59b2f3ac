/*
 * fuzz_dicom - one DICOM file in memory (dicom.h: vox_dicom_read_mem) on
 * arbitrary bytes: our layout walk, then GDCM's header and pixel reading
 * behind it.  Whatever is accepted must be a consistent one-slice grid;
 * whatever is refused must leave none and say why.  Built only when the
 * Makefile finds GDCM (HAVE_DICOM).
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "common/dicom.h"
#include "common/grid.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct vox_err err = { 0 };
	struct vox_grid g;
	int rc;

	vox_grid_init(&g);
	rc = vox_dicom_read_mem(data, size, &g, &err);
	if (rc == 0) {
		size_t n = vox_grid_count(&g) * vox_sample_size(g.type);
		volatile uint8_t sum = 0;

		if (!g.data || !n || g.dim[2] != 1)
			abort();
		for (size_t i = 0; i < n; i += 97)
			sum ^= ((const uint8_t *)g.data)[i];
		(void)sum;
	} else if (g.data || rc > 0 || !err.msg[0]) {
		abort();
	}
	vox_grid_release(&g);
	return 0;
}
