/*
 * cluster.c - the cluster description: parser, writer, shorthand.
 *
 * The parser takes a whole file in memory, one line at a time through a
 * fixed buffer, so no line, word or count is used before it is bounded.  A
 * file must end with a newline: a file cut short in the middle of its last
 * line ("link tcp 10.0.0.2:70" of ":7000") would otherwise parse into a
 * plausible, wrong cluster.
 *
 * A uart hop is one cable, so a board whose uart devices are named must
 * have exactly one node with an off-board parent, and no device may be
 * used twice on one machine (a board or the root controller); both are
 * checked once the topology is known.  Launcher-chosen devices ("-", a pty
 * per hop) are exempt.
 */
#include "cluster.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "alloc.h"
#include "infile.h"

#define WORDS_MAX 12

/* What the messages need besides the result. */
struct parse {
	const char *name;
	int line;                               /* current line, 1-based */
	int board_line[VOX_CLUSTER_BOARDS_MAX]; /* where each board was described, 0: not yet */
	int topology_line;
	int mesh_line;
	int display_line;
	int key_line, insecure_line, memory_line;
	int bind_line[VOX_CLUSTER_BOARDS_MAX];
	int gpio_line[VOX_CLUSTER_GPIO_ROLES], stage_line;
	int busy_line[VOX_CLUSTER_BOARDS_MAX];  /* gpio board B busy */
	struct vox_err *err;
};

__attribute__((format(printf, 2, 3)))
static int perr(struct parse *p, const char *fmt, ...)
{
	char what[VOX_ERR_LEN];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(what, sizeof(what), fmt, ap);
	va_end(ap);
	return vox_err_set(p->err, -EINVAL, "%s:%d: %s", p->name, p->line, what);
}

/* Decimal digits only, at most @max.  Returns 0, -EINVAL (not a number) or -ERANGE. */
static int parse_num(const char *s, uint32_t max, uint32_t *out)
{
	uint64_t v = 0;

	if (!*s)
		return -EINVAL;
	for (; *s; s++) {
		if (*s < '0' || *s > '9')
			return -EINVAL;
		if (v <= UINT32_MAX)
			v = v * 10 + (uint64_t)(*s - '0');
	}
	if (v > max)
		return -ERANGE;
	*out = (uint32_t)v;
	return 0;
}

static int parse_number(struct parse *p, const char *word, const char *what, uint32_t max,
			uint32_t *out)
{
	int ret = parse_num(word, max, out);

	if (ret == -EINVAL)
		return perr(p, "bad number '%.40s' for %s", word, what);
	if (ret == -ERANGE)
		return perr(p, "%s %.40s: at most %u", what, word, max);
	return 0;
}

/* Copy @s into a name field; "-" means "chosen by the launcher" (""). */
static int parse_name(struct parse *p, const char *s, const char *what, char *out)
{
	size_t n = strlen(s);

	if (strcmp(s, "-") == 0)
		n = 0;
	if (n >= VOX_CLUSTER_NAME_MAX)
		return perr(p, "%s '%.40s...' too long (at most %d bytes)", what, s,
			    VOX_CLUSTER_NAME_MAX - 1);
	memcpy(out, s, n);
	out[n] = '\0';
	return 0;
}

/* HOST:PORT or [V6ADDR]:PORT. */
static int parse_tcp(struct parse *p, const char *s, struct vox_cluster_hop *hop)
{
	const char *colon, *host = s;
	size_t hlen;
	uint32_t port;
	int ret;

	if (s[0] == '[') {
		const char *close = strchr(s, ']');

		if (!close || close[1] != ':')
			return perr(p, "bad tcp address '%.40s' (want [ADDRESS]:PORT)", s);
		host = s + 1;
		hlen = (size_t)(close - host);
		colon = close + 1;
	} else {
		colon = strchr(s, ':');
		if (!colon || strrchr(s, ':') != colon)
			return perr(p, "bad tcp address '%.40s' (want HOST:PORT)", s);
		hlen = (size_t)(colon - s);
	}
	if (hlen == 0)
		return perr(p, "bad tcp address '%.40s': no host", s);
	if (hlen >= VOX_CLUSTER_NAME_MAX)
		return perr(p, "tcp host too long (at most %d bytes)", VOX_CLUSTER_NAME_MAX - 1);
	ret = parse_number(p, colon + 1, "tcp port", 65535, &port);
	if (ret)
		return ret;
	memcpy(hop->host, host, hlen);
	hop->host[hlen] = '\0';
	hop->port = (uint16_t)port;
	return 0;
}

/* link uart DEVICE BAUD from PEER_DEVICE [rtscts], from w[0] = DEVICE */
static int parse_uart(struct parse *p, char **w, int nw, struct vox_cluster_hop *hop)
{
	int ret;

	if ((nw != 4 && nw != 5) || strcmp(w[2], "from") != 0 ||
	    (nw == 5 && strcmp(w[4], "rtscts") != 0))
		return perr(p, "link uart takes DEVICE BAUD from PEER_DEVICE [rtscts]");
	ret = parse_name(p, w[0], "uart device", hop->device);
	if (!ret)
		ret = parse_number(p, w[1], "baud", VOX_CLUSTER_BAUD_MAX, &hop->baud);
	if (!ret && hop->baud == 0)
		ret = perr(p, "baud 0");
	if (!ret)
		ret = parse_name(p, w[3], "uart peer device", hop->peer);
	hop->rtscts = nw == 5;
	return ret;
}

/* board B cores C link KIND ARGS... */
static int parse_board(struct parse *p, struct vox_cluster *c, char **w, int nw)
{
	struct vox_cluster_hop *hop;
	uint32_t idx = 0, cores = 0;
	int ret;

	if (nw < 2)
		return perr(p, "board: missing board number");
	ret = parse_number(p, w[1], "board", VOX_CLUSTER_BOARDS_MAX - 1, &idx);
	if (ret)
		return ret;
	if (p->board_line[idx])
		return perr(p, "board %u already described on line %d", idx, p->board_line[idx]);
	if (nw < 4 || strcmp(w[2], "cores") != 0)
		return perr(p, "board %u: expected 'cores N'", idx);
	ret = parse_num(w[3], VOX_TOPO_NODES_MAX, &cores);
	if (ret == -EINVAL)
		return perr(p, "bad number '%.40s' for cores", w[3]);
	if (ret == 0 && cores == 0)
		return perr(p, "board %u: cores 0 (at least 1)", idx);
	if (ret == -ERANGE || c->nodes + (int)cores > VOX_TOPO_NODES_MAX)
		return perr(p, "too many nodes: board %u takes the total past %d (cores %.40s after %d)",
			    idx, VOX_TOPO_NODES_MAX, w[3], c->nodes);
	if (nw < 6 || strcmp(w[4], "link") != 0)
		return perr(p, "board %u: expected 'link tcp|uart|pair ...'", idx);

	hop = &c->board[idx].up;
	if (strcmp(w[5], "tcp") == 0) {
		hop->kind = VOX_HOP_TCP;
		ret = nw == 7 ? parse_tcp(p, w[6], hop) : perr(p, "link tcp takes HOST:PORT");
	} else if (strcmp(w[5], "uart") == 0) {
		hop->kind = VOX_HOP_UART;
		ret = parse_uart(p, w + 6, nw - 6, hop);
	} else if (strcmp(w[5], "pair") == 0) {
		hop->kind = VOX_HOP_PAIR;
		ret = nw == 6 ? 0 : perr(p, "link pair takes nothing more");
	} else {
		ret = perr(p, "unknown link '%.40s' (tcp, uart or pair)", w[5]);
	}
	if (ret)
		return ret;
	/* core k listens on PORT + k */
	if (hop->kind == VOX_HOP_TCP && hop->port && hop->port + cores - 1 > 65535)
		return perr(p, "board %u: tcp ports %u..%u: at most 65535", idx, hop->port,
			    hop->port + cores - 1);
	c->board[idx].cores = (int)cores;
	c->nodes += (int)cores;
	if ((int)idx >= c->boards)
		c->boards = (int)idx + 1;
	p->board_line[idx] = p->line;
	return 0;
}

/* display link tcp HOST:PORT | display link uart DEVICE BAUD from PEER [rtscts] */
static int parse_display(struct parse *p, struct vox_cluster *c, char **w, int nw)
{
	struct vox_cluster_hop *hop = &c->display;
	int ret;

	if (p->display_line)
		return perr(p, "display already described on line %d", p->display_line);
	if (nw < 3 || strcmp(w[1], "link") != 0)
		return perr(p, "display: expected 'link tcp|uart ...'");
	if (strcmp(w[2], "tcp") == 0) {
		hop->kind = VOX_HOP_TCP;
		ret = nw == 4 ? parse_tcp(p, w[3], hop) : perr(p, "display link tcp takes HOST:PORT");
		if (!ret && hop->port == 0)
			ret = perr(p, "display: tcp port 0 (no launcher starts a display: name its port)");
	} else if (strcmp(w[2], "uart") == 0) {
		hop->kind = VOX_HOP_UART;
		ret = parse_uart(p, w + 3, nw - 3, hop);
		if (!ret && (!hop->device[0] || !hop->peer[0]))
			ret = perr(p, "display: uart device '-' (no launcher starts a display: name both devices)");
	} else {
		ret = perr(p, "display: unknown link '%.40s' (tcp or uart)", w[2]);
	}
	if (ret)
		return ret;
	c->has_display = true;
	p->display_line = p->line;
	return 0;
}

/* key PATH, insecure, bind B ADDR, memory MIB: who may connect, what a node may use. */
static int parse_access(struct parse *p, struct vox_cluster *c, char **w, int nw)
{
	uint32_t v;
	int ret;

	if (strcmp(w[0], "key") == 0) {
		if (p->key_line)
			return perr(p, "key already given on line %d", p->key_line);
		if (nw != 2)
			return perr(p, "key takes one PATH (the cluster key file)");
		if (strlen(w[1]) >= VOX_CLUSTER_PATH_MAX)
			return perr(p, "key: path longer than %d bytes", VOX_CLUSTER_PATH_MAX - 1);
		snprintf(c->key, sizeof(c->key), "%s", w[1]);
		p->key_line = p->line;
	} else if (strcmp(w[0], "insecure") == 0) {
		if (p->insecure_line)
			return perr(p, "insecure already given on line %d", p->insecure_line);
		if (nw != 1)
			return perr(p, "insecure takes nothing more");
		c->insecure = true;
		p->insecure_line = p->line;
	} else if (strcmp(w[0], "memory") == 0) {
		if (p->memory_line)
			return perr(p, "memory already given on line %d", p->memory_line);
		if (nw != 2)
			return perr(p, "memory takes MIB (each node's budget)");
		ret = parse_number(p, w[1], "memory", VOX_CLUSTER_MEMORY_MAX, &v);
		if (ret)
			return ret;
		if (v == 0)
			return perr(p, "memory 0 (at least 1 MiB)");
		c->memory_mib = v;
		p->memory_line = p->line;
	} else {
		if (nw != 3)
			return perr(p, "bind takes B ADDR (board B's listeners bind ADDR)");
		ret = parse_number(p, w[1], "bind", VOX_CLUSTER_BOARDS_MAX - 1, &v);
		if (ret)
			return ret;
		if (p->bind_line[v])
			return perr(p, "bind %u already given on line %d", v, p->bind_line[v]);
		ret = parse_name(p, w[2], "bind address", c->board[v].bind);
		if (ret)
			return ret;
		p->bind_line[v] = p->line;
	}
	if (c->key[0] && c->insecure)
		return perr(p, "key and insecure both given: choose one");
	return 0;
}

static const char *const gpio_names[VOX_CLUSTER_GPIO_ROLES] = { "busy", "button", "step", "dir" };

const char *vox_cluster_gpio_name(enum vox_cluster_gpio_role r)
{
	return r < VOX_CLUSTER_GPIO_ROLES ? gpio_names[r] : "?";
}

/* CHIP LINE [active-low] of a gpio statement, into @g. */
static int parse_gpio_line(struct parse *p, char **w, int nw, struct vox_cluster_gpio *g)
{
	int ret = parse_name(p, w[0], "gpio chip", g->chip);

	if (!ret)
		ret = parse_number(p, w[1], "gpio line", 1023, &g->line);
	if (ret)
		return ret;
	g->active_low = nw == 3;
	g->set = true;
	return 0;
}

/* gpio board B busy CHIP LINE [active-low]: a node board's busy LED. */
static int parse_gpio_board(struct parse *p, struct vox_cluster *c, char **w, int nw)
{
	uint32_t b;
	int ret;

	if (nw < 6 || nw > 7 || strcmp(w[3], "busy") || (nw == 7 && strcmp(w[6], "active-low")))
		return perr(p, "gpio board takes B busy CHIP LINE [active-low]");
	ret = parse_number(p, w[2], "gpio board", VOX_CLUSTER_BOARDS_MAX - 1, &b);
	if (ret)
		return ret;
	if (p->busy_line[b])
		return perr(p, "gpio board %u busy already given on line %d", b, p->busy_line[b]);
	ret = parse_gpio_line(p, w + 4, nw - 4, &c->board[b].busy);
	if (!ret)
		p->busy_line[b] = p->line;
	return ret;
}

/* gpio ROLE CHIP LINE [active-low]; stage pulse US settle MS (docs/grabber.md). */
static int parse_gpio(struct parse *p, struct vox_cluster *c, char **w, int nw)
{
	uint32_t v, settle;
	int r, ret;

	if (strcmp(w[0], "gpio") == 0 && nw >= 2 && strcmp(w[1], "board") == 0)
		return parse_gpio_board(p, c, w, nw);
	if (strcmp(w[0], "stage") == 0) {
		if (p->stage_line)
			return perr(p, "stage already given on line %d", p->stage_line);
		if (nw != 5 || strcmp(w[1], "pulse") || strcmp(w[3], "settle"))
			return perr(p, "stage takes 'pulse US settle MS'");
		ret = parse_number(p, w[2], "stage pulse", 1000000, &v);
		if (!ret)
			ret = parse_number(p, w[4], "stage settle", 60000, &settle);
		if (ret)
			return ret;
		if (v == 0)
			return perr(p, "stage pulse 0 (at least 1 us)");
		c->stage_pulse_us = v;
		c->stage_settle_ms = settle;
		p->stage_line = p->line;
		return 0;
	}
	for (r = 0; r < VOX_CLUSTER_GPIO_ROLES && (nw < 2 || strcmp(w[1], gpio_names[r])); r++)
		;
	if (r == VOX_CLUSTER_GPIO_ROLES || nw < 4 || nw > 5 ||
	    (nw == 5 && strcmp(w[4], "active-low")))
		return perr(p, "gpio takes busy|button|step|dir CHIP LINE [active-low], or "
			    "board B busy CHIP LINE [active-low]");
	if (p->gpio_line[r])
		return perr(p, "gpio %s already given on line %d", gpio_names[r], p->gpio_line[r]);
	ret = parse_gpio_line(p, w + 2, nw - 2, &c->gpio[r]);
	if (!ret)
		p->gpio_line[r] = p->line;
	return ret;
}

static int parse_line(struct parse *p, struct vox_cluster *c, char *line)
{
	char *w[WORDS_MAX];
	char *hash = strchr(line, '#'), *save = NULL;
	int nw = 0;

	if (hash)
		*hash = '\0';
	for (char *s = strtok_r(line, " \t\r", &save); s; s = strtok_r(NULL, " \t\r", &save)) {
		if (nw == WORDS_MAX)
			return perr(p, "too many words (at most %d)", WORDS_MAX);
		w[nw++] = s;
	}
	if (nw == 0)
		return 0;
	if (strcmp(w[0], "topology") == 0) {
		if (p->topology_line)
			return perr(p, "topology already given on line %d", p->topology_line);
		if (nw != 2 || vox_topo_kind_parse(w[1], &c->topology))
			return perr(p, "topology takes 'pipeline' or 'tree'");
		p->topology_line = p->line;
		return 0;
	}
	if (strcmp(w[0], "mesh") == 0) {
		if (p->mesh_line)
			return perr(p, "mesh already given on line %d", p->mesh_line);
		if (nw != 1)
			return perr(p, "mesh takes no words");
		c->mesh = true;
		p->mesh_line = p->line;
		return 0;
	}
	if (strcmp(w[0], "board") == 0)
		return parse_board(p, c, w, nw);
	if (strcmp(w[0], "display") == 0)
		return parse_display(p, c, w, nw);
	if (strcmp(w[0], "key") == 0 || strcmp(w[0], "insecure") == 0 ||
	    strcmp(w[0], "bind") == 0 || strcmp(w[0], "memory") == 0)
		return parse_access(p, c, w, nw);
	if (strcmp(w[0], "gpio") == 0 || strcmp(w[0], "stage") == 0)
		return parse_gpio(p, c, w, nw);
	return perr(p, "unknown keyword '%.40s' (topology, mesh, board, display, key, "
		    "insecure, bind, memory, gpio or stage)", w[0]);
}

/* Board-major node ids.  Returns the index of the first board not described, or -1. */
static int number_nodes(struct vox_cluster *c)
{
	int first = 0;

	for (int b = 0; b < c->boards; b++) {
		if (c->board[b].cores == 0)
			return b;
		c->board[b].first = first;
		first += c->board[b].cores;
	}
	return -1;
}

/* A uart device in use: slot 0 is the root controller, slot b+1 board b. */
struct uart_use {
	int slot;
	const char *dev;
};

static int uart_claim(struct parse *p, struct uart_use *use, int *n, int slot, const char *dev,
		      int b)
{
	if (!dev[0])
		return 0;
	for (int k = 0; k < *n; k++) {
		if (use[k].slot != slot || strcmp(use[k].dev, dev) != 0)
			continue;
		if (slot == 0)
			return perr(p, "board %d: uart device %s used twice on the root", b, dev);
		return perr(p, "board %d: uart device %s used twice on board %d", b, dev, slot - 1);
	}
	use[*n].slot = slot;
	use[(*n)++].dev = dev;
	return 0;
}

/* The display's PEER is a device on the root: not one that board 0's cable uses. */
static int display_uart_check(struct parse *p, const struct vox_cluster *c)
{
	const struct vox_cluster_hop *b0 = &c->board[0].up;

	if (b0->kind == VOX_HOP_UART && strcmp(b0->peer, c->display.peer) == 0) {
		p->line = p->display_line;
		return perr(p, "display: uart device %s used twice on the root (board 0's link)",
			    c->display.peer);
	}
	return 0;
}

/* The uart rules of the file comment. */
static int check_uarts(struct parse *p, const struct vox_cluster *c, const struct vox_topo *t)
{
	struct uart_use *use;
	int ret = 0, nuse = 0;

	/* at most two ends per board */
	use = vox_calloc(2 * (size_t)c->boards, sizeof(*use));
	if (!use)
		return vox_err_set(p->err, -ENOMEM, "%s: out of memory", p->name);
	for (int b = 0; b < c->boards && !ret; b++) {
		const struct vox_cluster_board *bd = &c->board[b];
		int hops = 0, from = -1;

		if (bd->up.kind != VOX_HOP_UART || (!bd->up.device[0] && !bd->up.peer[0]))
			continue;
		p->line = p->board_line[b];
		for (int i = bd->first; i < bd->first + bd->cores; i++) {
			int parent = t->node[i].parent, pb = -1, core;

			if (parent != VOX_TOPO_CONTROLLER)
				vox_cluster_locate(c, parent, &pb, &core);
			if (pb != b) {
				hops++;
				from = pb;
			}
		}
		if (hops != 1) {
			ret = perr(p, "board %d: a uart link is one hop, but the %s gives this board %d; "
				   "use tcp", b, vox_topo_kind_name(c->topology), hops);
			break;
		}
		ret = uart_claim(p, use, &nuse, b + 1, bd->up.device, b);
		if (!ret)
			ret = uart_claim(p, use, &nuse, from + 1, bd->up.peer, b);
	}
	vox_free(use);
	if (!ret && c->has_display && c->display.kind == VOX_HOP_UART)
		ret = display_uart_check(p, c);
	return ret;
}

int vox_cluster_mesh_check(const struct vox_cluster *c, int *board, char *why, size_t n)
{
	*board = -1;
	if (!c->mesh)
		return 0;
	for (int b = 0; b < c->boards; b++) {
		enum vox_hop_kind k = c->board[b].up.kind;

		*board = b;
		if (k == VOX_HOP_UART) {
			snprintf(why, n, "mesh: board %d's link is uart, and a cable carries one hop "
				 "(a mesh links every node to every other: use tcp)", b);
			return -EINVAL;
		}
		if (k != c->board[0].up.kind) {
			snprintf(why, n, "mesh: board %d's link is %s but board 0's is %s (a mesh is "
				 "all tcp or, in one process, all pair)", b,
				 k == VOX_HOP_TCP ? "tcp" : "pair",
				 c->board[0].up.kind == VOX_HOP_TCP ? "tcp" : "pair");
			return -EINVAL;
		}
	}
	*board = -1;
	return 0;
}

static int parse_text(struct parse *p, struct vox_cluster *c, const char *text, size_t len)
{
	struct vox_topo *t;
	size_t pos = 0;
	int ret, missing;

	c->topology = VOX_TOPO_KIND_PIPELINE;
	while (pos < len) {
		const char *nl = memchr(text + pos, '\n', len - pos);
		size_t n = nl ? (size_t)(nl - (text + pos)) : len - pos;
		char line[VOX_CLUSTER_LINE_MAX + 1];

		p->line++;
		if (n > VOX_CLUSTER_LINE_MAX)
			return perr(p, "line too long (%zu bytes, at most %d)", n, VOX_CLUSTER_LINE_MAX);
		if (!nl)
			return perr(p, "truncated (the last line has no newline)");
		if (memchr(text + pos, '\0', n))
			return perr(p, "NUL byte (not a text file)");
		memcpy(line, text + pos, n);
		line[n] = '\0';
		ret = parse_line(p, c, line);
		if (ret)
			return ret;
		pos += n + 1;
	}
	if (p->line == 0)
		p->line = 1;
	if (c->boards == 0)
		return perr(p, "no boards");
	missing = number_nodes(c);
	if (missing >= 0)
		return perr(p, "board %d missing (boards go up to %d)", missing, c->boards - 1);
	for (int b = c->boards; b < VOX_CLUSTER_BOARDS_MAX; b++)
		if (p->bind_line[b]) {
			p->line = p->bind_line[b];
			return perr(p, "bind %d: no such board (boards go up to %d)", b,
				    c->boards - 1);
		}
	for (int b = c->boards; b < VOX_CLUSTER_BOARDS_MAX; b++)
		if (p->busy_line[b]) {
			p->line = p->busy_line[b];
			return perr(p, "gpio board %d: no such board (boards go up to %d)", b,
				    c->boards - 1);
		}
	t = vox_malloc(sizeof(*t));
	if (!t)
		return vox_err_set(p->err, -ENOMEM, "%s: out of memory", p->name);
	ret = vox_topo_build(t, c->nodes, c->topology);
	if (!ret)
		ret = check_uarts(p, c, t);
	vox_free(t);
	if (!ret) {
		char why[VOX_ERR_LEN - 80];
		int b;

		if (vox_cluster_mesh_check(c, &b, why, sizeof(why))) {
			p->line = b >= 0 && p->board_line[b] ? p->board_line[b] : p->mesh_line;
			ret = perr(p, "%s", why);
		}
	}
	return ret;
}

struct vox_cluster *vox_cluster_parse(const char *text, size_t len, const char *name,
				      struct vox_err *err)
{
	struct vox_cluster *c;
	struct parse *p;
	int ret;

	if (len > VOX_CLUSTER_FILE_MAX) {
		vox_err_set(err, -EINVAL, "%s: %zu bytes, more than a cluster file may have (%u)",
			    name, len, VOX_CLUSTER_FILE_MAX);
		errno = EINVAL;
		return NULL;
	}
	c = vox_calloc(1, sizeof(*c));
	if (!c)
		goto err_nomem;
	p = vox_calloc(1, sizeof(*p));
	if (!p)
		goto err_free_cluster;
	p->name = name;
	p->err = err;
	ret = parse_text(p, c, text, len);
	vox_free(p);
	if (ret) {
		vox_free(c);
		errno = -ret;
		return NULL;
	}
	return c;

err_free_cluster:
	vox_free(c);
err_nomem:
	vox_err_set(err, -ENOMEM, "%s: out of memory", name);
	errno = ENOMEM;
	return NULL;
}

struct vox_cluster *vox_cluster_load(const char *path, struct vox_err *err)
{
	struct vox_cluster *c;
	char *text = NULL;
	size_t len = 0;
	int ret;

	ret = vox_infile_read(path, VOX_CLUSTER_FILE_MAX, &text, &len, err);
	if (ret == -EFBIG && len)
		ret = vox_err_set(err, -EINVAL, "%s: %zu bytes, more than a cluster file may have (%u)",
				  path, len, VOX_CLUSTER_FILE_MAX);
	else if (ret == -EFBIG)
		ret = vox_err_set(err, -EINVAL, "%s: more than a cluster file may have (%u bytes)",
				  path, VOX_CLUSTER_FILE_MAX);
	if (ret) {
		errno = -ret;
		return NULL;
	}
	c = vox_cluster_parse(text, len, path, err);
	ret = errno;
	vox_free(text);
	errno = ret;
	return c;
}

__attribute__((format(printf, 3, 4)))
static struct vox_cluster *short_err(struct vox_err *err, const char *spec, const char *fmt, ...)
{
	char what[VOX_ERR_LEN];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(what, sizeof(what), fmt, ap);
	va_end(ap);
	vox_err_set(err, -EINVAL, "cluster '%.64s': %s", spec, what);
	errno = EINVAL;
	return NULL;
}

/* Leading decimal number of *@s, advancing it; -1 when none or above VOX_TOPO_NODES_MAX. */
static long short_num(const char **s)
{
	long v = 0;

	if (**s < '0' || **s > '9')
		return -1;
	for (; **s >= '0' && **s <= '9'; (*s)++)
		if (v <= VOX_TOPO_NODES_MAX)
			v = v * 10 + (**s - '0');
	return v;
}

struct vox_cluster *vox_cluster_shorthand(const char *spec, struct vox_err *err)
{
	static const char *const usage = "want BxC[,tcp|uart|pair][,pipeline|tree][,mesh], e.g. 2x4,tree";
	enum vox_topo_kind kind = VOX_TOPO_KIND_PIPELINE;
	enum vox_hop_kind link = VOX_HOP_TCP;
	bool have_kind = false, have_link = false, mesh = false;
	const char *s = spec;
	struct vox_cluster *c;
	long boards, cores;

	boards = short_num(&s);
	if (boards < 0 || (*s != 'x' && *s != 'X'))
		return short_err(err, spec, "%s", usage);
	s++;
	cores = short_num(&s);
	if (cores < 0 || (*s != '\0' && *s != ','))
		return short_err(err, spec, "%s", usage);
	if (boards == 0 || cores == 0)
		return short_err(err, spec, "%s 0 (at least 1)", boards == 0 ? "boards" : "cores");
	if (boards * cores > VOX_TOPO_NODES_MAX)
		return short_err(err, spec, "too many nodes: %ld (at most %d)",
				 boards * cores, VOX_TOPO_NODES_MAX);
	while (*s == ',') {
		const char *opt = ++s;
		size_t n = strcspn(opt, ",");
		char word[16];

		s += n;
		if (n == 0 || n >= sizeof(word))
			return short_err(err, spec, "unknown option '%.*s' (tcp, uart, pair, pipeline, tree or mesh)",
					 (int)(n < 16 ? n : 16), opt);
		memcpy(word, opt, n);
		word[n] = '\0';
		if (strcmp(word, "tcp") == 0 || strcmp(word, "uart") == 0 ||
		    strcmp(word, "pair") == 0) {
			if (have_link)
				return short_err(err, spec, "link given twice");
			have_link = true;
			link = word[0] == 't' ? VOX_HOP_TCP : word[0] == 'u' ? VOX_HOP_UART : VOX_HOP_PAIR;
		} else if (strcmp(word, "mesh") == 0) {
			if (mesh)
				return short_err(err, spec, "mesh given twice");
			mesh = true;
		} else if (vox_topo_kind_parse(word, &kind) == 0) {
			if (have_kind)
				return short_err(err, spec, "topology given twice");
			have_kind = true;
		} else {
			return short_err(err, spec, "unknown option '%s' (tcp, uart, pair, pipeline, tree or mesh)",
					 word);
		}
	}
	if (mesh && link == VOX_HOP_UART)
		return short_err(err, spec, "mesh over uart: a cable carries one hop (use tcp or pair)");

	c = vox_calloc(1, sizeof(*c));
	if (!c) {
		vox_err_set(err, -ENOMEM, "cluster '%.64s': out of memory", spec);
		errno = ENOMEM;
		return NULL;
	}
	c->topology = kind;
	c->mesh = mesh;
	c->boards = (int)boards;
	c->nodes = (int)(boards * cores);
	for (int b = 0; b < c->boards; b++) {
		struct vox_cluster_hop *hop = &c->board[b].up;

		c->board[b].cores = (int)cores;
		hop->kind = link;
		if (link == VOX_HOP_TCP)
			memcpy(hop->host, "127.0.0.1", sizeof("127.0.0.1"));
		if (link == VOX_HOP_UART)
			hop->baud = VOX_CLUSTER_BAUD_DEFAULT;
	}
	number_nodes(c);
	return c;
}

void vox_cluster_free(struct vox_cluster *c)
{
	vox_free(c);
}

/* snprintf that keeps a running total and never writes past @size. */
__attribute__((format(printf, 4, 5)))
static void out(char *buf, size_t size, size_t *len, const char *fmt, ...)
{
	va_list ap;
	int n;

	va_start(ap, fmt);
	n = vsnprintf(*len < size ? buf + *len : NULL, *len < size ? size - *len : 0, fmt, ap);
	va_end(ap);
	if (n > 0)
		*len += (size_t)n;
}

/* A hop's words after "link", and the newline. */
static void format_hop(const struct vox_cluster_hop *h, char *buf, size_t size, size_t *len)
{
	switch (h->kind) {
	case VOX_HOP_TCP:
		if (strchr(h->host, ':'))
			out(buf, size, len, "tcp [%s]:%u\n", h->host, h->port);
		else
			out(buf, size, len, "tcp %s:%u\n", h->host, h->port);
		break;
	case VOX_HOP_UART:
		out(buf, size, len, "uart %s %u from %s%s\n", h->device[0] ? h->device : "-",
		    h->baud, h->peer[0] ? h->peer : "-", h->rtscts ? " rtscts" : "");
		break;
	case VOX_HOP_PAIR:
		out(buf, size, len, "pair\n");
		break;
	}
}

/* The key, insecure, memory and bind statements of @c. */
static void format_access(const struct vox_cluster *c, char *buf, size_t size,
				      size_t *len)
{
	if (c->key[0])
		out(buf, size, len, "key %s\n", c->key);
	if (c->insecure)
		out(buf, size, len, "insecure\n");
	if (c->memory_mib)
		out(buf, size, len, "memory %u\n", c->memory_mib);
	for (int b = 0; b < c->boards; b++)
		if (c->board[b].bind[0])
			out(buf, size, len, "bind %d %s\n", b, c->board[b].bind);
}

/* The gpio and stage statements of @c. */
static void format_gpio(const struct vox_cluster *c, char *buf, size_t size, size_t *len)
{
	for (int r = 0; r < VOX_CLUSTER_GPIO_ROLES; r++)
		if (c->gpio[r].set)
			out(buf, size, len, "gpio %s %s %u%s\n", gpio_names[r], c->gpio[r].chip,
			    c->gpio[r].line, c->gpio[r].active_low ? " active-low" : "");
	for (int b = 0; b < c->boards; b++)
		if (c->board[b].busy.set)
			out(buf, size, len, "gpio board %d busy %s %u%s\n", b, c->board[b].busy.chip,
			    c->board[b].busy.line, c->board[b].busy.active_low ? " active-low" : "");
	if (c->stage_pulse_us)
		out(buf, size, len, "stage pulse %u settle %u\n", c->stage_pulse_us,
		    c->stage_settle_ms);
}

static bool line_equal(const struct vox_cluster_gpio *x, const struct vox_cluster_gpio *y)
{
	return x->set == y->set && (!x->set || (!strcmp(x->chip, y->chip) && x->line == y->line &&
						x->active_low == y->active_low));
}

static bool gpio_equal(const struct vox_cluster *a, const struct vox_cluster *b)
{
	for (int r = 0; r < VOX_CLUSTER_GPIO_ROLES; r++)
		if (!line_equal(&a->gpio[r], &b->gpio[r]))
			return false;
	for (int i = 0; i < a->boards && i < b->boards; i++)
		if (!line_equal(&a->board[i].busy, &b->board[i].busy))
			return false;
	return a->stage_pulse_us == b->stage_pulse_us && a->stage_settle_ms == b->stage_settle_ms;
}

size_t vox_cluster_format(const struct vox_cluster *c, char *buf, size_t size)
{
	size_t len = 0;

	if (size)
		buf[0] = '\0';
	out(buf, size, &len, "# voxproc cluster: %d nodes on %d boards (docs/cluster.md)\n",
	    c->nodes, c->boards);
	out(buf, size, &len, "topology %s\n", vox_topo_kind_name(c->topology));
	if (c->mesh)
		out(buf, size, &len, "mesh\n");
	for (int b = 0; b < c->boards; b++) {
		out(buf, size, &len, "board %d cores %d link ", b, c->board[b].cores);
		format_hop(&c->board[b].up, buf, size, &len);
	}
	if (c->has_display) {
		out(buf, size, &len, "display link ");
		format_hop(&c->display, buf, size, &len);
	}
	format_access(c, buf, size, &len);
	format_gpio(c, buf, size, &len);
	return len;
}

int vox_cluster_locate(const struct vox_cluster *c, int id, int *board, int *core)
{
	if (id < 0 || id >= c->nodes)
		return -EINVAL;
	for (int b = 0; b < c->boards; b++)
		if (id < c->board[b].first + c->board[b].cores) {
			*board = b;
			*core = id - c->board[b].first;
			return 0;
		}
	return -EINVAL;
}

int vox_cluster_topo(const struct vox_cluster *c, struct vox_topo *t)
{
	return vox_topo_build(t, c->nodes, c->topology);
}

int vox_cluster_uplink(const struct vox_cluster *c, const struct vox_topo *t, int id,
		       struct vox_cluster_hop *hop)
{
	int board, core, pboard = -1, pcore;

	if (t->count != c->nodes || vox_cluster_locate(c, id, &board, &core))
		return -EINVAL;
	if (t->node[id].parent != VOX_TOPO_CONTROLLER)
		vox_cluster_locate(c, t->node[id].parent, &pboard, &pcore);
	if (pboard == board) {
		memset(hop, 0, sizeof(*hop));
		hop->kind = VOX_HOP_PAIR;
	} else {
		*hop = c->board[board].up;
	}
	return 0;
}

static bool hop_equal(const struct vox_cluster_hop *a, const struct vox_cluster_hop *b)
{
	if (a->kind != b->kind)
		return false;
	switch (a->kind) {
	case VOX_HOP_TCP:
		return strcmp(a->host, b->host) == 0 && a->port == b->port;
	case VOX_HOP_UART:
		return strcmp(a->device, b->device) == 0 && strcmp(a->peer, b->peer) == 0 &&
		       a->baud == b->baud && a->rtscts == b->rtscts;
	case VOX_HOP_PAIR:
		return true;
	}
	return false;
}

bool vox_cluster_equal(const struct vox_cluster *a, const struct vox_cluster *b)
{
	if (a->topology != b->topology || a->mesh != b->mesh || a->boards != b->boards || a->nodes != b->nodes ||
	    a->has_display != b->has_display)
		return false;
	if (a->has_display && !hop_equal(&a->display, &b->display))
		return false;
	for (int i = 0; i < a->boards; i++)
		if (a->board[i].cores != b->board[i].cores || a->board[i].first != b->board[i].first ||
		    !hop_equal(&a->board[i].up, &b->board[i].up) ||
		    strcmp(a->board[i].bind, b->board[i].bind) != 0)
			return false;
	return strcmp(a->key, b->key) == 0 && a->insecure == b->insecure &&
	       a->memory_mib == b->memory_mib && gpio_equal(a, b);
}
