/*
 * tfg_cli.c - voxtfg's command line and its sessions (tfg_cli.h).
 *
 * Sessions follow node/serve.c's pattern: the listener stays bound from
 * start to end, accepts with a short timeout so that the stop flag is
 * seen, and while a session runs a helper thread tells any other root
 * that this display is busy.
 */
#include "tfg_cli.h"

#include <getopt.h>
#include <limits.h>
#include <poll.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "common/args.h"
#include "common/cluster.h"
#include "link/portreport.h"
#include "link/tcp.h"
#include "link/uart.h"
#include "tfg/display.h"
#include "tfg/grab.h"
#include "tfg/stage.h"
#include "common/gpio.h"
#include "tfg/server.h"

#define CLI_ACCEPT_MS 1000     /* how often an idle display looks at the stop flag */
#define CLI_POLL_MS   100      /* how often the refuser looks at the session's end */
#define CLI_REPORT_MS 5000
#define CLI_LINK_MS   5000

const char vox_tfg_cli_usage[] =
	"usage: voxtfg --listen [HOST:]PORT | --tty DEV [--baud B] [--rtscts] | --config FILE\n"
	"              --backend fbdev:PATH|png:FILE[,WxH] [--once] [--port-fd FD]\n"
	"  --listen [HOST:]PORT  serve roots on HOST:PORT (HOST default 127.0.0.1; PORT 0: any)\n"
	"  --tty DEV             serve the root on a serial line (opened again per session)\n"
	"  --baud B              its rate (default 115200); --rtscts: hardware flow control\n"
	"  --config FILE         the display statement of a cluster file (docs/cluster.md)\n"
	"  --backend SPEC        fbdev:/dev/fb0, or png:FILE[,WxH] (default 1280x800; written at\n"
	"                        each session's quit and at exit)\n"
	"  --grab SOURCE         synth[:WxH][,noise=S][,seed=N], files:DIR or libcamera[:ID][,WxH]:\n"
	"                        frames for tfg.snapshot.grab / tfg.continuous.grab (default none)\n"
	"  --gpio gpiod|test     the backend of the config's gpio lines (default gpiod;\n"
	"                        test: no hardware, changes only counted)\n"
	"  --stats               at the end, the counters and each gpio line's toggles\n"
	"  --gpio-info CHIP      print each line of CHIP as the kernel has it (consumer,\n"
	"                        direction, active-low; as gpioinfo does) and exit\n"
	"  --once                serve one session, then exit (0 if it ended with quit)\n"
	"  --port-fd FD          write 'port 65534 PORT' and 'ready' to FD once listening\n"
	"  --version, --help\n"
	"Prints 'listening on PORT' once listening.  Serves one root after another; a second\n"
	"root while one is served is refused.\n"
	"SIGINT/SIGTERM end the service (exit 0).\n";

enum { OPT_LISTEN = 256, OPT_TTY, OPT_BAUD, OPT_RTSCTS, OPT_CONFIG, OPT_BACKEND, OPT_ONCE,
       OPT_PORT_FD, OPT_VERSION, OPT_HELP, OPT_GRAB, OPT_GPIO,
       OPT_STATS, OPT_GPIO_INFO };

static const struct option options[] = {
	{ "listen", required_argument, NULL, OPT_LISTEN },
	{ "tty", required_argument, NULL, OPT_TTY },
	{ "baud", required_argument, NULL, OPT_BAUD },
	{ "rtscts", no_argument, NULL, OPT_RTSCTS },
	{ "config", required_argument, NULL, OPT_CONFIG },
	{ "backend", required_argument, NULL, OPT_BACKEND },
	{ "once", no_argument, NULL, OPT_ONCE },
	{ "grab", required_argument, NULL, OPT_GRAB },
	{ "gpio", required_argument, NULL, OPT_GPIO },
	{ "stats", no_argument, NULL, OPT_STATS },
	{ "gpio-info", required_argument, NULL, OPT_GPIO_INFO },
	{ "port-fd", required_argument, NULL, OPT_PORT_FD },
	{ "version", no_argument, NULL, OPT_VERSION },
	{ "help", no_argument, NULL, OPT_HELP },
	{ NULL, 0, NULL, 0 },
};

static int parse_option(int opt, const char *arg, struct vox_tfg_cli *cli, struct vox_err *err)
{
	uint32_t v;

	switch (opt) {
	case OPT_LISTEN: cli->listen = arg; return 0;
	case OPT_TTY: cli->tty = arg; return 0;
	case OPT_BAUD:
		if (vox_arg_uint("baud", arg, 50, 4000000, &cli->baud, err))
			return -EINVAL;
		return vox_uart_baud_ok(cli->baud)
			       ? 0 : vox_err_set(err, -EINVAL, "--baud %s: not a termios rate", arg);
	case OPT_RTSCTS: cli->rtscts = true; return 0;
	case OPT_CONFIG: cli->config = arg; return 0;
	case OPT_BACKEND: cli->backend = arg; return 0;
	case OPT_ONCE: cli->once = true; return 0;
	case OPT_GRAB: cli->grab = arg; return 0;
	case OPT_STATS: cli->stats = true; return 0;
	case OPT_GPIO_INFO: cli->gpio_info = arg; return 0;
	case OPT_GPIO:
		if (strcmp(arg, "gpiod") && strcmp(arg, "test"))
			return vox_err_set(err, -EINVAL, "--gpio %s: gpiod or test", arg);
		cli->gpio = arg;
		return 0;
	case OPT_PORT_FD:
		if (vox_arg_uint("port-fd", arg, 0, INT_MAX, &v, err))
			return -EINVAL;
		cli->port_fd = (int)v;
		return 0;
	case OPT_VERSION: cli->version = true; return 0;
	default: cli->help = true; return 0;
	}
}

int vox_tfg_cli_parse(int argc, char **argv, struct vox_tfg_cli *cli, struct vox_err *err)
{
	int opt;

	memset(cli, 0, sizeof(*cli));
	cli->port_fd = -1;
	opterr = 0;
	optind = 0;
	while ((opt = getopt_long(argc, argv, "h", options, NULL)) != -1) {
		if (opt == '?' || opt == ':')
			return vox_err_set(err, -EINVAL, "unknown or incomplete option '%s' (see --help)",
					   argv[optind - 1]);
		if (parse_option(opt, optarg, cli, err))
			return -EINVAL;
	}
	if (cli->help || cli->version)
		return 0;
	if (optind < argc)
		return vox_err_set(err, -EINVAL, "unexpected argument '%s'", argv[optind]);
	if (cli->gpio_info)
		return 0;
	if (!!cli->listen + !!cli->tty + !!cli->config != 1)
		return vox_err_set(err, -EINVAL, "give one of --listen, --tty, --config (see --help)");
	if ((cli->baud || cli->rtscts) && !cli->tty)
		return vox_err_set(err, -EINVAL, "--baud/--rtscts: for --tty");
	if (!cli->backend)
		return vox_err_set(err, -EINVAL, "--backend fbdev:PATH|png:FILE[,WxH] is required");
	if (cli->gpio && !cli->config)
		return vox_err_set(err, -EINVAL, "--gpio: the lines come from --config FILE");
	return 0;
}

/* Where roots come from: a listener, or a serial device opened per session. */
struct where {
	char host[VOX_CLUSTER_NAME_MAX];
	uint16_t port;
	int lfd;                            /* tcp: bound for the whole service */
	char device[VOX_CLUSTER_NAME_MAX];  /* uart */
	struct vox_uart_cfg uart;
};

/* --listen [HOST:]PORT */
static int where_listen(struct where *w, const char *arg, struct vox_err *err)
{
	const char *c = strrchr(arg, ':');
	uint32_t port;

	if (vox_arg_uint("listen", c ? c + 1 : arg, 0, 65535, &port, NULL) ||
	    (c && (c == arg || c - arg >= (long)sizeof(w->host))))
		return vox_err_set(err, -EINVAL, "--listen %s: not [HOST:]PORT", arg);
	snprintf(w->host, sizeof(w->host), "%.*s", c ? (int)(c - arg) : 9,
		 c ? arg : "127.0.0.1");
	w->port = (uint16_t)port;
	return 0;
}

/* --config FILE: the display statement's end at the display. */
static int where_config(struct where *w, const char *path, struct vox_err *err)
{
	struct vox_cluster *c = vox_cluster_load(path, err);
	int rc = 0;

	if (!c)
		return err && err->code ? err->code : -EINVAL;
	if (!c->has_display) {
		rc = vox_err_set(err, -EINVAL, "%s: no display statement (docs/cluster.md)", path);
	} else if (c->display.kind == VOX_HOP_TCP) {
		snprintf(w->host, sizeof(w->host), "%s", c->display.host);
		w->port = c->display.port;
	} else {
		snprintf(w->device, sizeof(w->device), "%s", c->display.device);
		w->uart = (struct vox_uart_cfg){ c->display.baud, c->display.rtscts };
	}
	vox_cluster_free(c);
	return rc;
}

static int where_init(struct where *w, const struct vox_tfg_cli *cli, struct vox_err *err)
{
	memset(w, 0, sizeof(*w));
	w->lfd = -1;
	if (cli->config)
		return where_config(w, cli->config, err);
	if (cli->listen)
		return where_listen(w, cli->listen, err);
	if (strlen(cli->tty) >= sizeof(w->device))
		return vox_err_set(err, -EINVAL, "--tty %s: name too long", cli->tty);
	snprintf(w->device, sizeof(w->device), "%s", cli->tty);
	w->uart = (struct vox_uart_cfg){ cli->baud ? cli->baud : 115200, cli->rtscts };
	return 0;
}

/* Bind the listener and tell --port-fd and @out where. */
static int where_bind(struct where *w, int *port_fd, FILE *out, struct vox_err *err)
{
	struct vox_port_report r = { .count = 1, .node = { VOX_NODE_DISPLAY } };
	uint16_t bound;

	w->lfd = vox_tcp_listen(w->host, w->port, &bound, err);
	if (w->lfd < 0)
		return w->lfd;
	r.port[0] = bound;
	if (out) {
		fprintf(out, "listening on %u\n", bound);
		fflush(out);
	}
	if (*port_fd >= 0) {
		vox_portreport_write(*port_fd, &r, CLI_REPORT_MS);
		close(*port_fd);
		*port_fd = -1;
	}
	return 0;
}

/* The refuser: while a session runs, every other root is told and closed. */
struct refuser {
	int lfd;
	atomic_bool done;
	pthread_t thread;
};

static void refuse(int lfd)
{
	static const char text[] = "display: serving another root; try again later";
	struct vox_link_opts o = { .node = VOX_NODE_DISPLAY, .timeout_ms = 1000 };
	struct vox_link *l = vox_tcp_accept(lfd, &o, 0, NULL);
	struct vox_msg m = { .type = VOX_MSG_MESSAGE };

	if (!l)
		return;
	memcpy(m.u.text.sender, "tfg", 3);
	m.u.text.len = (uint16_t)(sizeof(text) - 1);
	m.u.text.text = text;
	vox_link_send_msg(l, VOX_NODE_ROOT, &m, 1000);
	vox_link_free(l);
}

static void *refuser_main(void *arg)
{
	struct refuser *r = arg;
	struct pollfd p = { .fd = r->lfd, .events = POLLIN };

	while (!atomic_load(&r->done))
		if (poll(&p, 1, CLI_POLL_MS) > 0 && (p.revents & POLLIN))
			refuse(r->lfd);
	return NULL;
}

/* The next root's link: accepted (NULL with -ETIMEDOUT now and then), or the device opened. */
static struct vox_link *where_next(struct where *w, struct vox_err *err)
{
	/* uncompressed: the display answers hello itself (server.c) and sends little */
	struct vox_link_opts o = { .node = VOX_NODE_DISPLAY, .timeout_ms = CLI_LINK_MS };

	if (w->lfd >= 0)
		return vox_tcp_accept(w->lfd, &o, CLI_ACCEPT_MS, err);
	return vox_uart_open(w->device, &w->uart, &o, err);
}

/* One session on @l.  Returns vox_tfg_serve's code. */
static int session(struct vox_display *d, const struct vox_tfg_grabber *g, struct where *w,
		   struct vox_link *l, const volatile sig_atomic_t *stop, struct vox_tfg_stats *st,
		   struct vox_err *err)
{
	struct refuser r = { .lfd = w->lfd };
	bool refusing = false;
	int rc;

	atomic_init(&r.done, false);
	if (w->lfd >= 0)
		refusing = pthread_create(&r.thread, NULL, refuser_main, &r) == 0;
	rc = vox_tfg_serve_grab(d, g, l, stop, st, err);
	if (refusing) {
		atomic_store(&r.done, true);
		pthread_join(r.thread, NULL);
	}
	return rc;
}

static int serve_all(struct vox_display *d, const struct vox_tfg_grabber *g, struct where *w,
		     const struct vox_tfg_cli *cli, unsigned *sessions, struct vox_tfg_stats *st,
		     struct vox_err *err)
{
	static const volatile sig_atomic_t never;
	const volatile sig_atomic_t *stop = cli->stop ? cli->stop : &never;

	while (!*stop) {
		struct vox_err e = { 0 };
		struct vox_link *l = where_next(w, &e);
		int rc;

		if (!l && w->lfd >= 0 && e.code == -ETIMEDOUT)
			continue;
		if (!l)
			return vox_err_set(err, e.code ? e.code : -EIO, "%s", e.msg);
		rc = session(d, g, w, l, stop, st, &e);
		vox_link_free(l);
		if (sessions)
			(*sessions)++;
		if (cli->once)
			return rc && rc != -EINTR
				       ? vox_err_set(err, rc, "the session ended without quit: %s", e.msg)
				       : 0;
		if (rc && w->lfd < 0 && rc != -EINTR && rc != -ETIMEDOUT)
			return vox_err_set(err, rc, "%s: %s", w->device, e.msg);
	}
	return 0;
}

/* --grab: the source, or NULL (told on @out) when it cannot be opened. */
static struct vox_grab *grab_open(const char *spec, FILE *out)
{
	struct vox_err e = { 0 };
	struct vox_grab *g = spec ? vox_grab_open(spec, &e) : NULL;

	if (spec && !g && out) {
		fprintf(out, "grab: %s; serving without a grabber\n", e.msg);
		fflush(out);
	}
	return g;
}

/* The grabber's hardware: the config's gpio lines and the stage on them. */
struct hw {
	struct vox_gpio *gpio;
	struct vox_gpio_line *line[VOX_CLUSTER_GPIO_ROLES];
	struct vox_stage *stage;
	struct vox_tfg_grabber gr;
};

static int hw_lines(struct hw *h, const struct vox_cluster *c, struct vox_err *err)
{
	static const int initial[VOX_CLUSTER_GPIO_ROLES] = { 0, -1, 0, 0 };
	char consumer[32];

	for (int r = 0; r < VOX_CLUSTER_GPIO_ROLES; r++) {
		const struct vox_cluster_gpio *cg = &c->gpio[r];
		struct vox_gpio_where w = { .offset = cg->line, .active_low = cg->active_low };

		if (!cg->set)
			continue;
		snprintf(w.chip, sizeof(w.chip), "%s", cg->chip);
		snprintf(consumer, sizeof(consumer), "voxproc-%s", vox_cluster_gpio_name(r));
		h->line[r] = vox_gpio_request(h->gpio, &w, consumer, initial[r], err);
		if (!h->line[r])
			return err && err->code ? err->code : -EIO;
	}
	if (!!h->line[VOX_CLUSTER_GPIO_STEP] != !!h->line[VOX_CLUSTER_GPIO_DIR])
		return vox_err_set(err, -EINVAL, "a z-stage needs both gpio step and gpio dir");
	if (h->line[VOX_CLUSTER_GPIO_STEP]) {
		h->stage = vox_stage_new(h->line[VOX_CLUSTER_GPIO_STEP], h->line[VOX_CLUSTER_GPIO_DIR],
					 c->stage_pulse_us ? c->stage_pulse_us : VOX_STAGE_PULSE_US,
					 c->stage_pulse_us ? c->stage_settle_ms : VOX_STAGE_SETTLE_MS);
		if (!h->stage)
			return vox_err_set(err, -ENOMEM, "no memory for the stage");
	}
	return 0;
}

static int hw_open(struct hw *h, const struct vox_tfg_cli *cli, struct vox_grab *g,
		   struct vox_err *err)
{
	struct vox_cluster *c;
	int rc = 0;

	memset(h, 0, sizeof(*h));
	h->gr.grab = g;
	if (!cli->config)
		return 0;
	c = vox_cluster_load(cli->config, err);
	if (!c)
		return err && err->code ? err->code : -EINVAL;
	for (int r = 0; r < VOX_CLUSTER_GPIO_ROLES && !h->gpio && rc == 0; r++)
		if (c->gpio[r].set) {
			h->gpio = cli->gpio && !strcmp(cli->gpio, "test") ? vox_gpio_test()
									  : vox_gpio_gpiod();
			if (!h->gpio)
				rc = vox_err_set(err, -ENOMEM, "no memory for gpio");
		}
	if (rc == 0 && h->gpio)
		rc = hw_lines(h, c, err);
	vox_cluster_free(c);
	h->gr.stage = h->stage;
	h->gr.busy = h->line[VOX_CLUSTER_GPIO_BUSY];
	h->gr.button = h->line[VOX_CLUSTER_GPIO_BUTTON];
	return rc;
}

static void hw_close(struct hw *h)
{
	vox_stage_free(h->stage);
	vox_gpio_free(h->gpio);   /* its lines with it */
}

/* --stats */
static void hw_stats(const struct hw *h, const struct vox_tfg_stats *st, FILE *out)
{
	fprintf(out, "stats: commands %u refused %u snapshots %u live %llu presses %u moves %u "
		"steps %llu\n", st->commands, st->refused, st->snapshots,
		(unsigned long long)st->live, st->presses, st->moves,
		(unsigned long long)(h->stage ? vox_stage_steps(h->stage) : 0));
	for (int r = 0; r < VOX_CLUSTER_GPIO_ROLES; r++)
		if (h->line[r] && r != VOX_CLUSTER_GPIO_BUTTON)
			fprintf(out, "gpio %s: %llu toggles\n", vox_cluster_gpio_name(r),
				(unsigned long long)vox_gpio_toggles(h->line[r]));
	fflush(out);
}

/* --gpio-info CHIP: "chip NAME [LABEL] N lines", then "line O: ..." a line. */
static int gpio_info(const char *chip, FILE *out, struct vox_err *err)
{
	struct vox_gpio_info info[64];
	char label[64];
	unsigned n;
	int rc = vox_gpio_gpiod_info(chip, label, info, 64, &n, err);

	if (rc || !out)
		return rc;
	fprintf(out, "chip %s [%s] %u lines\n", chip, label, n);
	for (unsigned i = 0; i < n && i < 64; i++)
		fprintf(out, "line %u: %s%s%s %s%s\n", i, info[i].used ? "\"" : "unused",
			info[i].consumer, info[i].used ? "\"" : "", info[i].output ? "output" : "input",
			info[i].active_low ? " active-low" : "");
	return 0;
}

int vox_tfg_cli_run(struct vox_tfg_cli *cli, FILE *out, unsigned *sessions, struct vox_err *err)
{
	struct vox_tfg_stats st = { 0 };
	struct vox_display *d = NULL;
	struct vox_err e = { 0 };
	struct hw h = { 0 };
	struct where w;
	int rc, crc;

	if (cli->gpio_info)
		return gpio_info(cli->gpio_info, out, err);
	rc = where_init(&w, cli, err);

	if (rc == 0) {
		d = vox_display_open(cli->backend, err);
		rc = d ? 0 : err && err->code ? err->code : -EIO;
	}
	if (rc == 0)
		rc = hw_open(&h, cli, grab_open(cli->grab, out), err);
	/* bound only once the screen is there: a root that connects is served at once */
	if (rc == 0 && !w.device[0])
		rc = where_bind(&w, &cli->port_fd, out, err);
	if (cli->port_fd >= 0)
		close(cli->port_fd);
	cli->port_fd = -1;
	if (rc == 0)
		rc = serve_all(d, &h.gr, &w, cli, sessions, &st, err);
	if (w.lfd >= 0)
		close(w.lfd);
	if (cli->stats && out)
		hw_stats(&h, &st, out);
	vox_grab_free(h.gr.grab);
	hw_close(&h);
	crc = vox_display_close(d, &e);
	if (crc && !rc)
		rc = vox_err_set(err, crc, "%s: %s", cli->backend, e.msg);
	return rc;
}
