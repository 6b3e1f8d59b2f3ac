/*
 * display.c - the root's end of a display (display.h).
 *
 * The display answers commands only when something is wrong, so the root
 * never waits on one: before each command it takes whatever the display
 * said meanwhile without waiting (a poll of the link), and quit's echo at
 * the end is the one answer it waits for - it proves every command before
 * it was carried out, in order.
 *
 * An in-process display (png:, fbdev:) is tfg's display with its server
 * loop on a thread at the far end of a pair link, so the root drives it
 * through exactly the messages a voxtfg on the network gets.
 */
#include "display.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/args.h"
#include "link/fdio.h"
#include "link/link.h"
#include "link/pair.h"
#include "link/tcp.h"
#include "link/uart.h"
#include "tfg/display.h"
#include "tfg/server.h"

#define DISP_TIMEOUT_MS   5000
#define DISP_REFUSED_MS   3000   /* a voxtfg still closing the last root's session */
#define DISP_UART_TIMEOUT_MS 60000
#define DISP_QUIT_MS      30000  /* quit's echo: the display flushes first (a png written) */
#define DISP_SPEC_MAX     512
#define DISP_BAND_BYTES   (1u << 20)
#define DISP_SENDER       "root"

struct vox_disp {
	char spec[DISP_SPEC_MAX];
	struct vox_link *link;
	bool broken;                 /* a send failed: the link is unusable */
	unsigned slot;               /* the LUT slot in use */
	bool dirty[4];               /* slot n holds a table other than built-in n */
	/* in-process: the display and its server thread */
	struct vox_display *local;
	struct vox_link *far;        /* the server's end of the pair */
	pthread_t thread;
	bool running;
	int served;                  /* the server loop's return */
	struct vox_err serr;
};

static void *disp_serve(void *arg)
{
	struct vox_disp *d = arg;

	d->served = vox_tfg_serve(d->local, d->far, NULL, NULL, &d->serr);
	return NULL;
}

/* An in-process display on the backend @spec: a pair link, the far end served on a thread. */
static int disp_local(struct vox_disp *d, const char *spec, const struct vox_link_opts *o,
		      struct vox_err *err)
{
	struct vox_link_opts fo = *o;
	struct vox_link *ends[2];
	int rc;

	d->local = vox_display_open(spec, err);
	if (!d->local)
		return err && err->code ? err->code : -EIO;
	fo.node = VOX_NODE_DISPLAY;
	rc = vox_pair_new(o, &fo, ends);
	if (rc)
		return vox_err_set(err, rc, "display %s: %s", spec, strerror(-rc));
	d->link = ends[0];
	d->far = ends[1];
	if (pthread_create(&d->thread, NULL, disp_serve, d) != 0)
		return vox_err_set(err, -EAGAIN, "display %s: no thread for the display", spec);
	d->running = true;
	return 0;
}

/*
 * "uart:DEV[,BAUD][,rtscts]".  A serial line is slow (a 256x256 slice
 * takes 5.7 s at 115200 baud), so its calls get a longer timeout.
 */
static struct vox_link *disp_uart(const char *spec, const struct vox_link_opts *o,
				  struct vox_err *err)
{
	struct vox_link_opts uo = *o;
	struct vox_uart_cfg cfg = { .baud = VOX_DISP_BAUD_DEFAULT };
	char dev[DISP_SPEC_MAX], *c;
	const char *rate = NULL;

	snprintf(dev, sizeof(dev), "%s", spec);
	c = strrchr(dev, ',');
	if (c && !strcmp(c + 1, "rtscts")) {
		cfg.rtscts = true;
		*c = '\0';
		c = strrchr(dev, ',');
	}
	if (c) {
		*c = '\0';
		rate = c + 1;
	}
	if (rate && (vox_arg_uint("baud", rate, 50, 4000000, &cfg.baud, NULL) ||
		     !vox_uart_baud_ok(cfg.baud))) {
		vox_err_set(err, -EINVAL, "%s is not a termios rate", rate);
		errno = EINVAL;
		return NULL;
	}
	uo.timeout_ms = DISP_UART_TIMEOUT_MS;
	return vox_uart_open(dev, &cfg, &uo, err);
}

/* "tcp:HOST:PORT" */
static struct vox_link *disp_tcp(const char *spec, const struct vox_link_opts *o,
				 struct vox_err *err)
{
	struct vox_tcp_retry r = { .attempts = 5, .base_ms = 100, .max_ms = 1000 };
	const char *colon = strrchr(spec, ':');
	char host[256];
	uint32_t port;

	if (!colon || colon == spec || colon - spec >= (long)sizeof(host) ||
	    vox_arg_uint("port", colon + 1, 1, 65535, &port, NULL)) {
		vox_err_set(err, -EINVAL, "not tcp:HOST:PORT");
		errno = EINVAL;
		return NULL;
	}
	snprintf(host, sizeof(host), "%.*s", (int)(colon - spec), spec);
	return vox_tcp_connect(host, (uint16_t)port, o, &r, o->timeout_ms, err);
}

/* The link (and the in-process display) of @spec. */
static int disp_connect(struct vox_disp *d, const char *spec, struct vox_err *err)
{
	struct vox_link_opts o = { .node = VOX_NODE_ROOT, .compress = true,
				   .timeout_ms = DISP_TIMEOUT_MS };

	if (!strncmp(spec, "png:", 4) || !strncmp(spec, "fbdev:", 6)) {
		o.compress = false;   /* a socketpair: nothing to save */
		return disp_local(d, spec, &o, err);
	}
	if (!strncmp(spec, "tcp:", 4))
		d->link = disp_tcp(spec + 4, &o, err);
	else if (!strncmp(spec, "uart:", 5))
		d->link = disp_uart(spec + 5, &o, err);
	else
		return vox_err_set(err, -EINVAL,
				   "not tcp:HOST:PORT, uart:DEV[,BAUD][,rtscts], png:FILE[,WxH] or fbdev:PATH");
	return d->link ? 0 : err && err->code ? err->code : -EIO;
}

/*
 * Hello; a display that refuses because it still closes the last root's
 * session (tfg_cli.h) is tried again for a few seconds before that is the
 * answer.
 */
static int disp_hello(struct vox_disp *d, const char *spec, struct vox_err *err)
{
	int64_t deadline = vox_now_ms() + DISP_REFUSED_MS;

	for (;;) {
		int rc = vox_link_hello(d->link, VOX_ROLE_ROOT, DISP_TIMEOUT_MS, NULL, err);

		if (rc != -ECONNREFUSED || vox_now_ms() >= deadline)
			return rc;
		usleep(100 * 1000);
		vox_link_free(d->link);
		d->link = NULL;
		memset(err, 0, sizeof(*err));
		rc = disp_connect(d, spec, err);
		if (rc)
			return rc;
	}
}

/* The layout's fixed items, as the seed's display showed them from the start. */
static int disp_greet(struct vox_disp *d, struct vox_err *err)
{
	struct vox_msg logo = { .type = VOX_MSG_TFG_LOGO }, bar = { .type = VOX_MSG_TFG_GREY_REF_BAR };
	int rc = vox_link_send_msg(d->link, VOX_NODE_DISPLAY, &logo, -1);

	if (rc == 0)
		rc = vox_link_send_msg(d->link, VOX_NODE_DISPLAY, &bar, -1);   /* 0 x 0: the layout's */
	return rc ? vox_err_set(err, rc, "%s", strerror(-rc)) : 0;
}

static struct vox_disp *disp_start(const char *spec, struct vox_err *err)
{
	struct vox_disp *d = vox_calloc(1, sizeof(*d));
	struct vox_err e = { 0 };
	int rc;

	if (!d) {
		vox_err_set(err, -ENOMEM, "display: out of memory");
		errno = ENOMEM;
		return NULL;
	}
	snprintf(d->spec, sizeof(d->spec), "%s", spec);
	rc = disp_connect(d, spec, &e);
	if (rc == 0)
		rc = disp_hello(d, spec, &e);
	if (rc == 0)
		rc = disp_greet(d, &e);
	if (rc) {
		vox_err_set(err, rc, "display %.200s: %.300s", spec, e.msg);
		vox_disp_close(d, NULL);
		errno = -rc;
		return NULL;
	}
	return d;
}

struct vox_disp *vox_disp_open(const char *spec, struct vox_err *err)
{
	if (strlen(spec) >= DISP_SPEC_MAX) {
		vox_err_set(err, -EINVAL, "display '%.40s...': spec too long", spec);
		errno = EINVAL;
		return NULL;
	}
	return disp_start(spec, err);
}

struct vox_disp *vox_disp_hop(const struct vox_cluster_hop *hop, struct vox_err *err)
{
	char spec[DISP_SPEC_MAX];

	if (hop->kind == VOX_HOP_TCP && hop->port)
		snprintf(spec, sizeof(spec), strchr(hop->host, ':') ? "tcp:[%s]:%u" : "tcp:%s:%u",
			 hop->host, hop->port);
	else if (hop->kind == VOX_HOP_UART && hop->peer[0])
		snprintf(spec, sizeof(spec), "uart:%s,%u%s", hop->peer, hop->baud,
			 hop->rtscts ? ",rtscts" : "");
	else {
		vox_err_set(err, -EINVAL, "display: the cluster file's link is neither tcp nor uart");
		errno = EINVAL;
		return NULL;
	}
	return disp_start(spec, err);
}

const char *vox_disp_spec(const struct vox_disp *d)
{
	return d->spec;
}

unsigned vox_disp_slot(const struct vox_disp *d)
{
	return d->slot;
}

/*
 * What the display said meanwhile (its `message`s) as warnings, until
 * nothing more is there (@timeout_ms 0) or, with @until, until that
 * message came (*@seen) or @timeout_ms passed.
 */
static void disp_drain(struct vox_disp *d, int timeout_ms, uint16_t until, bool *seen,
		       struct vox_err *err)
{
	int64_t deadline = vox_now_ms() + timeout_ms;

	for (int n = 0; n < 1000; n++) {
		struct vox_link_msg raw;
		struct vox_msg m;

		if (vox_link_recv(d->link, &raw, vox_left_ms(deadline)))
			return;
		if (vox_msg_parse(raw.type, raw.payload, raw.len, &m, NULL))
			continue;
		if (m.type == VOX_MSG_MESSAGE)
			vox_err_warn(err, "display %.100s: %.*s", d->spec,
				     (int)(m.u.text.len > 300 ? 300 : m.u.text.len), m.u.text.text);
		if (until && m.type == until) {
			*seen = true;
			return;
		}
	}
}

static int disp_send(struct vox_disp *d, const struct vox_msg *m, struct vox_err *err)
{
	int rc;

	if (d->broken)
		return vox_err_set(err, -ECONNRESET, "display %.200s: its link failed before",
				   d->spec);
	disp_drain(d, 0, 0, NULL, err);
	rc = vox_link_send_msg(d->link, VOX_NODE_DISPLAY, m, -1);
	if (rc) {
		d->broken = true;
		return vox_err_set(err, rc, "display %.200s: %s: %s", d->spec,
				   vox_msg_name(m->type), strerror(-rc));
	}
	return 0;
}

/*
 * In bands of at most DISP_BAND_BYTES, as nodes stream rows: any image
 * the root can render stays far below every object limit on the way.
 */
static int disp_bands(struct vox_disp *d, uint16_t type, const uint8_t *pix, uint32_t w,
		      uint32_t h, unsigned bpp, struct vox_err *err)
{
	struct vox_msg m = { .type = type };
	uint32_t band = w ? DISP_BAND_BYTES / ((size_t)w * bpp) : 1;
	int rc = 0;

	if (band == 0)
		band = 1;
	for (uint32_t r = 0; r < h && rc == 0; r += band) {
		uint32_t n = h - r < band ? h - r : band;

		m.u.lines = (struct vox_msg_lines){ 0, w, h, r, n, pix + (size_t)r * w * bpp };
		rc = disp_send(d, &m, err);
	}
	return rc;
}

int vox_disp_image(struct vox_disp *d, const uint8_t *pix, uint32_t w, uint32_t h,
		   struct vox_err *err)
{
	return disp_bands(d, VOX_MSG_TFG_LOAD_IMAGE, pix, w, h, 1, err);
}

int vox_disp_image_rgb(struct vox_disp *d, const uint8_t *rgb, uint32_t w, uint32_t h,
		       struct vox_err *err)
{
	return disp_bands(d, VOX_MSG_TFG_LOAD_IMAGE_RGB, rgb, w, h, 3, err);
}

static int32_t disp_cdeg(double deg)
{
	double r = fmod(deg, 360.0);

	return (int32_t)lround(r * 100);
}

int vox_disp_params(struct vox_disp *d, const struct vox_disp_params *p, struct vox_err *err)
{
	struct vox_msg m = { .type = VOX_MSG_TFG_LOAD_PARAMS };
	struct vox_msg_params *q = &m.u.params;
	double r[3][3];

	vox_rotation(p->rot[0], p->rot[1], p->rot[2], r);
	for (int a = 0; a < 3; a++) {
		q->angle_cdeg[a] = disp_cdeg(p->rot[a]);
		/* object axis a is column a of R; view z points away from the viewer */
		q->axis[a][0] = (int16_t)lround(r[0][a] * VOX_PARAMS_UNIT);
		q->axis[a][1] = (int16_t)lround(r[1][a] * VOX_PARAMS_UNIT);
		q->axis[a][2] = (int16_t)lround(-r[2][a] * VOX_PARAMS_UNIT);
	}
	q->mode = (uint8_t)p->mode;
	q->threshold = p->threshold;
	q->lut = (uint8_t)d->slot;
	q->zcut = p->zcut;
	snprintf(q->desc, sizeof(q->desc), "%s", p->desc ? p->desc : "");
	return disp_send(d, &m, err);
}

int vox_disp_slice(struct vox_disp *d, uint32_t z, const uint8_t *data, uint32_t dx, uint32_t dy,
		   struct vox_err *err)
{
	struct vox_msg m = { .type = VOX_MSG_TFG_LOAD_SLICE };

	m.u.slice = (struct vox_msg_slice){ 0, z, dx, dy, data };
	return disp_send(d, &m, err);
}

/* The grabbed slice of request @request, or the display's complaint as the error. */
static int disp_grabbed(struct vox_disp *d, uint32_t request, int timeout_ms, uint8_t **pix,
			uint32_t *w, uint32_t *h, struct vox_err *err)
{
	int64_t deadline = vox_now_ms() + timeout_ms;
	bool failed = false;

	for (int n = 0; n < 1000; n++) {
		struct vox_link_msg raw;
		struct vox_msg m;
		int rc = vox_link_recv(d->link, &raw, vox_left_ms(deadline));

		if (rc == -ETIMEDOUT && failed)
			return -EIO;
		if (rc == -ETIMEDOUT)
			return vox_err_set(err, rc, "display %.200s: no grabbed slice within %d ms",
					   d->spec, timeout_ms);
		if (rc)
			return vox_err_set(err, rc, "display %.200s: %s", d->spec, strerror(-rc));
		if (vox_msg_parse(raw.type, raw.payload, raw.len, &m, NULL))
			continue;
		if (m.type == VOX_MSG_MESSAGE && !failed) {
			/* the first complaint is the one to report, whichever command it names */
			vox_err_set(err, -EIO, "display %.200s: %.*s", d->spec,
				    (int)(m.u.text.len > 300 ? 300 : m.u.text.len), m.u.text.text);
			failed = true;
			if (m.u.text.len > 18 && !memcmp(m.u.text.text, "tfg.snapshot.grab:", 18))
				continue;   /* tfg.send.slice is still to answer */
			return -EIO;
		}
		if (m.type == VOX_MSG_MESSAGE)
			return -EIO;
		if (m.type != VOX_MSG_DATA_SLICE || m.u.slice.request != request)
			continue;
		if (failed)
			return -EIO;   /* the slice before, sent back after a grab that failed */
		*pix = vox_malloc((size_t)m.u.slice.dx * m.u.slice.dy);
		if (!*pix)
			return vox_err_set(err, -ENOMEM, "no memory for a grabbed slice");
		memcpy(*pix, m.u.slice.data, (size_t)m.u.slice.dx * m.u.slice.dy);
		*w = m.u.slice.dx;
		*h = m.u.slice.dy;
		return 0;
	}
	return vox_err_set(err, -EPROTO, "display %.200s: no grabbed slice among its messages",
			   d->spec);
}

int vox_disp_grab(struct vox_disp *d, uint32_t frames, uint8_t **pix, uint32_t *w, uint32_t *h,
		  struct vox_err *err)
{
	struct vox_msg m = { .type = VOX_MSG_TFG_SNAPSHOT_GRAB };
	uint32_t request = 0x6a0b0000u | (frames & 0xffffu);
	int rc;

	m.u.request = (struct vox_msg_request){ request, frames };
	rc = disp_send(d, &m, err);
	if (rc)
		return rc;
	m.type = VOX_MSG_TFG_SEND_SLICE;
	m.u.request = (struct vox_msg_request){ request, 0 };
	rc = disp_send(d, &m, err);
	if (rc)
		return rc;
	return disp_grabbed(d, request, 10000 + (int)(frames > 1000 ? 1000 : frames) * 100, pix, w,
			    h, err);
}

int vox_disp_stage_move(struct vox_disp *d, int32_t steps, struct vox_err *err)
{
	struct vox_msg m = { .type = VOX_MSG_TFG_STAGE_MOVE };

	m.u.request = (struct vox_msg_request){ 0, (uint32_t)steps };
	return disp_send(d, &m, err);
}

int vox_disp_stage_home(struct vox_disp *d, struct vox_err *err)
{
	struct vox_msg m = { .type = VOX_MSG_TFG_STAGE_HOME };

	return disp_send(d, &m, err);
}

int vox_disp_histogram(struct vox_disp *d, const uint64_t bins[256], struct vox_err *err)
{
	struct vox_msg m = { .type = VOX_MSG_TFG_LOAD_HISTOGRAM };

	memcpy(m.u.histogram.bins, bins, sizeof(m.u.histogram.bins));
	return disp_send(d, &m, err);
}

static int disp_load_lut(struct vox_disp *d, unsigned slot, const struct vox_lut *lut,
			 struct vox_err *err)
{
	struct vox_msg m = { .type = VOX_MSG_TFG_LOAD_LUT };

	m.u.lut.lut = (uint8_t)slot;
	memcpy(m.u.lut.r, lut->r, 256);
	memcpy(m.u.lut.g, lut->g, 256);
	memcpy(m.u.lut.b, lut->b, 256);
	return disp_send(d, &m, err);
}

int vox_disp_lut(struct vox_disp *d, const struct vox_lut *lut, int builtin, struct vox_err *err)
{
	struct vox_msg m = { .type = VOX_MSG_TFG_SELECT_LUT };
	unsigned slot = builtin >= 0 ? (unsigned)builtin : d->slot;
	int rc = 0;

	if (builtin > 3)
		return vox_err_set(err, -EINVAL, "display: LUT %d: the built-in tables are 0..3",
				   builtin);
	if (builtin < 0 || d->dirty[slot])
		rc = disp_load_lut(d, slot, builtin < 0 ? lut : vox_lut_builtin(slot), err);
	if (rc)
		return rc;
	d->dirty[slot] = builtin < 0;
	m.u.byte.value = (uint8_t)slot;
	rc = disp_send(d, &m, err);
	if (rc == 0)
		d->slot = slot;
	return rc;
}

/* Quit and its echo: everything sent before has been carried out. */
static int disp_quit(struct vox_disp *d, struct vox_err *err)
{
	struct vox_msg m = { .type = VOX_MSG_QUIT };
	bool seen = false;
	int rc = disp_send(d, &m, err);

	if (rc)
		return rc;
	disp_drain(d, DISP_QUIT_MS, VOX_MSG_QUIT, &seen, err);
	if (!seen)
		return vox_err_set(err, -ETIMEDOUT, "display %.200s: quit was not answered",
				   d->spec);
	return 0;
}

int vox_disp_close(struct vox_disp *d, struct vox_err *err)
{
	int rc = 0, lrc;

	if (!d)
		return 0;
	if (d->link && (!d->local || d->running))
		rc = disp_quit(d, err);
	vox_link_free(d->link);   /* the server's loop ends, if it has not */
	if (d->running) {
		pthread_join(d->thread, NULL);
		if (d->served && d->served != -ECONNRESET && !rc)
			rc = vox_err_set(err, d->served, "display %.200s: %.300s", d->spec,
					 d->serr.msg);
	}
	vox_link_free(d->far);
	lrc = vox_display_close(d->local, err);
	if (lrc && !rc)
		rc = lrc;
	vox_free(d);
	return rc;
}
