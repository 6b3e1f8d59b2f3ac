/*
 * rawvol.c - voxel data in a file, plain or gzip, and the reader under it.
 *
 * Gzip is decoded with inflate rather than gzread: gzread silently skips
 * non-gzip bytes after the last member, and trailing bytes must be an error
 * here.  Concatenated members (RFC 1952 lets a file be a series of them) are
 * accepted.  zlib's own allocations go through vox_calloc as well, so the
 * allocation-failure tests reach them.
 */
#define ZLIB_CONST
#include "rawvol.h"

#include <fcntl.h>
#include <inttypes.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "alloc.h"

#define VOL_IO_CHUNK    (1u << 30)  /* largest single read()/write()/z_stream length */

/*
 * Deflate codes a 258-byte match in at least 2 bits, so a gzip stream never
 * expands by more than 1032:1; fewer compressed bytes than n / 1032 cannot
 * hold n voxels.
 */
#define GZ_MAX_RATIO 1032u

/* ---- the reader ------------------------------------------------------- */

int vox_rawvol_open(struct vox_rawvol_in *in, const char *path, struct vox_err *err)
{
	struct stat st;
	int e;

	in->path = path;
	in->offset = 0;
	in->pos = 0;
	in->len = 0;
	in->fd = open(path, O_RDONLY | O_CLOEXEC);
	if (in->fd < 0) {
		e = errno;
		return vox_err_set(err, -e, "%s: cannot open: %s", path, strerror(e));
	}
	if (fstat(in->fd, &st) < 0) {
		e = errno;
		close(in->fd);
		return vox_err_set(err, -e, "%s: cannot stat: %s", path, strerror(e));
	}
	if (S_ISDIR(st.st_mode)) {
		close(in->fd);
		return vox_err_set(err, -EISDIR, "%s: is a directory", path);
	}
	in->size = S_ISREG(st.st_mode) ? (int64_t)st.st_size : -1;
	return 0;
}

/*
 * Nothing was written through this descriptor, so an error from close()
 * cannot mean lost data; there is nothing to report.
 */
void vox_rawvol_close(struct vox_rawvol_in *in)
{
	close(in->fd);
}

/* Bytes left after the consumed part, for a regular file (else -1). */
static int64_t in_remaining(const struct vox_rawvol_in *in)
{
	if (in->size < 0)
		return -1;
	return (uint64_t)in->size > in->offset ? in->size - (int64_t)in->offset : 0;
}

static ssize_t read_retry(int fd, void *buf, size_t n)
{
	ssize_t r;

	if (n > VOL_IO_CHUNK)
		n = VOL_IO_CHUNK;
	do
		r = read(fd, buf, n);
	while (r < 0 && errno == EINTR);
	return r;
}

ssize_t vox_rawvol_fill(struct vox_rawvol_in *in, size_t want, struct vox_err *err)
{
	if (in->len - in->pos >= want)
		return (ssize_t)(in->len - in->pos);
	memmove(in->buf, in->buf + in->pos, in->len - in->pos);
	in->len -= in->pos;
	in->pos = 0;
	while (in->len < want) {
		ssize_t r = read_retry(in->fd, in->buf + in->len, sizeof(in->buf) - in->len);

		if (r < 0) {
			int e = errno;

			return vox_err_set(err, -e, "%s: read: %s", in->path, strerror(e));
		}
		if (r == 0)
			break;
		in->len += (size_t)r;
	}
	return (ssize_t)in->len;
}

void vox_rawvol_consume(struct vox_rawvol_in *in, size_t n)
{
	in->pos += n;
	in->offset += n;
}

/* Read up to @n bytes into @dst; *@got says how many came before end of file. */
static int in_read(struct vox_rawvol_in *in, uint8_t *dst, size_t n, size_t *got,
		   struct vox_err *err)
{
	size_t done = in->len - in->pos < n ? in->len - in->pos : n;

	memcpy(dst, in->buf + in->pos, done);
	vox_rawvol_consume(in, done);
	while (done < n) {
		ssize_t r = read_retry(in->fd, dst + done, n - done);

		if (r < 0) {
			int e = errno;

			return vox_err_set(err, -e, "%s: read: %s", in->path, strerror(e));
		}
		if (r == 0)
			break;
		done += (size_t)r;
		in->offset += (uint64_t)r;
	}
	*got = done;
	return 0;
}

static bool in_gzip_magic(struct vox_rawvol_in *in, struct vox_err *err, int *rc)
{
	ssize_t avail = vox_rawvol_fill(in, 2, err);

	*rc = avail < 0 ? (int)avail : 0;
	return avail >= 2 && in->buf[in->pos] == 0x1f && in->buf[in->pos + 1] == 0x8b;
}

/* ---- data readers ----------------------------------------------------- */

/* Exactly @n bytes of data up to end of file. */
static int read_plain(struct vox_rawvol_in *in, uint8_t *dst, size_t n, const char *shape,
		      const char *what, struct vox_err *err)
{
	size_t got = 0;
	ssize_t more;
	int rc;

	rc = in_read(in, dst, n, &got, err);
	if (rc)
		return rc;
	if (got < n)
		return vox_err_set(err, -EPROTO, "%s: %s %zu bytes, expected %zu for %s",
				   in->path, what, got, n, shape);
	more = vox_rawvol_fill(in, 1, err);
	if (more < 0)
		return (int)more;
	if (more > 0)
		return vox_err_set(err, -EPROTO, "%s: %s more than %zu bytes, expected %zu for %s",
				   in->path, what, n, n, shape);
	return 0;
}

/*
 * Exactly @n bytes decompressed from the gzip stream that runs to end of
 * file.  Once @n bytes are out, inflate gets a one-byte spare buffer: any
 * byte landing there means the stream is too long.
 */
static int read_gzip(struct vox_rawvol_in *in, uint8_t *dst, size_t n, const char *shape,
		     struct vox_err *err)
{
	z_stream zs;
	unsigned char spare;
	size_t done = 0;
	int zrc, rc;

	if (!in_gzip_magic(in, err, &rc))
		return rc ? rc : vox_err_set(err, -EPROTO, "%s: not gzip data (no 1f 8b magic)",
					     in->path);
	memset(&zs, 0, sizeof(zs));
	zs.zalloc = vox_zalloc;
	zs.zfree = vox_zfree;
	zrc = inflateInit2(&zs, 16 + MAX_WBITS);
	if (zrc != Z_OK)
		return vox_err_set(err, zrc == Z_MEM_ERROR ? -ENOMEM : -EPROTO,
				   "%s: cannot start gzip decoder: %s", in->path,
				   zrc == Z_MEM_ERROR ? "out of memory" : zError(zrc));

	for (;;) {
		ssize_t avail = vox_rawvol_fill(in, 1, err);
		size_t in_before, out_before, produced;

		if (avail < 0) {
			rc = (int)avail;
			goto out_end;
		}
		if (avail == 0 && done < n) {
			rc = vox_err_set(err, -EPROTO,
					 "%s: gzip data truncated after %zu of %zu bytes (%s)",
					 in->path, done, n, shape);
			goto out_end;
		}
		if (avail == 0) {
			rc = vox_err_set(err, -EPROTO,
					 "%s: gzip data truncated: the stream ends without its trailer",
					 in->path);
			goto out_end;
		}
		zs.next_in = in->buf + in->pos;
		zs.avail_in = (uInt)avail;
		if (done < n) {
			zs.next_out = dst + done;
			zs.avail_out = (uInt)(n - done < VOL_IO_CHUNK ? n - done : VOL_IO_CHUNK);
		} else {
			zs.next_out = &spare;
			zs.avail_out = 1;
		}
		in_before = zs.avail_in;
		out_before = zs.avail_out;
		zrc = inflate(&zs, Z_NO_FLUSH);
		vox_rawvol_consume(in, in_before - zs.avail_in);
		produced = out_before - zs.avail_out;
		if (done == n && produced) {
			rc = vox_err_set(err, -EPROTO,
					 "%s: gzip data decompresses to more than %zu bytes (%s)",
					 in->path, n, shape);
			goto out_end;
		}
		done += produced;

		switch (zrc) {
		case Z_OK:
			break;
		case Z_BUF_ERROR:
			/* No progress with input and output both offered: cannot happen. */
			if (in_before == zs.avail_in && !produced) {
				rc = vox_err_set(err, -EPROTO, "%s: gzip decoder stalled", in->path);
				goto out_end;
			}
			break;
		case Z_STREAM_END:
			avail = vox_rawvol_fill(in, 1, err);
			if (avail < 0) {
				rc = (int)avail;
				goto out_end;
			}
			if (avail == 0)
				goto out_done;
			if (!in_gzip_magic(in, err, &rc)) {
				if (!rc)
					rc = vox_err_set(err, -EPROTO,
							 "%s: unexpected data after the gzip stream",
							 in->path);
				goto out_end;
			}
			zrc = inflateReset(&zs);
			if (zrc != Z_OK) {
				rc = vox_err_set(err, -EPROTO, "%s: gzip decoder: %s", in->path,
						 zError(zrc));
				goto out_end;
			}
			break;
		case Z_MEM_ERROR:
			rc = vox_err_set(err, -ENOMEM, "%s: out of memory in the gzip decoder",
					 in->path);
			goto out_end;
		default:
			rc = vox_err_set(err, -EPROTO, "%s: corrupt gzip data: %s", in->path,
					 zs.msg ? zs.msg : zError(zrc));
			goto out_end;
		}
	}

out_done:
	rc = 0;
	if (done < n)
		rc = vox_err_set(err, -EPROTO,
				 "%s: gzip data decompresses to %zu bytes, expected %zu for %s",
				 in->path, done, n, shape);
out_end:
	inflateEnd(&zs);
	return rc;
}

int vox_rawvol_check_size(const struct vox_rawvol_in *in, size_t n, bool gz, const char *what,
			  const char *shape, struct vox_err *err)
{
	int64_t have = in_remaining(in);

	if (have >= 0 && !gz && (uint64_t)have != n)
		return vox_err_set(err, -EPROTO, "%s: %s %" PRId64 " bytes, expected %zu for %s",
				   in->path, what, have, n, shape);
	if (have >= 0 && gz && (uint64_t)have < n / GZ_MAX_RATIO)
		return vox_err_set(err, -EPROTO,
				   "%s: %" PRId64 " bytes of gzip data cannot hold %zu bytes (%s)",
				   in->path, have, n, shape);
	return 0;
}

int vox_rawvol_read_data(struct vox_rawvol_in *in, void *dst, size_t n, bool gz,
			 const char *what, const char *shape, struct vox_err *err)
{
	return gz ? read_gzip(in, dst, n, shape, err) : read_plain(in, dst, n, shape, what, err);
}

int vox_rawvol_read(struct vox_rawvol_in *in, uint32_t dx, uint32_t dy, uint32_t dz, bool gz,
		    bool after_header, struct vox_volume **out, struct vox_err *err)
{
	const char *what = after_header ? "data after the header is" : "size";
	size_t n = vox_volume_count(dx, dy, dz);
	struct vox_volume *v;
	char shape[48];
	int rc;

	snprintf(shape, sizeof(shape), "%ux%ux%u", dx, dy, dz);
	rc = vox_rawvol_check_size(in, n, gz, what, shape, err);
	if (rc)
		return rc;
	v = vox_volume_new(dx, dy, dz);
	if (!v)
		return vox_err_set(err, -ENOMEM, "%s: out of memory for %ux%ux%u voxels",
				   in->path, dx, dy, dz);
	rc = vox_rawvol_read_data(in, v->src, n, gz, what, shape, err);
	if (rc) {
		vox_volume_free(v);
		return rc;
	}
	vox_volume_reload_orig(v);
	*out = v;
	return 0;
}

int vox_rawvol_load(const char *path, uint32_t dx, uint32_t dy, uint32_t dz, bool gzip,
		    struct vox_volume **out, struct vox_err *err)
{
	struct vox_rawvol_in in;
	int rc;

	rc = vox_rawvol_open(&in, path, err);
	if (rc)
		return rc;
	rc = vox_rawvol_read(&in, dx, dy, dz, gzip, false, out, err);
	vox_rawvol_close(&in);
	return rc;
}

/* ---- writing ---------------------------------------------------------- */

static int write_gzip(struct vox_sink *f, const uint8_t *data, size_t n, const char *path,
		      struct vox_err *err)
{
	unsigned char out[VOX_RAWVOL_BUF];
	size_t left = n;
	z_stream zs;
	int zrc, rc;

	memset(&zs, 0, sizeof(zs));
	zs.zalloc = vox_zalloc;
	zs.zfree = vox_zfree;
	zrc = deflateInit2(&zs, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 16 + MAX_WBITS, 8,
			   Z_DEFAULT_STRATEGY);
	if (zrc != Z_OK)
		return vox_err_set(err, zrc == Z_MEM_ERROR ? -ENOMEM : -EIO,
				   "%s: cannot start gzip encoder: %s", path,
				   zrc == Z_MEM_ERROR ? "out of memory" : zError(zrc));
	zs.next_in = data;
	do {
		if (zs.avail_in == 0 && left > 0) {
			size_t chunk = left < VOL_IO_CHUNK ? left : VOL_IO_CHUNK;

			zs.avail_in = (uInt)chunk;
			left -= chunk;
		}
		zs.next_out = out;
		zs.avail_out = sizeof(out);
		zrc = deflate(&zs, left == 0 ? Z_FINISH : Z_NO_FLUSH);
		if (zrc != Z_OK && zrc != Z_STREAM_END && zrc != Z_BUF_ERROR) {
			rc = vox_err_set(err, -EIO, "%s: gzip encoder: %s", path, zError(zrc));
			goto out_end;
		}
		rc = vox_sink_write(f, out, sizeof(out) - zs.avail_out, err);
		if (rc)
			goto out_end;
	} while (zrc != Z_STREAM_END);
	zrc = deflateEnd(&zs);
	if (zrc != Z_OK)
		return vox_err_set(err, -EIO, "%s: gzip encoder: %s", path, zError(zrc));
	return 0;

out_end:
	deflateEnd(&zs);
	return rc;
}


int vox_rawvol_write_bytes(struct vox_sink *f, const void *data, size_t n, bool gzip,
			   struct vox_err *err)
{
	return gzip ? write_gzip(f, data, n, f->path, err) : vox_sink_write(f, data, n, err);
}

int vox_rawvol_write(struct vox_sink *f, const struct vox_volume *v, bool gzip,
		     struct vox_err *err)
{
	return vox_rawvol_write_bytes(f, v->dst, vox_volume_count(v->dx, v->dy, v->dz), gzip, err);
}

int vox_rawvol_save(const struct vox_volume *v, const char *path, bool gzip,
		    struct vox_err *err)
{
	struct vox_sink f;
	int rc;

	if (!vox_volume_count(v->dx, v->dy, v->dz))
		return vox_err_set(err, -EINVAL, "%s: volume has bad dimensions %ux%ux%u",
				   path, v->dx, v->dy, v->dz);
	rc = vox_sink_open(&f, path, err);
	if (rc)
		return rc;
	rc = vox_rawvol_write(&f, v, gzip, err);
	if (rc) {
		vox_sink_abort(&f);
		return rc;
	}
	return vox_sink_commit(&f, err);
}
