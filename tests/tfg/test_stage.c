/*
 * test_stage.c - the grabber's GPIO (firmware/common/gpio*.c,
 * debounce.c, firmware/tfg/stage.c and their use in server.c) through
 * the test backend: the pulses and their order for a 16-slice
 * acquisition as the root drives it, the stage home after an aborted
 * session, the busy line around each grab, button presses debounced on
 * their timestamps, and line requests that cannot be had.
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
#include "common/debounce.h"
#include "common/gpio.h"
#include "link/link.h"
#include "link/pair.h"
#include "tfg/display.h"
#include "tfg/grab.h"
#include "tfg/server.h"
#include "tfg/stage.h"
#include "support/fixture.h"

enum { BUSY = 0, BUTTON = 1, STEP = 2, DIR = 3 };
#define MS 1000000ull

struct rig {
	struct vox_display *d;
	struct vox_gpio *gpio;
	struct vox_gpio_line *busy, *button, *step, *dir;
	struct vox_stage *stage;
	struct vox_tfg_grabber gr;
	struct vox_link *root, *far;
	pthread_t thread;
	int rc;
	struct vox_tfg_stats st;
	struct vox_err err;
};

static struct vox_gpio_line *line(struct rig *r, uint32_t offset, const char *name, int value)
{
	struct vox_gpio_where w = { .chip = "gpiochip0", .offset = offset };
	struct vox_err err = { 0 };
	struct vox_gpio_line *l = vox_gpio_request(r->gpio, &w, name, value, &err);

	if (!l)
		fail_msg("%s: %s", name, err.msg);
	return l;
}

static void *serve_main(void *arg)
{
	struct rig *r = arg;

	r->rc = vox_tfg_serve_grab(r->d, &r->gr, r->far, NULL, &r->st, &r->err);
	return NULL;
}

/* The display on a test gpio: busy, button, a stage of 1 us pulses and no settling. */
static void rig_open(void **state, struct rig *r)
{
	char path[PATH_LEN], spec[PATH_LEN + 8];
	struct vox_err err = { 0 };

	memset(r, 0, sizeof(*r));
	fx_path(state, "screen.png", path);
	snprintf(spec, sizeof(spec), "png:%s", path);
	r->d = vox_display_open(spec, &err);
	assert_non_null(r->d);
	r->gpio = vox_gpio_test();
	assert_non_null(r->gpio);
	r->busy = line(r, BUSY, "voxproc-busy", 0);
	r->button = line(r, BUTTON, "voxproc-button", -1);
	r->step = line(r, STEP, "voxproc-step", 0);
	r->dir = line(r, DIR, "voxproc-dir", 0);
	r->stage = vox_stage_new(r->step, r->dir, 1, 0);
	assert_non_null(r->stage);
	r->gr = (struct vox_tfg_grabber){ .grab = vox_grab_open("synth:32x16,noise=0", &err),
					  .stage = r->stage, .busy = r->busy,
					  .button = r->button, .button_frames = 2 };
	assert_non_null(r->gr.grab);
}

static void rig_start(struct rig *r)
{
	struct vox_link_opts ro = { .node = VOX_NODE_ROOT, .timeout_ms = 5000 };
	struct vox_link_opts fo = { .node = VOX_NODE_DISPLAY, .timeout_ms = 5000 };
	struct vox_link *ends[2];
	struct vox_msg_hello peer;
	struct vox_err err = { 0 };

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

	m.u.request = (struct vox_msg_request){ request, arg };
	assert_int_equal(vox_link_send_msg(r->root, VOX_NODE_DISPLAY, &m, 5000), 0);
}

/* tfg.send.slice and its answer: everything sent before has been carried out. */
static void sync_slice(struct rig *r, uint32_t request)
{
	struct vox_link_msg raw;
	struct vox_msg m;

	send_req(r, VOX_MSG_TFG_SEND_SLICE, request, 0);
	assert_int_equal(vox_link_recv_msg(r->root, &raw, &m, 5000), 0);
	if (m.type != VOX_MSG_DATA_SLICE)
		fail_msg("expected data.slice, got %s", vox_msg_name(m.type));
}

static void rig_close(struct rig *r)
{
	vox_link_free(r->far);
	vox_stage_free(r->stage);
	vox_grab_free(r->gr.grab);
	vox_gpio_free(r->gpio);
	assert_int_equal(vox_display_close(r->d, NULL), 0);
}

static void quit(struct rig *r)
{
	struct vox_link_msg raw;
	struct vox_msg m;

	send_req(r, VOX_MSG_QUIT, 9, 0);
	assert_int_equal(vox_link_recv_msg(r->root, &raw, &m, 5000), 0);
	assert_int_equal(m.type, VOX_MSG_QUIT);
	pthread_join(r->thread, NULL);
	if (r->rc)
		fail_msg("serve: %s", r->err.msg);
	vox_link_free(r->root);
}

/* Append @text @n times to @buf. */
static void repeat(char *buf, size_t len, const char *text, unsigned n)
{
	for (unsigned i = 0; i < n; i++)
		strncat(buf, text, len - strlen(buf) - 1);
}

/*
 * 16 slices as grab-volume takes them: a snapshot, then a move of 2 steps,
 * 15 times over, a last snapshot, home.  The log: busy up and down around
 * each snapshot, the direction set up once before the first step, two
 * step pulses a move, and home: direction down, 30 pulses.
 */
static void test_stage_sixteen_slices_pulse_in_order_and_home(void **state)
{
	static char want[16384];
	struct rig r;

	rig_open(state, &r);
	rig_start(&r);
	want[0] = '\0';
	for (unsigned z = 0; z < 16; z++) {
		send_req(&r, VOX_MSG_TFG_SNAPSHOT_GRAB, z, 1);
		repeat(want, sizeof(want), "0:1 0:0 ", 1);
		if (z == 15)
			break;
		send_req(&r, VOX_MSG_TFG_STAGE_MOVE, 0, 2);
		if (z == 0)
			repeat(want, sizeof(want), "3:1 ", 1);
		repeat(want, sizeof(want), "2:1 2:0 ", 2);
	}
	send_req(&r, VOX_MSG_TFG_STAGE_HOME, 0, 0);
	repeat(want, sizeof(want), "3:0 ", 1);
	repeat(want, sizeof(want), "2:1 2:0 ", 30);
	sync_slice(&r, 100);
	assert_string_equal(vox_gpio_test_log(r.gpio), want);
	assert_int_equal(vox_stage_position(r.stage), 0);
	assert_int_equal(vox_stage_steps(r.stage), 60);
	assert_int_equal(vox_gpio_toggles(r.step), 120);
	assert_int_equal(vox_gpio_toggles(r.dir), 2);
	assert_int_equal(vox_gpio_toggles(r.busy), 32);
	quit(&r);
	assert_int_equal(r.st.snapshots, 16);
	assert_int_equal(r.st.moves, 16);
	rig_close(&r);
}

/* The root goes away half-way (an abort): the display brings the stage home by itself. */
static void test_stage_goes_home_after_an_aborted_acquisition(void **state)
{
	struct rig r;

	rig_open(state, &r);
	rig_start(&r);
	for (unsigned z = 0; z < 5; z++) {
		send_req(&r, VOX_MSG_TFG_SNAPSHOT_GRAB, z, 1);
		send_req(&r, VOX_MSG_TFG_STAGE_MOVE, 0, 3);
	}
	sync_slice(&r, 100);
	assert_int_equal(vox_stage_position(r.stage), 15);
	vox_link_free(r.root);   /* the root killed mid-volume */
	pthread_join(r.thread, NULL);
	assert_int_equal(r.rc, -ECONNRESET);
	assert_int_equal(vox_stage_position(r.stage), 0);
	assert_int_equal(vox_stage_steps(r.stage), 30);
	assert_non_null(strstr(vox_gpio_test_log(r.gpio), "3:0 2:1 2:0"));
	assert_int_equal(r.st.moves, 6);
	assert_int_equal(vox_gpio_toggles(r.busy), 10);
	rig_close(&r);
}

static void test_stage_refuses_moves_beyond_its_range(void **state)
{
	struct rig r;
	struct vox_err err = { 0 };

	rig_open(state, &r);
	assert_int_equal(vox_stage_move(r.stage, VOX_STAGE_RANGE + 1, &err), -ERANGE);
	assert_non_null(strstr(err.msg, "range"));
	assert_int_equal(vox_stage_steps(r.stage), 0);
	assert_string_equal(vox_gpio_test_log(r.gpio), "");
	rig_close(&r);
}

/* Bounces within 30 ms are one press; a release's bounces none. */
static void test_debounce_counts_presses_on_event_timestamps(void **state)
{
	struct vox_debounce d;
	static const struct { bool rising; uint64_t ns; bool press; } ev[] = {
		{ true, 1000 * MS, true }, { false, 1001 * MS, false }, { true, 1003 * MS, false },
		{ false, 1200 * MS, false }, { true, 1202 * MS, false }, { false, 1204 * MS, false },
		{ true, 1500 * MS, true }, { false, 1600 * MS, false },
	};

	(void)state;
	vox_debounce_init(&d, VOX_DEBOUNCE_NS_DEFAULT);
	for (size_t i = 0; i < sizeof(ev) / sizeof(ev[0]); i++)
		if (vox_debounce_edge(&d, ev[i].rising, ev[i].ns) != ev[i].press)
			fail_msg("edge %zu at %llu ms: press %d expected", i,
				 (unsigned long long)(ev[i].ns / MS), ev[i].press);
	assert_int_equal(d.presses, 2);
}

/* Two bouncy presses on the button: two snapshots, busy lit for each. */
static void test_button_press_grabs_a_snapshot(void **state)
{
	/* press (bouncing), release (bouncing), press, release */
	static const uint64_t t[] = { 10, 11, 12, 300, 302, 303, 900, 1000 };
	struct rig r;

	rig_open(state, &r);
	for (size_t i = 0; i < sizeof(t) / sizeof(t[0]); i++)
		assert_int_equal(vox_gpio_test_inject(r.gpio, BUTTON, i % 2 == 0, t[i] * MS), 0);
	rig_start(&r);
	sync_slice(&r, 1);   /* the edges were read before the first message */
	quit(&r);
	assert_int_equal(r.st.presses, 2);
	assert_int_equal(r.st.snapshots, 2);
	assert_int_equal(vox_grab_frames(r.gr.grab), 4);
	assert_int_equal(vox_gpio_toggles(r.busy), 4);
	rig_close(&r);
}

static void test_gpio_lines_that_cannot_be_had_are_named(void **state)
{
	struct vox_gpio *g = vox_gpio_test();
	struct vox_gpio_where w = { .chip = "gpiochip0", .offset = 64 };
	struct vox_err err = { 0 };
	struct vox_gpio_line *l;
	struct vox_gpio_edge e;

	(void)state;
	assert_null(vox_gpio_request(g, &w, "voxproc-step", 0, &err));
	assert_non_null(strstr(err.msg, "no line 64"));
	w.offset = 5;
	l = vox_gpio_request(g, &w, "voxproc-step", 0, &err);
	assert_non_null(l);
	assert_null(vox_gpio_request(g, &w, "voxproc-dir", 0, &err));
	assert_int_equal(err.code, -EBUSY);
	assert_int_equal(vox_gpio_edge(l, 0, &e, &err), -EINVAL);
	assert_string_equal(vox_gpio_consumer(l), "voxproc-step");
	vox_gpio_free(g);
	/* libgpiod on a chip that does not exist here */
	g = vox_gpio_gpiod();
	snprintf(w.chip, sizeof(w.chip), "no-such-gpiochip");
	assert_null(vox_gpio_request(g, &w, "voxproc-busy", 0, &err));
	assert_int_equal(err.code, -ENODEV);
	assert_non_null(strstr(err.msg, "no-such-gpiochip"));
	vox_gpio_free(g);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_stage_sixteen_slices_pulse_in_order_and_home,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_stage_goes_home_after_an_aborted_acquisition,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_stage_refuses_moves_beyond_its_range, fx_setup,
						fx_teardown),
		cmocka_unit_test(test_debounce_counts_presses_on_event_timestamps),
		cmocka_unit_test_setup_teardown(test_button_press_grabs_a_snapshot, fx_setup,
						fx_teardown),
		cmocka_unit_test(test_gpio_lines_that_cannot_be_had_are_named),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
