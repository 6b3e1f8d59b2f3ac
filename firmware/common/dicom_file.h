/*
 * dicom_file.h - one DICOM file, as the series reader (dicom.h) needs it:
 * the few tags that place and size its image, and its decoded pixels.
 *
 * The backend is a library: GDCM (dicom_file_gdcm.cpp, C++ behind this C
 * interface, built when the Makefile finds libgdcm-dev for the target), or
 * none (dicom_file_none.c: every call fails with -ENOTSUP and says why, as
 * in a cross build, where Debian's GDCM cannot be installed for arm64 beside
 * amd64).  The generic code never asks which; vox_dicom_backend() says.
 *
 * A file is read from @path, or from the @len bytes at @buf when @buf is not
 * NULL (@path then only names it in messages).
 *
 * Threading: reentrant (GDCM keeps no global state we touch).
 */
#ifndef VOX_DICOM_FILE_H
#define VOX_DICOM_FILE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "error.h"

#define VOX_DICOM_UID_LEN 65

/* What a file's header says; a "have_" false means the tag is absent or unreadable. */
struct vox_dicom_file {
	char series[VOX_DICOM_UID_LEN];   /* SeriesInstanceUID (0020,000E), "" if none */
	uint32_t rows, cols;              /* (0028,0010), (0028,0011) */
	uint32_t frames;                  /* NumberOfFrames (0028,0008), 1 if absent */
	unsigned samples;                 /* SamplesPerPixel (0028,0002), 1 if absent */
	unsigned bits_alloc, bits_stored; /* (0028,0100), (0028,0101) */
	bool is_signed;                   /* PixelRepresentation (0028,0103) == 1 */
	char photometric[20];             /* (0028,0004), "" if none */
	bool have_pos, have_orient, have_pixel_spacing, have_pixel_data;
	double pos[3];                    /* ImagePositionPatient (0020,0032), mm */
	double orient[6];                 /* ImageOrientationPatient (0020,0037): row, column */
	double pixel_spacing[2];          /* PixelSpacing (0028,0030): between rows, columns */
	double slope, inter;              /* RescaleSlope/Intercept (0028,1053/1052): 1, 0 */
};

/*
 * The library that reads DICOM ("GDCM 3.0.21"), or NULL when this build has
 * none; then vox_dicom_unavailable() says why.
 */
const char *vox_dicom_backend(void);
const char *vox_dicom_unavailable(void);

/*
 * Read the header of a DICOM file (everything before the pixel data) into
 * *@f.  Returns 0, or -EINVAL (not DICOM, or unreadable: truncated,
 * corrupt) / -ENOTSUP (no backend) / -ENOMEM, with a message naming @path.
 */
int vox_dicom_file_header(const char *path, const void *buf, size_t len,
			  struct vox_dicom_file *f, struct vox_err *err);

/*
 * Decode the pixels of a file whose header @f was read (and checked by the
 * caller: one frame, one sample, 8/16-bit) into @out, exactly @out_len
 * bytes (rows * cols * bits_alloc / 8), in this machine's byte order,
 * as stored (before the bits_stored mask and the rescale).  Returns 0, or
 * -EINVAL (no pixel data, a size other than the header's, a compression
 * the library cannot decode) / -ENOTSUP / -ENOMEM with a message naming @path.
 */
int vox_dicom_file_pixels(const char *path, const void *buf, size_t len,
			  const struct vox_dicom_file *f, void *out, size_t out_len,
			  struct vox_err *err);

#endif
