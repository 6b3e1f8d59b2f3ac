/*
 * test_root_grab.c - the root's grab commands (firmware/root/root.c,
 * docs/root.md; vox_disp_grab in firmware/root/display.c) against a
 * voxtfg with a grabber: grab-volume from the file source gives a volume
 * whose slices are the source's slices, saved like any object; from the
 * synthetic one, fitted to a loaded object's slice size (centre crop);
 * grab-slice replaces one slice; grab N gives the image; the z-stage
 * stepped and homed (voxtfg --stats on the test GPIO backend); without a
 * camera (voxtfg --grab libcamera here) or a display, clear errors and
 * the root works on.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/png.h"
#include "link/portreport.h"
#include "root/root.h"
#include "support/cluster.h"
#include "support/fixture.h"
#include "support/program.h"
#include "support/tfg.h"

#define SW 40
#define SH 24
#define SLICES 5

static pid_t started;

static int teardown(void **state)
{
	if (started > 0) {
		kill(started, SIGKILL);
		waitpid(started, NULL, 0);
		started = 0;
	}
	return fx_teardown(state);
}

/*
 * Start `voxtfg --listen 127.0.0.1:0 --backend png:... --once [--grab @grab]`
 * (or, with @config, `--config @config --gpio test --stats`, stdout to
 * @out); its port.
 */
static uint16_t voxtfg_with(void **state, const char *grab, const char *config, const char *out)
{
	char screen[PATH_LEN], backend[PATH_LEN + 8];
	const char *args[16];
	int n = 0;

	fx_path(state, "screen.png", screen);
	snprintf(backend, sizeof(backend), "png:%s", screen);
	if (config) {
		args[n++] = "--config";
		args[n++] = config;
		args[n++] = "--gpio";
		args[n++] = "test";
		args[n++] = "--stats";
	} else {
		args[n++] = "--listen";
		args[n++] = "127.0.0.1:0";
	}
	args[n++] = "--backend";
	args[n++] = backend;
	args[n++] = "--once";
	if (grab) {
		args[n++] = "--grab";
		args[n++] = grab;
	}
	args[n] = NULL;
	return tfg_start(args, out, &started);
}

static uint16_t voxtfg(void **state, const char *grab)
{
	return voxtfg_with(state, grab, NULL, NULL);
}

static void run_ok(struct vox_root *r, const char *line)
{
	struct vox_err err = { 0 };

	if (vox_root_run(r, line, &err))
		fail_msg("%s: %s", line, err.msg);
}

static void run_fails(struct vox_root *r, const char *line, const char *words)
{
	struct vox_err err = { 0 };

	if (vox_root_run(r, line, &err) == 0)
		fail_msg("%s: succeeded", line);
	if (!strstr(err.msg, words))
		fail_msg("%s: \"%s\" does not say \"%s\"", line, err.msg, words);
}

/* SLICES distinct PNG slices in @dir: slice z is (x * 3 + y * 5 + z * 40) mod 256. */
static void write_slices(const char *dir, uint8_t *all)
{
	char path[PATH_LEN + 32];
	struct vox_err err = { 0 };

	for (uint32_t z = 0; z < SLICES; z++) {
		uint8_t *s = all + (size_t)z * SW * SH;

		for (uint32_t y = 0; y < SH; y++)
			for (uint32_t x = 0; x < SW; x++)
				s[y * SW + x] = (uint8_t)(x * 3 + y * 5 + z * 40);
		snprintf(path, sizeof(path), "%s/s%u.png", dir, z);
		assert_int_equal(vox_png_write_grey(path, s, SW, SH, &err), 0);
	}
}

static void connect_root(struct vox_root *r, uint16_t port)
{
	char line[64];

	snprintf(line, sizeof(line), "display tcp:127.0.0.1:%u", port);
	run_ok(r, line);
}

static uint8_t *read_raw(const char *path, size_t want)
{
	size_t n;
	uint8_t *b = fx_read_file(path, &n);

	assert_non_null(b);
	assert_int_equal(n, want);
	return b;
}

static void test_grab_volume_slices_equal_the_source_slices(void **state)
{
	char dir[PATH_LEN], grab[PATH_LEN + 8], out[PATH_LEN], line[PATH_LEN + 32];
	static uint8_t want[SLICES * SW * SH];
	struct vox_root *r = vox_root_new();
	const struct vox_root_settings *s;
	uint8_t *got;

	fx_path(state, "src", dir);
	assert_int_equal(mkdir(dir, 0700), 0);
	write_slices(dir, want);
	snprintf(grab, sizeof(grab), "files:%s", dir);
	connect_root(r, voxtfg(state, grab));
	run_ok(r, "grab-volume 5 1");
	s = vox_root_settings(r);
	assert_int_equal(s->dx, SW);
	assert_int_equal(s->dy, SH);
	assert_int_equal(s->dz, SLICES);
	assert_string_equal(s->object, "grab:5");
	fx_path(state, "out.raw", out);
	snprintf(line, sizeof(line), "save-object raw:%s", out);
	run_ok(r, line);
	got = read_raw(out, sizeof(want));
	for (uint32_t z = 0; z < SLICES; z++)
		if (memcmp(got + (size_t)z * SW * SH, want + (size_t)z * SW * SH, SW * SH))
			fail_msg("slice %u differs from the source's slice %u", z, z);
	vox_free(got);
	/* grab-slice 2: the source goes on with its slice 0 (it cycles), so slice 2 becomes that */
	run_ok(r, "grab-slice 2 1");
	run_ok(r, line);
	got = read_raw(out, sizeof(want));
	assert_memory_equal(got + 2 * SW * SH, want, SW * SH);
	assert_memory_equal(got + 3 * SW * SH, want + 3 * SW * SH, SW * SH);
	vox_free(got);
	run_fails(r, "grab-slice 5 1", "slice");
	run_fails(r, "grab-volume 2 0", "frames");
	run_ok(r, "quit");
	vox_root_free(r);
}

/* A loaded object's slice size wins: the synthetic 64x48 scene centre-cropped to 32x32. */
static void test_grab_volume_fits_the_loaded_object(void **state)
{
	struct vox_root *r = vox_root_new();
	char out[PATH_LEN], zero[PATH_LEN], line[2 * PATH_LEN + 32];
	static uint8_t zeros[32 * 32 * 4];
	uint8_t scene[64 * 48], *got;
	const uint8_t *img;
	uint32_t w, h;

	connect_root(r, voxtfg(state, "synth:64x48,noise=0"));
	run_ok(r, "grab 3");
	img = vox_root_image(r, &w, &h);
	assert_non_null(img);
	assert_int_equal(w, 64);
	assert_int_equal(h, 48);
	memcpy(scene, img, sizeof(scene));
	fx_path(state, "zero.raw", zero);
	fx_write_file(zero, zeros, sizeof(zeros));
	snprintf(line, sizeof(line), "load raw:32x32x4:%s", zero);
	run_ok(r, line);
	run_ok(r, "grab-volume 3 2");
	fx_path(state, "fit.raw", out);
	snprintf(line, sizeof(line), "save-object raw:%s", out);
	run_ok(r, line);
	got = read_raw(out, 3 * 32 * 32);
	for (uint32_t z = 0; z < 3; z++)
		for (uint32_t y = 0; y < 32; y++)
			for (uint32_t x = 0; x < 32; x++)
				if (got[(z * 32 + y) * 32 + x] != scene[(y + 8) * 64 + x + 16])
					fail_msg("voxel (%u,%u,%u): %u, the scene's centre %u", x, y, z,
						 got[(z * 32 + y) * 32 + x], scene[(y + 8) * 64 + x + 16]);
	vox_free(got);
	run_ok(r, "quit");
	vox_root_free(r);
}

static void test_grab_without_a_grabber_or_display_says_so(void **state)
{
	struct vox_root *r = vox_root_new();

	run_fails(r, "grab 1", "no display attached");
	/* voxtfg --grab libcamera where no camera is: it says so, and serves without a grabber */
	connect_root(r, voxtfg(state, "libcamera"));
	run_fails(r, "grab 4", "no grab backend");
	run_fails(r, "grab-volume 3 1", "no grab backend");
	assert_string_equal(vox_root_settings(r)->object, "");
	run_ok(r, "load phantom:head; render mip 0,0,0");   /* the root works on */
	run_ok(r, "quit");
	vox_root_free(r);
}

/* A port nobody listens on now (the cluster file must name the display's). */
static uint16_t free_port(void)
{
	struct sockaddr_in a = { .sin_family = AF_INET, .sin_addr.s_addr = htonl(INADDR_LOOPBACK) };
	socklen_t len = sizeof(a);
	int fd = socket(AF_INET, SOCK_STREAM, 0);

	assert_true(fd >= 0);
	assert_int_equal(bind(fd, (struct sockaddr *)&a, sizeof(a)), 0);
	assert_int_equal(getsockname(fd, (struct sockaddr *)&a, &len), 0);
	close(fd);
	return ntohs(a.sin_port);
}

/*
 * A 16-slice grab-volume on a display with a z-stage (the cluster file's
 * gpio lines on the test backend): voxtfg's own counters after the
 * session - 15 moves of 2 steps and home (30 steps), 2 toggles a step,
 * the direction up once and down once, the busy LED on and off a slice.
 */
static void test_grab_volume_steps_the_stage_and_homes_it(void **state)
{
	char cfg[PATH_LEN], out[PATH_LEN], text[1024];
	struct vox_root *r = vox_root_new();
	uint16_t port = free_port();
	size_t n;
	uint8_t *got;
	int st;

	fx_path(state, "cluster.conf", cfg);
	fx_path(state, "voxtfg.out", out);
	snprintf(text, sizeof(text), "board 0 cores 1 link tcp 127.0.0.1:0\n"
		 "display link tcp 127.0.0.1:%u\ninsecure\n"
		 "gpio busy gpiochip0 0\ngpio step gpiochip0 2\ngpio dir gpiochip0 3 active-low\n"
		 "stage pulse 1 settle 0\n", port);
	fx_write_file(cfg, text, strlen(text));
	voxtfg_with(state, "synth:16x8,noise=0", cfg, out);
	connect_root(r, port);
	run_ok(r, "grab-volume 16 1 2");
	assert_int_equal(vox_root_settings(r)->dz, 16);
	run_ok(r, "quit");
	vox_root_free(r);
	assert_int_equal(waitpid(started, &st, 0), started);
	started = 0;
	assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
	got = fx_read_file(out, &n);
	assert_non_null(got);
	snprintf(text, sizeof(text), "%.*s", (int)n, (const char *)got);
	vox_free(got);
	if (!strstr(text, "snapshots 16 ") || !strstr(text, "moves 16 ") ||
	    !strstr(text, "steps 60\n") || !strstr(text, "gpio step: 120 toggles") ||
	    !strstr(text, "gpio dir: 2 toggles") || !strstr(text, "gpio busy: 32 toggles"))
		fail_msg("voxtfg --stats said:\n%s", text);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_grab_volume_slices_equal_the_source_slices,
						fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_grab_volume_fits_the_loaded_object, fx_setup,
						teardown),
		cmocka_unit_test_setup_teardown(test_grab_volume_steps_the_stage_and_homes_it,
						fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_grab_without_a_grabber_or_display_says_so,
						fx_setup, teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
