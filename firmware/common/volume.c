/*
 * volume.c - voxel volumes: allocation, the row summary, file formats.
 *
 * Reading goes through one small buffered reader over a file descriptor
 * (struct vol_in), shared by every format: the NRRD header parser takes
 * lines from it, and the data that follows (or a whole raw file) is either
 * copied straight into the volume or fed to inflate.  Sizes are checked
 * against what the file can hold before the volume is allocated, so a header
 * that lies about its sizes costs nothing.
 *
 * Gzip is decoded with inflate rather than gzread: gzread silently skips
 * non-gzip bytes after the last member, and trailing bytes must be an error
 * here.  Concatenated members (RFC 1952 lets a file be a series of them) are
 * accepted.  zlib's own allocations go through vox_calloc as well, so the
 * allocation-failure tests reach them.
 *
 * Saving writes a temporary file next to the target, fsyncs it and renames
 * it over the target: the target is either the old file or the whole new one.
 */
#define ZLIB_CONST
#include "volume.h"

#include <fcntl.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "alloc.h"
#include "outfile.h"
#include "phantom.h"

#define VOL_IO_BUF      16384
#define VOL_IO_CHUNK    (1u << 30)  /* largest single read()/write()/z_stream length */
#define NRRD_LINE_MAX   1024
#define NRRD_HEADER_MAX 65536

/*
 * Deflate codes a 258-byte match in at least 2 bits, so a gzip stream never
 * expands by more than 1032:1; fewer compressed bytes than n / 1032 cannot
 * hold n voxels.
 */
#define GZ_MAX_RATIO 1032u

_Static_assert(VOX_VOXELS_MAX <= SIZE_MAX / 2, "two voxel sets must fit in size_t");
_Static_assert(VOX_DIM_MAX <= UINT16_MAX, "struct vox_rowspan holds x in 16 bits");

/* ---- dimensions and the volume object ---------------------------------- */

static bool dim_ok(uint64_t d)
{
	return d >= 1 && d <= VOX_DIM_MAX;
}

size_t vox_volume_count(uint64_t dx, uint64_t dy, uint64_t dz)
{
	uint64_t n;

	if (!dim_ok(dx) || !dim_ok(dy) || !dim_ok(dz))
		return 0;
	n = dx * dy * dz; /* at most 2^36: no overflow in 64 bits */
	if (n > VOX_VOXELS_MAX)
		return 0;
	return (size_t)n;
}

int vox_volume_check_dims(uint64_t dx, uint64_t dy, uint64_t dz, const char *what,
			  struct vox_err *err)
{
	if (!what)
		what = "volume";
	if (!dim_ok(dx) || !dim_ok(dy) || !dim_ok(dz))
		return vox_err_set(err, -EINVAL,
				   "%s: dimensions %" PRIu64 "x%" PRIu64 "x%" PRIu64
				   " out of range (each 1..%u)", what, dx, dy, dz, VOX_DIM_MAX);
	if (!vox_volume_count(dx, dy, dz))
		return vox_err_set(err, -EOVERFLOW,
				   "%s: %" PRIu64 "x%" PRIu64 "x%" PRIu64 " = %" PRIu64
				   " voxels, more than the limit %lu", what, dx, dy, dz,
				   dx * dy * dz, (unsigned long)VOX_VOXELS_MAX);
	return 0;
}

struct vox_volume *vox_volume_new(uint32_t dx, uint32_t dy, uint32_t dz)
{
	struct vox_volume *v;
	size_t n;
	int rc;

	rc = vox_volume_check_dims(dx, dy, dz, NULL, NULL);
	if (rc) {
		errno = -rc;
		return NULL;
	}
	n = vox_volume_count(dx, dy, dz);

	v = vox_calloc(1, sizeof(*v));
	if (!v)
		goto err_nomem;
	v->dx = dx;
	v->dy = dy;
	v->dz = dz;
	v->src = vox_calloc(n, 1);
	if (!v->src)
		goto err_free_v;
	v->dst = vox_calloc(n, 1);
	if (!v->dst)
		goto err_free_src;
	v->span = vox_calloc((size_t)dy * dz, sizeof(*v->span));
	if (!v->span)
		goto err_free_dst;
	return v;

err_free_dst:
	vox_free(v->dst);
err_free_src:
	vox_free(v->src);
err_free_v:
	vox_free(v);
err_nomem:
	errno = ENOMEM;
	return NULL;
}

void vox_volume_free(struct vox_volume *v)
{
	if (!v)
		return;
	vox_free(v->span);
	vox_free(v->dst);
	vox_free(v->src);
	vox_free(v);
}

/*
 * The row summary runs after every load and every change to .dst, so it is
 * written for speed: the zero margins are skipped a 64-bit word at a time,
 * and the maximum is taken in blocks of 16, a fixed trip count gcc -O2
 * vectorises (SSE2 / NEON).  Measured on 512x512x128 at -O2 (x86-64): a
 * byte-at-a-time scan took 17-25 ms, this 7-16 ms depending on how much air
 * (and noise in it) the volume has.
 */
static uint32_t first_nonzero(const uint8_t *row, uint32_t dx)
{
	uint32_t x = 0;
	uint64_t w;

	for (; x + 8 <= dx; x += 8) {
		memcpy(&w, row + x, 8);
		if (w)
			break;
	}
	while (x < dx && row[x] == 0)
		x++;
	return x;
}

/* One past the last non-zero voxel; the row has one. */
static uint32_t end_nonzero(const uint8_t *row, uint32_t dx)
{
	uint32_t x = dx;
	uint64_t w;

	for (; x >= 8; x -= 8) {
		memcpy(&w, row + x - 8, 8);
		if (w)
			break;
	}
	while (row[x - 1] == 0)
		x--;
	return x;
}

static struct vox_rowspan span_of_row(const uint8_t *row, uint32_t dx)
{
	struct vox_rowspan s = { 0, 0, 0 };
	uint32_t lo, hi, x;
	uint8_t max = 0;

	lo = first_nonzero(row, dx);
	if (lo == dx)
		return s;
	hi = end_nonzero(row, dx);
	for (x = lo; x + 16 <= hi; x += 16) {
		const uint8_t *p = row + x; /* p[k], not row[x + k]: no unsigned wrap to rule out */

		for (int k = 0; k < 16; k++)
			max = p[k] > max ? p[k] : max;
	}
	for (; x < hi; x++)
		max = row[x] > max ? row[x] : max;
	s.lo = (uint16_t)lo;
	s.hi = (uint16_t)hi;
	s.max = max;
	return s;
}

void vox_volume_dst_changed(struct vox_volume *v)
{
	size_t rows = (size_t)v->dy * v->dz;
	const uint8_t *row = v->dst;

	for (size_t r = 0; r < rows; r++, row += v->dx)
		v->span[r] = span_of_row(row, v->dx);
}

void vox_volume_reload_orig(struct vox_volume *v)
{
	memcpy(v->dst, v->src, vox_volume_count(v->dx, v->dy, v->dz));
	vox_volume_dst_changed(v);
}

void vox_volume_result_as_orig(struct vox_volume *v)
{
	memcpy(v->src, v->dst, vox_volume_count(v->dx, v->dy, v->dz));
}

/* ---- small helpers ---------------------------------------------------- */

static bool ends_with(const char *s, const char *suffix)
{
	size_t n = strlen(s), k = strlen(suffix);

	return n >= k && strcmp(s + n - k, suffix) == 0;
}

static bool is_blank(char c)
{
	return c == ' ' || c == '\t';
}

static const char *skip_blanks(const char *s)
{
	while (is_blank(*s))
		s++;
	return s;
}

/*
 * Decimal digits at @s into *@val, saturating at UINT64_MAX (the range checks
 * that follow reject such values).  Returns the end, or NULL if @s does not
 * start with a digit.  No sign, no base prefix: these are sizes.
 */
static const char *parse_uint(const char *s, uint64_t *val)
{
	uint64_t v = 0;

	if (*s < '0' || *s > '9')
		return NULL;
	for (; *s >= '0' && *s <= '9'; s++) {
		unsigned d = (unsigned)(*s - '0');

		v = v > (UINT64_MAX - d) / 10 ? UINT64_MAX : v * 10 + d;
	}
	*val = v;
	return s;
}

/* zlib allocates through us, so allocation-failure tests reach it too. */
static voidpf vol_zalloc(voidpf opaque, uInt items, uInt size)
{
	(void)opaque;
	return vox_calloc(items, size);
}

static void vol_zfree(voidpf opaque, voidpf p)
{
	(void)opaque;
	vox_free(p);
}

/* ---- the reader ------------------------------------------------------- */

struct vol_in {
	const char *path;
	int fd;
	int64_t size;     /* file size, or -1 when not a regular file */
	uint64_t offset;  /* file offset of buf[pos]: bytes consumed so far */
	size_t pos, len;  /* buf[pos..len) is read but not consumed */
	unsigned char buf[VOL_IO_BUF];
};

static int in_open(struct vol_in *in, const char *path, struct vox_err *err)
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
static void in_close(struct vol_in *in)
{
	close(in->fd);
}

/* Bytes left after the consumed part, for a regular file (else -1). */
static int64_t in_remaining(const struct vol_in *in)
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

/*
 * Make at least @want (<= VOL_IO_BUF) unconsumed bytes available unless the
 * file ends first.  Returns how many are available (0 at end of file) or a
 * negative errno.
 */
static ssize_t in_fill(struct vol_in *in, size_t want, struct vox_err *err)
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

static void in_consume(struct vol_in *in, size_t n)
{
	in->pos += n;
	in->offset += n;
}

/* Read up to @n bytes into @dst; *@got says how many came before end of file. */
static int in_read(struct vol_in *in, uint8_t *dst, size_t n, size_t *got,
		   struct vox_err *err)
{
	size_t done = in->len - in->pos < n ? in->len - in->pos : n;

	memcpy(dst, in->buf + in->pos, done);
	in_consume(in, done);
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

/*
 * The next line, without "\n" or "\r\n", into @line.  Returns 1, 0 if the
 * file ends before the line does, or a negative errno.
 */
static int in_line(struct vol_in *in, char *line, size_t cap, unsigned lineno,
		   struct vox_err *err)
{
	size_t n = 0;

	for (;;) {
		ssize_t avail = in_fill(in, 1, err);
		unsigned char c;

		if (avail < 0)
			return (int)avail;
		if (avail == 0)
			return 0;
		c = in->buf[in->pos];
		in_consume(in, 1);
		if (c == '\n')
			break;
		if (c == '\0')
			return vox_err_set(err, -EPROTO, "%s: NRRD header line %u contains a NUL byte",
					   in->path, lineno);
		if (n + 1 >= cap)
			return vox_err_set(err, -EPROTO, "%s: NRRD header line %u longer than %zu bytes",
					   in->path, lineno, cap - 1);
		line[n++] = (char)c;
	}
	if (n > 0 && line[n - 1] == '\r')
		n--;
	line[n] = '\0';
	return 1;
}

static bool in_gzip_magic(struct vol_in *in, struct vox_err *err, int *rc)
{
	ssize_t avail = in_fill(in, 2, err);

	*rc = avail < 0 ? (int)avail : 0;
	return avail >= 2 && in->buf[in->pos] == 0x1f && in->buf[in->pos + 1] == 0x8b;
}

/* ---- data readers ----------------------------------------------------- */

struct vol_dims {
	uint32_t d[3];
};

/* Exactly @n bytes of data up to end of file. */
static int read_plain(struct vol_in *in, uint8_t *dst, size_t n, const struct vol_dims *dm,
		      const char *what, struct vox_err *err)
{
	size_t got = 0;
	ssize_t more;
	int rc;

	rc = in_read(in, dst, n, &got, err);
	if (rc)
		return rc;
	if (got < n)
		return vox_err_set(err, -EPROTO, "%s: %s %zu bytes, expected %zu for %ux%ux%u",
				   in->path, what, got, n, dm->d[0], dm->d[1], dm->d[2]);
	more = in_fill(in, 1, err);
	if (more < 0)
		return (int)more;
	if (more > 0)
		return vox_err_set(err, -EPROTO, "%s: %s more than %zu bytes, expected %zu for %ux%ux%u",
				   in->path, what, n, n, dm->d[0], dm->d[1], dm->d[2]);
	return 0;
}

/*
 * Exactly @n bytes decompressed from the gzip stream that runs to end of
 * file.  Once @n bytes are out, inflate gets a one-byte spare buffer: any
 * byte landing there means the stream is too long.
 */
static int read_gzip(struct vol_in *in, uint8_t *dst, size_t n, const struct vol_dims *dm,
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
	zs.zalloc = vol_zalloc;
	zs.zfree = vol_zfree;
	zrc = inflateInit2(&zs, 16 + MAX_WBITS);
	if (zrc != Z_OK)
		return vox_err_set(err, zrc == Z_MEM_ERROR ? -ENOMEM : -EPROTO,
				   "%s: cannot start gzip decoder: %s", in->path,
				   zrc == Z_MEM_ERROR ? "out of memory" : zError(zrc));

	for (;;) {
		ssize_t avail = in_fill(in, 1, err);
		size_t in_before, out_before, produced;

		if (avail < 0) {
			rc = (int)avail;
			goto out_end;
		}
		if (avail == 0 && done < n) {
			rc = vox_err_set(err, -EPROTO,
					 "%s: gzip data truncated after %zu of %zu bytes (%ux%ux%u)",
					 in->path, done, n, dm->d[0], dm->d[1], dm->d[2]);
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
		in_consume(in, in_before - zs.avail_in);
		produced = out_before - zs.avail_out;
		if (done == n && produced) {
			rc = vox_err_set(err, -EPROTO,
					 "%s: gzip data decompresses to more than %zu bytes (%ux%ux%u)",
					 in->path, n, dm->d[0], dm->d[1], dm->d[2]);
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
			avail = in_fill(in, 1, err);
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
				 "%s: gzip data decompresses to %zu bytes, expected %zu for %ux%ux%u",
				 in->path, done, n, dm->d[0], dm->d[1], dm->d[2]);
out_end:
	inflateEnd(&zs);
	return rc;
}

/*
 * Read the rest of @in into a new volume of @dm: raw (exactly the voxel
 * count) or gzip.  @after_header says whether the data follows a header, for
 * the wording of the size message.
 */
static int read_volume(struct vol_in *in, const struct vol_dims *dm, bool gz,
		       bool after_header, struct vox_volume **out, struct vox_err *err)
{
	const char *what = after_header ? "data after the header is" : "size";
	size_t n = vox_volume_count(dm->d[0], dm->d[1], dm->d[2]);
	int64_t have = in_remaining(in);
	struct vox_volume *v;
	int rc;

	if (have >= 0 && !gz && (uint64_t)have != n)
		return vox_err_set(err, -EPROTO, "%s: %s %" PRId64 " bytes, expected %zu for %ux%ux%u",
				   in->path, what, have, n, dm->d[0], dm->d[1], dm->d[2]);
	if (have >= 0 && gz && (uint64_t)have < n / GZ_MAX_RATIO)
		return vox_err_set(err, -EPROTO,
				   "%s: %" PRId64 " bytes of gzip data cannot hold %zu voxels (%ux%ux%u)",
				   in->path, have, n, dm->d[0], dm->d[1], dm->d[2]);

	v = vox_volume_new(dm->d[0], dm->d[1], dm->d[2]);
	if (!v)
		return vox_err_set(err, -ENOMEM, "%s: out of memory for %ux%ux%u voxels",
				   in->path, dm->d[0], dm->d[1], dm->d[2]);
	rc = gz ? read_gzip(in, v->src, n, dm, err) : read_plain(in, v->src, n, dm, what, err);
	if (rc) {
		vox_volume_free(v);
		return rc;
	}
	vox_volume_reload_orig(v);
	*out = v;
	return 0;
}

/* ---- raw:WxHxD:PATH --------------------------------------------------- */

static int load_raw(const char *spec, struct vox_volume **out, struct vox_err *err)
{
	const char *p = spec + strlen("raw:");
	uint64_t d[3];
	struct vol_dims dm;
	struct vol_in in;
	int rc;

	for (int i = 0; i < 3; i++) {
		p = parse_uint(p, &d[i]);
		if (!p || *p != (i < 2 ? 'x' : ':'))
			return vox_err_set(err, -EINVAL, "%s: bad spec, expected raw:WxHxD:PATH", spec);
		p++;
	}
	if (!*p)
		return vox_err_set(err, -EINVAL, "%s: bad spec, no PATH in raw:WxHxD:PATH", spec);
	rc = vox_volume_check_dims(d[0], d[1], d[2], p, err);
	if (rc)
		return rc;
	for (int i = 0; i < 3; i++)
		dm.d[i] = (uint32_t)d[i];

	rc = in_open(&in, p, err);
	if (rc)
		return rc;
	rc = read_volume(&in, &dm, ends_with(p, ".gz"), false, out, err);
	in_close(&in);
	return rc;
}

/* ---- phantom:NAME[,noise=N][,seed=S] ---------------------------------- */

static int load_phantom(const char *spec, struct vox_volume **out, struct vox_err *err)
{
	const char *p = spec + strlen("phantom:");
	struct vox_phantom_opts opts = { 0, 0 };
	struct vox_volume *v = NULL;
	size_t len = strcspn(p, ",");
	char name[32];
	uint64_t val;
	int rc;

	if (len == 0 || len >= sizeof(name))
		return vox_err_set(err, -EINVAL,
				   "%s: bad spec, expected phantom:NAME[,noise=N][,seed=S]", spec);
	memcpy(name, p, len);
	name[len] = '\0';
	for (p += len; *p == ','; ) {
		const char *q;

		p++;
		if (strncmp(p, "noise=", 6) == 0) {
			q = parse_uint(p + 6, &val);
			if (!q || val > 255 || (*q && *q != ','))
				return vox_err_set(err, -EINVAL, "%s: noise must be 0..255", spec);
			opts.noise = (unsigned)val;
		} else if (strncmp(p, "seed=", 5) == 0) {
			q = parse_uint(p + 5, &val);
			if (!q || val > UINT32_MAX || (*q && *q != ','))
				return vox_err_set(err, -EINVAL, "%s: seed must be 0..%" PRIu32,
						   spec, UINT32_MAX);
			opts.seed = (uint32_t)val;
		} else {
			return vox_err_set(err, -EINVAL,
					   "%s: unknown phantom option '%.*s' (noise=N, seed=S)",
					   spec, (int)strcspn(p, ","), p);
		}
		p = q;
	}

	rc = vox_phantom_new(name, &opts, &v, err);
	if (rc)
		return rc;
	*out = v;
	return 0;
}

/* ---- NRRD ------------------------------------------------------------- */

#define NRRD_MAX_AXES 16

struct nrrd_hdr {
	bool have_type, have_dim, have_sizes, have_enc;
	bool gzip;
	bool odd_spacing;
	uint64_t dim;
	unsigned nsizes;
	uint64_t sizes[3];
};

static bool nrrd_type_is_uchar(const char *t)
{
	static const char *const names[] = { "uchar", "unsigned char", "uint8", "uint8_t" };

	for (size_t i = 0; i < sizeof(names) / sizeof(names[0]); i++)
		if (strcmp(t, names[i]) == 0)
			return true;
	return false;
}

static bool near_one(double x)
{
	return x > 1.0 - 1e-6 && x < 1.0 + 1e-6;
}

/* "spacings: 1 1 2": any number other than 1 ("nan" means unknown, fine). */
static bool nrrd_spacings_odd(const char *s)
{
	for (;;) {
		char *end;
		double x;

		s = skip_blanks(s);
		if (!*s)
			return false;
		if (strncmp(s, "nan", 3) == 0 || strncmp(s, "NaN", 3) == 0) {
			s += 3;
			continue;
		}
		x = strtod(s, &end);
		if (end == s)
			return false; /* not numbers: nothing we would use anyway */
		if (!near_one(x))
			return true;
		s = end;
	}
}

/* "space directions: (1,0,0) (0,1,0) (0,0,2)": any vector not of length 1. */
static bool nrrd_directions_odd(const char *s)
{
	for (;;) {
		double len2 = 0;

		s = skip_blanks(s);
		if (!*s)
			return false;
		if (strncmp(s, "none", 4) == 0) {
			s += 4;
			continue;
		}
		if (*s++ != '(')
			return false;
		for (;;) {
			char *end;
			double x = strtod(s, &end);

			if (end == s)
				return false;
			len2 += x * x;
			s = skip_blanks(end);
			if (*s == ')')
				break;
			if (*s++ != ',')
				return false;
		}
		s++;
		if (!near_one(len2))
			return true;
	}
}

/* One "field: value" line; @value has no leading or trailing blanks. */
static int nrrd_field(const char *path, unsigned lineno, const char *field, const char *value,
		      struct nrrd_hdr *h, struct vox_err *err)
{
	const char *p;
	uint64_t n;

	if (strcmp(field, "type") == 0) {
		if (h->have_type)
			goto err_duplicate;
		if (!nrrd_type_is_uchar(value))
			return vox_err_set(err, -EINVAL,
					   "%s: NRRD type '%.64s' not supported (only uchar)",
					   path, value);
		h->have_type = true;
	} else if (strcmp(field, "dimension") == 0) {
		if (h->have_dim)
			goto err_duplicate;
		p = parse_uint(value, &h->dim);
		if (!p || *p)
			return vox_err_set(err, -EINVAL, "%s: NRRD line %u: bad dimension '%.64s'",
					   path, lineno, value);
		if (h->dim != 3)
			return vox_err_set(err, -EINVAL,
					   "%s: NRRD dimension %" PRIu64 " not supported (only 3)",
					   path, h->dim);
		h->have_dim = true;
	} else if (strcmp(field, "sizes") == 0) {
		if (h->have_sizes)
			goto err_duplicate;
		for (p = value; *p; p = skip_blanks(p)) {
			p = parse_uint(p, &n);
			if (!p || (*p && !is_blank(*p)) || h->nsizes >= NRRD_MAX_AXES)
				return vox_err_set(err, -EINVAL, "%s: NRRD line %u: bad sizes '%.64s'",
						   path, lineno, value);
			if (h->nsizes < 3)
				h->sizes[h->nsizes] = n;
			h->nsizes++;
		}
		h->have_sizes = true;
	} else if (strcmp(field, "encoding") == 0) {
		if (h->have_enc)
			goto err_duplicate;
		if (strcmp(value, "raw") == 0)
			h->gzip = false;
		else if (strcmp(value, "gzip") == 0 || strcmp(value, "gz") == 0)
			h->gzip = true;
		else
			return vox_err_set(err, -EINVAL,
					   "%s: NRRD encoding '%.64s' not supported (only raw, gzip)",
					   path, value);
		h->have_enc = true;
	} else if (strcmp(field, "data file") == 0 || strcmp(field, "datafile") == 0) {
		return vox_err_set(err, -EINVAL,
				   "%s: detached NRRD data ('%s: %.64s') not supported; "
				   "the data must follow the header", path, field, value);
	} else if (strcmp(field, "line skip") == 0 || strcmp(field, "lineskip") == 0 ||
		   strcmp(field, "byte skip") == 0 || strcmp(field, "byteskip") == 0) {
		if (strcmp(value, "0") != 0)
			return vox_err_set(err, -EINVAL, "%s: NRRD '%s: %.64s' not supported",
					   path, field, value);
	} else if (strcmp(field, "spacings") == 0) {
		h->odd_spacing |= nrrd_spacings_odd(value);
	} else if (strcmp(field, "space directions") == 0) {
		h->odd_spacing |= nrrd_directions_odd(value);
	}
	/* Anything else (endian, kinds, space, labels, ...) does not change uchar data. */
	return 0;

err_duplicate:
	return vox_err_set(err, -EINVAL, "%s: NRRD line %u: field '%s' given twice",
			   path, lineno, field);
}

/* Header from the magic line to the blank line; leaves @in at the data. */
static int nrrd_header(struct vol_in *in, struct nrrd_hdr *h, struct vox_err *err)
{
	char line[NRRD_LINE_MAX + 1];
	unsigned lineno = 1;
	ssize_t avail;
	int rc;

	avail = in_fill(in, 8, err);
	if (avail < 0)
		return (int)avail;
	if (avail >= 2 && in->buf[in->pos] == 0x1f && in->buf[in->pos + 1] == 0x8b)
		return vox_err_set(err, -EINVAL,
				   "%s: the whole file is gzip-compressed; expected an NRRD header "
				   "(compressed NRRD keeps the header plain, 'encoding: gzip')",
				   in->path);
	if (avail < 8 || memcmp(in->buf + in->pos, "NRRD000", 7) != 0 ||
	    in->buf[in->pos + 7] < '0' || in->buf[in->pos + 7] > '9')
		return vox_err_set(err, -EINVAL, "%s: not an NRRD file (no NRRD000x magic)",
				   in->path);
	if (in->buf[in->pos + 7] < '1' || in->buf[in->pos + 7] > '5')
		return vox_err_set(err, -EINVAL, "%s: NRRD format NRRD000%c not supported (1..5)",
				   in->path, in->buf[in->pos + 7]);
	rc = in_line(in, line, sizeof(line), lineno, err);
	if (rc < 0)
		return rc;
	if (rc == 0)
		return vox_err_set(err, -EPROTO, "%s: NRRD header truncated after the magic",
				   in->path);
	if (strlen(line) != 8)
		return vox_err_set(err, -EPROTO, "%s: bad NRRD magic line", in->path);

	for (;;) {
		char *colon, *value, *end;

		lineno++;
		if (in->offset > NRRD_HEADER_MAX)
			return vox_err_set(err, -EPROTO, "%s: NRRD header longer than %d bytes",
					   in->path, NRRD_HEADER_MAX);
		rc = in_line(in, line, sizeof(line), lineno, err);
		if (rc < 0)
			return rc;
		if (rc == 0)
			return vox_err_set(err, -EPROTO,
					   "%s: NRRD header ends at line %u without the blank line "
					   "before the data (truncated?)", in->path, lineno);
		if (line[0] == '\0')
			return 0;
		if (line[0] == '#')
			continue;
		colon = strchr(line, ':');
		if (!colon || colon == line)
			return vox_err_set(err, -EPROTO,
					   "%s: NRRD header line %u: expected 'field: value'",
					   in->path, lineno);
		if (colon[1] == '=')
			continue; /* "key:=value" pairs carry no geometry */
		*colon = '\0';
		value = (char *)skip_blanks(colon + 1);
		end = value + strlen(value);
		while (end > value && is_blank(end[-1]))
			*--end = '\0';
		rc = nrrd_field(in->path, lineno, line, value, h, err);
		if (rc)
			return rc;
	}
}

static int load_nrrd(const char *path, struct vox_volume **out, struct vox_err *err)
{
	struct nrrd_hdr h;
	struct vol_dims dm;
	struct vol_in in;
	const char *missing;
	int rc;

	memset(&h, 0, sizeof(h));
	rc = in_open(&in, path, err);
	if (rc)
		return rc;
	rc = nrrd_header(&in, &h, err);
	if (rc)
		goto out_close;

	missing = !h.have_type ? "type" : !h.have_dim ? "dimension" :
		  !h.have_sizes ? "sizes" : !h.have_enc ? "encoding" : NULL;
	if (missing) {
		rc = vox_err_set(err, -EINVAL, "%s: NRRD header lacks the required field '%s'",
				 path, missing);
		goto out_close;
	}
	if (h.nsizes != 3) {
		rc = vox_err_set(err, -EINVAL, "%s: NRRD sizes has %u values, dimension is 3",
				 path, h.nsizes);
		goto out_close;
	}
	rc = vox_volume_check_dims(h.sizes[0], h.sizes[1], h.sizes[2], path, err);
	if (rc)
		goto out_close;
	for (int i = 0; i < 3; i++)
		dm.d[i] = (uint32_t)h.sizes[i];

	rc = read_volume(&in, &dm, h.gzip, true, out, err);
	if (!rc && h.odd_spacing)
		vox_err_warn(err, "%s: NRRD voxel spacing other than 1 ignored; voxels are "
			     "treated as cubic", path);
out_close:
	in_close(&in);
	return rc;
}

int vox_volume_load(const char *spec, struct vox_volume **out, struct vox_err *err)
{
	if (!spec || !*spec || !out)
		return vox_err_set(err, -EINVAL, "volume load: no input given");
	if (strncmp(spec, "raw:", 4) == 0)
		return load_raw(spec, out, err);
	if (strncmp(spec, "phantom:", 8) == 0)
		return load_phantom(spec, out, err);
	return load_nrrd(spec, out, err);
}

/* ---- saving ----------------------------------------------------------- */

static int write_gzip(struct vox_outfile *f, const uint8_t *data, size_t n, const char *path,
		      struct vox_err *err)
{
	unsigned char out[VOL_IO_BUF];
	size_t left = n;
	z_stream zs;
	int zrc, rc;

	memset(&zs, 0, sizeof(zs));
	zs.zalloc = vol_zalloc;
	zs.zfree = vol_zfree;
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
		rc = vox_outfile_write(f, out, sizeof(out) - zs.avail_out, err);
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

int vox_volume_save(const struct vox_volume *v, const char *spec, bool gzip,
		    struct vox_err *err)
{
	struct vox_outfile f;
	const char *path;
	bool raw, gz;
	char hdr[256];
	size_t n;
	int rc;

	if (!v || !spec)
		return vox_err_set(err, -EINVAL, "volume save: no volume or no output given");
	raw = strncmp(spec, "raw:", 4) == 0;
	path = raw ? spec + 4 : spec;
	gz = raw ? ends_with(path, ".gz") : gzip || ends_with(path, ".nrrd.gz");
	if (!*path)
		return vox_err_set(err, -EINVAL, "%s: no PATH to save to", spec);
	if (raw && gzip && !gz)
		return vox_err_set(err, -EINVAL,
				   "%s: gzip asked for but the name does not end in .gz "
				   "(raw loads decide by the suffix)", path);
	n = vox_volume_count(v->dx, v->dy, v->dz);
	if (!n)
		return vox_err_set(err, -EINVAL, "%s: volume has bad dimensions %ux%ux%u",
				   path, v->dx, v->dy, v->dz);

	rc = vox_outfile_open(&f, path, err);
	if (rc)
		return rc;

	if (!raw) {
		int len = snprintf(hdr, sizeof(hdr),
				   "NRRD0004\n"
				   "# written by voxproc\n"
				   "type: uchar\n"
				   "dimension: 3\n"
				   "sizes: %" PRIu32 " %" PRIu32 " %" PRIu32 "\n"
				   "spacings: 1 1 1\n"
				   "endian: little\n"
				   "encoding: %s\n"
				   "\n", v->dx, v->dy, v->dz, gz ? "gzip" : "raw");

		rc = vox_outfile_write(&f, hdr, (size_t)len, err);
		if (rc)
			goto err_abort;
	}
	rc = gz ? write_gzip(&f, v->dst, n, path, err) : vox_outfile_write(&f, v->dst, n, err);
	if (rc)
		goto err_abort;
	return vox_outfile_commit(&f, err);

err_abort:
	vox_outfile_abort(&f);
	return rc;
}
