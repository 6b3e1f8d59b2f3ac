/*
 * console.c - voxroot's interactive console (console.h).
 *
 * Every pass of the loop draws the whole screen afresh into the screen's
 * back grid and flushes: screen.h sends only the cells that differ, so
 * the drawing code never has to know what changed (a moved highlight
 * costs two menu lines, a new frame time one status line).
 *
 * The interactive states speak the command language too: an arrow in the
 * rotate state is the line "turn 0,10,0; render", so what the console does
 * is what a script or the autopilot can say.  Slice browsing renders the
 * one slice as the VOI (the root has no display and no slice statistics
 * to show); the VOI found on entering is set again on leaving.
 */
#include "console.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "common/alloc.h"
#include "link/link.h"
#include "root/keys.h"
#include "root/menu.h"
#include "root/menus.h"
#include "root/preview.h"
#include "root/screen.h"

#define STATUS_ROW 2
#define STATUS_COL 38
#define STATUS_W   42
#define STATE_ROW  15
#define DEBUG_ROW  18
#define IMAGE_ROW  2          /* in a state, the image where the menu was */
#define IMAGE_COL  2
#define IMAGE_H    12
#define IMAGE_W    34
#define QUEUE_MAX  8          /* node messages waiting for their window */
#define WIN_TEXT   (VOX_ERR_LEN + 64)
#define IDLE_MS    500        /* how often an idle console looks at the window size */
#define PILOT_MS   300        /* the autopilot's pause between steps (keys are read meanwhile) */
#define PROGRESS_PCT 5        /* a progress line is redrawn after 5 % more ... */
#define PROGRESS_MS  100      /* ... or 100 ms, whichever comes first, not more often */
#define HIST_COLS  64         /* the histogram window: 256 bins summed by 4 */
#define HIST_H     10         /* rows of bars */
#define LUT_BAR    32         /* the LUT edit state's colour bar: entries around the one edited */
#define LOD_REPEAT_MS 150     /* a rotate key this soon after the last one's frame is a held key */
#define LOD_QUIET_MS  300     /* no key for this long after a coarse frame: the full one follows */

static const char ramp[] = " .:-=+*#%@";   /* the ASCII preview's, by luminance */

static const char leave_seq[] = "\033[0m\033[2J\033[H\033[?25h";

struct note {
	char title[80];
	char text[WIN_TEXT];
};

struct console {
	struct vox_root *r;
	struct vox_term *t;
	struct vox_screen *s;
	unsigned rows, cols;
	struct vox_menu menu;
	struct vox_keys keys;
	int state;                       /* enum vox_console_state */
	uint32_t slice;                  /* VOX_STATE_SLICE: the slice shown */
	uint32_t lut_i, lut_ch;          /* VOX_STATE_LUT: the entry and channel (0 R, 1 G, 2 B) */
	bool had_voi;                    /* VOX_STATE_SLICE: the VOI found on entering */
	struct vox_voi voi;
	bool win;                        /* a window is open: notes[0] */
	struct note notes[QUEUE_MAX];    /* the open window first, then those waiting */
	unsigned nnotes, dropped;
	bool debug;
	bool hist;                       /* the histogram window is open */
	bool pilot;                      /* the autopilot runs */
	const char *const *demo;         /* its script (menus.h) */
	unsigned ndemo, pilot_next, pilot_done, pilot_round;
	long pilot_due;                  /* when its next step runs (now_ms) */
	bool keys_waiting;               /* more input follows the key being handled */
	long rotated_ms;                 /* when the last rotate key's frame was done (now_ms) */
	bool lod_due;                    /* the shown frame is coarse: the full one is owed */
	char progress[48];               /* a long command's progress ("load  37%"), "" if none */
	unsigned progress_pct;
	long progress_ms;
	unsigned long commands, errors, keys_in, bytes_out, messages;
	char last[VOX_PROMPT_MAX + 64];  /* the last command line run */
};

static long now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec * 1000L + ts.tv_nsec / 1000000L;
}

static void leave_state(struct console *c);

/* ---- output ---- */

static int out(struct console *c, const void *buf, size_t len)
{
	c->bytes_out += len;
	return vox_term_write(c->t, buf, len);
}

static int beep(struct console *c)
{
	return out(c, "\a", 1);
}

/* ---- windows: errors, node messages, refusals ---- */

static void note_push(struct console *c, const char *title, const char *text)
{
	struct note *n;

	if (c->nnotes == QUEUE_MAX) {
		c->dropped++;
		return;
	}
	n = &c->notes[c->nnotes++];
	snprintf(n->title, sizeof(n->title), "%s", title);
	snprintf(n->text, sizeof(n->text), "%s", text);
	c->win = true;
}

static void note_pop(struct console *c)
{
	if (!c->nnotes)
		return;
	memmove(&c->notes[0], &c->notes[1], (c->nnotes - 1) * sizeof(c->notes[0]));
	c->nnotes--;
	c->win = c->nnotes > 0;
}

static void on_message(void *arg, uint16_t node, const char *sender, const char *text)
{
	struct console *c = arg;
	char title[80];

	c->messages++;
	snprintf(title, sizeof(title), "Message from node %u (%.40s)", node,
		 sender && sender[0] ? sender : "?");
	note_push(c, title, text ? text : "");
}

static void on_warning(void *arg, const char *text)
{
	note_push(arg, "Warning", text);
}

/* A command's results (region, distance) in a window, as a node's message is. */
static void on_result(void *arg, const char *line)
{
	note_push(arg, "Result", line);
}

/* The open window, centred, its text wrapped at blanks where it can be. */
static void draw_window(struct console *c)
{
	const struct note *n = &c->notes[0];
	unsigned w = c->cols < 70 ? c->cols : 70, inner = w - 4, h = 8;
	unsigned row = c->rows > h ? (c->rows - h) / 2 : 0, col = (c->cols - w) / 2;
	const char *p = n->text;
	char line[80];

	vox_screen_box(c->s, row, col, h, w, 0);
	vox_screen_put(c->s, row + 1, col + 2, n->title, VOX_ATTR_BOLD);
	for (unsigned l = 0; l < 4 && *p; l++) {
		size_t len = strlen(p), cut = len;

		if (len > inner) {
			cut = inner;
			while (cut > inner / 2 && p[cut] != ' ')
				cut--;
			if (p[cut] != ' ')
				cut = inner;
		}
		snprintf(line, sizeof(line), "%.*s", (int)cut, p);
		vox_screen_put(c->s, row + 2 + l, col + 2, line, 0);
		p += cut;
		while (*p == ' ')
			p++;
	}
	vox_screen_put(c->s, row + h - 2, col + 2, "any key closes", VOX_ATTR_REVERSE);
	vox_screen_cursor(c->s, row + h - 2, col + 2, false);
}

/* ---- commands ---- */

/* Run @line; a failure opens the error window.  Returns vox_root_run's code. */
static int run(struct console *c, const char *line)
{
	struct vox_err err = { 0 };
	int rc;

	c->commands++;
	snprintf(c->last, sizeof(c->last), "%s", line);
	rc = vox_root_run(c->r, line, &err);
	c->progress[0] = '\0';
	if (rc) {
		c->errors++;
		note_push(c, "Error", err.msg[0] ? err.msg : strerror(-rc));
	}
	return rc;
}

/* ---- drawing ---- */

static void status_line(struct console *c, unsigned i, const char *name, const char *value)
{
	char line[STATUS_W + 8];

	/* cut to the status box: a long object or cluster spec shows its start */
	snprintf(line, sizeof(line), "%-8s%.*s", name, (int)(sizeof(line) - 9), value);
	line[STATUS_W - 2] = '\0';
	vox_screen_put(c->s, STATUS_ROW + 1 + i, STATUS_COL + 1, line, 0);
}

static void draw_status(struct console *c)
{
	const struct vox_root_settings *st = vox_root_settings(c->r);
	char v[VOX_ROOT_SPEC_MAX + 64];
	unsigned i = 0;

	vox_screen_box(c->s, STATUS_ROW, STATUS_COL, 13, STATUS_W, 0);
	vox_screen_put(c->s, STATUS_ROW, STATUS_COL + 2, "Settings", VOX_ATTR_BOLD);
	status_line(c, i++, "Object", st->object[0] ? st->object : "(none)");
	snprintf(v, sizeof(v), "%ux%ux%u", st->dx, st->dy, st->dz);
	if (st->windowed)
		snprintf(v + strlen(v), sizeof(v) - strlen(v), "  window %g:%g%s", st->window.lo,
			 st->window.hi, st->window.automatic ? " auto" : "");
	status_line(c, i++, "Size", st->dx ? v : "-");
	status_line(c, i++, "Cluster", st->cluster[0] ? st->cluster : "this process");
	snprintf(v, sizeof(v), "%s  method %s", vox_mode_name(st->mode) ? vox_mode_name(st->mode) : "?",
		 vox_method_name(st->method) ? vox_method_name(st->method) : "?");
	status_line(c, i++, "Mode", v);
	snprintf(v, sizeof(v), "%g,%g,%g  step %g", st->rot[0], st->rot[1], st->rot[2], st->step);
	status_line(c, i++, "Angles", v);
	snprintf(v, sizeof(v), "%u  zcut %u  cue %u", st->threshold, st->zcut, st->cue);
	status_line(c, i++, "Thresh", v);
	snprintf(v, sizeof(v), "%u  slabs %u  skip %s", st->size, st->slabs,
		 st->skip_empty ? "yes" : "no");
	status_line(c, i++, "Image", v);
	if (st->have_voi)
		snprintf(v, sizeof(v), "%u:%u,%u:%u,%u:%u", st->voi.x0, st->voi.x1, st->voi.y0,
			 st->voi.y1, st->voi.z0, st->voi.z1);
	status_line(c, i++, "VOI", st->have_voi ? v : "all");
	snprintf(v, sizeof(v), "%u  add %s  gamma %g", st->lut, st->add ? "yes" : "no", st->gamma);
	status_line(c, i++, "LUT", v);
	snprintf(v, sizeof(v), "%.1f ms%s  rate %u  lod %s", st->last_ms,
		 st->coarse ? " coarse" : "", st->rate ? st->rate : VOX_METHOD_RATE_DEFAULT,
		 st->lod ? "on" : "off");
	status_line(c, i++, "Frame", v);
	status_line(c, i++, "Display", st->display[0] ? st->display : "none");
}

static unsigned luminance(const struct vox_lut *l, unsigned i)
{
	return (299u * l->r[i] + 587u * l->g[i] + 114u * l->b[i]) / 1000u;
}

/*
 * The LUT edit state: the entry's values, the channel being changed in
 * brackets, and an ASCII colour bar of the entries around it (each one
 * cell of the preview's luminance ramp; the screen has no colours), the
 * edited entry in reverse video.
 */
static void draw_lut(struct console *c)
{
	static const char names[3] = { 'R', 'G', 'B' };
	const struct vox_lut *l = vox_root_lut(c->r);
	uint32_t first = c->lut_i < LUT_BAR / 2 ? 0 : c->lut_i - LUT_BAR / 2;
	char line[160], bar[LUT_BAR + 1], one[2] = { 0, 0 };
	unsigned v[3], n = 0;

	if (!l)
		return;
	v[0] = l->r[c->lut_i];
	v[1] = l->g[c->lut_i];
	v[2] = l->b[c->lut_i];
	n = (unsigned)snprintf(line, sizeof(line), "LUT EDIT  entry %u ", c->lut_i);
	for (unsigned ch = 0; ch < 3; ch++)
		n += (unsigned)snprintf(line + n, sizeof(line) - n, " %c%c %u%c",
					ch == c->lut_ch ? '[' : ' ', names[ch], v[ch],
					ch == c->lut_ch ? ']' : ' ');
	vox_screen_put(c->s, STATE_ROW, 2, line, VOX_ATTR_BOLD);
	vox_screen_put(c->s, STATE_ROW + 1, 2,
		       "Up/Down: entry  Left/Right: R/G/B  +/-: 1  PgUp/PgDn: 16  Esc: back", 0);
	first = first + LUT_BAR > 256 ? 256 - LUT_BAR : first;
	for (unsigned i = 0; i < LUT_BAR; i++)
		bar[i] = ramp[luminance(l, first + i) * (sizeof(ramp) - 2) / 255];
	bar[LUT_BAR] = '\0';
	snprintf(line, sizeof(line), "entries %3u..%-3u |%s|", first, first + LUT_BAR - 1, bar);
	vox_screen_put(c->s, STATE_ROW + 2, 2, line, 0);
	one[0] = bar[c->lut_i - first];
	vox_screen_put(c->s, STATE_ROW + 2, 2 + 18 + (c->lut_i - first), one, VOX_ATTR_REVERSE);
}

static void draw_state(struct console *c)
{
	const struct vox_root_settings *st = vox_root_settings(c->r);
	char line[160];
	const char *keys = NULL;

	if (c->progress[0]) {
		vox_screen_put(c->s, STATE_ROW, 2, c->progress, VOX_ATTR_BOLD);
		return;
	}
	if (c->pilot) {
		snprintf(line, sizeof(line), "AUTOPILOT step %u/%u  round %u  %.100s", c->pilot_done,
			 c->ndemo, c->pilot_round, c->pilot_done ? c->demo[c->pilot_done - 1] : "");
		vox_screen_put(c->s, STATE_ROW, 2, line, VOX_ATTR_BOLD);
		vox_screen_put(c->s, STATE_ROW + 1, 2, "F10: stop  @: quit  (other keys beep)", 0);
		return;
	}
	switch (c->state) {
	case VOX_STATE_LUT:
		draw_lut(c);
		return;
	case VOX_STATE_ROTATE:
		snprintf(line, sizeof(line), "ROTATE  angles %g,%g,%g  step %g  frame %.1f ms%s",
			 st->rot[0], st->rot[1], st->rot[2], st->step, st->last_ms,
			 st->coarse ? "  coarse" : "");
		keys = "Up/Down: x  Left/Right: y  PgUp/PgDn: z  L: level of detail  Esc: back";
		break;
	case VOX_STATE_ZCUT:
		snprintf(line, sizeof(line), "Z-CUT  zcut %u  frame %.1f ms", st->zcut, st->last_ms);
		keys = "Up/Down: 1 deeper/nearer  PgUp/PgDn: 10  Esc: back";
		break;
	case VOX_STATE_SLICE:
		snprintf(line, sizeof(line), "SLICE  %u of 0..%u  frame %.1f ms", c->slice,
			 st->dz ? st->dz - 1 : 0, st->last_ms);
		keys = "Up/Down: next/previous  PgUp/PgDn: 10  Home/End  Esc: back";
		break;
	default:
		return;
	}
	vox_screen_put(c->s, STATE_ROW, 2, line, VOX_ATTR_BOLD);
	vox_screen_put(c->s, STATE_ROW + 1, 2, keys, 0);
}

/* In a state: the last image as ASCII (preview.h) where the menu's box was. */
static void draw_image(struct console *c)
{
	uint32_t w, h;
	const uint8_t *pix = vox_root_image(c->r, &w, &h);
	const char *p, *end;
	char *text, line[IMAGE_W];
	size_t len;

	vox_screen_box(c->s, IMAGE_ROW, IMAGE_COL, IMAGE_H, IMAGE_W, 0);
	vox_screen_put(c->s, IMAGE_ROW, IMAGE_COL + 2, "Image", VOX_ATTR_BOLD);
	text = pix ? vox_preview(pix, w, h, vox_root_lut(c->r), IMAGE_W - 2, IMAGE_H - 2,
				 VOX_PREVIEW_ASCII, &len) : NULL;
	if (!text)
		return;
	p = text;
	for (unsigned row = 0; row < IMAGE_H - 2 && p < text + len; row++) {
		end = memchr(p, '\r', (size_t)(text + len - p));
		if (!end)
			end = text + len;
		snprintf(line, sizeof(line), "%.*s", (int)(end - p), p);
		vox_screen_put(c->s, IMAGE_ROW + 1 + row, IMAGE_COL + 1, line, 0);
		p = end + 2;
	}
	vox_free(text);
}

/*
 * The debug pane's error lines: what the link caught and sent again, and
 * the UART's error counters (TIOCGICOUNT; "not available" on a pty).
 */
static void draw_link_errors(struct console *c, const struct vox_link_stats *ls)
{
	const struct vox_line_counters *u = &ls->line;
	char uart[96], line[200];

	if (!ls->line_rc)
		snprintf(uart, sizeof(uart), "frame %u ovr %u par %u brk %u buf %u", u->frame,
			 u->overrun, u->parity, u->brk, u->buf_overrun);
	else if (ls->line_rc == -EOPNOTSUPP)
		snprintf(uart, sizeof(uart), "none (not a serial line)");
	else
		snprintf(uart, sizeof(uart), "not available (%s)", strerror(-ls->line_rc));
	snprintf(line, sizeof(line), "caught %llu  resent %llu  dup %llu  uart errors: %s",
		 (unsigned long long)(ls->decoder.bad_crc + ls->decoder.bad_mac +
				      ls->decoder.bad_header),
		 (unsigned long long)ls->arq.retransmits, (unsigned long long)ls->arq.duplicates,
		 uart);
	if (c->rows > DEBUG_ROW + 5)   /* the last row is the key line */
		vox_screen_put(c->s, DEBUG_ROW + 4, 2, line, 0);
}

/* The debug pane's link line: the root's link to the cluster, if work runs on one. */
static void draw_link(struct console *c)
{
	struct vox_link_stats ls = { 0 };
	char line[160];

	if (vox_root_link_stats(c->r, &ls)) {
		snprintf(line, sizeof(line), "link: none (work runs in this process)");
		vox_screen_put(c->s, DEBUG_ROW + 3, 2, line, 0);
		return;
	}
	snprintf(line, sizeof(line), "link  frames in %llu out %llu  bytes in %llu out %llu",
		 (unsigned long long)ls.frames_in, (unsigned long long)ls.frames_out,
		 (unsigned long long)ls.bytes_in, (unsigned long long)ls.bytes_out);
	vox_screen_put(c->s, DEBUG_ROW + 3, 2, line, 0);
	draw_link_errors(c, &ls);
}

/*
 * The histogram window: the last histogram's 256 bins summed by 4 into
 * 64 columns, each a bar of '#' on a log scale (log(1 + n) of the
 * largest column's; a phantom's background would flatten a linear one),
 * any non-empty column at least one cell high.
 */
static void draw_histogram(struct console *c)
{
	const uint64_t *bin = vox_root_histogram(c->r);
	unsigned w = HIST_COLS + 4, h = HIST_H + 5;
	unsigned row = c->rows > h ? (c->rows - h) / 2 : 0, col = c->cols > w ? (c->cols - w) / 2 : 0;
	uint64_t sum[HIST_COLS] = { 0 }, max = 0, total = 0;
	char line[128];

	if (!bin)
		return;
	for (unsigned i = 0; i < 256; i++) {
		sum[i / 4] += bin[i];
		total += bin[i];
	}
	for (unsigned x = 0; x < HIST_COLS; x++)
		max = sum[x] > max ? sum[x] : max;
	vox_screen_box(c->s, row, col, h, w, 0);
	snprintf(line, sizeof(line), "Histogram  %llu voxels, largest column %llu (log scale)",
		 (unsigned long long)total, (unsigned long long)max);
	vox_screen_put(c->s, row + 1, col + 2, line, VOX_ATTR_BOLD);
	for (unsigned x = 0; x < HIST_COLS && max; x++) {
		unsigned bar = sum[x] ? (unsigned)ceil(HIST_H * log1p((double)sum[x]) /
						       log1p((double)max)) : 0;
		for (unsigned y = 0; y < bar && y < HIST_H; y++)
			vox_screen_put(c->s, row + 1 + HIST_H - y, col + 2 + x, "#", 0);
	}
	snprintf(line, sizeof(line), "%-32s%-28s%s", "0", "128", "255");
	vox_screen_put(c->s, row + 2 + HIST_H, col + 2, line, 0);
	vox_screen_put(c->s, row + 3 + HIST_H, col + 2, "any key closes", VOX_ATTR_REVERSE);
	vox_screen_cursor(c->s, row + 3 + HIST_H, col + 2, false);
}

static void draw_debug(struct console *c)
{
	char line[VOX_PROMPT_MAX + 80];

	snprintf(line, sizeof(line), "DEBUG  commands %lu  errors %lu  keys %lu  messages %lu",
		 c->commands, c->errors, c->keys_in, c->messages);
	vox_screen_put(c->s, DEBUG_ROW, 2, line, 0);
	snprintf(line, sizeof(line), "bytes to the terminal %lu  screen %ux%u", c->bytes_out,
		 c->rows, c->cols);
	vox_screen_put(c->s, DEBUG_ROW + 1, 2, line, 0);
	snprintf(line, sizeof(line), "last: %s", c->last);
	vox_screen_put(c->s, DEBUG_ROW + 2, 2, line, 0);
	draw_link(c);
}

static void draw(struct console *c)
{
	vox_screen_clear(c->s);
	draw_status(c);
	draw_state(c);
	if (c->debug)
		draw_debug(c);
	/* after the rest: its parameter window lies on top */
	vox_menu_draw(&c->menu, c->s);
	if (c->state != VOX_STATE_NONE || c->pilot)
		draw_image(c);
	vox_screen_put(c->s, c->rows - 1, 0,
		       "F2-F7 or Esc 2-7: menus  arrows  Return  F9 demo  # debug  @ quit", 0);
	if (c->hist)
		draw_histogram(c);
	if (c->win)
		draw_window(c);
}

/* Follow the terminal's size, draw, send what changed. */
static int refresh(struct console *c, struct vox_err *err)
{
	unsigned rows, cols;
	const char *bytes;
	size_t len;

	vox_term_size(c->t, &rows, &cols);
	rows = rows > 500 ? 500 : rows;
	cols = cols > 500 ? 500 : cols;
	if (!c->s || rows != c->rows || cols != c->cols) {
		struct vox_screen *s = vox_screen_new(rows, cols);
		if (!s)
			return vox_err_set(err, -errno, "console: screen %ux%u: %s", rows, cols,
					   strerror(errno));
		vox_screen_free(c->s);
		c->s = s;
		c->rows = rows;
		c->cols = cols;
	}
	draw(c);
	bytes = vox_screen_flush(c->s, &len);
	if (!bytes)
		return vox_err_set(err, -ENOMEM, "console: out of memory");
	if (len && out(c, bytes, len))
		return vox_err_set(err, -EIO, "console: cannot write to the terminal");
	return 0;
}

/*
 * A long command's progress (root.h): "load  37%" on the state line, the
 * screen flushed at once, but only after PROGRESS_PCT more or PROGRESS_MS
 * since the last one, so a slow line is not flooded with redraws.
 */
static void on_progress(void *arg, const char *what, uint32_t done, uint32_t total)
{
	struct console *c = arg;
	uint64_t d = done > total ? total : done;
	unsigned pct = total ? (unsigned)(d * 100 / total) : 0;
	long t = now_ms();
	struct vox_err err = { 0 };

	if (c->progress[0] && (pct <= c->progress_pct ||
			       (pct < c->progress_pct + PROGRESS_PCT && t - c->progress_ms < PROGRESS_MS)))
		return;
	snprintf(c->progress, sizeof(c->progress), "%.20s %3u%%", what ? what : "work", pct);
	c->progress_pct = pct;
	c->progress_ms = t;
	refresh(c, &err);   /* a terminal that fails fails the loop's next refresh too */
}

/* ---- the autopilot ---- */

static void pilot_start(struct console *c)
{
	leave_state(c);
	c->pilot = true;
	c->pilot_next = 0;
	c->pilot_done = 0;
	c->pilot_round = 1;
	c->pilot_due = now_ms();
}

/* Run the demo's next step once its pause is over; a failing step stops the autopilot. */
static void pilot_tick(struct console *c)
{
	if (!c->pilot || now_ms() < c->pilot_due || vox_root_quitting(c->r))
		return;
	c->pilot_done = c->pilot_next + 1;
	if (run(c, c->demo[c->pilot_next])) {
		c->pilot = false;
		return;
	}
	c->pilot_next = (c->pilot_next + 1) % c->ndemo;
	if (!c->pilot_next)
		c->pilot_round++;
	c->pilot_due = now_ms() + PILOT_MS;
}

/* While the autopilot runs: F10 stops it, '@' quits, Ctrl-L redraws, anything else beeps. */
static int pilot_key(struct console *c, const struct vox_key *k)
{
	if (k->code == VOX_KEY_F1 + 9) {
		c->pilot = false;
		return 0;
	}
	if (k->code == VOX_KEY_CHAR && k->ch == '@') {
		c->pilot = false;
		run(c, "quit");
		return 0;
	}
	return beep(c);
}

/* ---- the shell ---- */

static void shell_child(int fd, const char *sh)
{
	signal(SIGINT, SIG_DFL);
	signal(SIGQUIT, SIG_DFL);
	for (int i = 0; i < 3; i++) {
		if (fd == i)
			fcntl(fd, F_SETFD, 0);
		else
			dup2(fd, i);
	}
	execl(sh, sh, (char *)NULL);
	_exit(127);
}

/* Suspend the console, run $SHELL on its line, resume with a full redraw. */
static int run_shell(struct console *c)
{
	const char *sh = getenv("SHELL");
	struct sigaction ign = { .sa_handler = SIG_IGN }, old_int, old_quit;
	char why[VOX_ERR_LEN];
	int status = 0, rc;
	pid_t pid;

	if (!sh || !sh[0])
		sh = "/bin/sh";
	out(c, leave_seq, sizeof(leave_seq) - 1);
	rc = vox_term_suspend(c->t);
	if (rc) {
		snprintf(why, sizeof(why), "shell: cannot restore the terminal: %s", strerror(-rc));
		note_push(c, "Error", why);
		return 0;
	}
	/* as system(3): the keys that stop the shell's jobs must not stop us */
	sigemptyset(&ign.sa_mask);
	sigaction(SIGINT, &ign, &old_int);
	sigaction(SIGQUIT, &ign, &old_quit);
	pid = fork();
	if (pid == 0)
		shell_child(vox_term_fd(c->t), sh);
	while (pid > 0 && waitpid(pid, &status, 0) < 0 && errno == EINTR)
		;
	sigaction(SIGINT, &old_int, NULL);
	sigaction(SIGQUIT, &old_quit, NULL);
	rc = vox_term_resume(c->t);
	vox_screen_invalidate(c->s);
	if (pid < 0 || rc || (WIFEXITED(status) && WEXITSTATUS(status) == 127)) {
		snprintf(why, sizeof(why), "shell: %s: %s", sh,
			 pid < 0 || rc ? strerror(pid < 0 ? errno : -rc) : "cannot be run");
		note_push(c, "Error", why);
	}
	return 0;
}

/* ---- interactive states ---- */

static int slice_show(struct console *c)
{
	const struct vox_root_settings *st = vox_root_settings(c->r);
	char line[128];

	snprintf(line, sizeof(line), "voi 0:%u,0:%u,%u:%u; render", st->dx, st->dy, c->slice,
		 c->slice + 1);
	return run(c, line);
}

static void leave_state(struct console *c)
{
	char line[128];

	if (c->state == VOX_STATE_SLICE) {
		if (c->had_voi)
			snprintf(line, sizeof(line), "voi %u:%u,%u:%u,%u:%u", c->voi.x0, c->voi.x1,
				 c->voi.y0, c->voi.y1, c->voi.z0, c->voi.z1);
		else
			snprintf(line, sizeof(line), "voi all");
		c->state = VOX_STATE_NONE;
		run(c, line);
	}
	c->state = VOX_STATE_NONE;
}

static int enter_state(struct console *c, int state)
{
	const struct vox_root_settings *st = vox_root_settings(c->r);

	switch (state) {
	case VOX_STATE_SHELL:
		return run_shell(c);
	case VOX_STATE_SLICE:
		if (!st->dz) {
			note_push(c, "Error", "slices: no object loaded");
			return 0;
		}
		c->had_voi = st->have_voi;
		c->voi = st->voi;
		c->slice = st->have_voi ? st->voi.z0 : 0;
		c->state = state;
		if (slice_show(c))
			leave_state(c);
		return 0;
	case VOX_STATE_ROTATE:
	case VOX_STATE_ZCUT:
		c->state = state;
		if (run(c, "render"))
			leave_state(c);
		return 0;
	case VOX_STATE_LUT:
		c->state = state;
		return 0;
	case VOX_STATE_HISTOGRAM:
		if (!run(c, "histogram"))
			c->hist = vox_root_histogram(c->r) != NULL;
		return 0;
	default:
		return beep(c);
	}
}

/* @v moved by @d within [0, @max]; false if it cannot move. */
static bool move(uint32_t *v, int d, uint32_t max)
{
	int64_t n = (int64_t)*v + d;

	n = n < 0 ? 0 : n > max ? max : n;
	if (n == *v)
		return false;
	*v = (uint32_t)n;
	return true;
}

static int step_of(const struct vox_key *k)
{
	switch (k->code) {
	case VOX_KEY_UP: return 1;
	case VOX_KEY_DOWN: return -1;
	case VOX_KEY_PGUP: return 10;
	case VOX_KEY_PGDN: return -10;
	default: return 0;
	}
}

/* Input is waiting on the line beyond what was read (a held key's repeats queue there). */
static bool input_waiting(const struct console *c)
{
	struct pollfd p = { .fd = vox_term_fd(c->t), .events = POLLIN };

	return c->keys_waiting || poll(&p, 1, 0) > 0;
}

/*
 * An arrow turns and renders; with `lod on`, a key that comes while more
 * are waiting or within LOD_REPEAT_MS of the last one's frame (a held
 * key's repeats) renders coarse, and lod_tick owes the full frame.
 */
static int rotate_key(struct console *c, const struct vox_key *k)
{
	const struct vox_root_settings *st = vox_root_settings(c->r);
	double s = st->step, d[3] = { 0, 0, 0 };
	bool coarse;
	char line[128];

	switch (k->code) {
	case VOX_KEY_UP: d[0] = -s; break;
	case VOX_KEY_DOWN: d[0] = s; break;
	case VOX_KEY_LEFT: d[1] = -s; break;
	case VOX_KEY_RIGHT: d[1] = s; break;
	case VOX_KEY_PGUP: d[2] = -s; break;
	case VOX_KEY_PGDN: d[2] = s; break;
	case VOX_KEY_CHAR:
		if (k->ch != 'l' && k->ch != 'L')
			return beep(c);
		run(c, st->lod ? "lod off" : "lod on");
		return 0;
	default: return beep(c);
	}
	coarse = st->lod && (input_waiting(c) || now_ms() - c->rotated_ms < LOD_REPEAT_MS);
	snprintf(line, sizeof(line), "turn %g,%g,%g; render%s", d[0], d[1], d[2],
		 coarse ? " coarse" : "");
	if (run(c, line))
		leave_state(c);
	c->lod_due = vox_root_settings(c->r)->coarse;
	c->rotated_ms = now_ms();
	return 0;
}

/* The full frame once the keys have stopped for LOD_QUIET_MS after a coarse one. */
static void lod_tick(struct console *c)
{
	if (!c->lod_due || now_ms() - c->rotated_ms < LOD_QUIET_MS || vox_root_quitting(c->r))
		return;
	c->lod_due = false;
	if (vox_root_settings(c->r)->coarse)
		run(c, "render");
}

static int zcut_slice_key(struct console *c, const struct vox_key *k)
{
	const struct vox_root_settings *st = vox_root_settings(c->r);
	uint32_t z = c->state == VOX_STATE_ZCUT ? st->zcut : c->slice;
	uint32_t max = c->state == VOX_STATE_ZCUT ? VOX_IMAGE_MAX : st->dz - 1;
	char line[64];
	bool moved;

	if (k->code == VOX_KEY_HOME || k->code == VOX_KEY_END)
		moved = move(&z, k->code == VOX_KEY_HOME ? -(int)max : (int)max, max);
	else
		moved = step_of(k) && move(&z, step_of(k), max);
	if (!moved)
		return beep(c);
	if (c->state == VOX_STATE_SLICE) {
		c->slice = z;
		if (slice_show(c))
			leave_state(c);
		return 0;
	}
	snprintf(line, sizeof(line), "zcut %u; render", z);
	if (run(c, line))
		leave_state(c);
	return 0;
}

/*
 * The LUT edit state: Up/Down (Home/End) the entry, Left/Right the
 * channel, +/- and PgUp/PgDn change it by 1 and 16 with `lut-entry`.
 */
static int lut_key(struct console *c, const struct vox_key *k)
{
	const struct vox_lut *l = vox_root_lut(c->r);
	uint32_t v[3];
	char line[64];
	int d = 0;

	if (!l)
		return beep(c);
	v[0] = l->r[c->lut_i];
	v[1] = l->g[c->lut_i];
	v[2] = l->b[c->lut_i];
	switch (k->code) {
	case VOX_KEY_UP: return move(&c->lut_i, 1, 255) ? 0 : beep(c);
	case VOX_KEY_DOWN: return move(&c->lut_i, -1, 255) ? 0 : beep(c);
	case VOX_KEY_HOME: return move(&c->lut_i, -255, 255) ? 0 : beep(c);
	case VOX_KEY_END: return move(&c->lut_i, 255, 255) ? 0 : beep(c);
	case VOX_KEY_LEFT: return move(&c->lut_ch, -1, 2) ? 0 : beep(c);
	case VOX_KEY_RIGHT: return move(&c->lut_ch, 1, 2) ? 0 : beep(c);
	case VOX_KEY_PGUP: d = 16; break;
	case VOX_KEY_PGDN: d = -16; break;
	case VOX_KEY_CHAR: d = k->ch == '+' || k->ch == '=' ? 1 : k->ch == '-' ? -1 : 0; break;
	default: break;
	}
	if (!d || !move(&v[c->lut_ch], d, 255))
		return beep(c);
	snprintf(line, sizeof(line), "lut-entry %u %u,%u,%u", c->lut_i, v[0], v[1], v[2]);
	if (run(c, line))
		leave_state(c);
	return 0;
}

static int state_key(struct console *c, const struct vox_key *k)
{
	if (k->code == VOX_KEY_ESC) {
		leave_state(c);
		return 0;
	}
	if (k->code >= VOX_KEY_F1 + 1 && k->code <= VOX_KEY_F1 + 6) {
		leave_state(c);
		vox_menu_key(&c->menu, k);
		return 0;
	}
	if (c->state == VOX_STATE_ROTATE)
		return rotate_key(c, k);
	if (c->state == VOX_STATE_LUT)
		return lut_key(c, k);
	return zcut_slice_key(c, k);
}

/* ---- keys ---- */

/* The setting @word (a command's name) changes, as a number; false if not a number's. */
static bool setting_number(const struct vox_root_settings *st, const char *word, uint32_t *v)
{
	if (!strcmp(word, "threshold"))
		*v = st->threshold;
	else if (!strcmp(word, "zcut"))
		*v = st->zcut;
	else if (!strcmp(word, "cue"))
		*v = st->cue;
	else if (!strcmp(word, "size"))
		*v = st->size;
	else if (!strcmp(word, "slabs"))
		*v = st->slabs;
	else if (!strcmp(word, "step"))
		*v = (uint32_t)st->step;
	else
		return false;
	return true;
}

/* The setting @word changes, as the text a parameter window edits; false if none. */
static bool setting_text(const struct vox_root_settings *st, const char *word, char *t, size_t n)
{
	const char *name = NULL;

	if (!strcmp(word, "mode"))
		name = vox_mode_name(st->mode);
	else if (!strcmp(word, "method"))
		name = vox_method_name(st->method);
	else if (!strcmp(word, "cluster"))
		name = st->cluster;
	else if (!strcmp(word, "skip") || !strcmp(word, "add"))
		name = (word[0] == 's' ? st->skip_empty : st->add) ? "y" : "n";
	else if (!strcmp(word, "rot"))
		snprintf(t, n, "%g,%g,%g", st->rot[0], st->rot[1], st->rot[2]);
	else if (!strcmp(word, "gamma"))
		snprintf(t, n, "%g", st->gamma);
	else
		return false;
	if (name)
		snprintf(t, n, "%s", name);
	return true;
}

/*
 * A parameter window the menu just opened (empty, or an integer's at its
 * minimum) holds the current value of the setting instead, so Return alone
 * keeps it.
 */
static void prefill(struct console *c)
{
	const struct vox_menu_entry *e = c->menu.asked;
	const struct vox_root_settings *st = vox_root_settings(c->r);
	char word[16], text[VOX_ROOT_SPEC_MAX];
	uint32_t v;

	if (!e || sscanf(e->command, "%15[a-z-]", word) != 1)
		return;
	if (e->ask == VOX_PROMPT_INT) {
		if (setting_number(st, word, &v) && v >= e->min && v <= e->max)
			vox_prompt_open_int(&c->menu.prompt, e->question, e->min, e->max, v);
	} else if (setting_text(st, word, text, sizeof(text))) {
		vox_prompt_open(&c->menu.prompt, e->ask, e->question, text);
	}
}

static int on_key(struct console *c, const struct vox_key *k)
{
	struct vox_menu_event ev;
	bool asking;

	c->keys_in++;
	if (c->win) {
		note_pop(c);
		return 0;
	}
	if (c->hist) {
		c->hist = false;
		return 0;
	}
	if (k->code == VOX_KEY_CHAR && k->ch == 0x0c) {
		/* Ctrl-L: draw everything again (a board's stderr may have written over us) */
		vox_screen_invalidate(c->s);
		return 0;
	}
	if (c->pilot)
		return pilot_key(c, k);
	if (!c->menu.asking && k->code == VOX_KEY_F1 + 8) {
		pilot_start(c);
		return 0;
	}
	if (!c->menu.asking && k->code == VOX_KEY_CHAR && k->ch == '@') {
		run(c, "quit");
		return 0;
	}
	if (!c->menu.asking && k->code == VOX_KEY_CHAR && k->ch == '#') {
		c->debug = !c->debug;
		return 0;
	}
	if (c->state != VOX_STATE_NONE)
		return state_key(c, k);
	asking = c->menu.asking;
	ev = vox_menu_key(&c->menu, k);
	if (!asking && c->menu.asking)
		prefill(c);
	switch (ev.kind) {
	case VOX_MENU_BEEP:
		return beep(c);
	case VOX_MENU_COMMAND:
		run(c, ev.command);
		return 0;
	case VOX_MENU_ENTER:
		return enter_state(c, ev.state);
	case VOX_MENU_REFUSED:
		note_push(c, "Not available", ev.command);
		return 0;
	case VOX_MENU_NOTHING:
		return 0;
	}
	return 0;
}

/* Esc or q: what aborts a running grab-volume. */
static bool abort_key(const struct vox_key *k)
{
	return k->code == VOX_KEY_ESC || (k->code == VOX_KEY_CHAR && (k->ch == 'q' || k->ch == 'Q'));
}

/*
 * root.h's abort question, asked between the slices of a grab-volume:
 * the keys typed meanwhile, read without blocking (a lone ESC is given
 * its VOX_KEYS_ESC_MS to become a sequence).  Keys other than Esc and q
 * are dropped: the grab is what runs.
 */
static bool abort_feed(struct console *c, const uint8_t *buf, long n)
{
	struct vox_key keys[2];
	bool stop = false;

	for (long i = 0; i < n; i++) {
		unsigned nk = vox_keys_feed(&c->keys, buf[i], keys);

		c->keys_in++;
		for (unsigned k = 0; k < nk; k++)
			stop = stop || abort_key(&keys[k]);
	}
	return stop;
}

static bool console_abort(void *arg)
{
	struct console *c = arg;
	struct vox_key k;
	uint8_t buf[64];
	long n = vox_term_read(c->t, buf, sizeof(buf), 0);
	bool stop = abort_feed(c, buf, n);

	if (!stop && vox_keys_pending(&c->keys)) {
		n = vox_term_read(c->t, buf, sizeof(buf), VOX_KEYS_ESC_MS);
		stop = n > 0 ? abort_feed(c, buf, n) : vox_keys_expire(&c->keys, &k) && abort_key(&k);
	}
	return stop;
}

/* Read what came (or the ESC timeout), turn it into keys, act on each. */
static int read_keys(struct console *c, struct vox_err *err)
{
	int timeout = vox_keys_pending(&c->keys) ? VOX_KEYS_ESC_MS : IDLE_MS;
	long left = c->pilot_due - now_ms();
	struct vox_key keys[2];
	uint8_t buf[64];
	long n;

	c->keys_waiting = false;
	if (c->pilot && left < timeout)
		timeout = left < 0 ? 0 : (int)left;
	left = c->rotated_ms + LOD_QUIET_MS - now_ms();
	if (c->lod_due && left < timeout)
		timeout = left < 0 ? 0 : (int)left;
	n = vox_term_read(c->t, buf, sizeof(buf), timeout);

	if (n < 0)
		return vox_err_set(err, (int)n, "console: %s",
				   n == -ECONNRESET ? "the line hung up" : strerror((int)-n));
	if (n == 0 && vox_keys_expire(&c->keys, &keys[0]))
		return on_key(c, &keys[0]) ? vox_err_set(err, -EIO, "console: cannot write") : 0;
	for (long i = 0; i < n && !vox_root_quitting(c->r); i++) {
		unsigned nk = vox_keys_feed(&c->keys, buf[i], keys);
		for (unsigned k = 0; k < nk && !vox_root_quitting(c->r); k++) {
			c->keys_waiting = i + 1 < n || k + 1 < nk;
			if (on_key(c, &keys[k]))
				return vox_err_set(err, -EIO, "console: cannot write");
		}
	}
	c->keys_waiting = false;
	return 0;
}

int vox_console_run(struct vox_root *r, struct vox_term *t, struct vox_err *err)
{
	const struct vox_menu_def *top;
	struct console *c;
	unsigned ntop;
	int rc;

	c = vox_calloc(1, sizeof(*c));
	if (!c)
		return vox_err_set(err, -ENOMEM, "console: out of memory");
	c->r = r;
	c->t = t;
	top = vox_menus(&ntop);
	rc = vox_menu_init(&c->menu, top, ntop);
	if (rc) {
		vox_free(c);
		return vox_err_set(err, rc, "console: the menu tables do not fit");
	}
	vox_keys_init(&c->keys);
	c->demo = vox_autopilot(&c->ndemo);
	vox_root_on_message(r, on_message, c);
	vox_root_on_warning(r, on_warning, c);
	vox_root_on_result(r, on_result, c);
	vox_root_on_progress(r, on_progress, c);
	vox_root_on_abort(r, console_abort, c);
	while (!(rc = refresh(c, err)) && !vox_root_quitting(r) && !vox_root_interrupted(r)) {
		rc = read_keys(c, err);
		if (rc)
			break;
		pilot_tick(c);
		lod_tick(c);
	}
	vox_root_on_abort(r, NULL, NULL);
	vox_root_on_progress(r, NULL, NULL);
	vox_root_on_warning(r, NULL, NULL);
	vox_root_on_message(r, NULL, NULL);
	vox_root_on_result(r, NULL, NULL);
	if (rc == 0 && vox_root_interrupted(r))
		rc = vox_err_set(err, -EINTR, "console: interrupted (a signal came)");
	out(c, leave_seq, sizeof(leave_seq) - 1);
	vox_screen_free(c->s);
	vox_free(c);
	return rc;
}

int vox_console_session(struct vox_root *r, const char *tty, uint32_t baud, struct vox_err *err)
{
	struct vox_term *t = vox_term_open(tty, baud, err);
	int rc;

	if (!t)
		return err && err->code ? err->code : -errno;
	rc = vox_console_run(r, t, err);
	vox_term_close(t);
	return rc;
}
