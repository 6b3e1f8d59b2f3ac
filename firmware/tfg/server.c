/*
 * server.c - the display node's server loop (server.h).
 *
 * Every message is parsed here rather than by vox_link_recv_msg, which
 * drops what does not parse: a display must say what it could not carry
 * out, so a payload that fails its layout is answered with the parser's
 * own words.  Each command is one call into the display's layout and
 * drawing code (layout.h, draw.h), then a present, so that a framebuffer
 * shows every command as it comes.
 *
 * The display answers the root's hello rather than greeting first: on a
 * serial line the root may open its end after the display has, and a
 * greeting sent to nobody is lost; an answer never is.
 */
#include "server.h"

#include <stdio.h>
#include <string.h>

#include "common/alloc.h"
#include "common/debounce.h"
#include "tfg/draw.h"
#include "tfg/layout.h"

#define SERVE_POLL_MS  1000   /* how often a waiting loop looks at the stop flag */
#define SERVE_SEND_MS  5000
#define SERVE_SENDER   "tfg"

/* A `message` back to the root: @what (a message name) and why. */
static int say(struct vox_link *l, const char *what, const char *why)
{
	struct vox_msg m = { .type = VOX_MSG_MESSAGE };
	char text[VOX_TEXT_MAX];
	int n = snprintf(text, sizeof(text), "%s: %s", what, why);

	memcpy(m.u.text.sender, SERVE_SENDER, sizeof(SERVE_SENDER) - 1);
	m.u.text.len = (uint16_t)(n < 0 ? 0 : (size_t)n >= sizeof(text) ? sizeof(text) - 1 : (size_t)n);
	m.u.text.text = text;
	return vox_link_send_msg(l, VOX_NODE_ROOT, &m, SERVE_SEND_MS);
}

/* The root's hello: answered with ours, or refused for another protocol version. */
static int answer_hello(struct vox_link *l, const struct vox_msg_hello *h, struct vox_err *err)
{
	struct vox_msg m = { .type = VOX_MSG_HELLO };
	char why[128];

	if (h->version != VOX_HELLO_VERSION) {
		snprintf(why, sizeof(why), "peer speaks protocol version %u, this end version %u",
			 h->version, VOX_HELLO_VERSION);
		say(l, "hello", why);
		return vox_err_set(err, -EPROTO, "display: %s", why);
	}
	vox_link_set_peer_max(l, h->max_payload);
	m.u.hello = (struct vox_msg_hello){ .version = VOX_HELLO_VERSION, .node = VOX_NODE_DISPLAY,
					    .role = VOX_ROLE_DISPLAY,
					    .max_payload = VOX_FRAME_PAYLOAD_MAX,
					    .features = VOX_FEATURES };
	return vox_link_send_msg(l, VOX_NODE_ROOT, &m, SERVE_SEND_MS);
}

/* tfg.send.image / tfg.send.slice: what the last image's rectangle holds now. */
static int send_back(struct vox_display *d, struct vox_link *l, const struct vox_msg *q,
		     struct vox_err *err)
{
	struct vox_msg m = { 0 };
	uint8_t *pix;
	uint32_t w, h;
	int rc = vox_tfg_read_image(d, &pix, &w, &h, err);

	if (rc)
		return rc;
	if (q->type == VOX_MSG_TFG_SEND_SLICE) {
		m.type = VOX_MSG_DATA_SLICE;
		m.u.slice = (struct vox_msg_slice){ q->u.request.request, q->u.request.arg, w, h, pix };
	} else {
		m.type = VOX_MSG_DATA_IMAGE;
		m.u.lines = (struct vox_msg_lines){ q->u.request.request, w, h, 0, h, pix };
	}
	rc = vox_link_send_msg(l, VOX_NODE_ROOT, &m, SERVE_SEND_MS);
	vox_free(pix);
	return rc ? vox_err_set(err, rc, "reply not sent: %s", strerror(-rc)) : 0;
}

static int draw_params(struct vox_display *d, const struct vox_msg_params *w, struct vox_err *err)
{
	struct vox_tfg_params p = { .mode = w->mode, .threshold = w->threshold, .lut = w->lut,
				    .zcut = w->zcut };

	_Static_assert(sizeof(p.desc) == sizeof(w->desc), "descriptor sizes agree");
	memcpy(p.angle_cdeg, w->angle_cdeg, sizeof(p.angle_cdeg));
	memcpy(p.axis, w->axis, sizeof(p.axis));
	memcpy(p.desc, w->desc, sizeof(p.desc));
	return vox_tfg_draw_params(d, &p, err);
}

/* The drawing commands: one call each into layout.h / draw.h. */
static int draw(struct vox_display *d, const struct vox_msg *m, struct vox_err *err)
{
	const struct vox_msg_box *b = &m->u.box;

	switch (m->type) {
	case VOX_MSG_TFG_LOAD_SLICE:
		return vox_tfg_load_slice(d, m->u.slice.dx, m->u.slice.dy, m->u.slice.data, err);
	case VOX_MSG_TFG_LOAD_IMAGE:
		return vox_tfg_load_image(d, m->u.lines.w, m->u.lines.h, m->u.lines.row0,
					  m->u.lines.nrows, m->u.lines.data, err);
	case VOX_MSG_TFG_LOAD_IMAGE_RGB:
		return vox_tfg_load_image_rgb(d, m->u.lines.w, m->u.lines.h, m->u.lines.row0,
					      m->u.lines.nrows, m->u.lines.data, err);
	case VOX_MSG_TFG_MEM_PRESET:
		vox_display_preset(d, m->u.byte.value);
		return 0;
	case VOX_MSG_TFG_LOAD_HISTOGRAM:
		return vox_tfg_draw_histogram(d, m->u.histogram.bins, err);
	case VOX_MSG_TFG_SLICE_BORDER:
		return vox_tfg_slice_border(d, b->x, b->y, b->w, b->h, b->colour, err);
	case VOX_MSG_TFG_LOAD_STRING:
		return vox_draw_string(d, m->u.string.x, m->u.string.y, 1, m->u.string.bg,
				       m->u.string.fg, m->u.string.text, m->u.string.len, err);
	case VOX_MSG_TFG_LOGO:
		return vox_tfg_draw_logo(d, err);
	case VOX_MSG_TFG_DRAW_LINE:
		return vox_draw_line(d, m->u.line.x0, m->u.line.y0, m->u.line.x1, m->u.line.y1,
				     m->u.line.colour, err);
	case VOX_MSG_TFG_GREY_REF_BAR:
		return vox_tfg_grey_bar(d, b->x, b->y, b->w, b->h, err);
	case VOX_MSG_TFG_TEST_PATTERN:
		return vox_tfg_test_pattern(d, err);
	case VOX_MSG_TFG_SELECT_LUT:
		if (m->u.byte.value > 3)
			return vox_err_set(err, -EINVAL, "LUT %u: the display has LUTs 0..3",
					   m->u.byte.value);
		return vox_display_select_lut(d, m->u.byte.value, err);
	case VOX_MSG_TFG_LOAD_LUT: {
		struct vox_lut lut;

		memcpy(lut.r, m->u.lut.r, 256);
		memcpy(lut.g, m->u.lut.g, 256);
		memcpy(lut.b, m->u.lut.b, 256);
		return vox_display_load_lut(d, m->u.lut.lut, &lut, err);
	}
	case VOX_MSG_TFG_LOAD_PARAMS:
		return draw_params(d, &m->u.params, err);
	case VOX_MSG_MESSAGE:
		return vox_tfg_draw_message(d, m->u.text.text, m->u.text.len, err);
	default:
		return vox_err_set(err, -ENOTSUP, "not a display command");
	}
}

/* A session: what its messages act on. */
struct session {
	struct vox_display *d;
	struct vox_grab *g;
	const struct vox_tfg_grabber *gr;   /* never NULL (an empty one) */
	struct vox_debounce button;
	struct vox_link *l;
	const volatile sig_atomic_t *stop;
	struct vox_tfg_stats *st;
	uint8_t *frame;         /* the grabber's frame size, allocated at the first grab */
};

static int serve_one(struct session *s, const struct vox_link_msg *raw, struct vox_err *err);

static int grab_buffer(struct session *s, struct vox_err *err)
{
	if (!s->frame)
		s->frame = vox_malloc((size_t)vox_grab_width(s->g) * vox_grab_height(s->g));
	return s->frame ? 0 : vox_err_set(err, -ENOMEM, "no memory for a %ux%u frame",
					  vox_grab_width(s->g), vox_grab_height(s->g));
}

/* The busy line (if any) to @on; its failure is the display's, not the grab's: ignored. */
static void busy(struct session *s, int on)
{
	if (s->gr->busy)
		vox_gpio_set(s->gr->busy, on, NULL);
}

/* tfg.snapshot.grab N: the mean of N frames, placed as a slice. */
static int snapshot(struct session *s, unsigned n, struct vox_err *err)
{
	int rc = grab_buffer(s, err);

	busy(s, 1);
	if (rc == 0)
		rc = vox_grab_integrate(s->g, n, s->frame, err);
	busy(s, 0);
	if (rc == 0)
		rc = vox_tfg_load_slice(s->d, vox_grab_width(s->g), vox_grab_height(s->g), s->frame,
					err);
	if (rc == 0)
		s->st->snapshots++;
	return rc;
}

/*
 * tfg.continuous.grab: frames shown until a message comes (looked for
 * between frames) or the stop flag.  Returns 0 with *@have set if a
 * message other than tfg.stop.grab ended it (in *@next, to be served),
 * or the grabber's, the display's or the link's error.
 */
static int live(struct session *s, struct vox_link_msg *next, bool *have, struct vox_err *err)
{
	int rc = grab_buffer(s, err);

	*have = false;
	if (rc == 0)
		rc = vox_grab_start(s->g, err);
	busy(s, 1);
	while (rc == 0 && !(s->stop && *s->stop)) {
		rc = vox_grab_frame(s->g, s->frame, err);
		if (rc == 0)
			rc = vox_tfg_load_slice(s->d, vox_grab_width(s->g), vox_grab_height(s->g),
						s->frame, err);
		if (rc == 0)
			rc = vox_display_present(s->d, err);
		if (rc)
			break;
		s->st->live++;
		rc = vox_link_recv(s->l, next, 0);
		if (rc == -ETIMEDOUT) {
			rc = 0;
			continue;
		}
		if (rc == 0)
			*have = next->type != VOX_MSG_TFG_STOP_GRAB;
		break;
	}
	vox_grab_stop(s->g);
	busy(s, 0);
	return rc;
}

/* The grab messages with a grabber; *@have as live() sets it. */
static int grab(struct session *s, const struct vox_msg *m, struct vox_link_msg *next, bool *have,
		struct vox_err *err)
{
	struct vox_stage *st = s->gr->stage;
	int rc;

	*have = false;
	if (m->type == VOX_MSG_TFG_STAGE_MOVE || m->type == VOX_MSG_TFG_STAGE_HOME) {
		if (!st)
			return 0;   /* a display without a stage grabs where it is */
		rc = m->type == VOX_MSG_TFG_STAGE_HOME
			     ? vox_stage_home(st, err)
			     : vox_stage_move(st, (int32_t)m->u.request.arg, err);
		s->st->moves += rc == 0;
		return rc;
	}
	if (!s->g)
		return vox_err_set(err, -ENOTSUP, "no grab backend on this display");
	if (m->type == VOX_MSG_TFG_SNAPSHOT_GRAB)
		return snapshot(s, m->u.request.arg, err);
	if (m->type == VOX_MSG_TFG_STOP_GRAB)
		return 0;   /* nothing running: nothing to stop */
	return live(s, next, have, err);
}

static bool is_grab(uint16_t type)
{
	return type == VOX_MSG_TFG_SNAPSHOT_GRAB || type == VOX_MSG_TFG_CONTINUOUS_GRAB ||
	       type == VOX_MSG_TFG_STOP_GRAB || type == VOX_MSG_TFG_STAGE_MOVE ||
	       type == VOX_MSG_TFG_STAGE_HOME;
}

/* One message of the session.  Returns 0 (served), 1 (quit), or a link error. */
static int serve_one(struct session *s, const struct vox_link_msg *raw, struct vox_err *err)
{
	struct vox_display *d = s->d;
	struct vox_link *l = s->l;
	struct vox_tfg_stats *st = s->st;
	struct vox_link_msg next;
	bool have = false;
	struct vox_err e = { 0 };
	const char *name = vox_msg_name(raw->type);
	char unknown[32];
	struct vox_msg m;
	int rc = vox_msg_parse(raw->type, raw->payload, raw->len, &m, &e);

	if (!name) {
		snprintf(unknown, sizeof(unknown), "type 0x%04x", raw->type);
		name = unknown;
	}
	if (rc == 0 && m.type == VOX_MSG_HELLO)
		return answer_hello(l, &m.u.hello, err);
	if (rc == 0 && m.type == VOX_MSG_QUIT) {
		rc = vox_display_flush(d, &e);
		if (rc)
			say(l, "quit", e.msg);   /* the screen could not be kept: say so, still quit */
		return vox_link_send_msg(l, VOX_NODE_ROOT, &m, SERVE_SEND_MS) ? -ECONNRESET : 1;
	}
	if (rc == 0 && (m.type == VOX_MSG_TFG_SEND_SLICE || m.type == VOX_MSG_TFG_SEND_IMAGE))
		rc = send_back(d, l, &m, &e);
	else if (rc == 0 && is_grab(m.type))
		rc = grab(s, &m, &next, &have, &e);
	else if (rc == 0)
		rc = draw(d, &m, &e);
	if (rc == 0)
		rc = vox_display_present(d, &e);
	if (rc == 0) {
		st->commands++;
		return have ? serve_one(s, &next, err) : 0;   /* what ended a live grab */
	}
	st->refused++;
	if (rc == -ENOMSG)
		return say(l, name, "unknown message type");
	return say(l, name, e.msg[0] ? e.msg : strerror(-rc));
}

int vox_tfg_serve(struct vox_display *d, struct vox_link *l, const volatile sig_atomic_t *stop,
		  struct vox_tfg_stats *st, struct vox_err *err)
{
	return vox_tfg_serve_grab(d, NULL, l, stop, st, err);
}

/* Presses of the button since last looked: each a snapshot, shown. */
static void button_poll(struct session *s)
{
	struct vox_gpio_edge e;
	struct vox_err ignored = { 0 };

	for (int n = 0; n < 64 && vox_gpio_edge(s->gr->button, 0, &e, NULL) == 1; n++) {
		if (!vox_debounce_edge(&s->button, e.rising, e.ns) || !s->g)
			continue;
		s->st->presses++;
		if (snapshot(s, s->gr->button_frames ? s->gr->button_frames : 8, &ignored) == 0)
			vox_display_present(s->d, &ignored);
	}
}

/* The session's end: the stage home, the screen kept, the frame freed. */
static void session_end(struct session *s)
{
	struct vox_err e = { 0 };

	if (s->gr->stage && vox_stage_position(s->gr->stage) != 0 &&
	    vox_stage_home(s->gr->stage, &e) == 0)
		s->st->moves++;
	busy(s, 0);
	vox_free(s->frame);
}

int vox_tfg_serve_grab(struct vox_display *d, const struct vox_tfg_grabber *gr,
		       struct vox_link *l, const volatile sig_atomic_t *stop,
		       struct vox_tfg_stats *st, struct vox_err *err)
{
	static const struct vox_tfg_grabber nothing;
	struct vox_tfg_stats none = { 0 };
	struct session s = { .d = d, .gr = gr ? gr : &nothing, .l = l, .stop = stop,
			     .st = st ? st : &none };
	/* a button is looked at between messages, so the wait for one is short */
	int wait = s.gr->button ? 50 : stop ? SERVE_POLL_MS : 60 * SERVE_POLL_MS;
	struct vox_err e = { 0 };
	int rc;

	s.g = s.gr->grab;
	vox_debounce_init(&s.button, s.gr->debounce_ns ? s.gr->debounce_ns
						      : VOX_DEBOUNCE_NS_DEFAULT);
	for (;;) {
		struct vox_link_msg raw;

		if (stop && *stop) {
			rc = vox_err_set(err, -EINTR, "display: stopped");
			break;
		}
		if (s.gr->button)
			button_poll(&s);
		rc = vox_link_recv(l, &raw, wait);
		if (rc == -ETIMEDOUT)
			continue;
		if (rc) {
			vox_err_set(err, rc, "display: the root's link: %s", strerror(-rc));
			break;
		}
		rc = serve_one(&s, &raw, err);
		if (rc == 1) {
			session_end(&s);
			return 0;
		}
		if (rc) {
			if (!err || !err->code)
				vox_err_set(err, rc, "display: the root's link: %s", strerror(-rc));
			break;
		}
	}
	session_end(&s);
	vox_display_flush(d, &e);   /* what was shown stays shown */
	return rc;
}
