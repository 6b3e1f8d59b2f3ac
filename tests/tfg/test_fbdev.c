/*
 * test_fbdev.c - the fbdev display backend on a fake framebuffer (a file in
 * the test directory mapped shared, with the geometry of a 16, 24 or 32 bpp
 * device and a line length longer than the visible width), checked pixel by
 * pixel in the mapping and in the file, and the refusal of paths that are
 * not framebuffers.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <fcntl.h>
#include <linux/fb.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include "common/lut.h"
#include "support/fixture.h"
#include "tfg/backend.h"
#include "tfg/display.h"

#define SENTINEL 0xa5
#define PAD 12          /* bytes of each line beyond the visible width */

struct fake {
	struct fb_var_screeninfo var;
	struct fb_fix_screeninfo fix;
	uint8_t *mem;             /* the file @path mapped shared */
	unsigned bytes;
	size_t len;               /* of the file and mapping (a test may change fix.smem_len) */
	char path[PATH_LEN];
};

static struct fb_bitfield bf(unsigned off, unsigned len)
{
	return (struct fb_bitfield){ .offset = off, .length = len };
}

/* A fake device of @xres x @yres at @bpp, RGB565 / BGR888 / XRGB8888 as virtio-gpu and vc4 give. */
static void fake_init(void **state, struct fake *f, unsigned bpp, unsigned xres, unsigned yres,
		      unsigned yoff)
{
	int fd;

	memset(f, 0, sizeof(*f));
	f->bytes = bpp / 8;
	f->var.xres = xres;
	f->var.yres = yres;
	f->var.yoffset = yoff;
	f->var.bits_per_pixel = bpp;
	if (bpp == 16) {
		f->var.red = bf(11, 5);
		f->var.green = bf(5, 6);
		f->var.blue = bf(0, 5);
	} else {
		f->var.red = bf(16, 8);
		f->var.green = bf(8, 8);
		f->var.blue = bf(0, 8);
	}
	f->fix.type = FB_TYPE_PACKED_PIXELS;
	f->fix.visual = FB_VISUAL_TRUECOLOR;
	f->fix.line_length = xres * f->bytes + PAD;
	f->fix.smem_len = f->fix.line_length * (yres + yoff) + 64;  /* and a tail */
	f->len = f->fix.smem_len;
	fx_path(state, "fb.mem", f->path);
	fd = open(f->path, O_RDWR | O_CREAT | O_TRUNC, 0600);
	assert_true(fd >= 0);
	assert_int_equal(ftruncate(fd, f->fix.smem_len), 0);
	f->mem = mmap(NULL, f->fix.smem_len, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
	assert_true(f->mem != MAP_FAILED);
	close(fd);
	memset(f->mem, SENTINEL, f->fix.smem_len);
}

/* The file holds what the mapping shows; unmap. */
static void fake_free(struct fake *f)
{
	size_t n;
	uint8_t *back = fx_read_file(f->path, &n);

	assert_int_equal(n, f->len);
	assert_memory_equal(back, f->mem, n);
	free(back);
	munmap(f->mem, f->len);
}

/* Expected channel value, written here from the definition: round(v * (2^len - 1) / 255). */
static uint32_t chan(uint8_t v, unsigned len)
{
	double max = (1u << len) - 1;

	return (uint32_t)(v * max / 255.0 + 0.5);
}

static uint32_t expect_pixel(const struct fake *f, const struct vox_lut *l, uint8_t i)
{
	return chan(l->r[i], f->var.red.length) << f->var.red.offset |
	       chan(l->g[i], f->var.green.length) << f->var.green.offset |
	       chan(l->b[i], f->var.blue.length) << f->var.blue.offset;
}

static uint32_t read_pixel(const struct fake *f, unsigned x, unsigned y)
{
	const uint8_t *p = f->mem + (size_t)(y + f->var.yoffset) * f->fix.line_length + x * f->bytes;
	uint32_t v = 0;

	for (unsigned b = 0; b < f->bytes; b++)
		v |= (uint32_t)p[b] << (8 * b);
	return v;
}

/* Every visible pixel shows mem through @l; every other byte is still the sentinel. */
static void check_screen(const struct fake *f, const uint8_t *mem, const struct vox_lut *l)
{
	unsigned w = f->var.xres, h = f->var.yres;

	for (size_t off = 0; off < f->fix.smem_len; off++) {
		size_t line = off / f->fix.line_length, col = off % f->fix.line_length;
		bool visible = line >= f->var.yoffset && line < f->var.yoffset + h && col < w * f->bytes;

		if (!visible)
			assert_int_equal(f->mem[off], SENTINEL);
	}
	for (unsigned y = 0; y < h; y++)
		for (unsigned x = 0; x < w; x++)
			assert_int_equal(read_pixel(f, x, y), expect_pixel(f, l, mem[y * w + x]));
}

static struct vox_display *fake_display(struct fake *f)
{
	struct vox_err err = { 0 };
	struct vox_backend *be = vox_fb_attach(f->mem, &f->var, &f->fix, &err);
	struct vox_display *d;

	assert_non_null(be);
	d = vox_display_new(be, &err);
	assert_non_null(d);
	assert_int_equal(vox_display_width(d), f->var.xres);
	assert_int_equal(vox_display_height(d), f->var.yres);
	assert_string_equal(vox_display_backend_name(d), "fbdev");
	return d;
}

static void pattern(struct vox_display *d)
{
	uint8_t *m = vox_display_mem(d);
	uint32_t w = vox_display_width(d), h = vox_display_height(d);

	for (uint32_t y = 0; y < h; y++)
		for (uint32_t x = 0; x < w; x++)
			m[y * w + x] = (uint8_t)(x * 7 + y * 13);
	vox_display_damage(d, 0, 0, w, h);
}

static void run_depth(void **state, unsigned bpp, unsigned yoff)
{
	struct vox_err err = { 0 };
	struct fake f;
	struct vox_display *d;

	fake_init(state, &f, bpp, 37, 11, yoff);
	d = fake_display(&f);
	check_screen(&f, vox_display_cmem(d), vox_lut_builtin(0));   /* shown once, black */
	pattern(d);
	assert_int_equal(vox_display_present(d, &err), 0);
	check_screen(&f, vox_display_cmem(d), vox_lut_builtin(0));
	for (unsigned n = 1; n < 4; n++) {
		assert_int_equal(vox_display_select_lut(d, n, &err), 0);
		check_screen(&f, vox_display_cmem(d), vox_lut_builtin(n));
	}
	assert_int_equal(vox_display_close(d, &err), 0);
	fake_free(&f);
}

/*
 * The direct-colour layer on each depth: its rectangle holds its RGB packed
 * as the table's entries are (each channel scaled to its length), the rest
 * the table's; a table switch keeps it; ended, the table shows there again.
 */
static void test_fbdev_colour_layer_packs_its_rgb_at_every_depth(void **state)
{
	static const unsigned depths[] = { 16, 24, 32 };

	for (size_t k = 0; k < sizeof(depths) / sizeof(depths[0]); k++) {
		struct vox_rect r = { 4, 2, 10, 6 };
		struct vox_err err = { 0 };
		uint8_t rgb[10 * 6 * 3];
		struct fake f;
		struct vox_display *d;

		fake_init(state, &f, depths[k], 37, 11, 1);
		d = fake_display(&f);
		pattern(d);
		for (size_t i = 0; i < sizeof(rgb); i++)
			rgb[i] = (uint8_t)(i * 29 + 11);
		assert_int_equal(vox_display_put_rgb(d, r, 0, 6, rgb, &err), 0);
		for (unsigned n = 0; n < 4; n += 3) {
			if (n)
				assert_int_equal(vox_display_select_lut(d, n, &err), 0);
			else
				assert_int_equal(vox_display_present(d, &err), 0);
			for (unsigned y = 0; y < 11; y++)
				for (unsigned x = 0; x < 37; x++) {
					bool in = x >= 4 && x < 14 && y >= 2 && y < 8;
					const uint8_t *c = rgb + 3 * ((y - 2) * 10 + (x - 4));
					uint32_t want = in ?
						chan(c[0], f.var.red.length) << f.var.red.offset |
						chan(c[1], f.var.green.length) << f.var.green.offset |
						chan(c[2], f.var.blue.length) << f.var.blue.offset :
						expect_pixel(&f, vox_lut_builtin(n),
							     vox_display_cmem(d)[y * 37 + x]);

					assert_int_equal(read_pixel(&f, x, y), want);
				}
		}
		vox_display_drop_rgb(d);
		assert_int_equal(vox_display_present(d, &err), 0);
		check_screen(&f, vox_display_cmem(d), vox_lut_builtin(3));
		assert_int_equal(vox_display_close(d, &err), 0);
		fake_free(&f);
	}
}

static void test_fbdev_16bpp_565_shows_every_pixel_through_each_lut(void **state)
{
	run_depth(state, 16, 0);
}

static void test_fbdev_24bpp_shows_every_pixel_through_each_lut(void **state)
{
	run_depth(state, 24, 0);
}

static void test_fbdev_32bpp_shows_every_pixel_through_each_lut(void **state)
{
	run_depth(state, 32, 0);
}

static void test_fbdev_honours_the_y_offset_of_the_visible_area(void **state)
{
	run_depth(state, 32, 3);
}

static void test_fbdev_565_scales_known_values(void **state)
{
	struct vox_err err = { 0 };
	struct vox_lut l = { 0 };
	struct fake f;
	struct vox_display *d;
	uint8_t *m;

	fake_init(state, &f, 16, 4, 1, 0);
	d = fake_display(&f);
	l.r[1] = l.g[1] = l.b[1] = 255;          /* white: 0xffff */
	l.r[2] = l.g[2] = l.b[2] = 128;          /* 128 -> r 16, g 32, b 16: 0x8410 */
	l.r[3] = 255;                            /* pure red: 0xf800 */
	l.g[4] = 4;                              /* 4 * 63 / 255 = 0.99 -> 1: 0x0020 */
	m = vox_display_mem(d);
	for (int i = 0; i < 4; i++)
		m[i] = (uint8_t)(i + 1);
	vox_display_damage(d, 0, 0, 4, 1);
	assert_int_equal(vox_display_load_lut(d, 0, &l, &err), 0);
	assert_int_equal(read_pixel(&f, 0, 0), 0xffff);
	assert_int_equal(read_pixel(&f, 1, 0), 0x8410);
	assert_int_equal(read_pixel(&f, 2, 0), 0xf800);
	assert_int_equal(read_pixel(&f, 3, 0), 0x0020);
	vox_display_close(d, &err);
	fake_free(&f);
}

static void test_fbdev_dirty_rectangle_updates_only_that_rectangle(void **state)
{
	struct vox_err err = { 0 };
	struct fake f;
	struct vox_display *d;
	uint8_t *m;

	fake_init(state, &f, 32, 20, 10, 0);
	d = fake_display(&f);
	m = vox_display_mem(d);
	memset(m, 200, 20 * 10);                 /* changed everywhere, damaged in one place */
	vox_display_damage(d, 3, 4, 5, 2);
	assert_int_equal(vox_display_present(d, &err), 0);
	for (unsigned y = 0; y < 10; y++)
		for (unsigned x = 0; x < 20; x++) {
			bool in = x >= 3 && x < 8 && y >= 4 && y < 6;

			assert_int_equal(read_pixel(&f, x, y), in ? 0xc8c8c8u : 0u);
		}
	assert_int_equal(vox_display_damaged(d).w, 0);
	vox_display_close(d, &err);
	fake_free(&f);
}

static void expect_attach_einval(struct fake *f, const char *words)
{
	struct vox_err err = { 0 };

	assert_null(vox_fb_attach(f->mem, &f->var, &f->fix, &err));
	assert_int_equal(errno, EINVAL);
	assert_non_null(strstr(err.msg, words));
}

static void test_fbdev_attach_refuses_geometry_it_cannot_drive(void **state)
{
	struct fake f;

	fake_init(state, &f, 32, 8, 4, 0);
	f.var.bits_per_pixel = 8;
	expect_attach_einval(&f, "8 bits per pixel");
	f.var.bits_per_pixel = 32;
	f.fix.line_length = 8 * 4 - 1;
	expect_attach_einval(&f, "line length 31");
	f.fix.line_length = 8 * 4 + PAD;
	f.fix.smem_len = 100;
	expect_attach_einval(&f, "does not fit in 100 bytes");
	f.fix.smem_len = (8 * 4 + PAD) * 4;
	f.var.green = bf(8, 9);
	expect_attach_einval(&f, "green channel of 9 bits");
	f.var.green = bf(28, 8);
	expect_attach_einval(&f, "green channel of 8 bits at bit 28");
	f.var.green = bf(8, 8);
	f.fix.visual = FB_VISUAL_PSEUDOCOLOR;
	expect_attach_einval(&f, "true colour only");
	f.fix.visual = FB_VISUAL_TRUECOLOR;
	f.var.xres = 0;
	expect_attach_einval(&f, "visible size 0x4");
	fake_free(&f);
}

static void expect_open_fails(const char *path, int code, const char *words)
{
	struct vox_err err = { 0 };

	errno = 0;
	assert_null(vox_fb_open(path, &err));
	assert_int_equal(errno, code);
	assert_non_null(strstr(err.msg, path));
	assert_non_null(strstr(err.msg, words));
}

static void test_fbdev_open_refuses_a_regular_file_and_leaves_it_untouched(void **state)
{
	char path[PATH_LEN];
	uint8_t *back;
	size_t n;
	struct stat st;

	fx_path(state, "fb0", path);
	fx_write_file(path, "not a framebuffer", 17);
	expect_open_fails(path, ENOTTY, "a regular file");
	back = fx_read_file(path, &n);
	assert_int_equal(n, 17);
	assert_memory_equal(back, "not a framebuffer", 17);
	free(back);
	assert_int_equal(stat(path, &st), 0);
	assert_true(S_ISREG(st.st_mode));
}

static void test_fbdev_open_refuses_a_missing_path_without_creating_it(void **state)
{
	char path[PATH_LEN];

	fx_path(state, "fb-missing", path);
	expect_open_fails(path, ENOENT, "No such file");
	assert_int_equal(fx_count_files(state), 0);
}

static void test_fbdev_open_refuses_a_char_device_that_is_not_a_framebuffer(void **state)
{
	char path[PATH_LEN];
	struct stat st;

	fx_path(state, "null", path);
	assert_int_equal(mknod(path, S_IFCHR | 0600, makedev(1, 3)), 0);   /* as /dev/null */
	expect_open_fails(path, ENOTTY, "char device 1:3");
	assert_int_equal(stat(path, &st), 0);
	assert_true(S_ISCHR(st.st_mode));
	assert_int_equal(st.st_rdev, makedev(1, 3));
}

static void test_fbdev_open_refuses_a_directory(void **state)
{
	const struct fx *fx = *state;

	expect_open_fails(fx->dir, ENOTTY, "a directory");
}

/* A framebuffer node with no driver behind it (none exists here): the open fails, named. */
static void test_fbdev_open_of_a_framebuffer_node_without_a_device_fails_clearly(void **state)
{
	struct vox_err err = { 0 };
	char path[PATH_LEN];

	fx_path(state, "fb31", path);
	assert_int_equal(mknod(path, S_IFCHR | 0600, makedev(29, 31)), 0);
	errno = 0;
	assert_null(vox_fb_open(path, &err));
	assert_true(errno == ENXIO || errno == ENODEV || errno == ENOTTY);
	assert_non_null(strstr(err.msg, path));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_fbdev_colour_layer_packs_its_rgb_at_every_depth,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_fbdev_16bpp_565_shows_every_pixel_through_each_lut, fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_fbdev_24bpp_shows_every_pixel_through_each_lut, fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_fbdev_32bpp_shows_every_pixel_through_each_lut, fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_fbdev_honours_the_y_offset_of_the_visible_area, fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_fbdev_565_scales_known_values, fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_fbdev_dirty_rectangle_updates_only_that_rectangle, fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_fbdev_attach_refuses_geometry_it_cannot_drive, fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_fbdev_open_refuses_a_regular_file_and_leaves_it_untouched,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_fbdev_open_refuses_a_missing_path_without_creating_it,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_fbdev_open_refuses_a_char_device_that_is_not_a_framebuffer,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_fbdev_open_refuses_a_directory, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_fbdev_open_of_a_framebuffer_node_without_a_device_fails_clearly,
						fx_setup, fx_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
