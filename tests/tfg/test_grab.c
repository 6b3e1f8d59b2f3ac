/*
 * test_grab.c - the grabber (firmware/tfg/grab*.c) and the display's grab
 * messages (server.c): frame integration on the synthetic source (noise
 * variance 1/N, the mean against a direct computation), the file source's
 * order, bad specs, a machine without a camera, and tfg.snapshot.grab /
 * tfg.continuous.grab / tfg.stop.grab served over an in-board pair.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "common/png.h"
#include "link/link.h"
#include "link/pair.h"
#include "tfg/display.h"
#include "tfg/grab.h"
#include "tfg/server.h"
#include "support/fixture.h"

#define GW 96
#define GH 64
#define PX ((size_t)GW * GH)

static struct vox_grab *open_ok(const char *spec)
{
	struct vox_err err = { 0 };
	struct vox_grab *g = vox_grab_open(spec, &err);

	if (!g)
		fail_msg("%s: %s", spec, err.msg);
	return g;
}

/* Variance of @a - @b over the frame. */
static double variance(const uint8_t *a, const uint8_t *b)
{
	double s = 0, s2 = 0;

	for (size_t i = 0; i < PX; i++) {
		double d = (double)a[i] - b[i];

		s += d;
		s2 += d * d;
	}
	return s2 / PX - (s / PX) * (s / PX);
}

/*
 * Noise of standard deviation 8: a mean of N frames has variance 64 / N
 * plus the 1/12 of its rounding; measured over 6144 pixels it must come
 * within 10% of that (the estimate's own spread is ~2%).
 */
static void test_grab_integration_noise_variance_falls_as_one_over_n(void **state)
{
	struct vox_grab *clean = open_ok("synth:96x64,noise=0");
	struct vox_grab *noisy = open_ok("synth:96x64,noise=8,seed=7");
	uint8_t scene[PX], mean[PX];
	static const unsigned ns[] = { 1, 4, 16, 64 };
	struct vox_err err = { 0 };

	(void)state;
	assert_int_equal(vox_grab_frame(clean, scene, &err), 0);
	for (size_t k = 0; k < sizeof(ns) / sizeof(ns[0]); k++) {
		double want = 64.0 / ns[k] + 1.0 / 12, got;

		assert_int_equal(vox_grab_integrate(noisy, ns[k], mean, &err), 0);
		got = variance(mean, scene);
		if (got < 0.9 * want || got > 1.1 * want)
			fail_msg("N=%u: variance %.3f, want %.3f within 10%%", ns[k], got, want);
	}
	assert_int_equal(vox_grab_frames(noisy), 1 + 4 + 16 + 64);
	vox_grab_free(clean);
	vox_grab_free(noisy);
}

/* The integrated slice against the same frames summed and rounded here. */
static void test_grab_integration_equals_the_direct_mean(void **state)
{
	struct vox_grab *a = open_ok("synth:96x64,noise=20,seed=3");
	struct vox_grab *b = open_ok("synth:96x64,noise=20,seed=3");
	uint8_t mean[PX], frame[PX];
	static uint32_t sum[PX];
	struct vox_err err = { 0 };
	const unsigned n = 7;

	(void)state;
	memset(sum, 0, sizeof(sum));
	for (unsigned f = 0; f < n; f++) {
		assert_int_equal(vox_grab_frame(b, frame, &err), 0);
		for (size_t i = 0; i < PX; i++)
			sum[i] += frame[i];
	}
	assert_int_equal(vox_grab_integrate(a, n, mean, &err), 0);
	for (size_t i = 0; i < PX; i++)
		if (mean[i] != (uint8_t)((sum[i] + n / 2) / n))
			fail_msg("pixel %zu: %u, the direct mean %u", i, mean[i], (sum[i] + n / 2) / n);
	assert_int_equal(vox_grab_integrate(a, 0, mean, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "frames to integrate"));
	assert_int_equal(vox_grab_integrate(a, VOX_GRAB_FRAMES_MAX + 1, mean, &err), -EINVAL);
	vox_grab_free(a);
	vox_grab_free(b);
}

/* Frames of one seed repeat; another seed differs; noise 0 is the scene every time. */
static void test_grab_synth_is_seeded_and_deterministic(void **state)
{
	struct vox_grab *a = open_ok("synth:96x64,seed=5"), *b = open_ok("synth:96x64,seed=5");
	struct vox_grab *c = open_ok("synth:96x64,seed=6");
	uint8_t fa[PX], fb[PX], fc[PX];
	struct vox_err err = { 0 };

	(void)state;
	assert_int_equal(vox_grab_width(a), GW);
	assert_int_equal(vox_grab_height(a), GH);
	assert_string_equal(vox_grab_name(a), "synth");
	assert_int_equal(vox_grab_frame(a, fa, &err), 0);
	assert_int_equal(vox_grab_frame(b, fb, &err), 0);
	assert_int_equal(vox_grab_frame(c, fc, &err), 0);
	assert_memory_equal(fa, fb, PX);
	assert_memory_not_equal(fa, fc, PX);
	vox_grab_free(a);
	vox_grab_free(b);
	vox_grab_free(c);
}

static void test_grab_files_gives_the_slices_in_natural_order(void **state)
{
	char dir[PATH_LEN], path[PATH_LEN + 32], spec[PATH_LEN + 8];
	static const unsigned order[] = { 2, 10, 1 };   /* written out of order */
	uint8_t pix[6 * 4], got[6 * 4];
	struct vox_err err = { 0 };
	struct vox_grab *g;

	fx_path(state, "", dir);
	for (size_t k = 0; k < 3; k++) {
		memset(pix, (int)(order[k] * 10), sizeof(pix));
		snprintf(path, sizeof(path), "%s/slice%u.png", dir, order[k]);
		assert_int_equal(vox_png_write_grey(path, pix, 6, 4, &err), 0);
	}
	snprintf(spec, sizeof(spec), "files:%s", dir);
	g = open_ok(spec);
	assert_int_equal(vox_grab_width(g), 6);
	assert_int_equal(vox_grab_height(g), 4);
	for (unsigned round = 0; round < 2; round++) {
		static const unsigned want[] = { 10, 20, 100 };

		for (size_t k = 0; k < 3; k++) {
			assert_int_equal(vox_grab_frame(g, got, &err), 0);
			assert_int_equal(got[0], want[k]);
			assert_int_equal(got[23], want[k]);
		}
	}
	vox_grab_free(g);
}

static void bad_spec(const char *spec, int code, const char *words)
{
	struct vox_err err = { 0 };
	struct vox_grab *g = vox_grab_open(spec, &err);

	if (g)
		fail_msg("%s: opened", spec);
	assert_int_equal(err.code, code);
	assert_int_equal(errno, -code);
	if (!strstr(err.msg, words))
		fail_msg("%s: \"%s\" does not say \"%s\"", spec, err.msg, words);
}

static void test_grab_bad_specs_are_named(void **state)
{
	char spec[PATH_LEN + 16];

	bad_spec("webcam", -EINVAL, "grab source 'webcam'");
	bad_spec("synth:0x4", -EINVAL, "synth width");
	bad_spec("synth:8x8,noise=99", -EINVAL, "synth noise");
	bad_spec("synth:8x8,bright", -EINVAL, "'bright'");
	bad_spec("files:", -EINVAL, "give the folder");
	fx_path(state, "nothing-here", spec);
	memmove(spec + 6, spec, strlen(spec) + 1);
	memcpy(spec, "files:", 6);
	bad_spec(spec, -ENOENT, "nothing-here");
}

/* make test runs where no camera exists: the backend starts, finds none, says so. */
static void test_grab_libcamera_without_a_camera_says_no_camera(void **state)
{
	struct vox_err err = { 0 };
	struct vox_grab *g = vox_grab_open("libcamera", &err);

	(void)state;
	if (g)
		fail_msg("a camera is attached (%ux%u): this test wants a machine without one",
			 vox_grab_width(g), vox_grab_height(g));
	assert_int_equal(err.code, -ENODEV);
	assert_non_null(strstr(err.msg, "no camera"));
	bad_spec("libcamera:cam0,640", -EINVAL, "not WxH");
}

/* The display's grab messages over a pair. */
struct rig {
	struct vox_display *d;
	struct vox_grab *g;
	struct vox_link *root, *far;
	pthread_t thread;
	int rc;
	struct vox_tfg_stats st;
	struct vox_err err;
};

static void *serve_main(void *arg)
{
	struct rig *r = arg;
	struct vox_tfg_grabber gr = { .grab = r->g };

	r->rc = vox_tfg_serve_grab(r->d, &gr, r->far, NULL, &r->st, &r->err);
	return NULL;
}

static void rig_start(void **state, struct rig *r, const char *grab)
{
	struct vox_link_opts ro = { .node = VOX_NODE_ROOT, .timeout_ms = 5000 };
	struct vox_link_opts fo = { .node = VOX_NODE_DISPLAY, .timeout_ms = 5000 };
	char path[PATH_LEN], spec[PATH_LEN + 16];
	struct vox_link *ends[2];
	struct vox_msg_hello peer;
	struct vox_err err = { 0 };

	memset(r, 0, sizeof(*r));
	fx_path(state, "screen.png", path);
	snprintf(spec, sizeof(spec), "png:%s", path);
	r->d = vox_display_open(spec, &err);
	if (!r->d)
		fail_msg("%s: %s", spec, err.msg);
	r->g = grab ? open_ok(grab) : NULL;
	assert_int_equal(vox_pair_new(&ro, &fo, ends), 0);
	r->root = ends[0];
	r->far = ends[1];
	assert_int_equal(pthread_create(&r->thread, NULL, serve_main, r), 0);
	if (vox_link_hello(r->root, VOX_ROLE_ROOT, 5000, &peer, &err))
		fail_msg("hello: %s", err.msg);
}

static void send_req(struct rig *r, uint16_t type, uint32_t request, uint32_t arg)
{
	struct vox_msg m = { .type = type };

	m.u.request.request = request;
	m.u.request.arg = arg;
	assert_int_equal(vox_link_send_msg(r->root, VOX_NODE_DISPLAY, &m, 5000), 0);
}

static void expect(struct rig *r, uint16_t type, struct vox_msg *m)
{
	struct vox_link_msg raw;
	int rc = vox_link_recv_msg(r->root, &raw, m, 5000);

	if (rc)
		fail_msg("waiting for %s: %s", vox_msg_name(type), strerror(-rc));
	if (m->type != type)
		fail_msg("expected %s, got %s: %.*s", vox_msg_name(type), vox_msg_name(m->type),
			 m->type == VOX_MSG_MESSAGE ? (int)m->u.text.len : 0,
			 m->type == VOX_MSG_MESSAGE ? m->u.text.text : "");
}

static void expect_text(struct rig *r, const char *words)
{
	struct vox_msg m;
	char text[VOX_TEXT_MAX + 1];

	expect(r, VOX_MSG_MESSAGE, &m);
	snprintf(text, sizeof(text), "%.*s", (int)m.u.text.len, m.u.text.text);
	if (!strstr(text, words))
		fail_msg("message \"%s\" does not say \"%s\"", text, words);
}

static void rig_stop(struct rig *r)
{
	struct vox_msg back;

	send_req(r, VOX_MSG_QUIT, 5, 0);
	expect(r, VOX_MSG_QUIT, &back);
	pthread_join(r->thread, NULL);
	if (r->rc)
		fail_msg("serve: %s", r->err.msg);
	vox_link_free(r->root);
	vox_link_free(r->far);
	vox_grab_free(r->g);
	assert_int_equal(vox_display_close(r->d, NULL), 0);
}

/* snapshot.grab 5, then send.slice: the slice is the 5-frame mean of a twin source. */
static void test_server_snapshot_grab_is_sent_back_as_the_integrated_slice(void **state)
{
	struct vox_grab *twin = open_ok("synth:96x64,noise=10,seed=9");
	uint8_t want[PX];
	struct vox_err err = { 0 };
	struct vox_msg m;
	struct rig r;

	rig_start(state, &r, "synth:96x64,noise=10,seed=9");
	assert_int_equal(vox_grab_integrate(twin, 5, want, &err), 0);
	send_req(&r, VOX_MSG_TFG_SNAPSHOT_GRAB, 1, 5);
	send_req(&r, VOX_MSG_TFG_SEND_SLICE, 2, 0);
	expect(&r, VOX_MSG_DATA_SLICE, &m);
	assert_int_equal(m.u.slice.request, 2);
	assert_int_equal(m.u.slice.dx, GW);
	assert_int_equal(m.u.slice.dy, GH);
	assert_memory_equal(m.u.slice.data, want, PX);
	/* a failing grab is answered and the loop serves on */
	send_req(&r, VOX_MSG_TFG_SNAPSHOT_GRAB, 3, 0);
	expect_text(&r, "frames to integrate");
	send_req(&r, VOX_MSG_TFG_SEND_SLICE, 4, 0);
	expect(&r, VOX_MSG_DATA_SLICE, &m);
	assert_memory_equal(m.u.slice.data, want, PX);
	rig_stop(&r);
	assert_int_equal(r.st.snapshots, 1);
	vox_grab_free(twin);
}

/* continuous.grab shows frames until stop.grab; then the screen holds the last one. */
static void test_server_continuous_grab_runs_until_stop(void **state)
{
	struct vox_grab *twin = open_ok("synth:96x64,noise=0");
	uint8_t scene[PX];
	struct vox_err err = { 0 };
	struct vox_msg m;
	struct rig r;

	rig_start(state, &r, "synth:96x64,noise=0");
	assert_int_equal(vox_grab_frame(twin, scene, &err), 0);
	send_req(&r, VOX_MSG_TFG_CONTINUOUS_GRAB, 1, 0);
	for (int i = 0; i < 500 && vox_grab_frames(r.g) < 3; i++)
		nanosleep(&(struct timespec){ 0, 10 * 1000 * 1000 }, NULL);
	send_req(&r, VOX_MSG_TFG_STOP_GRAB, 2, 0);
	send_req(&r, VOX_MSG_TFG_SEND_SLICE, 3, 0);
	expect(&r, VOX_MSG_DATA_SLICE, &m);
	assert_memory_equal(m.u.slice.data, scene, PX);
	/* a message other than stop ends it too, and is served */
	send_req(&r, VOX_MSG_TFG_CONTINUOUS_GRAB, 4, 0);
	send_req(&r, VOX_MSG_TFG_SEND_SLICE, 5, 0);
	expect(&r, VOX_MSG_DATA_SLICE, &m);
	assert_int_equal(m.u.slice.request, 5);
	rig_stop(&r);
	assert_true(r.st.live >= 3);
	vox_grab_free(twin);
}

/* Without a grabber: every grab message answered, the display serves on. */
static void test_server_without_a_grabber_says_so_and_serves_on(void **state)
{
	struct vox_msg m;
	struct rig r;

	rig_start(state, &r, NULL);
	send_req(&r, VOX_MSG_TFG_SNAPSHOT_GRAB, 1, 4);
	expect_text(&r, "no grab backend");
	send_req(&r, VOX_MSG_TFG_CONTINUOUS_GRAB, 2, 0);
	expect_text(&r, "no grab backend");
	send_req(&r, VOX_MSG_TFG_SEND_SLICE, 3, 0);
	expect_text(&r, "tfg.send.slice");   /* nothing placed yet: the server still answers */
	(void)m;
	rig_stop(&r);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_grab_integration_noise_variance_falls_as_one_over_n),
		cmocka_unit_test(test_grab_integration_equals_the_direct_mean),
		cmocka_unit_test(test_grab_synth_is_seeded_and_deterministic),
		cmocka_unit_test_setup_teardown(test_grab_files_gives_the_slices_in_natural_order,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_grab_bad_specs_are_named, fx_setup, fx_teardown),
		cmocka_unit_test(test_grab_libcamera_without_a_camera_says_no_camera),
		cmocka_unit_test_setup_teardown(
			test_server_snapshot_grab_is_sent_back_as_the_integrated_slice, fx_setup,
			fx_teardown),
		cmocka_unit_test_setup_teardown(test_server_continuous_grab_runs_until_stop, fx_setup,
						fx_teardown),
		cmocka_unit_test_setup_teardown(test_server_without_a_grabber_says_so_and_serves_on,
						fx_setup, fx_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
