/*
 * bench_display - how long a LUT switch takes: vox_display_select_lut re-maps
 * the whole 1280x800 screen into a framebuffer (printed, never asserted).
 *
 * The framebuffer is plain memory with the geometry a device gives
 * (vox_fb_attach): 16 bpp RGB565, 24 bpp BGR888, 32 bpp XRGB8888, each line
 * exactly a visible row (virtio-gpu's 5120 bytes at 32 bpp).  The screen holds
 * a pattern using all 256 indices; the switch alternates between LUT 2 and
 * LUT 3 REPS times after WARM untimed ones; the median ms per switch is
 * printed per depth with the target (<= 2 ms at 32 bpp, issue 11).
 * Then the png backend's flush (the whole screen through LUT 2 encoded and
 * written to a temporary file, removed afterwards), median of PNG_REPS.
 */
#include <linux/fb.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "benchkit.h"
#include "tfg/backend.h"
#include "tfg/display.h"

#define W 1280u
#define H 800u
#define REPS 41
#define WARM 3
#define PNG_REPS 5

static void geometry(unsigned bpp, struct fb_var_screeninfo *var, struct fb_fix_screeninfo *fix)
{
	memset(var, 0, sizeof(*var));
	memset(fix, 0, sizeof(*fix));
	var->xres = W;
	var->yres = H;
	var->bits_per_pixel = bpp;
	if (bpp == 16) {
		var->red = (struct fb_bitfield){ .offset = 11, .length = 5 };
		var->green = (struct fb_bitfield){ .offset = 5, .length = 6 };
		var->blue = (struct fb_bitfield){ .offset = 0, .length = 5 };
	} else {
		var->red = (struct fb_bitfield){ .offset = 16, .length = 8 };
		var->green = (struct fb_bitfield){ .offset = 8, .length = 8 };
		var->blue = (struct fb_bitfield){ .offset = 0, .length = 8 };
	}
	fix->type = FB_TYPE_PACKED_PIXELS;
	fix->visual = FB_VISUAL_TRUECOLOR;
	fix->line_length = W * bpp / 8;
	fix->smem_len = fix->line_length * H;
}

/* Median ms of one LUT switch at @bpp, or a negative value on error. */
static double bench_depth(unsigned bpp)
{
	struct fb_var_screeninfo var;
	struct fb_fix_screeninfo fix;
	struct vox_err err = { 0 };
	struct vox_display *d;
	double t[REPS], med;
	uint8_t *fb, *m;

	geometry(bpp, &var, &fix);
	fb = malloc(fix.smem_len);
	if (!fb)
		return -1;
	d = vox_display_new(vox_fb_attach(fb, &var, &fix, &err), &err);
	if (!d) {
		fprintf(stderr, "bench_display: %s\n", err.msg);
		free(fb);
		return -1;
	}
	m = vox_display_mem(d);
	for (uint32_t i = 0; i < W * H; i++)
		m[i] = (uint8_t)((i % W) ^ (i / W));
	vox_display_damage(d, 0, 0, W, H);
	for (int i = -WARM; i < REPS; i++) {
		double t0 = bench_now_ms();

		vox_display_select_lut(d, 2 + (unsigned)(i & 1), &err);
		if (i >= 0)
			t[i] = bench_now_ms() - t0;
	}
	qsort(t, REPS, sizeof(t[0]), bench_cmp_double);
	med = t[REPS / 2];
	vox_display_close(d, &err);
	free(fb);
	return med;
}

/* Median ms of a png flush of the 1280x800 screen (test pattern, LUT 2), or negative on error. */
static double bench_png(void)
{
	char path[] = "/tmp/bench_display.XXXXXX";
	char spec[64];
	struct vox_err err = { 0 };
	struct vox_display *d;
	double t[PNG_REPS];
	int fd = mkstemp(path);
	uint8_t *m;

	if (fd < 0)
		return -1;
	close(fd);
	snprintf(spec, sizeof(spec), "png:%s,%ux%u", path, W, H);
	d = vox_display_open(spec, &err);
	if (!d || vox_display_select_lut(d, 2, &err))
		goto err_out;
	m = vox_display_mem(d);
	for (uint32_t i = 0; i < W * H; i++)
		m[i] = (uint8_t)((i % W) / 5 + (i / W) / 64);
	for (int i = 0; i < PNG_REPS; i++) {
		double t0 = bench_now_ms();

		if (vox_display_flush(d, &err))
			goto err_out;
		t[i] = bench_now_ms() - t0;
	}
	vox_display_close(d, &err);
	unlink(path);
	qsort(t, PNG_REPS, sizeof(t[0]), bench_cmp_double);
	return t[PNG_REPS / 2];

err_out:
	fprintf(stderr, "bench_display: %s\n", err.msg);
	vox_display_close(d, &err);
	unlink(path);
	return -1;
}

int main(void)
{
	double png;
	static const unsigned depths[] = { 16, 24, 32 };

	printf("bench_display: LUT switch, whole %ux%u screen re-mapped (median of %d)\n", W, H, REPS);
	for (unsigned k = 0; k < 3; k++) {
		double ms = bench_depth(depths[k]);

		if (ms < 0)
			return 1;
		printf("  %2u bpp  %7.3f ms  %6.2f ns/pixel%s\n", depths[k], ms, ms * 1e6 / (W * H),
		       depths[k] == 32 ? "  (target <= 2 ms)" : "");
	}
	png = bench_png();
	if (png < 0)
		return 1;
	printf("  png flush (RGB through LUT 2)  %7.1f ms (median of %d)\n", png, PNG_REPS);
	return 0;
}
