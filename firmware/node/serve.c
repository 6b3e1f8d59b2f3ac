/*
 * serve.c - a board serving one root after another (serve.h).
 *
 * A session starts with vox_board_start on the bound listeners, accepting
 * with a short timeout so that the stop flag is seen; a start that timed
 * out (no root yet) or could not reach a child board (still starting, or
 * gone) is tried again.  The refuser thread then polls the listeners until
 * the session's board has stopped.
 */
#include "serve.h"

#include <poll.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "link/auth.h"
#include "link/message.h"
#include "link/tcp.h"

#define SERVE_ACCEPT_MS 1000    /* how often an idle board looks at the stop flag */
#define SERVE_POLL_MS   100     /* how often the refuser looks at the session's end */
#define SERVE_RETRY_MS  200     /* before starting again after a failed start */

struct refuser {
	const int *lfd;
	const struct vox_auth_key *key;
	int board, node;
	atomic_bool done;
	pthread_t thread;
};

/* Tell the root at the other end of @fd's next connection that this board is busy. */
static void refuse(const struct refuser *r, int lfd)
{
	struct vox_link_opts o = { .node = (uint16_t)r->node, .timeout_ms = 1000 };
	struct vox_link *l = vox_tcp_accept(lfd, &o, 0, NULL);
	struct vox_msg m = { .type = VOX_MSG_MESSAGE };
	char text[80], sender[16] = "";

	if (!l)
		return;
	/* only a peer that holds the key learns that the board is busy: strangers hear nothing */
	if (r->key && vox_auth_handshake(l, r->key, VOX_AUTH_DOWN, 1000, NULL)) {
		vox_link_free(l);
		return;
	}
	snprintf(text, sizeof(text), "board %d: serving another root; try again later", r->board);
	/* the seed's 8-byte sender id, NUL-padded */
	snprintf(sender, sizeof(sender), "board%d", r->board);
	memcpy(m.u.text.sender, sender, sizeof(m.u.text.sender));
	m.u.text.len = (uint16_t)strlen(text);
	m.u.text.text = text;
	vox_link_send_msg(l, VOX_NODE_ROOT, &m, 1000);
	vox_link_free(l);
}

static void *refuser_main(void *arg)
{
	struct refuser *r = arg;
	struct pollfd p[VOX_TOPO_NODES_MAX];
	nfds_t n = 0;

	for (int k = 0; k < VOX_TOPO_NODES_MAX; k++)
		if (r->lfd[k] >= 0)
			p[n++] = (struct pollfd){ .fd = r->lfd[k], .events = POLLIN };
	while (!atomic_load(&r->done)) {
		if (poll(p, n, SERVE_POLL_MS) <= 0)
			continue;
		for (nfds_t i = 0; i < n; i++)
			if (p[i].revents & POLLIN)
				refuse(r, p[i].fd);
	}
	return NULL;
}

/* One session: a board on the listeners, refusals meanwhile.  Returns 0 if it ran. */
static int serve_session(struct vox_board_cfg *cfg, const int *lfd, bool tcp, struct vox_err *err)
{
	const struct vox_cluster *c = cfg->cluster;
	struct refuser r = { .lfd = lfd, .key = cfg->key, .board = cfg->board,
			     .node = vox_topo_wire_id(c->board[cfg->board].first) };
	struct vox_board *b = vox_board_start(cfg, err);
	bool refusing;

	if (!b)
		return err && err->code ? err->code : -EIO;
	atomic_init(&r.done, false);
	refusing = tcp && pthread_create(&r.thread, NULL, refuser_main, &r) == 0;
	/* an error here is the session's end without quit (its root gone): the next may come */
	vox_board_join(b, NULL, NULL);
	if (refusing) {
		atomic_store(&r.done, true);
		pthread_join(r.thread, NULL);
	}
	return 0;
}

int vox_serve(struct vox_board_cfg *cfg, const volatile sig_atomic_t *stop, unsigned *sessions,
	      struct vox_err *err)
{
	const struct vox_cluster *c = cfg->cluster;
	int lfd[VOX_TOPO_NODES_MAX], rc = 0;
	bool tcp;

	if (!c || cfg->board < 0 || cfg->board >= c->boards)
		return vox_err_set(err, -EINVAL, "no such board");
	tcp = c->board[cfg->board].up.kind == VOX_HOP_TCP;
	for (int k = 0; k < VOX_TOPO_NODES_MAX; k++)
		lfd[k] = -1;
	if (tcp) {
		rc = vox_board_listen(cfg, lfd, err);
		if (rc)
			return rc;
		memcpy(cfg->listen_fd, lfd, sizeof(lfd));
		cfg->accept_timeout_ms = SERVE_ACCEPT_MS;
	}
	while (!*stop) {
		struct vox_err e = { 0 };

		rc = serve_session(cfg, lfd, tcp, &e);
		if (rc == 0 && sessions)
			(*sessions)++;
		if (rc && !tcp) {
			vox_err_set(err, rc, "%s", e.msg);   /* the device: nothing to wait for */
			break;
		}
		if (rc && rc != -ETIMEDOUT)
			usleep(SERVE_RETRY_MS * 1000);
		rc = 0;
	}
	for (int k = 0; k < VOX_TOPO_NODES_MAX; k++)
		if (lfd[k] >= 0)
			close(lfd[k]);
	return rc;
}
