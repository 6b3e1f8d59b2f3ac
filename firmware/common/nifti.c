/*
 * nifti.c - NIfTI-1 files in and out (nifti.h).
 *
 * zlib's gzread reads plain and gzip files alike, so one path serves .nii
 * and .nii.gz.  The header is decoded field by field from its offsets in
 * the standard (nifti1.h), swapped when sizeof_hdr reads 348 only in the
 * other byte order.
 */
#include "nifti.h"

#include <fcntl.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "alloc.h"
#include "rawvol.h"
#include "sink.h"

#define NII_GZ_MAX_RATIO 1032u               /* deflate's largest expansion */
#define NII_OFFSET_MAX (64u << 20)           /* header extensions beyond this: refused */
#define NII_CHUNK (1u << 30)

struct nii_hdr {
	const uint8_t *b;
	bool swap;
};

static uint32_t nii_u32(const struct nii_hdr *h, size_t off)
{
	uint32_t v;

	memcpy(&v, h->b + off, 4);
	return h->swap ? __builtin_bswap32(v) : v;
}

static int16_t nii_i16(const struct nii_hdr *h, size_t off)
{
	uint16_t v;

	memcpy(&v, h->b + off, 2);
	return (int16_t)(h->swap ? __builtin_bswap16(v) : v);
}

static double nii_f32(const struct nii_hdr *h, size_t off)
{
	uint32_t u = nii_u32(h, off);
	float f;

	memcpy(&f, &u, 4);
	return f;
}

static bool nii_type(int16_t code, enum vox_sample *t)
{
	switch (code) {
	case 2: *t = VOX_SAMPLE_U8; return true;
	case 256: *t = VOX_SAMPLE_I8; return true;
	case 4: *t = VOX_SAMPLE_I16; return true;
	case 512: *t = VOX_SAMPLE_U16; return true;
	case 8: *t = VOX_SAMPLE_I32; return true;
	case 768: *t = VOX_SAMPLE_U32; return true;
	case 16: *t = VOX_SAMPLE_F32; return true;
	case 64: *t = VOX_SAMPLE_F64; return true;
	default: return false;
	}
}

/* The direction (RAS+ letters) of each voxel axis, from the sform or the qform. */
static void nii_orient(const struct nii_hdr *h, struct vox_grid *g)
{
	static const char pos[] = "RAS", neg[] = "LPI";
	double m[3][3];
	const char *which;

	if (nii_i16(h, 254) > 0) {
		for (int r = 0; r < 3; r++)
			for (int c = 0; c < 3; c++)
				m[r][c] = nii_f32(h, 280 + 16 * (size_t)r + 4 * (size_t)c);
		which = "sform";
	} else if (nii_i16(h, 252) > 0) {
		double b = nii_f32(h, 256), c = nii_f32(h, 260), d = nii_f32(h, 264);
		double a = 1 - (b * b + c * c + d * d), qfac = nii_f32(h, 76) < 0 ? -1 : 1;

		a = a > 0 ? sqrt(a) : 0;
		m[0][0] = a * a + b * b - c * c - d * d;
		m[0][1] = 2 * (b * c - a * d);
		m[0][2] = 2 * (b * d + a * c) * qfac;
		m[1][0] = 2 * (b * c + a * d);
		m[1][1] = a * a + c * c - b * b - d * d;
		m[1][2] = 2 * (c * d - a * b) * qfac;
		m[2][0] = 2 * (b * d - a * c);
		m[2][1] = 2 * (c * d + a * b);
		m[2][2] = (a * a + d * d - c * c - b * b) * qfac;
		which = "qform";
	} else {
		return;
	}
	char ax[3];

	for (int c = 0; c < 3; c++) {
		int best = 0;

		for (int r = 1; r < 3; r++)
			if (fabs(m[r][c]) > fabs(m[best][c]))
				best = r;
		if (!(fabs(m[best][c]) > 0))
			return;
		ax[c] = m[best][c] > 0 ? pos[best] : neg[best];
	}
	snprintf(g->orient, sizeof(g->orient), "x->%c y->%c z->%c (%s, RAS+)", ax[0], ax[1], ax[2],
		 which);
}

/* The header's sizes, type and geometry into @g (no data yet); *@offset where data starts. */
static int nii_parse(const struct nii_hdr *h, struct vox_grid *g, uint64_t *offset,
		     const char *path, struct vox_err *err)
{
	static const char *const units[] = { "", "m", "mm", "um" };
	int16_t nd = nii_i16(h, 40), code = nii_i16(h, 70);
	uint64_t dim[3], more = 1;
	double off = nii_f32(h, 108), slope = nii_f32(h, 112), inter = nii_f32(h, 116);

	if (memcmp(h->b + 344, "ni1", 4) == 0)
		return vox_err_set(err, -EINVAL, "%s: a NIfTI .hdr/.img pair; give a single-file "
				   ".nii", path);
	if (nd < 3 || nd > 7)
		return vox_err_set(err, -EINVAL, "%s: NIfTI with %d dimensions (3..7 are read)",
				   path, nd);
	for (int i = 0; i < 3; i++)
		dim[i] = nii_i16(h, 42 + 2 * (size_t)i) > 0 ? (uint64_t)nii_i16(h, 42 + 2 * (size_t)i) : 0;
	for (int i = 4; i <= nd; i++)
		more *= nii_i16(h, 40 + 2 * (size_t)i) > 0 ? (uint64_t)nii_i16(h, 40 + 2 * (size_t)i) : 1;
	if (!nii_type(code, &g->type))
		return vox_err_set(err, -EINVAL, "%s: NIfTI datatype %d not read (uint8, int8, int16, "
				   "uint16, int32, uint32, float32, float64)", path, code);
	if (!(off >= VOX_NIFTI_OFFSET_MIN) || off > NII_OFFSET_MAX || off != floor(off))
		return vox_err_set(err, -EPROTO, "%s: NIfTI vox_offset %g (a whole number from %d)",
				   path, off, VOX_NIFTI_OFFSET_MIN);
	*offset = (uint64_t)off;
	for (int i = 0; i < 3; i++) {
		double p = fabs(nii_f32(h, 80 + 4 * (size_t)i));

		g->have_spacing[i] = p > 0 && isfinite(p) && p < 1e9;
		g->spacing[i] = g->have_spacing[i] ? p : 1.0;
		g->dim[i] = (uint32_t)(dim[i] > UINT32_MAX ? 0 : dim[i]);
	}
	snprintf(g->unit, sizeof(g->unit), "%s", units[h->b[123] & 3]);
	if (slope != 0 && isfinite(slope) && isfinite(inter)) {
		g->slope = slope;
		g->inter = inter;
	}
	nii_orient(h, g);
	snprintf(g->format, sizeof(g->format), "NIfTI-1");
	if (more > 1)
		vox_err_warn(err, "%s: a 4-D NIfTI of %" PRIu64 " volumes: the first is read",
			     path, more);
	return vox_grid_check(dim[0], dim[1], dim[2], g->type, path, err);
}

/* Read exactly @n bytes (in chunks) or say why not. */
static int nii_gzread(gzFile z, void *dst, uint64_t n, const char *what, const char *path,
		      struct vox_err *err)
{
	uint8_t *p = dst;
	uint64_t done = 0;

	while (done < n) {
		unsigned k = n - done < NII_CHUNK ? (unsigned)(n - done) : NII_CHUNK;
		int r = gzread(z, p + done, k);
		int zerr;
		const char *m = gzerror(z, &zerr);

		if (r < 0 || (zerr != Z_OK && zerr != Z_BUF_ERROR))
			return vox_err_set(err, -EPROTO, "%s: corrupt NIfTI %s: %s", path, what,
					   m && *m ? m : "read error");
		if (r == 0)
			return vox_err_set(err, -EPROTO, "%s: NIfTI %s truncated after %" PRIu64
					   " of %" PRIu64 " bytes", path, what, done, n);
		done += (unsigned)r;
	}
	return 0;
}

/* The samples after the header, checked against what the file can hold. */
static int nii_data(gzFile z, struct vox_grid *g, uint64_t offset, uint64_t file_size, bool gz,
		    const char *path, struct vox_err *err)
{
	uint64_t bytes = (uint64_t)g->dim[0] * g->dim[1] * g->dim[2] * vox_sample_size(g->type);
	uint64_t end = offset + bytes, pos = VOX_NIFTI_HDR;
	uint8_t skip[4096];
	struct vox_grid tmp = *g;
	int rc;

	if (gz ? file_size * NII_GZ_MAX_RATIO < end : file_size < end)
		return vox_err_set(err, -EPROTO, "%s: NIfTI data truncated: %" PRIu64 " bytes%s "
				   "cannot hold %ux%ux%u %s samples after offset %" PRIu64, path,
				   file_size, gz ? " of gzip data" : "", g->dim[0], g->dim[1],
				   g->dim[2], vox_sample_name(g->type), offset);
	while (pos < offset) {
		uint64_t k = offset - pos < sizeof(skip) ? offset - pos : sizeof(skip);

		rc = nii_gzread(z, skip, k, "header extension", path, err);
		if (rc)
			return rc;
		pos += k;
	}
	rc = vox_grid_alloc(&tmp, g->dim[0], g->dim[1], g->dim[2], g->type, path, err);
	if (rc == 0)
		rc = nii_gzread(z, tmp.data, bytes, "data", path, err);
	if (rc) {
		vox_grid_release(&tmp);
		return rc;
	}
	*g = tmp;
	return 0;
}

int vox_nifti_read(const char *path, struct vox_grid *g, struct vox_err *err)
{
	uint8_t b[VOX_NIFTI_HDR];
	struct nii_hdr h = { b, false };
	struct stat st;
	uint64_t offset = 0;
	uint32_t size;
	gzFile z;
	bool gz;
	int fd = open(path, O_RDONLY | O_CLOEXEC), rc, e;

	if (fd < 0 || fstat(fd, &st) < 0) {
		e = errno;
		if (fd >= 0)
			close(fd);
		return vox_err_set(err, -e, "%s: cannot open: %s", path, strerror(e));
	}
	gz = pread(fd, b, 2, 0) == 2 && b[0] == 0x1f && b[1] == 0x8b;
	z = gzdopen(fd, "rb");
	if (!z) {
		close(fd);
		return vox_err_set(err, -ENOMEM, "%s: out of memory", path);
	}
	rc = nii_gzread(z, b, sizeof(b), "header", path, err);
	if (rc)
		goto out_close;
	memcpy(&size, b, 4);
	h.swap = size != VOX_NIFTI_HDR;
	if (nii_u32(&h, 0) != VOX_NIFTI_HDR || (memcmp(b + 344, "n+1", 4) && memcmp(b + 344, "ni1", 4))) {
		rc = vox_err_set(err, -EPROTO, "%s: not a NIfTI-1 file (sizeof_hdr 348, magic n+1)",
				 path);
		goto out_close;
	}
	rc = nii_parse(&h, g, &offset, path, err);
	if (rc == 0)
		rc = nii_data(z, g, offset, (uint64_t)st.st_size, gz, path, err);
	if (rc == 0 && h.swap)
		vox_grid_swap(g);
	if (rc)
		memset(g->dim, 0, sizeof(g->dim));
out_close:
	gzclose(z);
	return rc;
}

/* ---- writing ----------------------------------------------------------- */

static void put_i16(uint8_t *b, size_t off, int16_t v)
{
	memcpy(b + off, &v, 2);
}

static void put_f32(uint8_t *b, size_t off, double v)
{
	float f = (float)v;

	memcpy(b + off, &f, 4);
}

static int16_t nii_code(enum vox_sample t)
{
	static const int16_t codes[] = {
		[VOX_SAMPLE_U8] = 2, [VOX_SAMPLE_I8] = 256, [VOX_SAMPLE_U16] = 512,
		[VOX_SAMPLE_I16] = 4, [VOX_SAMPLE_U32] = 768, [VOX_SAMPLE_I32] = 8,
		[VOX_SAMPLE_F32] = 16, [VOX_SAMPLE_F64] = 64,
	};

	return codes[t];
}

/* The 352 bytes before the data of @g (little-endian on the machines we run on). */
static void nii_header(const struct vox_grid *g, const double spacing[3], const char *unit,
		       uint8_t *b)
{
	static const char *const units[] = { "", "m", "mm", "um" };
	int32_t size = VOX_NIFTI_HDR;

	memset(b, 0, VOX_NIFTI_OFFSET_MIN);
	memcpy(b, &size, 4);
	b[38] = 'r';
	put_i16(b, 40, 3);
	for (int i = 0; i < 3; i++)
		put_i16(b, 42 + 2 * (size_t)i, (int16_t)g->dim[i]);
	for (int i = 3; i < 7; i++)
		put_i16(b, 42 + 2 * (size_t)i, 1);
	put_i16(b, 70, nii_code(g->type));
	put_i16(b, 72, (int16_t)(8 * vox_sample_size(g->type)));
	put_f32(b, 76, 1);
	for (int i = 0; i < 3; i++) {
		put_f32(b, 80 + 4 * (size_t)i, spacing[i]);
		put_f32(b, 280 + 16 * (size_t)i + 4 * (size_t)i, spacing[i]);
	}
	put_f32(b, 108, VOX_NIFTI_OFFSET_MIN);
	put_f32(b, 112, g->slope);
	put_f32(b, 116, g->inter);
	for (unsigned u = 1; u < 4; u++)
		if (strcmp(unit, units[u]) == 0 || (u == 3 && strcmp(unit, "micron") == 0))
			b[123] = (uint8_t)u;
	snprintf((char *)b + 148, 80, "written by voxproc");
	put_i16(b, 254, 2);
	memcpy(b + 344, "n+1", 4);
}

int vox_nifti_save_grid(const struct vox_grid *g, const double spacing[3], const char *unit,
			const char *path, bool gzip, struct vox_err *err)
{
	uint8_t hdr[VOX_NIFTI_OFFSET_MIN];
	struct vox_sink s;
	int rc;

	if (!vox_volume_count(g->dim[0], g->dim[1], g->dim[2]) || g->dim[0] > INT16_MAX ||
	    g->dim[1] > INT16_MAX || g->dim[2] > INT16_MAX)
		return vox_err_set(err, -EINVAL, "%s: volume has bad dimensions %ux%ux%u",
				   path, g->dim[0], g->dim[1], g->dim[2]);
	nii_header(g, spacing, unit, hdr);
	rc = vox_sink_open(&s, path, err);
	if (rc)
		return rc;
	/* two gzip members (header, data) make one valid gzip file (RFC 1952) */
	rc = vox_rawvol_write_bytes(&s, hdr, sizeof(hdr), gzip, err);
	if (rc == 0)
		rc = vox_rawvol_write_bytes(&s, g->data, vox_grid_count(g) *
					    vox_sample_size(g->type), gzip, err);
	if (rc) {
		vox_sink_abort(&s);
		return rc;
	}
	return vox_sink_commit(&s, err);
}

int vox_nifti_save(const struct vox_volume *v, const char *path, bool gzip, struct vox_err *err)
{
	struct vox_grid g;

	vox_grid_of_volume(&g, v);
	return vox_nifti_save_grid(&g, v->spacing, v->unit, path, gzip, err);
}
