/*
 * fuzz_cluster - the cluster-file parser (common/cluster.c) on arbitrary
 * text.  A description it accepts must survive its own writer: formatted
 * and parsed again, it is the same; anything else must be a clean error.
 */
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "common/alloc.h"
#include "common/cluster.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct vox_err err = { 0 };
	struct vox_cluster *c = vox_cluster_parse((const char *)data, size, "fuzz", &err), *back;
	size_t n;
	char *text;

	if (!c) {
		if (!err.msg[0])
			abort();
		return 0;
	}
	n = vox_cluster_format(c, NULL, 0) + 1;
	text = malloc(n);
	if (!text || vox_cluster_format(c, text, n) + 1 != n)
		abort();
	back = vox_cluster_parse(text, n - 1, "formatted", &err);
	if (!back || !vox_cluster_equal(c, back))
		abort();
	vox_cluster_free(back);
	vox_cluster_free(c);
	free(text);
	return 0;
}
