/*
 * session.c - a cluster to work with (session.h).
 *
 * Recovery, after a render that lost a node (controller.h names it):
 * - a cluster the root started (BxC): what is left of it is ended (its
 *   board processes or threads reaped, the lost one killed: it may only
 *   be stopped), the same shape is started over one board fewer and
 *   loaded from the root's copy of the volume;
 * - a cluster file (boards that run on their own): the nodes still
 *   reachable are set up again over the same controller and loaded, when
 *   they are nodes 1..m with their parents as before (a pipeline's head,
 *   a tree's first nodes; a setup numbers nodes from 1): the nodes behind
 *   the lost one are cut off (over uart, and over tcp too, since a
 *   board's description fixes its children).  A lost node 1 leaves
 *   nothing; every later command still answers, naming the loss.
 * Either way the full cluster is tried again on a later command once a
 * jittered back-off (1 s doubling to 30 s) has passed: a BxC board is
 * started anew; a cluster file's lost board must first answer on its port
 * (tcp), then the session is ended in order and made again, whole.
 */
#include "session.h"

#include <signal.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/cluster.h"
#include "link/auth.h"
#include "link/fdio.h"
#include "link/hop.h"
#include "link/tcp.h"
#include "launch.h"
#include "spawn.h"

#define SESSION_TIMEOUT_MS 5000
#define SESSION_REFUSED_MS 3000   /* a serving board still closing its last session */
#define SESSION_SPEC_MAX   4160   /* "file:" and a path */
#define SESSION_STOP_MS    1000   /* what is left of a broken cluster, before it is killed */
#define REJOIN_BASE_MS     1000   /* the first back-off before the full shape is tried */
#define REJOIN_MAX_MS      30000

struct vox_session {
	struct vox_launch *launch;   /* pair links: in this process */
	struct vox_spawn *spawn;     /* else: board processes */
	struct vox_ctl *ctl;
	struct vox_topo topo;        /* a cluster file's: the boards run elsewhere */
	struct vox_cluster *file;    /* that cluster file, for connecting again */
	struct vox_auth_key key;     /* its key (unless it says insecure) */
	int timeout_ms;
	int silence_ms;              /* every link's liveness bound (0: link.h's default) */

	/* recovery of a cluster the root started (BxC): see the file's top */
	char spec[SESSION_SPEC_MAX]; /* as given */
	int boards_full, boards;     /* the cluster's boards, and how many work now */
	struct vox_topo plan;        /* a cluster file's: the nodes set up now (a re-plan's) */
	bool unsure;                 /* a re-plan failed: the nodes may not hold plan's slabs */
	int lost_board;              /* a cluster file's: the board probed before a rejoin */
	bool is_file;                /* a cluster file's boards (s->file may be reloading) */
	struct vox_volume *vol;      /* the root's copy of what was loaded, for reloading */
	int64_t rejoin_at;           /* when the full shape is tried again (boards < full) */
	unsigned rejoin_tries;
	uint32_t seed;               /* back-off jitter */
	unsigned losses;
	int64_t lost_at;              /* vox_now_ms() when the last loss was heard */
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
		vox_err_warn(err, "cluster %.200s: insecure (the cluster file says so): its links "
			     "are not authenticated; anyone who reaches its boards' ports can "
			     "command them", s->spec);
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
		return err && err->code ? err->code : -EIO;
	if (file) {
		s->file = c;
		*root = session_connect(s, c, err);
		return *root ? 0 : err && err->code ? err->code : -EIO;
	}
	s->boards = c->boards;
	if (all_pairs(c)) {
		s->launch = vox_launch_start(c, s->timeout_ms, root, err);
	} else {
		struct vox_spawn_cfg cfg = { .node_timeout_ms = s->timeout_ms,
					     .silence_ms = s->silence_ms };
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

/* The description the boards run, with their ports (NULL before they run). */
static const struct vox_cluster *session_cluster(const struct vox_session *s)
{
	return s->file ? s->file : s->spawn ? vox_spawn_cluster(s->spawn)
					    : s->launch ? vox_launch_cluster(s->launch) : NULL;
}

/* Where node @node (a wire id) runs, for the controller's words of a loss. */
static void session_name(void *arg, uint16_t node, char *buf, size_t size)
{
	const struct vox_cluster *c = session_cluster(arg);
	const struct vox_cluster_hop *h;
	int b, k;

	buf[0] = '\0';
	if (!c || node < 1 || vox_cluster_locate(c, node - 1, &b, &k))
		return;
	h = &c->board[b].up;
	if (h->kind == VOX_HOP_TCP)
		snprintf(buf, size, "board %d at %s:%u", b, h->host, (unsigned)(h->port + k));
	else if (h->kind == VOX_HOP_UART)
		snprintf(buf, size, "board %d at %s", b, h->device[0] ? h->device : "a pty");
	else
		snprintf(buf, size, "board %d (in this process)", b);
}

/* Start @spec (boards and controller), set it up and load s->vol into it. */
static int session_form(struct vox_session *s, const char *spec,
			const struct vox_progress *progress, struct vox_err *err)
{
	const struct vox_topo *topo;
	struct vox_link *root = NULL;

	if (session_open(s, spec, &root, err))
		goto err_free;
	topo = s->launch ? vox_launch_topo(s->launch)
			 : s->spawn ? vox_spawn_topo(s->spawn) : &s->topo;
	s->ctl = session_ctl(s, root, err);
	if (!s->ctl)
		goto err_join;
	vox_ctl_on_name(s->ctl, session_name, s);
	if (vox_ctl_setup(s->ctl, s->vol->dx, s->vol->dy, s->vol->dz, topo, err) ||
	    vox_ctl_load(s->ctl, s->vol, progress, err))
		goto err_quit;
	return 0;

err_quit:
	vox_ctl_quit(s->ctl, NULL);
	vox_ctl_free(s->ctl);
	s->ctl = NULL;
err_join:
	session_join(s, NULL);
err_free:
	vox_cluster_free(s->file);
	s->file = NULL;
	return err && err->code ? err->code : -EIO;
}

/* The root's copy of @vol's processed set: what the nodes load. */
static struct vox_volume *session_copy(const struct vox_volume *vol)
{
	struct vox_volume *v = vox_volume_new(vol->dx, vol->dy, vol->dz);
	size_t n = (size_t)vol->dx * vol->dy * vol->dz;

	if (!v)
		return NULL;
	vox_volume_copy_spacing(v, vol);
	memcpy(v->dst, vol->dst, n);
	memcpy(v->src, vol->dst, n);
	return v;
}

struct vox_session *vox_session_start_opts(const char *spec, const struct vox_volume *vol,
					   const struct vox_session_opts *o,
					   const struct vox_progress *progress,
					   struct vox_err *err)
{
	struct vox_session *s = vox_calloc(1, sizeof(*s));

	if (!s || strlen(spec) >= sizeof(s->spec) || !(s->vol = session_copy(vol))) {
		vox_err_set(err, s && strlen(spec) >= sizeof(s->spec) ? -ENAMETOOLONG : -ENOMEM,
			    "cluster %.40s: %s", spec, s ? "spec too long, or out of memory"
							: "out of memory");
		if (s)
			vox_free(s);
		return NULL;
	}
	snprintf(s->spec, sizeof(s->spec), "%s", spec);
	s->is_file = strncmp(spec, "file:", 5) == 0;
	s->timeout_ms = o && o->node_timeout_ms > 0 ? o->node_timeout_ms : SESSION_TIMEOUT_MS;
	s->silence_ms = o ? o->silence_ms : 0;
	s->seed = (uint32_t)vox_now_ms() ^ (uint32_t)getpid() << 16;
	if (session_form(s, spec, progress, err)) {
		vox_volume_free(s->vol);
		vox_free(s);
		return NULL;
	}
	s->boards_full = s->file ? s->file->boards : s->boards;
	s->boards = s->boards_full;
	s->plan = s->topo;
	return s;
}

struct vox_session *vox_session_start(const char *spec, const struct vox_volume *vol,
				      int node_timeout_ms, const struct vox_progress *progress,
				      struct vox_err *err)
{
	struct vox_session_opts o = { .node_timeout_ms = node_timeout_ms };

	return vox_session_start_opts(spec, vol, &o, progress, err);
}

struct vox_ctl *vox_session_ctl(struct vox_session *s)
{
	return s->ctl;
}

int vox_session_boards(const struct vox_session *s)
{
	return s->boards;
}

pid_t vox_session_pid(const struct vox_session *s, int board)
{
	return s->spawn ? vox_spawn_pid(s->spawn, board) : -1;
}

/* End what is left of a cluster after a loss: no quit (it may not come), reap or kill. */
static void session_drop(struct vox_session *s)
{
	vox_ctl_free(s->ctl);   /* its link's close ends every board's session */
	s->ctl = NULL;
	if (s->spawn)
		vox_spawn_stop(s->spawn, SESSION_STOP_MS, NULL, NULL);
	else if (s->launch)
		vox_launch_join(s->launch, NULL);
	s->spawn = NULL;
	s->launch = NULL;
}

/* The shorthand of s->spec with @boards boards ("3x2,tcp" -> "2x2,tcp"). */
static int session_shape(const struct vox_session *s, int boards, char *buf, size_t size)
{
	const char *x = strchr(s->spec, 'x');
	int n = x ? snprintf(buf, size, "%d%s", boards, x) : -1;

	return n > 0 && (size_t)n < size ? 0 : -EINVAL;
}

/*
 * Replace the cluster by one of @boards boards of the same shape, loaded
 * from the root's copy, with the old controller's message callback.  On
 * failure the session has no cluster (s->ctl NULL) until a later try.
 */
static int session_reform(struct vox_session *s, int boards, struct vox_err *err)
{
	vox_ctl_message_fn fn = NULL;
	void *arg = NULL;
	char spec[SESSION_SPEC_MAX];
	int rc = session_shape(s, boards, spec, sizeof(spec));

	if (rc)
		return vox_err_set(err, rc, "cluster %s: not a BxC shape", s->spec);
	if (s->ctl)
		vox_ctl_message_cb(s->ctl, &fn, &arg);
	session_drop(s);
	rc = session_form(s, spec, NULL, err);
	if (rc)
		return rc;
	vox_ctl_on_message(s->ctl, fn, arg);
	return 0;
}

/* Say @text to the user through the controller's message callback (sender "root"). */
static void session_say(struct vox_session *s, const char *text)
{
	vox_ctl_message_fn fn = NULL;
	void *arg = NULL;

	if (s->ctl)
		vox_ctl_message_cb(s->ctl, &fn, &arg);
	if (fn)
		fn(arg, VOX_NODE_ROOT, "root", text);
}

static void session_backoff(struct vox_session *s)
{
	struct vox_tcp_retry r = { .base_ms = REJOIN_BASE_MS, .max_ms = REJOIN_MAX_MS };

	s->rejoin_at = vox_now_ms() + vox_tcp_backoff_ms(&r, s->rejoin_tries++, &s->seed);
}

/* A cluster file's board @b answers on its first port (tcp): it may be back. */
static bool session_probe(const struct vox_session *s, int b)
{
	const struct vox_cluster_hop *h;
	struct vox_link_opts o = { .node = VOX_NODE_ROOT, .silence_ms = -1 };
	struct vox_link *l;

	if (!s->file || b < 0 || b >= s->file->boards)
		return true;
	h = &s->file->board[b].up;
	if (h->kind != VOX_HOP_TCP)
		return true;   /* a line cannot be asked without a session: just try */
	l = vox_tcp_connect(h->host, h->port, &o, NULL, 500, NULL);
	vox_link_free(l);   /* closed unauthenticated: the board drops it, never fatal */
	return l != NULL;
}

/* A cluster file's boards, whole again: the old session ended in order, a new one made. */
static int session_refile(struct vox_session *s, struct vox_err *err)
{
	struct vox_ctl *old = s->ctl;
	vox_ctl_message_fn fn = NULL;
	void *arg = NULL;
	int rc;

	if (old) {
		vox_ctl_message_cb(old, &fn, &arg);
		vox_ctl_quit(old, NULL);   /* what is left goes back to waiting for a root */
		vox_ctl_free(old);
		s->ctl = NULL;
	}
	vox_cluster_free(s->file);
	s->file = NULL;
	rc = session_form(s, s->spec, NULL, err);
	if (rc)
		return rc;
	vox_ctl_on_message(s->ctl, fn, arg);
	s->plan = s->topo;
	s->unsure = false;
	return 0;
}

/*
 * After a loss, once the back-off has passed: the full cluster again (a
 * board the root started is started anew; a cluster file's lost board
 * must answer its port first), else what ran before and a longer back-off.
 */
static int session_rejoin(struct vox_session *s, struct vox_err *err)
{
	struct vox_err e = { 0 };
	char text[VOX_ERR_LEN];
	int rc, before;

	if ((s->ctl && s->boards >= s->boards_full) || vox_now_ms() < s->rejoin_at)
		return s->ctl ? 0 : vox_err_set(err, -ENOTCONN,
						"cluster %s: no boards since the loss; trying again in %d ms",
						s->spec, vox_left_ms(s->rejoin_at));
	if (s->is_file && s->ctl && !session_probe(s, s->lost_board)) {
		session_backoff(s);
		return 0;
	}
	before = s->ctl ? s->boards : s->boards_full - 1;
	rc = s->is_file ? session_refile(s, &e) : session_reform(s, s->boards_full, &e);
	if (rc == 0) {
		s->rejoin_tries = 0;
		s->boards = s->boards_full;
		snprintf(text, sizeof(text), "cluster %.40s: all %d boards again (rejoined, loaded)",
			 s->spec, s->boards_full);
		session_say(s, text);
		return 0;
	}
	session_backoff(s);
	if (s->is_file || before < 1)
		return vox_err_set(err, rc, "cluster %.40s: rejoining: %s", s->spec, e.msg);
	rc = session_reform(s, before, err);
	if (rc == 0) {
		s->boards = before;
		snprintf(text, sizeof(text), "cluster %.40s: the full shape did not start (%.120s); "
			 "going on with %d boards", s->spec, e.msg, before);
		session_say(s, text);
	}
	return rc;
}

/*
 * Set the survivors up as @t and send each only the slices it did not
 * hold under s->plan: a node keeps what its new slab shares with its old
 * (node/subprocessor.c).  A node that had no room to keep them refuses the
 * setup once (its old slab freed): then everything is loaded again.
 */
static int session_reload_moved(struct vox_session *s, const struct vox_topo *t,
				struct vox_err *err)
{
	uint32_t dz = s->vol->dz, z0, z1, o0, o1;
	bool *need = vox_calloc(dz, sizeof(*need));
	int rc;

	if (!need)
		return vox_err_set(err, -ENOMEM, "re-plan: out of memory");
	if (s->unsure)
		memset(need, 1, dz * sizeof(*need));
	for (int i = 0; i < t->count && !s->unsure; i++) {
		if (vox_topo_slices(t, i, dz, 0, &z0, &z1))
			continue;
		if (vox_topo_slices(&s->plan, i, dz, 0, &o0, &o1))
			o0 = o1 = 0;   /* not a node before: it holds nothing */
		for (uint32_t z = z0; z < z1; z++)
			need[z] = z < o0 || z >= o1;
	}
	rc = vox_ctl_setup(s->ctl, s->vol->dx, s->vol->dy, dz, t, err);
	if (rc == -ENOMEM) {
		rc = vox_ctl_setup(s->ctl, s->vol->dx, s->vol->dy, dz, t, err);
		memset(need, 1, dz * sizeof(*need));
	}
	if (!rc)
		rc = vox_ctl_load_only(s->ctl, s->vol, need, NULL, err);
	s->unsure = rc != 0;   /* a half-done setup or load: the next re-plan sends everything */
	vox_free(need);
	return rc;
}

/*
 * A cluster file's nodes that the loss of node @gone (topology id) leaves
 * reachable, set up again over the same controller and loaded: possible
 * when they are the nodes 0..m-1 and keep their parents (a pipeline's
 * head; a tree's first nodes), since a setup numbers nodes from 1.
 */
static int session_replan(struct vox_session *s, int gone, struct vox_err *err)
{
	struct vox_topo t;
	int m = 0, b, k;

	if (gone <= 0)
		return vox_err_set(err, -ENOTCONN, "node 1 is the root's only way in");
	for (int i = 0; i < s->plan.count; i++) {
		if (vox_topo_contains(&s->plan, gone, i))
			continue;
		if (i != m++)
			return vox_err_set(err, -EOPNOTSUPP, "the nodes left are not numbered 1..%d",
					   m);
	}
	if (m < 1 || vox_topo_build(&t, m, s->plan.kind))
		return vox_err_set(err, -EINVAL, "no node is left");
	for (int i = 0; i < m; i++)
		if (t.node[i].parent != s->plan.node[i].parent)
			return vox_err_set(err, -EOPNOTSUPP, "the nodes left are not a %s of %d",
					   s->plan.kind == VOX_TOPO_KIND_TREE ? "tree" : "pipeline",
					   m);
	int rc = session_reload_moved(s, &t, err);
	if (rc)
		return rc;
	s->plan = t;
	s->boards = vox_cluster_locate(s->file, m - 1, &b, &k) == 0 ? b + 1 : s->boards;
	return 0;
}

/*
 * A render lost node @lost (the error of @err): go on with what is left.
 * Returns -ENOLINK with the loss, the missing slices and what happened in
 * @err, or the error that stopped the session.
 */
static int session_recover(struct vox_session *s, const struct vox_msg_lost *lost, int rc,
			   struct vox_err *err)
{
	char what[VOX_ERR_LEN];
	struct vox_err e = { 0 };
	struct vox_msg_lost again;
	int boards = s->boards - 1, b = 0, k;

	s->lost_at = vox_now_ms();
	snprintf(what, sizeof(what), "%s", err && err->msg[0] ? err->msg : "a node was lost");
	s->losses++;
	if (s->boards == s->boards_full) {   /* a new loss, not the same one said again */
		s->rejoin_tries = 0;
		session_backoff(s);
	}
	if (s->is_file) {
		if (s->boards == s->boards_full &&
		    vox_cluster_locate(s->file, lost->node - 1, &b, &k) == 0)
			s->lost_board = b;
		rc = session_replan(s, lost->node - 1, &e);
		/* a second loss heard meanwhile (its parent's merge.lost): without both */
		for (int i = 0; rc && i < s->plan.count && vox_ctl_lost(s->ctl, &again) &&
				again.node < lost->node; i++) {
			lost = &again;
			rc = session_replan(s, lost->node - 1, &e);
		}
		if (rc) {
			s->boards = 0;
			return vox_err_set(err, rc, "%s; the cluster cannot go on without it (%s): "
					   "the root tries again when board %d answers", what,
					   e.msg, s->lost_board);
		}
		return vox_err_set(err, -ENOLINK, "%s: the frame is incomplete (slices [%u,%u) "
				   "missing); going on with nodes 1..%d, reloaded", what, lost->z0,
				   lost->z1, s->plan.count);
	}
	if (s->spawn && lost->node >= 1 &&
	    vox_cluster_locate(vox_spawn_cluster(s->spawn), lost->node - 1, &b, &k) == 0 &&
	    vox_spawn_pid(s->spawn, b) > 0)
		kill(vox_spawn_pid(s->spawn, b), SIGKILL);   /* ours; maybe only stopped */
	if (boards < 1) {
		session_drop(s);
		return vox_err_set(err, rc, "%s; no board is left", what);
	}
	rc = session_reform(s, boards, &e);
	if (rc)
		return vox_err_set(err, rc, "%s; the cluster could not go on: %s", what, e.msg);
	s->boards = boards;
	return vox_err_set(err, -ENOLINK, "%s: the frame is incomplete (slices [%u,%u) missing); "
			   "going on with %d of %d boards, reloaded", what, lost->z0, lost->z1,
			   boards, s->boards_full);
}

int vox_session_render(struct vox_session *s, const struct vox_render_params *p,
		       const struct vox_render_method *how, struct vox_image *out,
		       struct vox_err *err)
{
	struct vox_msg_lost lost;
	int rc = session_rejoin(s, err);

	if (rc)
		return rc;
	rc = vox_ctl_render_method(s->ctl, p, how, out, err);
	if (!rc || !vox_ctl_lost(s->ctl, &lost))
		return rc;
	return session_recover(s, &lost, rc, err);
}


int vox_session_ready(struct vox_session *s, struct vox_err *err)
{
	return session_rejoin(s, err);
}

unsigned vox_session_losses(const struct vox_session *s)
{
	return s->losses;
}

int64_t vox_session_lost_at_ms(const struct vox_session *s)
{
	return s->lost_at;
}

int vox_session_stop(struct vox_session *s, struct vox_err *err)
{
	struct vox_err qerr = { 0 };
	int rc, qrc = 0;

	if (!s)
		return 0;
	if (s->ctl)
		qrc = vox_ctl_quit(s->ctl, &qerr);
	vox_ctl_free(s->ctl);
	rc = session_join(s, err);
	if (qrc && !rc)
		rc = vox_err_set(err, qrc, "quit: %s", qerr.msg);
	vox_cluster_free(s->file);
	vox_volume_free(s->vol);
	vox_free(s);
	return rc;
}
