/*
 * dicom_file_none.c - the DICOM file backend of a build without a DICOM
 * library (dicom_file.h): every read fails and says why.  The Makefile links
 * it when it finds no GDCM for the target (a cross build: Debian's
 * libgdcm-dev cannot be installed for arm64 beside amd64).
 */
#include "dicom_file.h"

#define NONE_WHY "DICOM: not built (no GDCM for this target when it was compiled: " \
	"install libgdcm-dev (tools/deps.sh) and rebuild)"

const char *vox_dicom_backend(void)
{
	return NULL;
}

const char *vox_dicom_unavailable(void)
{
	return NONE_WHY;
}

int vox_dicom_file_header(const char *path, const void *buf, size_t len,
			  struct vox_dicom_file *f, struct vox_err *err)
{
	(void)buf;
	(void)len;
	(void)f;
	return vox_err_set(err, -ENOTSUP, "%s: " NONE_WHY, path);
}

int vox_dicom_file_pixels(const char *path, const void *buf, size_t len,
			  const struct vox_dicom_file *f, void *out, size_t out_len,
			  struct vox_err *err)
{
	(void)buf;
	(void)len;
	(void)f;
	(void)out;
	(void)out_len;
	return vox_err_set(err, -ENOTSUP, "%s: " NONE_WHY, path);
}
