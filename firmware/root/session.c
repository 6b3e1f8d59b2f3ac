/* session.c - a cluster to work with (session.h). */
#include "session.h"

#include <string.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/cluster.h"
#include "link/auth.h"
#include "link/fdio.h"
#include "link/hop.h"
#include "launch.h"
#include "spawn.h"

#define SESSION_TIMEOUT_MS 5000
#define SESSION_REFUSED_MS 3000   /* a serving board still closing its last session */

struct vox_session {
	struct vox_launch *launch;   /* pair links: in this process */
	struct vox_spawn *spawn;     /* else: board processes */
	struct vox_ctl *ctl;
	struct vox_topo topo;        /* a cluster file's: the boards run elsewhere */
	struct vox_cluster *file;    /* that cluster file, for connecting again */
	struct vox_auth_key key;     /* its key (unless it says insecure) */
	int timeout_ms;
};

/* Stop what runs: the nodes after the root link went away or quit came back. */
static int session_join(struct vox_session *s, struct vox_err *err)
{
	int rc = 0;

	if (s->launch) {
		rc = vox_launch_join(s->launch, NULL);
		if (rc)
			vox_err_set(err, rc, "a node stopped without the cluster's quit");
	} else if (s->spawn) {
		rc = vox_spawn_stop(s->spawn, 2 * s->timeout_ms, NULL, err);
	}
	s->launch = NULL;
	s->spawn = NULL;
	return rc;
}

static bool all_pairs(const struct vox_cluster *c)
{
	for (int b = 0; b < c->boards; b++)
		if (c->board[b].up.kind != VOX_HOP_PAIR)
			return false;
	return true;
}

/* A cluster file's boards run already: connect to board 0's upstream hop. */
static struct vox_link *session_connect(struct vox_session *s, const struct vox_cluster *c,
					struct vox_err *err)
{
	struct vox_link_opts o = { .node = VOX_NODE_ROOT, .timeout_ms = s->timeout_ms };

	if (vox_hop_is_launchers(&c->board[0].up)) {
		vox_err_set(err, -EINVAL,
			    "board 0's link is made by a launcher (pair or uart '-'): give it an address, or use the BxC shorthand");
		return NULL;
	}
	if (vox_cluster_topo(c, &s->topo)) {
		vox_err_set(err, -EINVAL, "the cluster file's topology is not valid");
		return NULL;
	}
	if (!c->insecure) {
		if (!c->key[0]) {
			vox_err_set(err, -EACCES, "the cluster file names no key: add 'key FILE' "
				    "(docs/cluster.md), or 'insecure' for a lab cluster");
			return NULL;
		}
		if (vox_auth_key_load(c->key, &s->key, err))
			return NULL;
		o.key = &s->key;
	} else {
		vox_err_warn(err, "the cluster file says insecure: its links are not authenticated");
	}
	return vox_hop_up(&c->board[0].up, 0, -1, &o, 2 * s->timeout_ms, err);
}

/* The cluster of @spec, started here or connected to; the root's link in *@root. */
static int session_open(struct vox_session *s, const char *spec, struct vox_link **root,
			struct vox_err *err)
{
	bool file = strncmp(spec, "file:", 5) == 0;
	struct vox_cluster *c = file ? vox_cluster_load(spec + 5, err)
				     : vox_cluster_shorthand(spec, err);

	if (!c)
		return err && err->code ? err->code : -EINVAL;
	if (file) {
		s->file = c;
		*root = session_connect(s, c, err);
		return *root ? 0 : err && err->code ? err->code : -EIO;
	}
	if (all_pairs(c)) {
		s->launch = vox_launch_start(c, s->timeout_ms, root, err);
	} else {
		struct vox_spawn_cfg cfg = { .node_timeout_ms = s->timeout_ms };
		s->spawn = vox_spawn_start(c, &cfg, root, err);
	}
	vox_cluster_free(c);
	if (!s->launch && !s->spawn)
		return err && err->code ? err->code : -EIO;
	return 0;
}

/*
 * The controller over @root.  A serving board refuses a root while it
 * still closes the last session (serve.h): a refusal is tried again for a
 * few seconds before it is the answer.
 */
static struct vox_ctl *session_ctl(struct vox_session *s, struct vox_link *root,
				   struct vox_err *err)
{
	int64_t deadline = vox_now_ms() + SESSION_REFUSED_MS;

	for (;;) {
		struct vox_ctl *ctl = vox_ctl_new(root, s->timeout_ms, err);

		if (ctl || !s->file || !err || err->code != -ECONNREFUSED ||
		    vox_now_ms() >= deadline)
			return ctl;
		usleep(100 * 1000);
		root = session_connect(s, s->file, err);
		if (!root)
			return NULL;
	}
}

struct vox_session *vox_session_start(const char *spec, const struct vox_volume *vol,
				      int node_timeout_ms, const struct vox_progress *progress,
				      struct vox_err *err)
{
	struct vox_session *s = vox_calloc(1, sizeof(*s));
	const struct vox_topo *topo;
	struct vox_link *root = NULL;

	if (!s) {
		vox_err_set(err, -ENOMEM, "out of memory for the cluster");
		return NULL;
	}
	s->timeout_ms = node_timeout_ms > 0 ? node_timeout_ms : SESSION_TIMEOUT_MS;
	if (session_open(s, spec, &root, err))
		goto err_free;
	topo = s->launch ? vox_launch_topo(s->launch)
			 : s->spawn ? vox_spawn_topo(s->spawn) : &s->topo;
	s->ctl = session_ctl(s, root, err);
	if (!s->ctl)
		goto err_join;
	if (vox_ctl_setup(s->ctl, vol->dx, vol->dy, vol->dz, topo, err) ||
	    vox_ctl_load(s->ctl, vol, progress, err))
		goto err_quit;
	return s;

err_quit:
	vox_ctl_quit(s->ctl, NULL);
	vox_ctl_free(s->ctl);
err_join:
	session_join(s, NULL);
err_free:
	vox_cluster_free(s->file);
	vox_free(s);
	return NULL;
}

struct vox_ctl *vox_session_ctl(struct vox_session *s)
{
	return s->ctl;
}

int vox_session_stop(struct vox_session *s, struct vox_err *err)
{
	struct vox_err qerr = { 0 };
	int rc, qrc;

	if (!s)
		return 0;
	qrc = vox_ctl_quit(s->ctl, &qerr);
	vox_ctl_free(s->ctl);
	rc = session_join(s, err);
	if (qrc && !rc)
		rc = vox_err_set(err, qrc, "quit: %s", qerr.msg);
	vox_cluster_free(s->file);
	vox_free(s);
	return rc;
}
