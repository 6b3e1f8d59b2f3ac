/*
 * lut.c - built-in colour tables and the 768-byte LUT file.
 *
 * The file is read whole (infile.h, which refuses a longer one from its
 * size), and *out is written only after the size has been checked.
 */
#include "lut.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alloc.h"
#include "infile.h"
#include "lut_default.h"
#include "outfile.h"

_Static_assert(sizeof(struct vox_lut) == VOX_LUT_FILE_SIZE,
	       "struct vox_lut must be the 768-byte file image");

const struct vox_lut *vox_lut_builtin(unsigned n)
{
	return n < VOX_LUT_BUILTIN_COUNT ? &lut_default[n] : NULL;
}

bool vox_lut_is_grey(const struct vox_lut *lut)
{
	for (unsigned i = 0; i < 256; i++)
		if (lut->r[i] != i || lut->g[i] != i || lut->b[i] != i)
			return false;
	return true;
}

int vox_lut_load(const char *path, struct vox_lut *out, struct vox_err *err)
{
	size_t len;
	char *buf;
	int ret;

	ret = vox_infile_read(path, VOX_LUT_FILE_SIZE, &buf, &len, err);
	if (ret == -EFBIG && len)
		return vox_err_set(err, -EPROTO, "%s: LUT file is %zu bytes, expected %u (3x256)",
				   path, len, VOX_LUT_FILE_SIZE);
	if (ret == -EFBIG)
		return vox_err_set(err, -EPROTO,
				   "%s: LUT file is more than %u bytes, expected %u (3x256)",
				   path, VOX_LUT_FILE_SIZE, VOX_LUT_FILE_SIZE);
	if (ret)
		return ret;
	if (len != VOX_LUT_FILE_SIZE) {
		ret = vox_err_set(err, -EPROTO, "%s: LUT file is %zu bytes, expected %u (3x256)",
				  path, len, VOX_LUT_FILE_SIZE);
		goto out_free;
	}
	memcpy(out->r, buf, 256);
	memcpy(out->g, buf + 256, 256);
	memcpy(out->b, buf + 512, 256);
out_free:
	vox_free(buf);
	return ret;
}

int vox_lut_save(const char *path, const struct vox_lut *lut, struct vox_err *err)
{
	uint8_t buf[VOX_LUT_FILE_SIZE];
	struct vox_outfile f;
	int ret;

	memcpy(buf, lut->r, 256);
	memcpy(buf + 256, lut->g, 256);
	memcpy(buf + 512, lut->b, 256);
	ret = vox_outfile_open(&f, path, err);
	if (ret)
		return ret;
	ret = vox_outfile_write(&f, buf, sizeof(buf), err);
	if (ret) {
		vox_outfile_abort(&f);
		return ret;
	}
	return vox_outfile_commit(&f, err);
}
