/*
 * test_display.c - the root on a display (firmware/root/display.c and its
 * use in root.c, root_cli.c, render_cli.c): voxroot's render appears on
 * the screen through LUT 2 where docs/display.md puts it, equal to
 * voxrender's own PNG; a whole session leaves exactly the screen that the
 * same display calls made directly leave; the same over TCP to a voxtfg;
 * the root's own LUTs; complaints of the display as warnings; a display
 * that goes away is detached and the root works on; voxrender --display;
 * bad specs named.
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
#include <sys/wait.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/dataset.h"
#include "common/lut.h"
#include "common/png.h"
#include "common/volume.h"
#include "link/auth.h"
#include "link/hop.h"
#include "link/portreport.h"
#include "link/uart.h"
#include "tfg/server.h"
#include "root/display.h"
#include "root/root.h"
#include "tfg/display.h"
#include "tfg/layout.h"
#include "support/cluster.h"
#include "support/fixture.h"
#include "support/program.h"
#include "support/tfg.h"

static pid_t started, board;

static int teardown(void **state)
{
	if (started > 0) {
		kill(started, SIGKILL);
		waitpid(started, NULL, 0);
		started = 0;
	}
	if (board > 0) {
		kill(board, SIGKILL);
		waitpid(board, NULL, 0);
		board = 0;
	}
	return fx_teardown(state);
}

struct png {
	uint8_t *pix;
	uint32_t w, h;
	unsigned ch;
};

static struct png png_read(const char *path)
{
	struct png p;
	struct vox_err err = { 0 };

	if (vox_png_read(path, &p.pix, &p.w, &p.h, &p.ch, &err))
		fail_msg("%s", err.msg);
	return p;
}

static void run(const char *prog, const char *args)
{
	char cmd[4096];
	int st;

	program_command(cmd, sizeof(cmd), prog, args);
	st = system(cmd);
	if (!WIFEXITED(st) || WEXITSTATUS(st) != 0)
		fail_msg("%s failed (status %#x)", cmd, st);
}

/* Pixel (@x, @y) of @p as RGB. */
static void rgb(const struct png *p, uint32_t x, uint32_t y, uint8_t out[3])
{
	const uint8_t *q = p->pix + ((size_t)y * p->w + x) * p->ch;

	for (int c = 0; c < 3; c++)
		out[c] = q[p->ch == 3 ? c : 0];
}

/* The test: the render on the screen through LUT 2, at its documented place. */
static void test_display_voxroot_render_appears_through_lut_2_where_documented(void **state)
{
	char screen[PATH_LEN], ref[PATH_LEN], args[3 * PATH_LEN];
	const struct vox_lut *lut2 = vox_lut_builtin(2);
	struct vox_rect at;
	struct png s, r;

	fx_path(state, "screen.png", screen);
	fx_path(state, "ref.png", ref);
	snprintf(args, sizeof(args),
		 "-c 'load phantom:head; render view 30,45,0; lut 2; quit' --display png:%s", screen);
	run("voxroot", args);
	snprintf(args, sizeof(args), "phantom:head --rot 30,45,0 --lut 2 -o %s", ref);
	run("voxrender", args);
	s = png_read(screen);
	r = png_read(ref);
	assert_int_equal(s.w, VOX_TFG_SCREEN_W);
	assert_int_equal(s.h, VOX_TFG_SCREEN_H);
	assert_int_equal(s.ch, 3);
	assert_int_equal(r.ch, 3);
	/* centred in the image area (docs/display.md) */
	assert_int_equal(vox_tfg_place(r.w, r.h, &at, NULL), 0);
	assert_int_equal(at.x, VOX_TFG_IMAGE_X + (VOX_TFG_IMAGE_W - r.w) / 2);
	assert_int_equal(at.y, VOX_TFG_IMAGE_Y + (VOX_TFG_IMAGE_H - r.h) / 2);
	for (uint32_t y = 0; y < r.h; y++)
		for (uint32_t x = 0; x < r.w; x++) {
			uint8_t a[3], b[3];

			rgb(&s, at.x + x, at.y + y, a);
			rgb(&r, x, y, b);
			if (memcmp(a, b, 3))
				fail_msg("image pixel (%u, %u): screen %u,%u,%u, voxrender %u,%u,%u", x, y,
					 a[0], a[1], a[2], b[0], b[1], b[2]);
		}
	/* the rest of the image area is index 0 through LUT 2 */
	{
		uint8_t a[3];

		rgb(&s, VOX_TFG_IMAGE_X, VOX_TFG_IMAGE_Y, a);
		assert_int_equal(a[0], lut2->r[0]);
		assert_int_equal(a[1], lut2->g[0]);
		assert_int_equal(a[2], lut2->b[0]);
	}
	vox_free(s.pix);
	vox_free(r.pix);
}

static void root_line(struct vox_root *r, const char *line, struct vox_err *err)
{
	memset(err, 0, sizeof(*err));
	if (vox_root_run(r, line, err))
		fail_msg("%s: %s", line, err->msg);
}

static void same_png(const char *a, const char *b)
{
	struct png p = png_read(a), q = png_read(b);

	assert_int_equal(p.w, q.w);
	assert_int_equal(p.h, q.h);
	assert_int_equal(p.ch, q.ch);
	for (size_t i = 0; i < (size_t)p.w * p.h * p.ch; i++)
		if (p.pix[i] != q.pix[i])
			fail_msg("%s and %s differ at pixel (%zu, %zu)", a, b, i / p.ch % p.w,
				 i / p.ch / p.w);
	vox_free(p.pix);
	vox_free(q.pix);
}

/*
 * What the root sends for a session, made as direct calls on a display
 * of our own: the logo and grey bar of a display opened, each slice of
 * the load, the histogram, the render with its lines, then LUT 3 with the
 * lines again.
 */
static void direct_session(const char *spec, const struct vox_root *r)
{
	struct vox_err err = { 0 };
	struct vox_display *d = vox_display_open(spec, &err);
	struct vox_volume *v = NULL;
	struct vox_tfg_params p = { .angle_cdeg = { 3000, -4500, 1000 }, .mode = VOX_MODE_MIP,
				    .threshold = 20, .lut = 0, .zcut = 4, .desc = "phantom:head" };
	uint32_t w, h;
	const uint8_t *pix = vox_root_image(r, &w, &h);

	assert_non_null(d);
	assert_int_equal(vox_dataset_load("phantom:head", &v, NULL), 0);
	assert_int_equal(vox_tfg_draw_logo(d, NULL), 0);
	assert_int_equal(vox_tfg_grey_bar(d, 0, 0, 0, 0, NULL), 0);
	assert_int_equal(vox_display_select_lut(d, 0, NULL), 0);
	for (uint32_t z = 0; z < v->dz; z++)
		assert_int_equal(vox_tfg_load_slice(d, v->dx, v->dy,
						    v->dst + (size_t)z * v->dx * v->dy, NULL), 0);
	assert_int_equal(vox_tfg_draw_histogram(d, vox_root_histogram(r), NULL), 0);
	assert_int_equal(vox_tfg_load_image(d, w, h, 0, h, pix, NULL), 0);
	vox_tfg_params_axes(&p);
	assert_int_equal(vox_tfg_draw_params(d, &p, NULL), 0);
	assert_int_equal(vox_display_select_lut(d, 3, NULL), 0);
	p.lut = 3;
	assert_int_equal(vox_tfg_draw_params(d, &p, NULL), 0);
	assert_int_equal(vox_display_close(d, NULL), 0);
	vox_volume_free(v);
}

/* A whole session: the screen is exactly what the same display calls leave. */
static void test_display_root_session_leaves_the_screen_of_the_direct_calls(void **state)
{
	char screen[PATH_LEN], ref[PATH_LEN], line[PATH_LEN + 32], spec[PATH_LEN + 8];
	struct vox_root *r = vox_root_new();
	struct vox_err err = { 0 };

	fx_path(state, "root.png", screen);
	fx_path(state, "direct.png", ref);
	snprintf(line, sizeof(line), "display png:%s", screen);
	root_line(r, line, &err);
	assert_string_equal(vox_root_settings(r)->display, line + 8);
	root_line(r, "load phantom:head; threshold 20; histogram; zcut 4", &err);
	root_line(r, "render mip 30,-45,10; lut 3; rot 0,0,0", &err);
	assert_string_equal(err.warn, "");
	root_line(r, "display none", &err);
	assert_string_equal(err.warn, "");
	assert_string_equal(vox_root_settings(r)->display, "");
	snprintf(spec, sizeof(spec), "png:%s", ref);
	direct_session(spec, r);
	same_png(screen, ref);
	/* without a display the root works as before */
	root_line(r, "render; histogram; lut 1", &err);
	vox_root_free(r);
}

/* Start `voxtfg --listen 127.0.0.1:0 --backend @backend --once`; its port. */
static uint16_t voxtfg(const char *backend)
{
	const char *args[] = { "--listen", "127.0.0.1:0", "--backend", backend, "--once", NULL };

	return tfg_start(args, NULL, &started);
}

static int reap(void)
{
	int st;

	assert_int_equal(waitpid(started, &st, 0), started);
	started = 0;
	return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

/* The same session over TCP to a voxtfg gives the same screen as in this process. */
static void test_display_over_tcp_to_voxtfg_gives_the_same_screen(void **state)
{
	char local[PATH_LEN], remote[PATH_LEN], spec[PATH_LEN + 8], args[3 * PATH_LEN];
	static const char cmds[] = "load phantom:head; histogram; render shade 10,20,30; lut 2; "
				   "lut-entry 0 255,0,0; quit";
	uint16_t port;

	fx_path(state, "local.png", local);
	fx_path(state, "remote.png", remote);
	snprintf(spec, sizeof(spec), "png:%s", remote);
	port = voxtfg(spec);
	snprintf(args, sizeof(args), "-c '%s' --display tcp:127.0.0.1:%u", cmds, port);
	run("voxroot", args);
	assert_int_equal(reap(), 0);   /* the root's quit ended voxtfg's one session */
	snprintf(args, sizeof(args), "-c '%s' --display png:%s", cmds, local);
	run("voxroot", args);
	same_png(local, remote);
	/* the edited entry: index 0 (the background) is red through the slot in use */
	{
		struct png p = png_read(remote);
		uint8_t c[3];

		rgb(&p, VOX_TFG_IMAGE_X, VOX_TFG_IMAGE_Y, c);
		assert_int_equal(c[0], 255);
		assert_int_equal(c[1], 0);
		assert_int_equal(c[2], 0);
		vox_free(p.pix);
	}
}

/* The root's own tables go into the slot in use; that slot gets its built-in one back. */
static void test_display_own_lut_loads_into_the_slot_in_use_and_is_undone(void **state)
{
	char path[PATH_LEN], spec[PATH_LEN + 16];
	struct vox_err err = { 0 };
	struct vox_disp *d;
	struct vox_lut red;
	uint8_t black[16] = { 0 };
	struct png p;
	uint8_t c[3];

	fx_path(state, "lut.png", path);
	snprintf(spec, sizeof(spec), "png:%s,64x32", path);
	memset(&red, 0, sizeof(red));
	for (int i = 0; i < 256; i++)
		red.r[i] = 255;
	d = vox_disp_open(spec, &err);
	if (!d)
		fail_msg("%s", err.msg);
	assert_int_equal(vox_disp_lut(d, NULL, 3, &err), 0);
	assert_int_equal(vox_disp_slot(d), 3);
	assert_int_equal(vox_disp_lut(d, &red, -1, &err), 0);
	assert_int_equal(vox_disp_slot(d), 3);
	assert_int_equal(vox_disp_close(d, &err), 0);
	p = png_read(path);
	rgb(&p, 0, 0, c);   /* index 0 through the root's red table */
	assert_int_equal(c[0], 255);
	assert_int_equal(c[1], 0);
	vox_free(p.pix);
	/* select 3 again: the built-in table is loaded back first */
	d = vox_disp_open(spec, &err);
	assert_non_null(d);
	assert_int_equal(vox_disp_lut(d, &red, -1, &err), 0);   /* into slot 0 */
	assert_int_equal(vox_disp_slot(d), 0);
	assert_int_equal(vox_disp_lut(d, NULL, 0, &err), 0);
	assert_int_equal(vox_disp_close(d, &err), 0);
	p = png_read(path);
	assert_int_equal(p.ch, 1);   /* grey again: written as a grey PNG */
	assert_memory_equal(p.pix, black, sizeof(black));
	vox_free(p.pix);
}

/* What the display could not show comes back as a warning; the root goes on. */
static void test_display_complaints_are_warnings_and_a_lost_display_is_detached(void **state)
{
	char path[PATH_LEN], line[PATH_LEN + 32];
	struct vox_root *r = vox_root_new();
	struct vox_err err = { 0 };
	uint16_t port;

	fx_path(state, "w.png", path);
	snprintf(line, sizeof(line), "display png:%s", path);
	root_line(r, line, &err);
	/*
	 * An 800-pixel image does not fit the 768-pixel image area.  The
	 * complaint comes back with the next command sent, or at the latest
	 * with quit's echo when the display is closed.
	 */
	root_line(r, "load phantom:head; size 800; render; size 0; display none", &err);
	if (!strstr(err.warn, "tfg.load.image") || !strstr(err.warn, "800"))
		fail_msg("warning \"%s\"", err.warn);

	/* a voxtfg that dies: the next command warns and detaches, the root works on */
	snprintf(line, sizeof(line), "png:%s", path);
	port = voxtfg(line);
	snprintf(line, sizeof(line), "display tcp:127.0.0.1:%u", port);
	root_line(r, line, &err);
	assert_int_equal(kill(started, SIGKILL), 0);
	reap();
	for (int i = 0; i < 20 && vox_root_settings(r)->display[0]; i++)
		root_line(r, "render", &err);   /* until the dead link is noticed */
	assert_string_equal(vox_root_settings(r)->display, "");
	assert_non_null(strstr(err.warn, "display detached"));
	root_line(r, "render; histogram", &err);
	vox_root_free(r);
}

static void test_display_bad_specs_are_named(void **state)
{
	static const struct { const char *spec, *says; } cases[] = {
		{ "udp:1.2.3.4:5", "not tcp:HOST:PORT, uart:DEV[,BAUD][,rtscts], png:FILE[,WxH] or fbdev:PATH" },
		{ "tcp:nohost", "not tcp:HOST:PORT" },
		{ "tcp:127.0.0.1:0", "not tcp:HOST:PORT" },
		{ "uart:/dev/null,12345", "12345 is not a termios rate" },
		{ "uart:/nonexistent/tty", "/nonexistent/tty" },
		{ "png:", "png:" },
		{ "fbdev:/dev/null", "/dev/null" },
	};
	struct vox_root *r = vox_root_new();

	(void)state;
	for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); i++) {
		struct vox_err err = { 0 };
		char line[256];

		assert_null(vox_disp_open(cases[i].spec, &err));
		if (!strstr(err.msg, cases[i].says))
			fail_msg("%s: \"%s\"", cases[i].spec, err.msg);
		/* the root's command fails and keeps no display */
		snprintf(line, sizeof(line), "display \"%s\"", cases[i].spec);
		assert_true(vox_root_run(r, line, &err) < 0);
		assert_non_null(strstr(err.msg, "display: "));
		assert_string_equal(vox_root_settings(r)->display, "");
	}
	vox_root_free(r);
}

/* `voxnode --config @conf --board 0 --port-fd`: a one-shot board; its port. */
static uint16_t voxnode(const char *conf)
{
	char path[PATH_LEN], fdarg[16];
	struct vox_port_report rep = { 0 };
	struct vox_err err = { 0 };
	int p[2];

	program_path("voxnode", path);
	assert_int_equal(pipe(p), 0);
	snprintf(fdarg, sizeof(fdarg), "%d", p[1]);
	board = fork();
	assert_true(board >= 0);
	if (board == 0) {
		const char *qemu = getenv("QEMU_RUN");
		const char *argv[12];
		int n = 0;

		close(p[0]);
		if (qemu && qemu[0])
			argv[n++] = qemu;
		argv[n++] = path;
		argv[n++] = "--config";
		argv[n++] = conf;
		argv[n++] = "--board";
		argv[n++] = "0";
		argv[n++] = "--port-fd";
		argv[n++] = fdarg;
		argv[n] = NULL;
		execvp(argv[0], (char **)argv);
		_exit(127);
	}
	close(p[1]);
	if (vox_portreport_read(p[0], 10000 * cluster_time_scale(), &rep, &err))
		fail_msg("voxnode: %s", err.msg);
	close(p[0]);
	return rep.port[0];
}

/* `cluster file:F` whose file has a display statement: the root shows its work there. */
static void test_display_cluster_files_display_statement_is_used(void **state)
{
	char bconf[PATH_LEN], rconf[PATH_LEN], png[PATH_LEN], spec[PATH_LEN + 8], text[3 * PATH_LEN];
	char line[PATH_LEN + 64], key[PATH_LEN];
	struct vox_auth_key k;
	struct vox_root *r = vox_root_new();
	struct vox_err err = { 0 };
	uint16_t tport, nport;
	uint32_t w, h;
	struct vox_rect at;
	struct png s;
	int st;

	fx_path(state, "board.conf", bconf);
	fx_path(state, "root.conf", rconf);
	fx_path(state, "c.png", png);
	fx_path(state, "cluster.key", key);
	cluster_write_key(key, &k);
	snprintf(text, sizeof(text), "key %s\nboard 0 cores 2 link tcp 127.0.0.1:0\n", key);
	fx_write_file(bconf, text, strlen(text));
	nport = voxnode(bconf);
	snprintf(spec, sizeof(spec), "png:%s", png);
	tport = voxtfg(spec);
	snprintf(text, sizeof(text),
		 "key %s\nboard 0 cores 2 link tcp 127.0.0.1:%u\ndisplay link tcp 127.0.0.1:%u\n",
		 key, nport, tport);
	fx_write_file(rconf, text, strlen(text));
	snprintf(line, sizeof(line), "cluster file:%s", rconf);
	root_line(r, line, &err);
	snprintf(text, sizeof(text), "tcp:127.0.0.1:%u", tport);
	assert_string_equal(vox_root_settings(r)->display, text);
	root_line(r, "load phantom:head; render view 0,0,0; quit", &err);
	assert_int_equal(reap(), 0);
	assert_int_equal(waitpid(board, &st, 0), board);
	board = 0;
	assert_true(WIFEXITED(st) && WEXITSTATUS(st) == 0);
	/* the cluster's render on the display's screen, at its place */
	s = png_read(png);
	{
		const uint8_t *pix = vox_root_image(r, &w, &h);

		assert_int_equal(vox_tfg_place(w, h, &at, NULL), 0);
		for (uint32_t y = 0; y < h; y++)
			for (uint32_t x = 0; x < w; x++)
				assert_int_equal(s.pix[(size_t)(at.y + y) * s.w + at.x + x],
						 pix[(size_t)y * w + x]);
	}
	assert_int_equal(s.ch, 1);   /* LUT 0, grey */
	vox_free(s.pix);
	vox_root_free(r);

	/* voxrender --cluster-file takes the statement too */
	remove(png);
	nport = voxnode(bconf);
	tport = voxtfg(spec);
	snprintf(text, sizeof(text),
		 "key %s\nboard 0 cores 2 link tcp 127.0.0.1:%u\ndisplay link tcp 127.0.0.1:%u\n",
		 key, nport, tport);
	fx_write_file(rconf, text, strlen(text));
	fx_path(state, "vr.png", line);
	snprintf(text, sizeof(text), "phantom:head --cluster-file %s -o %s", rconf, line);
	run("voxrender", text);
	assert_int_equal(reap(), 0);
	assert_int_equal(waitpid(board, &st, 0), board);
	board = 0;
	s = png_read(png);
	{
		struct png f = png_read(line);

		assert_int_equal(vox_tfg_place(f.w, f.h, &at, NULL), 0);
		for (uint32_t y = 0; y < f.h; y++)
			assert_memory_equal(s.pix + (size_t)(at.y + y) * s.w + at.x, f.pix + (size_t)y * f.w,
					    f.w);
		vox_free(f.pix);
	}
	vox_free(s.pix);
}

struct uart_server {
	struct vox_display *d;
	struct vox_link *l;
	int rc;
	struct vox_err err;
};

static void *uart_serve(void *arg)
{
	struct uart_server *u = arg;

	u->rc = vox_tfg_serve(u->d, u->l, NULL, NULL, &u->err);
	return NULL;
}

/*
 * uart:DEV: the display's server loop on one end of a pty pair (COBS
 * framing, the hello answered), the root's client opening the other by
 * its name, as it opens a serial device.
 */
static void test_display_over_a_serial_line(void **state)
{
	struct vox_cluster_hop hop = { .kind = VOX_HOP_UART, .baud = 115200 };
	struct vox_link_opts o = { .node = VOX_NODE_DISPLAY, .timeout_ms = 5000 };
	char png[PATH_LEN], spec[PATH_LEN + 8], dev[PATH_LEN], udev[PATH_LEN + 16];
	struct uart_server u = { 0 };
	struct vox_err err = { 0 };
	struct vox_disp *d;
	uint8_t img[64 * 40];
	struct vox_rect at;
	pthread_t t;
	struct png p;
	int fd[2];

	fx_path(state, "u.png", png);
	snprintf(spec, sizeof(spec), "png:%s", png);
	u.d = vox_display_open(spec, &err);
	assert_non_null(u.d);
	assert_int_equal(vox_hop_fds(&hop, fd, &err), 0);
	assert_int_equal(ptsname_r(fd[0], dev, sizeof(dev)), 0);
	u.l = vox_uart_link(fd[0], &o);
	assert_non_null(u.l);
	assert_int_equal(pthread_create(&t, NULL, uart_serve, &u), 0);
	snprintf(udev, sizeof(udev), "uart:%s,115200", dev);
	d = vox_disp_open(udev, &err);
	if (!d)
		fail_msg("%s", err.msg);
	for (size_t i = 0; i < sizeof(img); i++)
		img[i] = (uint8_t)(i * 3);
	assert_int_equal(vox_disp_image(d, img, 64, 40, &err), 0);
	assert_int_equal(vox_disp_lut(d, NULL, 1, &err), 0);
	assert_int_equal(vox_disp_close(d, &err), 0);
	pthread_join(t, NULL);
	assert_int_equal(u.rc, 0);   /* ended with quit */
	vox_link_free(u.l);
	close(fd[1]);
	assert_int_equal(vox_display_close(u.d, NULL), 0);
	p = png_read(png);
	assert_int_equal(vox_tfg_place(64, 40, &at, NULL), 0);
	for (uint32_t y = 0; y < 40; y++)
		for (uint32_t x = 0; x < 64; x++) {
			uint8_t c[3];

			rgb(&p, at.x + x, at.y + y, c);
			assert_int_equal(c[0], 255 - img[y * 64 + x]);   /* LUT 1: inverse grey */
		}
	vox_free(p.pix);
}

/* voxrender --display: every frame on the screen, with or without -o. */
static void test_display_voxrender_shows_its_frame(void **state)
{
	char screen[PATH_LEN], ref[PATH_LEN], args[3 * PATH_LEN];
	struct vox_rect at;
	struct png s, r;

	fx_path(state, "vr.png", screen);
	fx_path(state, "ref.png", ref);
	snprintf(args, sizeof(args), "phantom:head --mode mip --rot 0,30,0 --lut 3 --display png:%s",
		 screen);
	run("voxrender", args);
	snprintf(args, sizeof(args), "phantom:head --mode mip --rot 0,30,0 --lut 3 -o %s", ref);
	run("voxrender", args);
	s = png_read(screen);
	r = png_read(ref);
	assert_int_equal(vox_tfg_place(r.w, r.h, &at, NULL), 0);
	for (uint32_t y = 0; y < r.h; y++)
		for (uint32_t x = 0; x < r.w; x++) {
			uint8_t a[3], b[3];

			rgb(&s, at.x + x, at.y + y, a);
			rgb(&r, x, y, b);
			if (memcmp(a, b, 3))
				fail_msg("pixel (%u, %u) differs", x, y);
		}
	vox_free(s.pix);
	vox_free(r.pix);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_display_voxroot_render_appears_through_lut_2_where_documented,
						fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_display_root_session_leaves_the_screen_of_the_direct_calls,
						fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_display_over_tcp_to_voxtfg_gives_the_same_screen,
						fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_display_own_lut_loads_into_the_slot_in_use_and_is_undone,
						fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_display_complaints_are_warnings_and_a_lost_display_is_detached,
						fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_display_bad_specs_are_named, fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_display_over_a_serial_line, fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_display_cluster_files_display_statement_is_used,
						fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_display_voxrender_shows_its_frame, fx_setup,
						teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
