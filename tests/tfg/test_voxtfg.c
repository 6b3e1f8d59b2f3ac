/*
 * test_voxtfg.c - voxtfg as a program: served over TCP on 127.0.0.1 with
 * the png backend, the scripted sequence of tests/tfg/golden/sequence.txt
 * gives sequence.png exactly; one root after another, a second root
 * refused while one is served, SIGTERM ending the service; the cluster
 * file's display statement; bad command lines.
 *
 * VOX_GOLDEN=write rewrites the golden PNG from this run (sequence.txt
 * says when that is right).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/geometry.h"
#include "common/png.h"
#include "link/link.h"
#include "link/hop.h"
#include "link/portreport.h"
#include "link/uart.h"
#include "link/tcp.h"
#include "tfg/layout.h"
#include "support/cluster.h"
#include "support/fixture.h"
#include "support/program.h"
#include "support/tfg.h"

#define GOLDEN_DIR "tests/tfg/golden"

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

/* Start voxtfg with @args (NULL-terminated); returns the port it listens on. */
static uint16_t voxtfg(const char *const *args)
{
	return tfg_start(args, NULL, &started);
}

/* Wait for voxtfg to exit; its status. */
static int reap(void)
{
	int st;

	assert_int_equal(waitpid(started, &st, 0), started);
	started = 0;
	return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

/* A root's link to the display at @port, hello said.  NULL with @err on a refusal. */
static struct vox_link *root_link(uint16_t port, struct vox_err *err)
{
	struct vox_link_opts o = { .node = VOX_NODE_ROOT, .timeout_ms = 5000 * cluster_time_scale() };
	struct vox_link *l = vox_tcp_connect("127.0.0.1", port, &o, NULL, o.timeout_ms, err);

	assert_non_null(l);
	if (vox_link_hello(l, VOX_ROLE_ROOT, o.timeout_ms, NULL, err)) {
		vox_link_free(l);
		return NULL;
	}
	return l;
}

/*
 * The next root: a display still closing the last session refuses for a
 * moment (its refuser stops after quit's echo), so try again for 3 s as
 * the root's display client does.
 */
static struct vox_link *next_root(uint16_t port)
{
	struct vox_err err = { 0 };
	struct vox_link *l = NULL;

	for (int i = 0; i < 30 * cluster_time_scale() && !l; i++) {
		l = root_link(port, &err);
		if (!l && err.code != -ECONNREFUSED)
			fail_msg("hello: %s", err.msg);
		if (!l)
			usleep(100 * 1000);
	}
	if (!l)
		fail_msg("still refused: %s", err.msg);
	return l;
}

static void send_msg(struct vox_link *l, const struct vox_msg *m)
{
	assert_int_equal(vox_link_send_msg(l, VOX_NODE_DISPLAY, m, -1), 0);
}

/* Quit and its echo; no `message` before it (every command was carried out). */
static void quit(struct vox_link *l)
{
	struct vox_msg m = { .type = VOX_MSG_QUIT };
	struct vox_link_msg raw;

	send_msg(l, &m);
	assert_int_equal(vox_link_recv_msg(l, &raw, &m, -1), 0);
	if (m.type == VOX_MSG_MESSAGE)
		fail_msg("the display said: %.*s", (int)m.u.text.len, m.u.text.text);
	assert_int_equal(m.type, VOX_MSG_QUIT);
	vox_link_free(l);
}

/* ---- the sequence player --------------------------------------------------- */

static uint8_t bulk[768 * 768];

/* Integer field @i of @w (failing the test on a non-number). */
static long field(char **w, int nw, int i, const char *line)
{
	char *end;
	long v;

	if (i >= nw)
		fail_msg("sequence: '%s': field %d missing", line, i);
	v = strtol(w[i], &end, 10);
	if (*end)
		fail_msg("sequence: '%s': '%s' is not a number", line, w[i]);
	return v;
}

/* Split @line into words ("quoted" words keep their blanks). */
static int words(char *line, char **w, int max)
{
	int n = 0;

	for (char *s = line; *s && n < max;) {
		while (*s == ' ' || *s == '\t')
			s++;
		if (!*s || *s == '#')
			break;
		if (*s == '"') {
			w[n++] = ++s;
			s += strcspn(s, "\"");
		} else {
			w[n++] = s;
			s += strcspn(s, " \t");
		}
		if (*s)
			*s++ = '\0';
	}
	return n;
}

static void play_data(struct vox_link *l, struct vox_msg *m, char **w, int nw, const char *line)
{
	if (m->type == VOX_MSG_TFG_LOAD_IMAGE) {
		uint32_t iw = (uint32_t)field(w, nw, 1, line), ih = (uint32_t)field(w, nw, 2, line);

		assert_true((uint64_t)iw * ih <= sizeof(bulk));
		for (uint32_t y = 0; y < ih; y++)
			for (uint32_t x = 0; x < iw; x++)
				bulk[y * iw + x] = (uint8_t)(x + 2 * y);
		/* in bands of 64 rows, as a node streams rows */
		for (uint32_t r = 0; r < ih; r += 64) {
			m->u.lines = (struct vox_msg_lines){ 0, iw, ih, r, ih - r < 64 ? ih - r : 64,
							     bulk + (size_t)r * iw };
			send_msg(l, m);
		}
		return;
	}
	if (m->type == VOX_MSG_TFG_LOAD_SLICE) {
		uint32_t dx = (uint32_t)field(w, nw, 1, line), dy = (uint32_t)field(w, nw, 2, line);

		for (uint32_t y = 0; y < dy; y++)
			for (uint32_t x = 0; x < dx; x++) {
				long ex = (long)x - dx / 2, ey = (long)y - dy / 2;
				bulk[y * dx + x] = (uint8_t)(8 * (long)sqrt((double)(ex * ex + ey * ey)));
			}
		m->u.slice = (struct vox_msg_slice){ 0, (uint32_t)field(w, nw, 3, line), dx, dy, bulk };
	} else if (m->type == VOX_MSG_TFG_LOAD_HISTOGRAM) {
		for (int i = 0; i < 256; i++)
			m->u.histogram.bins[i] = (uint64_t)(i * (255 - i));
	} else {   /* tfg.load.lut N inverse */
		m->u.lut.lut = (uint8_t)field(w, nw, 1, line);
		for (int i = 0; i < 256; i++)
			m->u.lut.r[i] = m->u.lut.g[i] = m->u.lut.b[i] = (uint8_t)(255 - i);
	}
	send_msg(l, m);
}

static void play_params(struct vox_link *l, struct vox_msg *m, char **w, int nw, const char *line)
{
	struct vox_tfg_params p = { .angle_cdeg = { (int32_t)field(w, nw, 1, line),
						    (int32_t)field(w, nw, 2, line),
						    (int32_t)field(w, nw, 3, line) } };
	int mode = nw > 4 ? vox_mode_parse(w[4]) : -1;

	if (mode < 0 || nw != 9)
		fail_msg("sequence: '%s': AX AY AZ MODE THRESHOLD LUT ZCUT DESC", line);
	vox_tfg_params_axes(&p);
	memcpy(m->u.params.angle_cdeg, p.angle_cdeg, sizeof(p.angle_cdeg));
	memcpy(m->u.params.axis, p.axis, sizeof(p.axis));
	m->u.params.mode = (uint8_t)mode;
	m->u.params.threshold = (uint8_t)field(w, nw, 5, line);
	m->u.params.lut = (uint8_t)field(w, nw, 6, line);
	m->u.params.zcut = (uint32_t)field(w, nw, 7, line);
	snprintf(m->u.params.desc, sizeof(m->u.params.desc), "%s", w[8]);
	send_msg(l, m);
}

/* One line of the sequence as its message. */
static void play_line(struct vox_link *l, char *line)
{
	char copy[512], *w[12];
	int nw, type, kind;
	struct vox_msg m = { 0 };

	snprintf(copy, sizeof(copy), "%s", line);
	nw = words(line, w, 12);
	if (nw == 0)
		return;
	type = vox_msg_lookup(w[0]);
	if (type < 0)
		fail_msg("sequence: '%s': unknown message", copy);
	m.type = (uint16_t)type;
	kind = vox_msg_kind(m.type);
	if (type == VOX_MSG_TFG_LOAD_PARAMS)
		return play_params(l, &m, w, nw, copy);
	if (type == VOX_MSG_TFG_LOAD_IMAGE || type == VOX_MSG_TFG_LOAD_SLICE ||
	    type == VOX_MSG_TFG_LOAD_HISTOGRAM || type == VOX_MSG_TFG_LOAD_LUT)
		return play_data(l, &m, w, nw, copy);
	if (kind == VOX_KIND_BYTE)
		m.u.byte.value = (uint8_t)field(w, nw, 1, copy);
	else if (kind == VOX_KIND_BOX)
		m.u.box = (struct vox_msg_box){ (int32_t)field(w, nw, 1, copy),
						(int32_t)field(w, nw, 2, copy),
						(uint32_t)field(w, nw, 3, copy),
						(uint32_t)field(w, nw, 4, copy),
						(uint8_t)field(w, nw, 5, copy) };
	else if (kind == VOX_KIND_LINE)
		m.u.line = (struct vox_msg_line){ (int32_t)field(w, nw, 1, copy),
						  (int32_t)field(w, nw, 2, copy),
						  (int32_t)field(w, nw, 3, copy),
						  (int32_t)field(w, nw, 4, copy),
						  (uint8_t)field(w, nw, 5, copy) };
	else if (kind == VOX_KIND_STRING && nw == 6)
		m.u.string = (struct vox_msg_string){ (int32_t)field(w, nw, 1, copy),
						      (int32_t)field(w, nw, 2, copy),
						      (uint8_t)field(w, nw, 3, copy),
						      (uint8_t)field(w, nw, 4, copy),
						      (uint16_t)strlen(w[5]), w[5] };
	else if (kind != VOX_KIND_REQUEST)
		fail_msg("sequence: '%s': fields not understood", copy);
	send_msg(l, &m);
}

static void play_file(struct vox_link *l, const char *path)
{
	size_t n;
	char *text = (char *)fx_read_file(path, &n), *save = NULL;

	text = realloc(text, n + 1);
	text[n] = '\0';
	for (char *line = strtok_r(text, "\n", &save); line; line = strtok_r(NULL, "\n", &save))
		play_line(l, line);
	free(text);
}

static void same_png(const char *got, const char *want)
{
	uint8_t *a, *b;
	uint32_t aw, ah, bw, bh;
	unsigned ac, bc;
	struct vox_err err = { 0 };

	if (vox_png_read(got, &a, &aw, &ah, &ac, &err))
		fail_msg("%s", err.msg);
	if (vox_png_read(want, &b, &bw, &bh, &bc, &err))
		fail_msg("%s (regenerate: VOX_GOLDEN=write)", err.msg);
	assert_int_equal(aw, bw);
	assert_int_equal(ah, bh);
	assert_int_equal(ac, bc);
	for (size_t i = 0; i < (size_t)aw * ah * ac; i++)
		if (a[i] != b[i])
			fail_msg("%s differs from %s first at pixel (%zu, %zu)", got, want,
				 i / ac % aw, i / ac / aw);
	vox_free(a);
	vox_free(b);
}

static void test_voxtfg_plays_the_golden_sequence_over_tcp(void **state)
{
	char png[PATH_LEN], spec[PATH_LEN + 8];
	const char *golden = GOLDEN_DIR "/sequence.png";
	const char *args[] = { "--listen", "127.0.0.1:0", "--backend", spec, "--once", NULL };
	struct vox_err err = { 0 };
	struct vox_link *l;
	uint16_t port;

	fx_path(state, "screen.png", png);
	snprintf(spec, sizeof(spec), "png:%s", png);
	port = voxtfg(args);
	l = root_link(port, &err);
	if (!l)
		fail_msg("hello: %s", err.msg);
	play_file(l, GOLDEN_DIR "/sequence.txt");
	quit(l);
	assert_int_equal(reap(), 0);   /* --once: the session's quit ends it */
	if (getenv("VOX_GOLDEN") && !strcmp(getenv("VOX_GOLDEN"), "write")) {
		size_t n;
		uint8_t *bytes = fx_read_file(png, &n);

		fx_write_file(golden, bytes, n);
		free(bytes);
	}
	same_png(png, golden);
}

/* One root after another; a second root while one is served is refused; SIGTERM ends it. */
static void test_voxtfg_serves_root_after_root_and_refuses_a_second(void **state)
{
	char png[PATH_LEN], spec[PATH_LEN + 16];
	const char *args[] = { "--listen", "127.0.0.1:0", "--backend", spec, NULL };
	struct vox_msg m = { .type = VOX_MSG_TFG_MEM_PRESET };
	struct vox_err err = { 0 };
	struct vox_link *a, *b;
	uint8_t *pix;
	uint32_t w, h;
	unsigned ch;
	uint16_t port;

	fx_path(state, "s.png", png);
	snprintf(spec, sizeof(spec), "png:%s,320x200", png);
	port = voxtfg(args);
	a = root_link(port, &err);
	assert_non_null(a);
	assert_null(root_link(port, &err));
	assert_int_equal(err.code, -ECONNREFUSED);
	assert_non_null(strstr(err.msg, "serving another root"));
	m.u.byte.value = 77;
	send_msg(a, &m);
	quit(a);
	assert_int_equal(vox_png_read(png, &pix, &w, &h, &ch, NULL), 0);
	assert_int_equal(w, 320);
	assert_int_equal(pix[0], 77);
	vox_free(pix);
	/* the next root; it vanishes without quit, and the display is still there */
	b = next_root(port);
	vox_link_free(b);
	b = next_root(port);
	m.u.byte.value = 33;
	send_msg(b, &m);
	quit(b);
	assert_int_equal(kill(started, SIGTERM), 0);
	assert_int_equal(reap(), 0);
	assert_int_equal(vox_png_read(png, &pix, &w, &h, &ch, NULL), 0);
	assert_int_equal(pix[0], 33);
	vox_free(pix);
}

/*
 * --tty: voxtfg opens one end of a pty pair by its name, as it opens a
 * serial device; the test is the root on the other end.  Until voxtfg has
 * opened its end, a hello may go unanswered: the root says it again.
 */
static void test_voxtfg_serves_over_a_serial_line(void **state)
{
	struct vox_cluster_hop hop = { .kind = VOX_HOP_UART, .baud = 115200 };
	struct vox_link_opts o = { .node = VOX_NODE_ROOT, .timeout_ms = 5000 * cluster_time_scale() };
	char png[PATH_LEN], spec[PATH_LEN + 16], dev[PATH_LEN], path[PATH_LEN];
	struct vox_msg m = { .type = VOX_MSG_TFG_MEM_PRESET, .u.byte.value = 200 };
	struct vox_err err = { 0 };
	struct vox_link *l;
	uint8_t *pix;
	uint32_t w, h;
	unsigned ch;
	int fd[2], rc = -1;

	fx_path(state, "tty.png", png);
	snprintf(spec, sizeof(spec), "png:%s,64x64", png);
	assert_int_equal(vox_hop_fds(&hop, fd, &err), 0);
	assert_int_equal(ptsname_r(fd[0], dev, sizeof(dev)), 0);
	program_path("voxtfg", path);
	started = fork();
	assert_true(started >= 0);
	if (started == 0) {
		const char *qemu = getenv("QEMU_RUN");
		const char *argv[12];
		int n = 0;

		if (qemu && qemu[0])
			argv[n++] = qemu;
		argv[n++] = path;
		argv[n++] = "--tty";
		argv[n++] = dev;
		argv[n++] = "--baud";
		argv[n++] = "115200";
		argv[n++] = "--backend";
		argv[n++] = spec;
		argv[n++] = "--once";
		argv[n] = NULL;
		execvp(argv[0], (char **)argv);
		_exit(127);
	}
	l = vox_uart_link(fd[0], &o);
	assert_non_null(l);
	/*
	 * One hello: the serial link's ARQ sends it again until voxtfg, still
	 * starting, has opened its end and acknowledged it (a hello per try
	 * would each be delivered and answered, and the answers would queue
	 * up before quit's echo).
	 */
	rc = vox_link_hello(l, VOX_ROLE_ROOT, 10000 * cluster_time_scale(), NULL, &err);
	if (rc)
		fail_msg("no hello over the pty: %s", err.msg);
	send_msg(l, &m);
	quit(l);   /* frees the link and its end */
	assert_int_equal(reap(), 0);
	close(fd[1]);
	assert_int_equal(vox_png_read(png, &pix, &w, &h, &ch, NULL), 0);
	assert_int_equal(w, 64);
	assert_int_equal(pix[64 * 64 - 1], 200);
	vox_free(pix);
}

/* --config: the cluster file's display statement says where to listen. */
static void test_voxtfg_listens_where_the_cluster_files_display_statement_says(void **state)
{
	char conf[PATH_LEN], png[PATH_LEN], spec[PATH_LEN + 8], text[128];
	const char *args[] = { "--config", conf, "--backend", spec, "--once", NULL };
	struct vox_err err = { 0 };
	struct vox_link *l;
	uint16_t port;
	int lfd;

	/* a free port: the kernel's choice, given back */
	lfd = vox_tcp_listen("127.0.0.1", 0, &port, NULL);
	assert_true(lfd >= 0);
	close(lfd);
	fx_path(state, "c.conf", conf);
	fx_path(state, "c.png", png);
	snprintf(spec, sizeof(spec), "png:%s", png);
	snprintf(text, sizeof(text), "board 0 cores 1 link pair\ndisplay link tcp 127.0.0.1:%u\n",
		 port);
	fx_write_file(conf, text, strlen(text));
	assert_int_equal(voxtfg(args), port);
	l = root_link(port, &err);
	if (!l)
		fail_msg("%s", err.msg);
	quit(l);
	assert_int_equal(reap(), 0);
}

/* A command line voxtfg cannot serve: exit 1 and a message saying why. */
static void test_voxtfg_bad_command_lines_fail_naming_the_problem(void **state)
{
	static const struct { const char *args, *says; } cases[] = {
		{ "--listen 127.0.0.1:0", "--backend" },
		{ "--listen 0 --tty /dev/null --backend png:x.png", "one of --listen, --tty, --config" },
		{ "--backend png:x.png", "one of --listen" },
		{ "--listen 127.0.0.1:0 --backend vga:0", "vga:0" },
		{ "--listen 127.0.0.1:0 --backend fbdev:/dev/null", "/dev/null" },
		{ "--listen 1.2.3.4.5:99999 --backend png:x.png", "99999" },
		{ "--tty /dev/null --baud 12345 --backend png:x.png", "--baud 12345" },
		{ "--listen 0 --baud 9600 --backend png:x.png", "--baud/--rtscts: for --tty" },
		{ "--config /nonexistent.conf --backend png:x.png", "/nonexistent.conf" },
	};
	char out[PATH_LEN], cmd[2 * PATH_LEN + 256], conf[PATH_LEN];

	fx_path(state, "stderr", out);
	fx_path(state, "nodisplay.conf", conf);
	fx_write_file(conf, "board 0 cores 1 link pair\n", 26);
	for (size_t i = 0; i <= sizeof(cases) / sizeof(cases[0]); i++) {
		char args[2 * PATH_LEN + 96];
		size_t n;
		char *text;
		int st;

		if (i < sizeof(cases) / sizeof(cases[0]))
			snprintf(args, sizeof(args), "%s 2>%s", cases[i].args, out);
		else
			snprintf(args, sizeof(args), "--config %s --backend png:x.png 2>%s", conf, out);
		program_command(cmd, sizeof(cmd), "voxtfg", args);
		st = system(cmd);
		assert_true(WIFEXITED(st));
		assert_int_equal(WEXITSTATUS(st), 1);
		text = (char *)fx_read_file(out, &n);
		text = realloc(text, n + 1);
		text[n] = '\0';
		if (!strstr(text, "voxtfg: ") ||
		    !strstr(text, i < sizeof(cases) / sizeof(cases[0]) ? cases[i].says
									 : "no display statement"))
			fail_msg("case %zu: stderr \"%s\"", i, text);
		free(text);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_voxtfg_plays_the_golden_sequence_over_tcp,
						fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_voxtfg_serves_root_after_root_and_refuses_a_second,
						fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_voxtfg_serves_over_a_serial_line, fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_voxtfg_listens_where_the_cluster_files_display_statement_says,
						fx_setup, teardown),
		cmocka_unit_test_setup_teardown(test_voxtfg_bad_command_lines_fail_naming_the_problem,
						fx_setup, teardown),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
