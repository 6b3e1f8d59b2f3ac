/*
 * rawvol.h - voxel data in a file: W*H*D bytes, plain or gzip-compressed.
 *
 * The raw volume format (raw:WxHxD:PATH in dataset.h) is nothing but this
 * data; NRRD (nrrd.h) puts a text header in front of it.  Both read through
 * struct vox_rawvol_in, a small buffered reader over a file descriptor: the
 * NRRD parser takes its header lines from the buffer, and the data that
 * follows is copied straight into the volume or fed to inflate.
 *
 * Reading checks sizes against what the file can hold before the volume is
 * allocated, so a header that lies about its sizes costs nothing.  Gzip data
 * must decompress to exactly W*H*D bytes and end at end of file;
 * concatenated gzip members (RFC 1952) are accepted.
 *
 * Errors name the file and the problem in @err->msg.  A failed read returns
 * no volume and touches nothing the caller already holds.
 *
 * Threading: reentrant; a reader belongs to one thread.
 */
#ifndef VOX_RAWVOL_H
#define VOX_RAWVOL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#include "error.h"
#include "sink.h"
#include "volume.h"

#define VOX_RAWVOL_BUF 16384

struct vox_rawvol_in {
	const char *path;   /* borrowed, for messages */
	int fd;
	int64_t size;       /* file size, or -1 when not a regular file */
	uint64_t offset;    /* file offset of buf[pos]: bytes consumed so far */
	size_t pos, len;    /* buf[pos..len) is read but not consumed */
	unsigned char buf[VOX_RAWVOL_BUF];
};

/*
 * Open @path for reading.  Returns 0, or a negative errno with a message:
 * that of open()/fstat() ("PATH: cannot open: ..."), or -EISDIR.
 */
int vox_rawvol_open(struct vox_rawvol_in *in, const char *path, struct vox_err *err);

/* Close the file (nothing was written through it: nothing to report). */
void vox_rawvol_close(struct vox_rawvol_in *in);

/*
 * Make at least @want (<= VOX_RAWVOL_BUF) unconsumed bytes available in
 * buf[pos..len) unless the file ends first.  Returns how many are available
 * (0 at end of file) or a negative errno with a message.
 */
ssize_t vox_rawvol_fill(struct vox_rawvol_in *in, size_t want, struct vox_err *err);

/* Mark @n available bytes as consumed. */
void vox_rawvol_consume(struct vox_rawvol_in *in, size_t n);

/*
 * Check that the rest of @in can hold @n bytes of data, plain (exactly @n)
 * or @gz (at least @n / 1032 bytes), for a regular file; anything passes for
 * a pipe.  Run before allocating.  Returns 0 or -EPROTO with a message using
 * @what ("data after the header is") and @shape ("4x4x3") for the words.
 */
int vox_rawvol_check_size(const struct vox_rawvol_in *in, size_t n, bool gz, const char *what,
			  const char *shape, struct vox_err *err);

/*
 * Read exactly @n bytes of data that runs to end of file into @dst, plain or
 * @gz.  Returns 0 or a negative errno as vox_rawvol_read(); @dst may be
 * partly written on failure.
 */
int vox_rawvol_read_data(struct vox_rawvol_in *in, void *dst, size_t n, bool gz,
			 const char *what, const char *shape, struct vox_err *err);

/*
 * Read the rest of @in as the voxels of a @dx x @dy x @dz volume (valid
 * dimensions, see vox_volume_check_dims), plain or @gzip, into a new volume
 * with src = dst and the row summary built; *@out receives it (caller frees
 * with vox_volume_free).  @after_header only words the size message ("data
 * after the header is N bytes" instead of "size N bytes").  Returns 0 or:
 *   -EPROTO  too few or too many bytes; gzip data that is truncated, corrupt,
 *            decompresses to another length, or is followed by other bytes
 *   -ENOMEM, or the errno of a failed read()
 */
int vox_rawvol_read(struct vox_rawvol_in *in, uint32_t dx, uint32_t dy, uint32_t dz, bool gzip,
		    bool after_header, struct vox_volume **out, struct vox_err *err);

/* Open @path, vox_rawvol_read() the whole file, close.  Errors as both. */
int vox_rawvol_load(const char *path, uint32_t dx, uint32_t dy, uint32_t dz, bool gzip,
		    struct vox_volume **out, struct vox_err *err);

/*
 * Append @n bytes of @data to @f, plain or @gzip (one gzip member).  Returns
 * 0 or a negative errno with a message (-ENOMEM, -EIO, or that of write());
 * @f is left open for the caller to commit or abort.
 */
int vox_rawvol_write_bytes(struct vox_sink *f, const void *data, size_t n, bool gzip,
			   struct vox_err *err);

/* Append .dst of @v to @f, as vox_rawvol_write_bytes(). */
int vox_rawvol_write(struct vox_sink *f, const struct vox_volume *v, bool gzip,
		     struct vox_err *err);

/*
 * Write .dst of @v as the whole file @path, plain or @gzip, through a sink
 * (sink.h: the file appears whole or not at all; "-" is standard output).  Returns 0 or
 * a negative errno (-EINVAL for a volume with bad dimensions) with a message
 * naming the file.
 */
int vox_rawvol_save(const struct vox_volume *v, const char *path, bool gzip,
		    struct vox_err *err);

#endif
