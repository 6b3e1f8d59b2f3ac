/*
 * bench_grab - the grabber's costs (docs/grabber.md): frames per second
 * of the synthetic source (with noise: Box-Muller per pixel; without: a
 * copy of the scene), the cost of integration per frame beyond the
 * frame's own (the sum and the final division, measured on the noiseless
 * source, whose frame is a memcpy), and z-stage steps per second on the
 * test GPIO backend (the pulse width sets the real rate: 1 us here shows
 * the software's ceiling, 500 us the default).  Medians of 7 runs.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "benchkit.h"
#include "common/alloc.h"
#include "common/gpio.h"
#include "tfg/grab.h"
#include "tfg/stage.h"

#define RUNS 7

static double now_s(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec + ts.tv_nsec / 1e9;
}

/* Seconds a frame of @spec, over @n frames (median). */
static double frame_s(const char *spec, unsigned n, uint8_t *buf)
{
	struct vox_err err = { 0 };
	struct vox_grab *g = vox_grab_synth_open(spec + 6, &err);
	double t[RUNS];

	if (!g) {
		fprintf(stderr, "bench_grab: %s: %s\n", spec, err.msg);
		exit(1);
	}
	for (int r = 0; r < RUNS; r++) {
		double t0 = now_s();

		for (unsigned i = 0; i < n; i++)
			vox_grab_frame(g, buf, &err);
		t[r] = (now_s() - t0) / n;
	}
	vox_grab_free(g);
	return bench_median(t, RUNS);
}

/* Seconds a frame of vox_grab_integrate(@n) on @spec (median). */
static double integrate_s(const char *spec, unsigned n, uint8_t *buf)
{
	struct vox_err err = { 0 };
	struct vox_grab *g = vox_grab_synth_open(spec + 6, &err);
	double t[RUNS];

	for (int r = 0; r < RUNS; r++) {
		double t0 = now_s();

		vox_grab_integrate(g, n, buf, &err);
		t[r] = (now_s() - t0) / n;
	}
	vox_grab_free(g);
	return bench_median(t, RUNS);
}

static double steps_per_s(uint32_t pulse_us, int32_t steps)
{
	struct vox_gpio *gp = vox_gpio_test();
	struct vox_gpio_where ws = { .chip = "bench", .offset = 0 }, wd = { .chip = "bench", .offset = 1 };
	struct vox_gpio_line *step = vox_gpio_request(gp, &ws, "step", 0, NULL);
	struct vox_gpio_line *dir = vox_gpio_request(gp, &wd, "dir", 0, NULL);
	struct vox_stage *s = vox_stage_new(step, dir, pulse_us, 0);
	double t[RUNS];

	for (int r = 0; r < RUNS; r++) {
		double t0 = now_s();

		vox_stage_move(s, steps, NULL);
		vox_stage_home(s, NULL);
		t[r] = 2.0 * steps / (now_s() - t0);
		vox_gpio_free(gp);   /* a fresh log each run: the test backend's log is bounded */
		gp = vox_gpio_test();
		step = vox_gpio_request(gp, &ws, "step", 0, NULL);
		dir = vox_gpio_request(gp, &wd, "dir", 0, NULL);
		vox_stage_free(s);
		s = vox_stage_new(step, dir, pulse_us, 0);
	}
	vox_stage_free(s);
	vox_gpio_free(gp);
	return bench_median(t, RUNS);
}

int main(void)
{
	static uint8_t buf[640 * 480];
	static const char *const specs[] = { "synth:256x256,noise=8", "synth:256x256,noise=0",
					     "synth:640x480,noise=8", "synth:640x480,noise=0" };
	double f0, i16;

	printf("bench_grab: medians of %d runs\n", RUNS);
	for (size_t k = 0; k < sizeof(specs) / sizeof(specs[0]); k++) {
		double s = frame_s(specs[k], 50, buf);

		printf("  %-24s %8.3f ms/frame  %8.0f frames/s\n", specs[k], s * 1e3, 1 / s);
	}
	f0 = frame_s("synth:640x480,noise=0", 50, buf);
	i16 = integrate_s("synth:640x480,noise=0", 16, buf);
	printf("  integration 640x480, N=16: %.3f ms/frame, of which the frame %.3f ms: "
	       "%.3f ms/frame (%.2f ns/pixel) to add it\n", i16 * 1e3, f0 * 1e3, (i16 - f0) * 1e3,
	       (i16 - f0) * 1e9 / (640 * 480));
	printf("  stage, 1 us pulses:   %8.0f steps/s\n", steps_per_s(1, 400));
	printf("  stage, 500 us pulses: %8.0f steps/s (default)\n", steps_per_s(500, 100));
	return 0;
}
