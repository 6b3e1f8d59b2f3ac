/*
 * test_server.c - the display's server loop (firmware/tfg/server.c) over
 * an in-board pair: every tfg.* command against the video memory it
 * leaves, compared byte for byte with the same call made directly on a
 * second display; the replies of tfg.send.*; every kind of bad input
 * answered with a `message` while the loop keeps serving; hello and quit.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "common/lut.h"
#include "common/png.h"
#include "link/link.h"
#include "link/pair.h"
#include "tfg/display.h"
#include "tfg/draw.h"
#include "tfg/layout.h"
#include "tfg/server.h"
#include "support/fixture.h"

#define W VOX_TFG_SCREEN_W
#define H VOX_TFG_SCREEN_H

/* A display served on a thread at the far end of a pair; the test holds the near end. */
struct rig {
	struct vox_display *d;
	struct vox_link *root, *far;
	pthread_t thread;
	int rc;
	struct vox_tfg_stats st;
	struct vox_err err;
};

static void *serve_main(void *arg)
{
	struct rig *g = arg;

	g->rc = vox_tfg_serve(g->d, g->far, NULL, &g->st, &g->err);
	return NULL;
}

static struct vox_display *screen(void **state, const char *name)
{
	char path[PATH_LEN], spec[PATH_LEN + 8];
	struct vox_err err = { 0 };
	struct vox_display *d;

	fx_path(state, name, path);
	snprintf(spec, sizeof(spec), "png:%s", path);
	d = vox_display_open(spec, &err);
	if (!d)
		fail_msg("%s: %s", spec, err.msg);
	return d;
}

/* A session on @d: the pair, the server thread, and the root's hello answered. */
static void rig_start(struct rig *g, struct vox_display *d)
{
	struct vox_link_opts ro = { .node = VOX_NODE_ROOT, .timeout_ms = 5000 };
	struct vox_link_opts fo = { .node = VOX_NODE_DISPLAY, .timeout_ms = 5000 };
	struct vox_link *ends[2];
	struct vox_msg_hello peer;
	struct vox_err err = { 0 };

	memset(g, 0, sizeof(*g));
	g->d = d;
	assert_int_equal(vox_pair_new(&ro, &fo, ends), 0);
	g->root = ends[0];
	g->far = ends[1];
	assert_int_equal(pthread_create(&g->thread, NULL, serve_main, g), 0);
	if (vox_link_hello(g->root, VOX_ROLE_ROOT, 5000, &peer, &err))
		fail_msg("hello: %s", err.msg);
	assert_int_equal(peer.role, VOX_ROLE_DISPLAY);
	assert_int_equal(peer.node, VOX_NODE_DISPLAY);
}

static void send_msg(struct rig *g, const struct vox_msg *m)
{
	assert_int_equal(vox_link_send_msg(g->root, VOX_NODE_DISPLAY, m, 5000), 0);
}

/* A raw payload of @type, as a broken or newer root would send it. */
static void send_raw(struct rig *g, uint16_t type, const void *p, size_t len)
{
	struct vox_link_msg raw = { .type = type, .src = VOX_NODE_ROOT, .dst = VOX_NODE_DISPLAY,
				    .payload = p, .len = len };

	assert_int_equal(vox_link_send(g->root, &raw, 5000), 0);
}

/* The next message from the display, parsed. */
static void expect(struct rig *g, uint16_t type, struct vox_msg *m)
{
	struct vox_link_msg raw;

	assert_int_equal(vox_link_recv_msg(g->root, &raw, m, 5000), 0);
	if (m->type != type)
		fail_msg("expected %s, got %s%s%.*s", vox_msg_name(type), vox_msg_name(m->type),
			 m->type == VOX_MSG_MESSAGE ? ": " : "",
			 m->type == VOX_MSG_MESSAGE ? (int)m->u.text.len : 0,
			 m->type == VOX_MSG_MESSAGE ? m->u.text.text : "");
}

/* A `message` back whose text holds @a and @b. */
static void expect_complaint(struct rig *g, const char *a, const char *b)
{
	struct vox_msg m;
	char text[VOX_TEXT_MAX + 1];

	expect(g, VOX_MSG_MESSAGE, &m);
	snprintf(text, sizeof(text), "%.*s", (int)m.u.text.len, m.u.text.text);
	assert_memory_equal(m.u.text.sender, "tfg", 3);
	if (!strstr(text, a) || !strstr(text, b))
		fail_msg("message \"%s\" does not name \"%s\" and \"%s\"", text, a, b);
}

/* Quit, its echo, the loop's clean end. */
static void rig_stop(struct rig *g)
{
	struct vox_msg m = { .type = VOX_MSG_QUIT }, back;

	m.u.request.request = 99;
	send_msg(g, &m);
	expect(g, VOX_MSG_QUIT, &back);
	assert_int_equal(back.u.request.request, 99);
	pthread_join(g->thread, NULL);
	if (g->rc)
		fail_msg("serve: %s", g->err.msg);
	vox_link_free(g->root);
	vox_link_free(g->far);
}

static void same_screen(const struct vox_display *a, const struct vox_display *b)
{
	const uint8_t *pa = vox_display_cmem(a), *pb = vox_display_cmem(b);

	for (size_t i = 0; i < (size_t)W * H; i++)
		if (pa[i] != pb[i])
			fail_msg("pixel (%zu, %zu): served %u, direct %u", i % W, i / W, pa[i], pb[i]);
	assert_int_equal(vox_display_active_lut(a), vox_display_active_lut(b));
	for (unsigned n = 0; n < 4; n++)
		assert_memory_equal(vox_display_lut(a, n), vox_display_lut(b, n), sizeof(struct vox_lut));
}

static uint8_t image[200 * 120], slice[64 * 48];
static uint64_t bins[256];
static struct vox_lut ramp;

static void fill_data(void)
{
	for (size_t i = 0; i < sizeof(image); i++)
		image[i] = (uint8_t)(i % 200 + i / 200);
	for (size_t i = 0; i < sizeof(slice); i++)
		slice[i] = (uint8_t)(i * 5);
	for (int i = 0; i < 256; i++) {
		bins[i] = (uint64_t)(i * (255 - i));
		ramp.r[i] = (uint8_t)i;
		ramp.g[i] = (uint8_t)(255 - i);
		ramp.b[i] = (uint8_t)(i / 2);
	}
}

/* Every drawing command served leaves the memory the direct calls leave. */
static void test_server_every_command_draws_what_the_display_call_draws(void **state)
{
	struct vox_display *d = screen(state, "served.png"), *ref = screen(state, "direct.png");
	struct vox_tfg_params tp = { { 3000, 4500, 0 }, VOX_MODE_MIP, 10, 2, 5, { { 0 } },
				     "phantom:head" };
	struct vox_msg m;
	struct rig g;

	fill_data();
	rig_start(&g, d);
	m = (struct vox_msg){ .type = VOX_MSG_TFG_TEST_PATTERN };
	send_msg(&g, &m);
	m = (struct vox_msg){ .type = VOX_MSG_TFG_MEM_PRESET, .u.byte.value = 7 };
	send_msg(&g, &m);
	m = (struct vox_msg){ .type = VOX_MSG_TFG_LOAD_SLICE,
			      .u.slice = { 0, 3, 64, 48, slice } };
	send_msg(&g, &m);
	m = (struct vox_msg){ .type = VOX_MSG_TFG_LOAD_IMAGE,
			      .u.lines = { 0, 200, 120, 0, 60, image } };
	send_msg(&g, &m);
	m.u.lines = (struct vox_msg_lines){ 0, 200, 120, 60, 60, image + 60 * 200 };
	send_msg(&g, &m);
	m = (struct vox_msg){ .type = VOX_MSG_TFG_SLICE_BORDER, .u.box = { 0, 0, 0, 0, 200 } };
	send_msg(&g, &m);
	m = (struct vox_msg){ .type = VOX_MSG_TFG_LOAD_HISTOGRAM };
	memcpy(m.u.histogram.bins, bins, sizeof(bins));
	send_msg(&g, &m);
	m = (struct vox_msg){ .type = VOX_MSG_TFG_LOAD_STRING,
			      .u.string = { 32, 700, 1, 254, 11, "hello world" } };
	send_msg(&g, &m);
	m = (struct vox_msg){ .type = VOX_MSG_TFG_LOGO };
	send_msg(&g, &m);
	m = (struct vox_msg){ .type = VOX_MSG_TFG_DRAW_LINE, .u.line = { -20, 5, 1300, 790, 99 } };
	send_msg(&g, &m);
	m = (struct vox_msg){ .type = VOX_MSG_TFG_GREY_REF_BAR, .u.box = { 0, 0, 0, 0, 0 } };
	send_msg(&g, &m);
	m = (struct vox_msg){ .type = VOX_MSG_TFG_GREY_REF_BAR, .u.box = { 100, 10, 50, 8, 0 } };
	send_msg(&g, &m);
	m = (struct vox_msg){ .type = VOX_MSG_TFG_LOAD_PARAMS };
	vox_tfg_params_axes(&tp);
	memcpy(m.u.params.angle_cdeg, tp.angle_cdeg, sizeof(tp.angle_cdeg));
	memcpy(m.u.params.axis, tp.axis, sizeof(tp.axis));
	m.u.params.mode = tp.mode;
	m.u.params.threshold = tp.threshold;
	m.u.params.lut = tp.lut;
	m.u.params.zcut = tp.zcut;
	memcpy(m.u.params.desc, tp.desc, sizeof(tp.desc));
	send_msg(&g, &m);
	m = (struct vox_msg){ .type = VOX_MSG_TFG_LOAD_LUT };
	m.u.lut.lut = 1;
	memcpy(m.u.lut.r, ramp.r, 256);
	memcpy(m.u.lut.g, ramp.g, 256);
	memcpy(m.u.lut.b, ramp.b, 256);
	send_msg(&g, &m);
	m = (struct vox_msg){ .type = VOX_MSG_TFG_SELECT_LUT, .u.byte.value = 1 };
	send_msg(&g, &m);
	m = (struct vox_msg){ .type = VOX_MSG_MESSAGE };
	memcpy(m.u.text.sender, "root", 4);
	m.u.text.len = 5;
	m.u.text.text = "ready";
	send_msg(&g, &m);
	rig_stop(&g);
	assert_int_equal(g.st.commands, 16);
	assert_int_equal(g.st.refused, 0);

	/* the same, called directly */
	assert_int_equal(vox_tfg_test_pattern(ref, NULL), 0);
	vox_display_preset(ref, 7);
	assert_int_equal(vox_tfg_load_slice(ref, 64, 48, slice, NULL), 0);
	assert_int_equal(vox_tfg_load_image(ref, 200, 120, 0, 120, image, NULL), 0);
	assert_int_equal(vox_tfg_slice_border(ref, 0, 0, 0, 0, 200, NULL), 0);
	assert_int_equal(vox_tfg_draw_histogram(ref, bins, NULL), 0);
	assert_int_equal(vox_draw_string(ref, 32, 700, 1, 1, 254, "hello world", 11, NULL), 0);
	assert_int_equal(vox_tfg_draw_logo(ref, NULL), 0);
	assert_int_equal(vox_draw_line(ref, -20, 5, 1300, 790, 99, NULL), 0);
	assert_int_equal(vox_tfg_grey_bar(ref, 0, 0, 0, 0, NULL), 0);
	assert_int_equal(vox_tfg_grey_bar(ref, 100, 10, 50, 8, NULL), 0);
	assert_int_equal(vox_tfg_draw_params(ref, &tp, NULL), 0);
	assert_int_equal(vox_display_load_lut(ref, 1, &ramp, NULL), 0);
	assert_int_equal(vox_display_select_lut(ref, 1, NULL), 0);
	assert_int_equal(vox_tfg_draw_message(ref, "ready", 5, NULL), 0);
	same_screen(d, ref);
	/* the image sits where the layout says: centred in the image area */
	{
		const uint8_t *mem = vox_display_cmem(d);
		uint32_t x0 = VOX_TFG_IMAGE_X + (VOX_TFG_IMAGE_W - 200) / 2;
		uint32_t y0 = VOX_TFG_IMAGE_Y + (VOX_TFG_IMAGE_H - 120) / 2;

		for (uint32_t y = 0; y < 120; y++)
			assert_memory_equal(mem + (size_t)(y0 + y) * W + x0, image + y * 200, 200);
	}
	vox_display_close(d, NULL);
	vox_display_close(ref, NULL);
}

/* tfg.send.image and tfg.send.slice answer with what the image's place holds. */
static void test_server_send_image_and_slice_read_back_the_placed_pixels(void **state)
{
	struct vox_display *d = screen(state, "s.png");
	struct vox_msg m, back;
	struct rig g;

	fill_data();
	rig_start(&g, d);
	/* nothing placed yet: a message, not a reply */
	m = (struct vox_msg){ .type = VOX_MSG_TFG_SEND_IMAGE, .u.request = { 5, 0 } };
	send_msg(&g, &m);
	expect_complaint(&g, "tfg.send.image", "");
	m = (struct vox_msg){ .type = VOX_MSG_TFG_LOAD_IMAGE,
			      .u.lines = { 0, 200, 120, 0, 120, image } };
	send_msg(&g, &m);
	m = (struct vox_msg){ .type = VOX_MSG_TFG_SEND_IMAGE, .u.request = { 6, 0 } };
	send_msg(&g, &m);
	expect(&g, VOX_MSG_DATA_IMAGE, &back);
	assert_int_equal(back.u.lines.request, 6);
	assert_int_equal(back.u.lines.w, 200);
	assert_int_equal(back.u.lines.h, 120);
	assert_int_equal(back.u.lines.nrows, 120);
	assert_memory_equal(back.u.lines.data, image, sizeof(image));
	m = (struct vox_msg){ .type = VOX_MSG_TFG_LOAD_SLICE, .u.slice = { 0, 9, 64, 48, slice } };
	send_msg(&g, &m);
	m = (struct vox_msg){ .type = VOX_MSG_TFG_SEND_SLICE, .u.request = { 7, 9 } };
	send_msg(&g, &m);
	expect(&g, VOX_MSG_DATA_SLICE, &back);
	assert_int_equal(back.u.slice.request, 7);
	assert_int_equal(back.u.slice.z, 9);
	assert_int_equal(back.u.slice.dx, 64);
	assert_int_equal(back.u.slice.dy, 48);
	assert_memory_equal(back.u.slice.data, slice, sizeof(slice));
	rig_stop(&g);
	vox_display_close(d, NULL);
}

/* Bad input of every kind: a message naming it, and the loop serves on. */
static void test_server_bad_input_gets_a_message_and_the_loop_serves_on(void **state)
{
	struct vox_display *d = screen(state, "bad.png");
	static uint8_t big[900 * 2];
	const uint8_t line10[10] = { 0 };
	uint8_t lut5[772] = { 5 };
	struct vox_msg m;
	struct rig g;

	rig_start(&g, d);
	/* an image line beyond the screen: a 900-row image does not fit the 768 area */
	m = (struct vox_msg){ .type = VOX_MSG_TFG_LOAD_IMAGE, .u.lines = { 0, 2, 900, 850, 1, big } };
	send_msg(&g, &m);
	expect_complaint(&g, "tfg.load.image", "900");
	/* a string past the right edge */
	m = (struct vox_msg){ .type = VOX_MSG_TFG_LOAD_STRING,
			      .u.string = { 1270, 10, 0, 255, 3, "abc" } };
	send_msg(&g, &m);
	expect_complaint(&g, "tfg.load.string", "");
	/* unknown LUT numbers: selected, and loaded (refused by the layout's parser) */
	m = (struct vox_msg){ .type = VOX_MSG_TFG_SELECT_LUT, .u.byte.value = 7 };
	send_msg(&g, &m);
	expect_complaint(&g, "tfg.select.lut", "LUT 7");
	send_raw(&g, VOX_MSG_TFG_LOAD_LUT, lut5, sizeof(lut5));
	expect_complaint(&g, "tfg.load.lut", "lut number");
	/* a truncated command, an unknown type, a node's command, a grab */
	send_raw(&g, VOX_MSG_TFG_DRAW_LINE, line10, sizeof(line10));
	expect_complaint(&g, "tfg.draw.line", "too short");
	send_raw(&g, 0x02ee, line10, sizeof(line10));
	expect_complaint(&g, "0x02ee", "unknown message type");
	send_raw(&g, 0x7f01, NULL, 0);
	expect_complaint(&g, "0x7f01", "unknown message type");
	m = (struct vox_msg){ .type = VOX_MSG_PE_RELOAD_ORIG };
	send_msg(&g, &m);
	expect_complaint(&g, "pe.reload.orig", "not a display command");
	m = (struct vox_msg){ .type = VOX_MSG_TFG_CONTINUOUS_GRAB };
	send_msg(&g, &m);
	expect_complaint(&g, "tfg.continuous.grab", "no grab backend on this display");
	m = (struct vox_msg){ .type = VOX_MSG_TFG_SNAPSHOT_GRAB, .u.request = { 1, 4 } };
	send_msg(&g, &m);
	expect_complaint(&g, "tfg.snapshot.grab", "no grab backend on this display");
	/* a line with a coordinate past the drawing range */
	m = (struct vox_msg){ .type = VOX_MSG_TFG_DRAW_LINE, .u.line = { 0, 0, 40000, 0, 1 } };
	send_msg(&g, &m);
	expect_complaint(&g, "tfg.draw.line", "");
	/* and after all that, a command still works */
	m = (struct vox_msg){ .type = VOX_MSG_TFG_MEM_PRESET, .u.byte.value = 42 };
	send_msg(&g, &m);
	rig_stop(&g);
	assert_int_equal(g.st.refused, 11);
	assert_int_equal(g.st.commands, 1);
	for (size_t i = 0; i < (size_t)W * H; i += 997)
		assert_int_equal(vox_display_cmem(d)[i], 42);
	vox_display_close(d, NULL);
}

/* The peer going away ends the session with -ECONNRESET; quit writes the png. */
static void test_server_quit_flushes_and_a_vanished_root_ends_the_session(void **state)
{
	char path[PATH_LEN];
	struct vox_display *d = screen(state, "q.png");
	struct vox_msg m = { .type = VOX_MSG_TFG_MEM_PRESET, .u.byte.value = 128 };
	struct rig g;
	uint8_t *pix;
	uint32_t w, h;
	unsigned ch;

	fx_path(state, "q.png", path);
	rig_start(&g, d);
	send_msg(&g, &m);
	rig_stop(&g);
	assert_int_equal(vox_png_read(path, &pix, &w, &h, &ch, NULL), 0);
	assert_int_equal(w, W);
	assert_int_equal(h, H);
	assert_int_equal(pix[0], 128);   /* table 0 is grey: 128 shows as 128 */
	vox_free(pix);
	/* a second session on the same display; the root vanishes without quit */
	rig_start(&g, d);
	vox_link_free(g.root);
	pthread_join(g.thread, NULL);
	assert_int_equal(g.rc, -ECONNRESET);
	vox_link_free(g.far);
	vox_display_close(d, NULL);
}

/* A root of another protocol version is told both versions and the session ends. */
static void test_server_refuses_another_protocol_version(void **state)
{
	struct vox_display *d = screen(state, "v.png");
	struct vox_link_opts ro = { .node = VOX_NODE_ROOT, .timeout_ms = 5000 };
	struct vox_msg m = { .type = VOX_MSG_HELLO };
	struct vox_link *ends[2];
	struct rig g = { .d = d };

	assert_int_equal(vox_pair_new(&ro, &ro, ends), 0);
	g.root = ends[0];
	g.far = ends[1];
	assert_int_equal(pthread_create(&g.thread, NULL, serve_main, &g), 0);
	m.u.hello = (struct vox_msg_hello){ .version = 1, .role = VOX_ROLE_ROOT,
					    .max_payload = 65536 };
	send_msg(&g, &m);
	expect_complaint(&g, "hello", "version 1, this end version 2");
	pthread_join(g.thread, NULL);
	assert_int_equal(g.rc, -EPROTO);
	vox_link_free(g.root);
	vox_link_free(g.far);
	vox_display_close(d, NULL);
}

static volatile sig_atomic_t stop_flag;

static void *serve_stoppable(void *arg)
{
	struct rig *g = arg;

	g->rc = vox_tfg_serve(g->d, g->far, &stop_flag, &g->st, &g->err);
	return NULL;
}

/* The stop flag ends a waiting loop within about a second (-EINTR), the screen flushed. */
static void test_server_stop_flag_ends_a_waiting_session(void **state)
{
	char path[PATH_LEN];
	struct vox_display *d = screen(state, "stop.png");
	struct vox_link_opts o = { .node = VOX_NODE_ROOT, .timeout_ms = 5000 };
	struct vox_msg m = { .type = VOX_MSG_TFG_MEM_PRESET, .u.byte.value = 9 };
	struct vox_link *ends[2];
	struct rig g = { .d = d };
	uint8_t *pix;
	uint32_t w, h;
	unsigned ch;

	stop_flag = 0;
	assert_int_equal(vox_pair_new(&o, &o, ends), 0);
	g.root = ends[0];
	g.far = ends[1];
	assert_int_equal(pthread_create(&g.thread, NULL, serve_stoppable, &g), 0);
	send_msg(&g, &m);
	/* the hello's answer comes after the preset was carried out */
	assert_int_equal(vox_link_hello(g.root, VOX_ROLE_ROOT, 5000, NULL, NULL), 0);
	stop_flag = 1;
	pthread_join(g.thread, NULL);
	assert_int_equal(g.rc, -EINTR);
	assert_int_equal(g.st.commands, 1);
	fx_path(state, "stop.png", path);
	assert_int_equal(vox_png_read(path, &pix, &w, &h, &ch, NULL), 0);
	assert_int_equal(pix[0], 9);
	vox_free(pix);
	vox_link_free(g.root);
	vox_link_free(g.far);
	vox_display_close(d, NULL);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_server_every_command_draws_what_the_display_call_draws,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_server_send_image_and_slice_read_back_the_placed_pixels,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_server_bad_input_gets_a_message_and_the_loop_serves_on,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_server_quit_flushes_and_a_vanished_root_ends_the_session,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_server_refuses_another_protocol_version,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_server_stop_flag_ends_a_waiting_session,
						fx_setup, fx_teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
