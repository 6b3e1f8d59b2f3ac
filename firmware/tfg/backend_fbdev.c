/*
 * backend_fbdev.c - the Linux framebuffer display backend.
 *
 * A table change turns the 256 LUT entries into 256 native pixel values
 * once (each channel scaled to its bit length and shifted to its offset);
 * an update is then one table look-up and one 2-, 3- or 4-byte store per
 * pixel, which is what bounds the LUT switch (docs/display.md has the
 * figures).  The device is checked to be a framebuffer before it is even
 * opened (a char device of major 29), and opened without O_CREAT or
 * O_TRUNC, so a wrong path is refused and never replaced or written.
 */
#include "tfg/backend.h"

#include <fcntl.h>
#include <linux/fb.h>
#include <linux/major.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include "common/alloc.h"

struct fb_backend {
	struct vox_backend base;
	uint8_t *pix0;            /* visible pixel (0, 0) */
	uint32_t line;            /* bytes per line */
	unsigned bytes;           /* bytes per pixel: 2, 3, 4 */
	struct fb_bitfield chan[3];
	uint32_t native[256];     /* the current table as pixel values */
	int fd;                   /* -1 for an attached (test) memory */
	void *map;
	size_t map_len;
};

static uint32_t fb_scale(uint8_t v, const struct fb_bitfield *c)
{
	uint32_t max = (1u << c->length) - 1;

	return (((uint32_t)v * max + 127) / 255) << c->offset;
}

static int fb_set_lut(struct vox_backend *be, const struct vox_lut *lut, struct vox_err *err)
{
	struct fb_backend *fb = (struct fb_backend *)be;

	(void)err;
	for (unsigned i = 0; i < 256; i++)
		fb->native[i] = fb_scale(lut->r[i], &fb->chan[0]) | fb_scale(lut->g[i], &fb->chan[1]) |
				fb_scale(lut->b[i], &fb->chan[2]);
	return 0;
}

/* The hot loop: one look-up and one store per pixel, little-endian bytes. */
/* One pixel value @v at @dst in the device's 2, 3 or 4 little-endian bytes. */
static void fb_store(const struct fb_backend *fb, uint8_t *dst, uint32_t v)
{
	if (fb->bytes == 4) {
		memcpy(dst, &v, 4);
	} else if (fb->bytes == 2) {
		uint16_t s = (uint16_t)v;

		memcpy(dst, &s, 2);
	} else {
		dst[0] = (uint8_t)v;
		dst[1] = (uint8_t)(v >> 8);
		dst[2] = (uint8_t)(v >> 16);
	}
}

/*
 * The pixels of the direct-colour layer @dc inside (x, y, w, h), over what
 * the table put there: each channel scaled to its bit length, as fb_set_lut
 * scales a table's.
 */
static void fb_direct(struct fb_backend *fb, const struct vox_direct *dc, uint32_t x, uint32_t y,
		      uint32_t w, uint32_t h)
{
	uint32_t x0 = x > dc->x ? x : dc->x, y0 = y > dc->y ? y : dc->y;
	uint64_t x1 = (uint64_t)x + w < (uint64_t)dc->x + dc->w ? (uint64_t)x + w :
								   (uint64_t)dc->x + dc->w;
	uint64_t y1 = (uint64_t)y + h < (uint64_t)dc->y + dc->h ? (uint64_t)y + h :
								   (uint64_t)dc->y + dc->h;

	for (uint32_t r = y0; r < y1; r++) {
		const uint8_t *src = dc->rgb + ((size_t)(r - dc->y) * dc->w + (x0 - dc->x)) * 3;
		uint8_t *dst = fb->pix0 + (size_t)r * fb->line + (size_t)x0 * fb->bytes;

		for (uint32_t c = x0; c < x1; c++, src += 3, dst += fb->bytes)
			fb_store(fb, dst, fb_scale(src[0], &fb->chan[0]) |
						  fb_scale(src[1], &fb->chan[1]) |
						  fb_scale(src[2], &fb->chan[2]));
	}
}

static int fb_update(struct vox_backend *be, const uint8_t *mem, uint32_t stride, uint32_t x,
		     uint32_t y, uint32_t w, uint32_t h, const struct vox_direct *dc,
		     struct vox_err *err)
{
	struct fb_backend *fb = (struct fb_backend *)be;
	const uint32_t *nat = fb->native;

	(void)err;
	for (uint32_t r = 0; r < h; r++) {
		const uint8_t *src = mem + (size_t)r * stride;
		uint8_t *dst = fb->pix0 + (size_t)(y + r) * fb->line + (size_t)x * fb->bytes;

		if (fb->bytes == 4) {
			for (uint32_t i = 0; i < w; i++) {
				uint32_t v = nat[src[i]];

				memcpy(dst + 4 * (size_t)i, &v, 4);
			}
		} else if (fb->bytes == 2) {
			for (uint32_t i = 0; i < w; i++) {
				uint16_t v = (uint16_t)nat[src[i]];

				memcpy(dst + 2 * (size_t)i, &v, 2);
			}
		} else {
			for (uint32_t i = 0; i < w; i++) {
				uint32_t v = nat[src[i]];

				dst[3 * i] = (uint8_t)v;
				dst[3 * i + 1] = (uint8_t)(v >> 8);
				dst[3 * i + 2] = (uint8_t)(v >> 16);
			}
		}
	}
	if (dc && dc->w && dc->h)
		fb_direct(fb, dc, x, y, w, h);
	return 0;
}

static int fb_flush(struct vox_backend *be, const uint8_t *mem, const struct vox_lut *lut,
		    const struct vox_direct *dc, struct vox_err *err)
{
	(void)be;
	(void)mem;
	(void)lut;
	(void)dc;
	(void)err;
	return 0;
}

static void fb_close(struct vox_backend *be)
{
	struct fb_backend *fb = (struct fb_backend *)be;

	if (fb->map)
		munmap(fb->map, fb->map_len);
	if (fb->fd >= 0)
		close(fb->fd);
	vox_free(fb);
}

static const struct vox_backend_ops fb_ops = {
	.name = "fbdev",
	.set_lut = fb_set_lut,
	.update = fb_update,
	.flush = fb_flush,
	.close = fb_close,
};

static int fb_check_channel(const struct fb_bitfield *c, const char *name, unsigned bpp,
			    struct vox_err *err)
{
	if (c->length == 0 || c->length > 8 || c->offset + c->length > bpp || c->msb_right)
		return vox_err_set(err, -EINVAL,
				   "framebuffer: %s channel of %u bits at bit %u%s does not fit a %u-bit pixel",
				   name, c->length, c->offset, c->msb_right ? " (msb right)" : "", bpp);
	return 0;
}

static int fb_check(const struct fb_var_screeninfo *var, const struct fb_fix_screeninfo *fix,
		    struct vox_err *err)
{
	unsigned bpp = var->bits_per_pixel, bytes = bpp / 8;
	int rc;

	if (bpp != 16 && bpp != 24 && bpp != 32)
		return vox_err_set(err, -EINVAL, "framebuffer: %u bits per pixel (16, 24 or 32 only)", bpp);
	if (fix->type != FB_TYPE_PACKED_PIXELS || fix->visual != FB_VISUAL_TRUECOLOR)
		return vox_err_set(err, -EINVAL,
				   "framebuffer: type %u visual %u (packed-pixel true colour only)",
				   fix->type, fix->visual);
	rc = fb_check_channel(&var->red, "red", bpp, err);
	if (!rc)
		rc = fb_check_channel(&var->green, "green", bpp, err);
	if (!rc)
		rc = fb_check_channel(&var->blue, "blue", bpp, err);
	if (rc)
		return rc;
	if (var->xres == 0 || var->yres == 0 || var->xres > VOX_BACKEND_DIM_MAX ||
	    var->yres > VOX_BACKEND_DIM_MAX)
		return vox_err_set(err, -EINVAL, "framebuffer: visible size %ux%u outside 1..%u",
				   var->xres, var->yres, VOX_BACKEND_DIM_MAX);
	if ((uint64_t)(var->xoffset + (uint64_t)var->xres) * bytes > fix->line_length)
		return vox_err_set(err, -EINVAL, "framebuffer: line length %u bytes is shorter than %u pixels of %u bytes at x offset %u",
				   fix->line_length, var->xres, bytes, var->xoffset);
	if ((uint64_t)(var->yoffset + (uint64_t)var->yres - 1) * fix->line_length +
	    ((uint64_t)var->xoffset + var->xres) * bytes > fix->smem_len)
		return vox_err_set(err, -EINVAL, "framebuffer: %ux%u at offset (%u,%u) does not fit in %u bytes of memory",
				   var->xres, var->yres, var->xoffset, var->yoffset, fix->smem_len);
	return 0;
}

struct vox_backend *vox_fb_attach(void *mem, const struct fb_var_screeninfo *var,
				  const struct fb_fix_screeninfo *fix, struct vox_err *err)
{
	struct fb_backend *fb;
	int rc = fb_check(var, fix, err);

	if (rc) {
		errno = -rc;
		return NULL;
	}
	fb = vox_calloc(1, sizeof(*fb));
	if (!fb) {
		vox_err_set(err, -ENOMEM, "framebuffer: out of memory");
		return NULL;
	}
	fb->base = (struct vox_backend){ .ops = &fb_ops, .width = var->xres, .height = var->yres };
	fb->bytes = var->bits_per_pixel / 8;
	fb->line = fix->line_length;
	fb->pix0 = (uint8_t *)mem + (size_t)var->yoffset * fb->line + (size_t)var->xoffset * fb->bytes;
	fb->chan[0] = var->red;
	fb->chan[1] = var->green;
	fb->chan[2] = var->blue;
	fb->fd = -1;
	return &fb->base;
}

/* Refuse anything but a framebuffer char device before opening it. */
static int fb_check_node(const struct stat *st, const char *path, struct vox_err *err)
{
	if (!S_ISCHR(st->st_mode))
		return vox_err_set(err, -ENOTTY, "%s: not a framebuffer (%s)", path,
				   S_ISREG(st->st_mode) ? "a regular file" :
				   S_ISDIR(st->st_mode) ? "a directory" :
				   S_ISBLK(st->st_mode) ? "a block device" : "not a device");
	if (major(st->st_rdev) != FB_MAJOR)
		return vox_err_set(err, -ENOTTY, "%s: not a framebuffer (char device %u:%u; fbdev is major %u)",
				   path, major(st->st_rdev), minor(st->st_rdev), FB_MAJOR);
	return 0;
}

/* Open, check it is still the node we looked at, and read the geometry. */
static int fb_open_fd(const char *path, struct fb_var_screeninfo *var,
		      struct fb_fix_screeninfo *fix, int *out, struct vox_err *err)
{
	struct stat st, st2;
	int fd = -1, rc;

	if (stat(path, &st))
		return vox_err_set(err, -errno, "%s: %s", path, strerror(errno));
	rc = fb_check_node(&st, path, err);
	if (rc)
		return rc;
	fd = open(path, O_RDWR | O_CLOEXEC | O_NOCTTY);
	if (fd < 0)
		return vox_err_set(err, -errno, "%s: %s", path, strerror(errno));
	if (fstat(fd, &st2) || st2.st_rdev != st.st_rdev || !S_ISCHR(st2.st_mode)) {
		rc = vox_err_set(err, -ENOTTY, "%s: changed while being opened", path);
		goto err_close;
	}
	if (ioctl(fd, FBIOGET_VSCREENINFO, var) || ioctl(fd, FBIOGET_FSCREENINFO, fix)) {
		rc = vox_err_set(err, -ENOTTY, "%s: not a framebuffer (FBIOGET_*SCREENINFO: %s)", path,
				 strerror(errno));
		goto err_close;
	}
	*out = fd;
	return 0;

err_close:
	close(fd);
	return rc;
}

struct vox_backend *vox_fb_open(const char *path, struct vox_err *err)
{
	struct fb_var_screeninfo var;
	struct fb_fix_screeninfo fix;
	struct fb_backend *fb;
	struct vox_backend *be;
	void *map;
	int fd = -1, rc;

	rc = fb_open_fd(path, &var, &fix, &fd, err);
	if (rc)
		goto err_set;
	map = mmap(NULL, fix.smem_len, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
	if (map == MAP_FAILED) {
		rc = vox_err_set(err, -errno, "%s: mmap of %u bytes: %s", path, fix.smem_len,
				 strerror(errno));
		goto err_close;
	}
	be = vox_fb_attach(map, &var, &fix, err);
	if (!be) {
		rc = -errno;
		goto err_unmap;
	}
	fb = (struct fb_backend *)be;
	fb->fd = fd;
	fb->map = map;
	fb->map_len = fix.smem_len;
	return be;

err_unmap:
	munmap(map, fix.smem_len);
err_close:
	close(fd);
err_set:
	errno = -rc;
	return NULL;
}
