/*
 * dicom_file_gdcm.cpp - the DICOM file backend on GDCM (dicom_file.h).
 *
 * GDCM is C++ and throws; nothing of it crosses this file: every call is
 * wrapped, an exception becomes -EINVAL (or -ENOMEM) with a message.  Tag
 * values are taken as GDCM's StringFilter prints them (it knows the VRs and
 * the transfer syntax's byte order) and parsed here, so a malformed value is
 * "absent", never an assertion inside the library.  The pixels go through
 * gdcm::ImageReader, which decodes every transfer syntax GDCM has codecs for
 * (uncompressed either byte order, RLE, JPEG, JPEG-LS, JPEG 2000).
 */
#include <cerrno>
#include <cstdlib>
#include <cmath>
#include <cstring>
#include <new>
#include <set>
#include <sstream>
#include <string>

#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmStringFilter.h>
#include <gdcmTrace.h>
#include <gdcmVersion.h>

extern "C" {
#include "dicom_file.h"
}

namespace {

const gdcm::Tag kPixelData(0x7fe0, 0x0010);

/* Up to @n backslash-separated numbers of @s into @v; true if all @n were there. */
bool parse_numbers(const std::string &s, double *v, int n)
{
	const char *p = s.c_str();

	for (int i = 0; i < n; i++) {
		char *end;

		while (*p == ' ')
			p++;
		v[i] = strtod(p, &end);
		if (end == p)
			return false;
		p = end;
		while (*p == ' ')
			p++;
		if (i < n - 1) {
			if (*p != '\\')
				return false;
			p++;
		}
	}
	return true;
}

bool parse_uint(const std::string &s, uint32_t *v)
{
	double d;

	if (!parse_numbers(s, &d, 1) || !(d >= 0) || d > 4294967295.0 || d != (uint32_t)d)
		return false;
	*v = (uint32_t)d;
	return true;
}

std::string tag_string(const gdcm::StringFilter &sf, const gdcm::DataSet &ds, uint16_t g,
		       uint16_t e)
{
	gdcm::Tag t(g, e);

	if (!ds.FindDataElement(t) || ds.GetDataElement(t).IsEmpty())
		return std::string();
	return sf.ToString(t);
}

/* A reader on @path, or on a stream over @buf. */
struct source {
	std::istringstream mem;

	source(const void *buf, size_t len)
		: mem(buf ? std::string((const char *)buf, len) : std::string()) {}
	bool open(gdcm::Reader &r, const char *path, const void *buf)
	{
		if (buf) {
			r.SetStream(mem);
			return true;
		}
		r.SetFileName(path);
		return true;
	}
};

void fill_header(const gdcm::File &file, struct vox_dicom_file *f)
{
	const gdcm::DataSet &ds = file.GetDataSet();
	gdcm::StringFilter sf;
	std::string s;
	uint32_t u;
	double v;

	sf.SetFile(file);
	memset(f, 0, sizeof(*f));
	f->frames = 1;
	f->samples = 1;
	f->slope = 1;
	s = tag_string(sf, ds, 0x0020, 0x000e);
	snprintf(f->series, sizeof(f->series), "%s", s.c_str());
	if (parse_uint(tag_string(sf, ds, 0x0028, 0x0010), &u))
		f->rows = u;
	if (parse_uint(tag_string(sf, ds, 0x0028, 0x0011), &u))
		f->cols = u;
	if (parse_uint(tag_string(sf, ds, 0x0028, 0x0008), &u))
		f->frames = u;
	if (parse_uint(tag_string(sf, ds, 0x0028, 0x0002), &u))
		f->samples = u;
	if (parse_uint(tag_string(sf, ds, 0x0028, 0x0100), &u))
		f->bits_alloc = u;
	if (parse_uint(tag_string(sf, ds, 0x0028, 0x0101), &u))
		f->bits_stored = u;
	if (parse_uint(tag_string(sf, ds, 0x0028, 0x0103), &u))
		f->is_signed = u == 1;
	s = tag_string(sf, ds, 0x0028, 0x0004);
	while (!s.empty() && (s.back() == ' ' || s.back() == '\0'))
		s.pop_back();
	snprintf(f->photometric, sizeof(f->photometric), "%s", s.c_str());
	f->have_pos = parse_numbers(tag_string(sf, ds, 0x0020, 0x0032), f->pos, 3);
	f->have_orient = parse_numbers(tag_string(sf, ds, 0x0020, 0x0037), f->orient, 6);
	f->have_pixel_spacing = parse_numbers(tag_string(sf, ds, 0x0028, 0x0030),
					      f->pixel_spacing, 2);
	/*
	 * GDCM asserts on a slope it reads as 0 (gdcmImageHelper.cxx), and
	 * reads a missing one as 0 when an intercept is there: a slope present
	 * but unreadable, or an intercept without a slope, is slope 0 here, so
	 * dicom.c refuses the file before GDCM decodes it.
	 */
	s = tag_string(sf, ds, 0x0028, 0x1053);
	if (!s.empty())
		f->slope = parse_numbers(s, &v, 1) ? v : 0;
	else if (ds.FindDataElement(gdcm::Tag(0x0028, 0x1052)))
		f->slope = 0;
	s = tag_string(sf, ds, 0x0028, 0x1052);
	if (!s.empty())
		f->inter = parse_numbers(s, &v, 1) ? v : NAN;
	f->have_pixel_data = ds.FindDataElement(kPixelData);
}

/* GDCM's own warnings would go to stderr; a module never prints (error.h). */
void quiet(void)
{
	gdcm::Trace::SetDebug(false);
	gdcm::Trace::SetWarning(false);
	gdcm::Trace::SetError(false);
}

int header(const char *path, const void *buf, size_t len, struct vox_dicom_file *f,
	   struct vox_err *err)
{
	source src(buf, len);
	gdcm::Reader r;

	src.open(r, path, buf);
	/* everything up to the pixel data, which is only looked for */
	if (!r.ReadUpToTag(kPixelData))
		return vox_err_set(err, -EINVAL, "%s: not a readable DICOM file (GDCM cannot parse "
				   "it: truncated or corrupt)", path);
	fill_header(r.GetFile(), f);
	return 0;
}

int pixels(const char *path, const void *buf, size_t len, const struct vox_dicom_file *f,
	   void *out, size_t out_len, struct vox_err *err)
{
	source src(buf, len);
	gdcm::ImageReader r;

	src.open(r, path, buf);
	if (!r.Read())
		return vox_err_set(err, -EINVAL, "%s: no image GDCM can read (pixel data missing, "
				   "truncated or corrupt)", path);
	const gdcm::Image &im = r.GetImage();
	const gdcm::PixelFormat &pf = im.GetPixelFormat();

	if (im.GetColumns() != f->cols || im.GetRows() != f->rows ||
	    pf.GetBitsAllocated() != f->bits_alloc || pf.GetSamplesPerPixel() != 1)
		return vox_err_set(err, -EINVAL, "%s: the image is %ux%u of %u bits, the header "
				   "says %ux%u of %u", path, im.GetColumns(), im.GetRows(),
				   (unsigned)pf.GetBitsAllocated(), f->cols, f->rows,
				   f->bits_alloc);
	if (im.GetBufferLength() != out_len)
		return vox_err_set(err, -EINVAL, "%s: the pixel data decode to %lu bytes, not %zu",
				   path, im.GetBufferLength(), out_len);
	if (!im.GetBuffer((char *)out))
		return vox_err_set(err, -EINVAL, "%s: the pixel data cannot be decoded (truncated, "
				   "or a compression GDCM has no codec for: %s)", path,
				   gdcm::TransferSyntax::GetTSString(
					   im.GetTransferSyntax()));
	return 0;
}

} /* namespace */

const char *vox_dicom_backend(void)
{
	return "GDCM " GDCM_VERSION;
}

const char *vox_dicom_unavailable(void)
{
	return "";
}

int vox_dicom_file_header(const char *path, const void *buf, size_t len,
			  struct vox_dicom_file *f, struct vox_err *err)
{
	try {
		quiet();
		return header(path, buf, len, f, err);
	} catch (const std::bad_alloc &) {
		return vox_err_set(err, -ENOMEM, "%s: out of memory reading the DICOM header", path);
	} catch (...) {
		return vox_err_set(err, -EINVAL, "%s: not a readable DICOM file (GDCM failed on it)",
				   path);
	}
}

int vox_dicom_file_pixels(const char *path, const void *buf, size_t len,
			  const struct vox_dicom_file *f, void *out, size_t out_len,
			  struct vox_err *err)
{
	try {
		quiet();
		return pixels(path, buf, len, f, out, out_len, err);
	} catch (const std::bad_alloc &) {
		return vox_err_set(err, -ENOMEM, "%s: out of memory decoding the DICOM pixels", path);
	} catch (...) {
		return vox_err_set(err, -EINVAL, "%s: the DICOM pixels cannot be read (GDCM failed "
				   "on them)", path);
	}
}
