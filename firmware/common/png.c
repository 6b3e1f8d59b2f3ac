/*
 * png.c - PNG files through libpng 1.6, with libpng's longjmp kept inside.
 *
 * libpng reports every error by calling our error callback and then
 * longjmp()ing to the setjmp() of the caller; it cannot return an error
 * code.  The house style avoids longjmp error paths, so the jump is fenced
 * in here:
 *
 *  - Exactly two functions call setjmp(): png_write_run() and
 *    png_read_run().  Each does only libpng calls, returns 0 or -1, and
 *    after the jump reads none of its own locals.  All state that must
 *    survive the jump (the pixel buffer being filled, the error words, the
 *    errno of a failed read/write, the out-of-memory flag) lives in a
 *    struct png_io owned by the non-jumping caller, reached through a
 *    pointer parameter that is never modified.  C11 7.13.2.1 only makes
 *    *modified locals of the setjmp caller* indeterminate, so nothing here
 *    needs to be volatile.
 *  - The callers do all resource handling (files, our buffers, the
 *    png_struct) with the usual goto cleanup, outside the jump's reach.
 *  - The error callback stores the message and jumps itself; if it
 *    returned, libpng's default handler would print to stderr.  The warning
 *    callback only stores its message (ends up in err->warn).
 *  - libpng's own allocations go through vox_malloc too, so the
 *    allocation-failure tests reach libpng's out-of-memory paths; a failure
 *    there is reported as -ENOMEM rather than as a libpng error.
 *
 * File access is plain read()/write() on a descriptor with a small buffer
 * (libpng asks for a few bytes at a time), short transfers and EINTR
 * handled.
 */
#include "png.h"

#include <fcntl.h>
#include <png.h>
#include <setjmp.h>
#include <stddef.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "alloc.h"
#include "outfile.h"

#define PNG_IO_BUF 8192

struct png_io {
	png_structp png;
	png_infop info;
	int fd;                 /* reading */
	struct vox_outfile *out; /* writing */
	int sys_errno;          /* errno of a failed read()/write(), else 0 */
	int code;               /* error found by our own checks, else 0 */
	bool nomem;             /* an allocation for libpng failed */
	bool eof;               /* read hit the end of the file */
	size_t pos, len;        /* buffer window: read [pos, len), write [0, len) */
	char msg[VOX_ERR_LEN];
	char warn[VOX_ERR_LEN];

	/* read results, owned by vox_png_read until handed over */
	uint8_t *pix;
	uint32_t w, h;
	unsigned channels;

	uint8_t buf[PNG_IO_BUF];
};

static void png_on_error(png_structp png, png_const_charp msg)
{
	struct png_io *io = png_get_error_ptr(png);

	snprintf(io->msg, sizeof(io->msg), "%s", msg);
	png_longjmp(png, 1);
}

static void png_on_warning(png_structp png, png_const_charp msg)
{
	struct png_io *io = png_get_error_ptr(png);

	snprintf(io->warn, sizeof(io->warn), "%s", msg);
}

static png_voidp png_on_malloc(png_structp png, png_alloc_size_t size)
{
	void *p = vox_malloc(size);

	if (!p) {
		struct png_io *io = png_get_mem_ptr(png);

		io->nomem = true;
	}
	return p;
}

static void png_on_free(png_structp png, png_voidp p)
{
	(void)png;
	vox_free(p);
}

/* The negative errno for a run that returned -1. */
static int png_io_code(const struct png_io *io)
{
	if (io->code)
		return io->code;
	if (io->nomem)
		return -ENOMEM;
	if (io->sys_errno)
		return -io->sys_errno;
	return -EPROTO;
}

/*
 * libpng's write (@write) or read struct for @io and its info struct, both
 * through our callbacks: 0, or -ENOMEM (said, for @path) with neither.
 */
static int png_io_start(struct png_io *io, bool write, const char *path, struct vox_err *err)
{
	io->png = write ? png_create_write_struct_2(PNG_LIBPNG_VER_STRING, io, png_on_error,
						    png_on_warning, io, png_on_malloc, png_on_free)
			: png_create_read_struct_2(PNG_LIBPNG_VER_STRING, io, png_on_error,
						   png_on_warning, io, png_on_malloc, png_on_free);
	if (io->png)
		io->info = png_create_info_struct(io->png);
	if (io->info)
		return 0;
	if (io->png && write)
		png_destroy_write_struct(&io->png, NULL);
	else if (io->png)
		png_destroy_read_struct(&io->png, NULL, NULL);
	return vox_err_set(err, -ENOMEM, "%s: out of memory", path);
}

/* ---- writing ---------------------------------------------------------- */

static void png_io_flush(png_structp png)
{
	struct png_io *io = png_get_io_ptr(png);
	int ret = vox_outfile_write(io->out, io->buf, io->len, NULL);

	if (ret) {
		io->sys_errno = -ret;
		png_error(png, strerror(-ret));
	}
	io->len = 0;
}

static void png_io_write(png_structp png, png_bytep data, size_t len)
{
	struct png_io *io = png_get_io_ptr(png);

	while (len > 0) {
		size_t n = sizeof(io->buf) - io->len;

		if (n == 0) {
			png_io_flush(png);
			continue;
		}
		if (n > len)
			n = len;
		memcpy(io->buf + io->len, data, n);
		io->len += n;
		data += n;
		len -= n;
	}
}

/* What a marked pixel @v shows: the mark's colour, shaded by @v (png.h). */
void vox_png_mark_rgb(uint8_t v, const uint8_t colour[3], uint8_t rgb[3])
{
	for (int c = 0; c < 3; c++)
		rgb[c] = (uint8_t)((colour[c] * (128u + v / 2u) + 127u) / 255u);
}

/*
 * @lut NULL: write @pix as grey, or with @rgb as RGB (3 bytes a pixel);
 * else RGB through @lut using @row (w * 3 bytes), the pixels where @mark
 * (NULL: none) is set in @colour.
 */
static int png_write_run(struct png_io *io, const uint8_t *pix, uint32_t w, uint32_t h,
			 const struct vox_lut *lut, bool rgb, uint8_t *row, const uint8_t *mark,
			 const uint8_t *colour)
{
	if (setjmp(png_jmpbuf(io->png)))
		return -1;

	png_set_write_fn(io->png, io, png_io_write, png_io_flush);
	png_set_IHDR(io->png, io->info, w, h, 8,
		     lut || rgb ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE,
		     PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
	png_write_info(io->png, io->info);
	for (uint32_t y = 0; y < h; y++) {
		const uint8_t *in = pix + (size_t)y * w * (rgb ? 3 : 1);

		if (!lut) {
			png_write_row(io->png, in);
			continue;
		}
		for (uint32_t x = 0; x < w; x++) {
			if (mark && mark[(size_t)y * w + x]) {
				vox_png_mark_rgb(in[x], colour, row + 3 * x);
				continue;
			}
			row[3 * x] = lut->r[in[x]];
			row[3 * x + 1] = lut->g[in[x]];
			row[3 * x + 2] = lut->b[in[x]];
		}
		png_write_row(io->png, row);
	}
	png_write_end(io->png, NULL);
	png_io_flush(io->png);
	return 0;
}

static int png_write_file(const char *path, const uint8_t *pix, uint32_t w, uint32_t h,
			  const struct vox_lut *lut, bool rgb, const uint8_t *mark,
			  const uint8_t *colour, struct vox_err *err)
{
	struct png_io io;
	struct vox_outfile out;
	uint8_t *row = NULL;
	int ret;

	if (!pix || w == 0 || h == 0 || w > VOX_PNG_DIM_MAX || h > VOX_PNG_DIM_MAX)
		return vox_err_set(err, -EINVAL, "%s: cannot write a %ux%u PNG (1..%u each way)",
				   path, w, h, VOX_PNG_DIM_MAX);
	memset(&io, 0, offsetof(struct png_io, buf));

	if (lut) {
		row = vox_malloc((size_t)w * 3);
		if (!row)
			return vox_err_set(err, -ENOMEM, "%s: out of memory", path);
	}
	ret = vox_outfile_open(&out, path, err);
	if (ret)
		goto err_free_row;
	io.out = &out;

	ret = png_io_start(&io, true, path, err);
	if (ret)
		goto err_abort;
	if (png_write_run(&io, pix, w, h, lut, rgb, row, mark, colour) < 0) {
		ret = png_io_code(&io);
		if (ret == -ENOMEM)
			vox_err_set(err, ret, "%s: out of memory", path);
		else
			vox_err_set(err, ret, "%s: cannot write PNG: %s", path, io.msg);
		goto err_destroy_png;
	}
	png_destroy_write_struct(&io.png, &io.info);

	ret = vox_outfile_commit(&out, err);
	if (ret)
		goto err_free_row;
	if (io.warn[0])
		vox_err_warn(err, "%s: %s", path, io.warn);
	vox_free(row);
	return 0;

err_destroy_png:
	png_destroy_write_struct(&io.png, &io.info);
err_abort:
	vox_outfile_abort(&out);
err_free_row:
	vox_free(row);
	return ret;
}

int vox_png_write_grey(const char *path, const uint8_t *pix, uint32_t w, uint32_t h,
		       struct vox_err *err)
{
	return png_write_file(path, pix, w, h, NULL, false, NULL, NULL, err);
}

int vox_png_write_rgb(const char *path, const uint8_t *pix, uint32_t w, uint32_t h,
		      struct vox_err *err)
{
	return png_write_file(path, pix, w, h, NULL, true, NULL, NULL, err);
}

int vox_png_write_lut(const char *path, const uint8_t *pix, uint32_t w, uint32_t h,
		      const struct vox_lut *lut, struct vox_err *err)
{
	if (lut && vox_lut_is_grey(lut))
		lut = NULL;
	return png_write_file(path, pix, w, h, lut, false, NULL, NULL, err);
}

int vox_png_write_marked(const char *path, const uint8_t *pix, uint32_t w, uint32_t h,
			 const struct vox_lut *lut, const uint8_t *mark, const uint8_t colour[3],
			 struct vox_err *err)
{
	return png_write_file(path, pix, w, h, lut ? lut : vox_lut_builtin(0), false, mark, colour,
			      err);
}

/* ---- reading ---------------------------------------------------------- */

/* Refill the buffer; false at end of file or on error (io->eof / io->sys_errno set). */
static bool png_io_fill(struct png_io *io)
{
	for (;;) {
		ssize_t n = read(io->fd, io->buf, sizeof(io->buf));

		if (n < 0) {
			if (errno == EINTR)
				continue;
			io->sys_errno = errno;
			return false;
		}
		if (n == 0) {
			io->eof = true;
			return false;
		}
		io->pos = 0;
		io->len = (size_t)n;
		return true;
	}
}

/* Copy up to @len bytes; returns how many (fewer only at end of file or on error). */
static size_t png_io_take(struct png_io *io, uint8_t *data, size_t len)
{
	size_t got = 0;

	while (got < len) {
		size_t n = io->len - io->pos;

		if (n == 0) {
			if (!png_io_fill(io))
				break;
			continue;
		}
		if (n > len - got)
			n = len - got;
		memcpy(data + got, io->buf + io->pos, n);
		io->pos += n;
		got += n;
	}
	return got;
}

static void png_io_read(png_structp png, png_bytep data, size_t len)
{
	struct png_io *io = png_get_io_ptr(png);

	if (png_io_take(io, data, len) == len)
		return;
	if (io->sys_errno)
		png_error(png, strerror(io->sys_errno));
	png_error(png, "truncated file (unexpected end of data)");
}

static int png_read_run(struct png_io *io)
{
	png_uint_32 w, h;
	size_t rowbytes;
	int depth, type, passes;

	if (setjmp(png_jmpbuf(io->png)))
		return -1;

	png_set_read_fn(io->png, io, png_io_read);
	png_set_sig_bytes(io->png, 8);
	/* Only PNG's own limit in libpng; ours is checked below, with our words. */
	png_set_user_limits(io->png, 0x7fffffffu, 0x7fffffffu);
	png_read_info(io->png, io->info);
	png_get_IHDR(io->png, io->info, &w, &h, &depth, &type, NULL, NULL, NULL);

	if (depth != 8 || (type != PNG_COLOR_TYPE_GRAY && type != PNG_COLOR_TYPE_RGB)) {
		snprintf(io->msg, sizeof(io->msg),
			 "unsupported PNG kind (colour type %d, bit depth %d); "
			 "need 8-bit grey or 8-bit RGB", type, depth);
		io->code = -EINVAL;
		return -1;
	}
	if (w > VOX_PNG_DIM_MAX || h > VOX_PNG_DIM_MAX) {
		snprintf(io->msg, sizeof(io->msg), "PNG is %ux%u, larger than %u each way",
			 (unsigned)w, (unsigned)h, VOX_PNG_DIM_MAX);
		io->code = -EINVAL;
		return -1;
	}
	io->channels = type == PNG_COLOR_TYPE_RGB ? 3 : 1;
	passes = png_set_interlace_handling(io->png);
	png_read_update_info(io->png, io->info);
	rowbytes = (size_t)w * io->channels;
	if (png_get_rowbytes(io->png, io->info) != rowbytes) {
		snprintf(io->msg, sizeof(io->msg), "unexpected PNG row size");
		io->code = -EPROTO;
		return -1;
	}
	io->pix = vox_malloc(rowbytes * h);
	if (!io->pix) {
		io->code = -ENOMEM;
		return -1;
	}
	/* Interlaced: each pass fills in more pixels of the same rows. */
	for (int p = 0; p < passes; p++)
		for (png_uint_32 y = 0; y < h; y++)
			png_read_row(io->png, io->pix + (size_t)y * rowbytes, NULL);
	png_read_end(io->png, NULL);
	io->w = w;
	io->h = h;
	return 0;
}

int vox_png_read(const char *path, uint8_t **pix, uint32_t *w, uint32_t *h,
		 unsigned *channels, struct vox_err *err)
{
	struct png_io io;
	uint8_t sig[8];
	int ret;

	memset(&io, 0, offsetof(struct png_io, buf));
	io.fd = open(path, O_RDONLY | O_CLOEXEC);
	if (io.fd < 0)
		return vox_err_set(err, -errno, "%s: cannot open: %s", path, strerror(errno));
	if (png_io_take(&io, sig, sizeof(sig)) != sizeof(sig) || png_sig_cmp(sig, 0, 8)) {
		if (io.sys_errno)
			ret = vox_err_set(err, -io.sys_errno, "%s: cannot read: %s", path,
					  strerror(io.sys_errno));
		else
			ret = vox_err_set(err, -EPROTO, "%s: not a PNG file (bad signature)", path);
		goto err_close_fd;
	}

	ret = png_io_start(&io, false, path, err);
	if (ret)
		goto err_close_fd;
	if (png_read_run(&io) < 0) {
		ret = png_io_code(&io);
		if (ret == -ENOMEM)
			vox_err_set(err, ret, "%s: out of memory", path);
		else if (io.sys_errno)
			vox_err_set(err, ret, "%s: cannot read: %s", path, io.msg);
		else
			vox_err_set(err, ret, "%s: %s", path, io.msg);
		goto err_free_pix;
	}
	png_destroy_read_struct(&io.png, &io.info, NULL);
	close(io.fd);

	if (io.warn[0])
		vox_err_warn(err, "%s: %s", path, io.warn);
	*pix = io.pix;
	*w = io.w;
	*h = io.h;
	*channels = io.channels;
	return 0;

err_free_pix:
	vox_free(io.pix);
	png_destroy_read_struct(&io.png, &io.info, NULL);
err_close_fd:
	close(io.fd);
	return ret;
}
