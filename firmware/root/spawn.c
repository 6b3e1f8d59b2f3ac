/*
 * spawn.c - board processes on this machine (spawn.h).
 *
 * Between fork() and exec() the child only calls async-signal-safe
 * functions on data prepared before the fork (argv, the descriptors to
 * keep), since the parent may run threads.
 */
#include "spawn.h"

#include <fcntl.h>
#include <limits.h>
#include <poll.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "common/alloc.h"
#include "link/auth.h"
#include "link/fdio.h"
#include "link/frame.h"
#include "link/hop.h"
#include "link/portreport.h"
#include "node/board.h"

#define SPAWN_ARGS_MAX  (16 + 2 * VOX_TOPO_NODES_MAX)
#define SPAWN_WORD_MAX  32

struct vox_spawn {
	struct vox_cluster *c;          /* with the ports the boards chose */
	struct vox_topo topo;
	pid_t pid[VOX_CLUSTER_BOARDS_MAX];
	int fd[VOX_TOPO_NODES_MAX][2];  /* launcher pty of the hop above node i: [0] upstream end,
					   [1] the node's (vox_hop_fds) */
	struct vox_auth_key key;        /* the cluster's key (spawn_key); unused if insecure */
	int key_fd;                     /* the ephemeral key's memfd, inherited by every board */
};

/* Arguments of one board's voxnode, built before the fork. */
struct spawn_args {
	char *argv[SPAWN_ARGS_MAX];
	char words[SPAWN_ARGS_MAX][SPAWN_WORD_MAX];
	char prefix[256];
	int argc;
	int keep[SPAWN_ARGS_MAX];       /* descriptors the child inherits */
	int nkeep;
};

int vox_spawn_program(char *buf, size_t len)
{
	const char *bin = getenv("VOX_BIN");
	char self[PATH_MAX];
	int n;

	if (bin && *bin) {
		n = snprintf(buf, len, "%s/voxnode", bin);
	} else {
		ssize_t k = readlink("/proc/self/exe", self, sizeof(self) - 1);
		char *slash;

		if (k < 0)
			return -errno;
		self[k] = '\0';
		slash = strrchr(self, '/');
		if (slash)
			*slash = '\0';
		n = snprintf(buf, len, "%s/voxnode", slash ? self : ".");
	}
	return n < 0 || (size_t)n >= len ? -ENAMETOOLONG : 0;
}

static int args_add(struct spawn_args *a, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));

static int args_add(struct spawn_args *a, const char *fmt, ...)
{
	va_list ap;
	int n;

	if (a->argc + 1 >= SPAWN_ARGS_MAX)
		return -E2BIG;
	va_start(ap, fmt);
	n = vsnprintf(a->words[a->argc], SPAWN_WORD_MAX, fmt, ap);
	va_end(ap);
	if (n < 0 || n >= SPAWN_WORD_MAX)
		return -E2BIG;
	a->argv[a->argc] = a->words[a->argc];
	a->argv[++a->argc] = NULL;
	return 0;
}

/* The prefix's words (split at blanks), then the program. */
static int args_start(struct spawn_args *a, const char *prefix, const char *program)
{
	char *save = NULL, *w;

	a->argc = 0;
	a->nkeep = 0;
	snprintf(a->prefix, sizeof(a->prefix), "%s", prefix);
	for (w = strtok_r(a->prefix, " \t", &save); w; w = strtok_r(NULL, " \t", &save)) {
		if (a->argc + 1 >= SPAWN_ARGS_MAX)
			return -E2BIG;
		a->argv[a->argc++] = w;
	}
	a->argv[a->argc++] = (char *)program;
	a->argv[a->argc] = NULL;
	return 0;
}

static void spawn_kill_all(struct vox_spawn *s)
{
	for (int b = 0; b < s->c->boards; b++)
		if (s->pid[b] > 0) {
			kill(s->pid[b], SIGKILL);
			while (waitpid(s->pid[b], NULL, 0) < 0 && errno == EINTR)
				;
			s->pid[b] = -1;
		}
}

static void spawn_close_ptys(struct vox_spawn *s, bool keep_root)
{
	for (int i = 0; i < VOX_TOPO_NODES_MAX; i++) {
		if (s->fd[i][1] >= 0)
			close(s->fd[i][1]);
		s->fd[i][1] = -1;
		if (s->fd[i][0] >= 0 && !(keep_root && i == 0)) {
			close(s->fd[i][0]);
			s->fd[i][0] = -1;
		}
	}
}

static void spawn_free(struct vox_spawn *s)
{
	spawn_close_ptys(s, false);
	if (s->key_fd >= 0)
		close(s->key_fd);
	memset(&s->key, 0, sizeof(s->key));
	vox_cluster_free(s->c);
	vox_free(s);
}

/* Say how a board process ended (its wait @status), into @buf. */
static void describe_status(char *buf, size_t len, int status)
{
	if (WIFEXITED(status))
		snprintf(buf, len, "exited with status %d", WEXITSTATUS(status));
	else if (WIFSIGNALED(status))
		snprintf(buf, len, "killed by signal %d (%s)", WTERMSIG(status),
			 strsignal(WTERMSIG(status)));
	else
		snprintf(buf, len, "ended with wait status %#x", status);
}

/* One pty pair per hop of a board whose uart devices are the launcher's. */
static int spawn_ptys(struct vox_spawn *s, struct vox_err *err)
{
	for (int b = 0; b < s->c->boards; b++)
		if (s->c->board[b].up.kind == VOX_HOP_PAIR)
			return vox_err_set(err, -EINVAL,
					   "board %d: a pair link runs in one process, not between "
					   "board processes (use tcp or uart)", b);
	for (int i = 0; i < s->c->nodes; i++) {
		struct vox_cluster_hop hop;
		struct vox_err e = { 0 };

		if (vox_cluster_uplink(s->c, &s->topo, i, &hop))
			return vox_err_set(err, -EINVAL, "node %d: no uplink", i + 1);
		if (hop.kind != VOX_HOP_UART)
			continue;
		if (!!hop.device[0] != !!hop.peer[0])
			return vox_err_set(err, -EINVAL,
					   "node %d: uart devices: name both ends or neither", i + 1);
		if (!vox_hop_is_launchers(&hop))
			continue;
		if (vox_hop_fds(&hop, s->fd[i], &e))
			return vox_err_set(err, e.code, "node %d: %s", i + 1, e.msg);
	}
	return 0;
}

/* Read the board's port report into s->c. */
static int spawn_wait_ready(struct vox_spawn *s, int b, int fd, const char *program,
			    int timeout_ms, struct vox_err *err)
{
	struct vox_cluster_board *bd = &s->c->board[b];
	struct vox_port_report *r = vox_malloc(sizeof(*r));
	struct vox_err e = { 0 };
	int rc;

	if (!r)
		return vox_err_set(err, -ENOMEM, "board %d: out of memory", b);
	rc = vox_portreport_read(fd, timeout_ms, r, &e);
	for (int i = 0; rc == 0 && i < r->count; i++) {
		int core, board;

		if (vox_cluster_locate(s->c, r->node[i] - 1, &board, &core) == 0 && board == b &&
		    r->port[i] > core && core == 0)
			bd->up.port = r->port[i];
	}
	if (rc == 0 && !r->ready) {
		int status = 0;
		char how[96] = "did not start";

		if (waitpid(s->pid[b], &status, 0) == s->pid[b]) {
			describe_status(how, sizeof(how), status);
			s->pid[b] = -1;
		}
		rc = vox_err_set(err, -EIO, "board %d: %s %s before it was ready", b, program, how);
	} else if (rc == -ETIMEDOUT) {
		vox_err_set(err, rc, "board %d (pid %d): not ready within %d ms", b, (int)s->pid[b],
			    timeout_ms);
	} else if (rc) {
		vox_err_set(err, rc, "board %d (pid %d): %s", b, (int)s->pid[b], e.msg);
	} else if (bd->up.kind == VOX_HOP_TCP && bd->up.port == 0) {
		rc = vox_err_set(err, -EPROTO, "board %d: voxnode reported no port for core 0", b);
	}
	vox_free(r);
	return rc;
}

/* The voxnode command line of board @b, descriptors to keep included. */
static int spawn_args(const struct vox_spawn *s, const struct vox_spawn_cfg *cfg,
		      const char *prefix, const char *program, int b, int conf_fd, int port_fd,
		      struct spawn_args *a)
{
	int rc = args_start(a, prefix, program);

	rc = rc ? rc : args_add(a, "--config");
	rc = rc ? rc : args_add(a, "/proc/self/fd/%d", conf_fd);
	rc = rc ? rc : args_add(a, "--board");
	rc = rc ? rc : args_add(a, "%d", b);
	rc = rc ? rc : args_add(a, "--port-fd");
	rc = rc ? rc : args_add(a, "%d", port_fd);
	if (cfg->silence_ms > 0) {
		rc = rc ? rc : args_add(a, "--silence");
		rc = rc ? rc : args_add(a, "%d", cfg->silence_ms);
	}
	if (cfg->node_timeout_ms > 0) {
		rc = rc ? rc : args_add(a, "--timeout");
		rc = rc ? rc : args_add(a, "%d", cfg->node_timeout_ms);
	}
	if (cfg->pin)
		rc = rc ? rc : args_add(a, "--pin");
	a->keep[a->nkeep++] = conf_fd;
	a->keep[a->nkeep++] = port_fd;
	if (s->key_fd >= 0)
		a->keep[a->nkeep++] = s->key_fd;
	for (int id = 0; id < s->topo.count && !rc; id++) {
		enum vox_board_end end = vox_board_hop_end(s->c, &s->topo, b, id);
		int fd = end == VOX_BOARD_END_NONE ? -1 : s->fd[id][end == VOX_BOARD_END_UP ? 0 : 1];

		if (fd < 0)
			continue;
		rc = args_add(a, "--hop-fd");
		rc = rc ? rc : args_add(a, "%d=%d", id + 1, fd);
		if (a->nkeep < SPAWN_ARGS_MAX)
			a->keep[a->nkeep++] = fd;
	}
	return rc;
}

/* A read-only in-memory file holding the description as board @b must see it. */
static int spawn_conf(const struct vox_spawn *s, int b, struct vox_err *err)
{
	size_t need = vox_cluster_format(s->c, NULL, 0) + 1;
	char *text = vox_malloc(need);
	int fd;

	if (!text)
		return vox_err_set(err, -ENOMEM, "board %d: out of memory", b);
	vox_cluster_format(s->c, text, need);
	fd = memfd_create("voxcluster.conf", MFD_CLOEXEC);
	if (fd < 0 || vox_fd_write(fd, text, need - 1, 1000, false) || lseek(fd, 0, SEEK_SET)) {
		int e = fd < 0 ? errno : EIO;
		if (fd >= 0)
			close(fd);
		vox_free(text);
		return vox_err_set(err, -e, "board %d: cannot write its description: %s", b,
				   strerror(e));
	}
	vox_free(text);
	return fd;
}

static int spawn_board(struct vox_spawn *s, const struct vox_spawn_cfg *cfg, const char *prefix,
		       const char *program, int b, struct vox_err *err)
{
	struct spawn_args *a = vox_calloc(1, sizeof(*a));
	int conf = -1, pipefd[2] = { -1, -1 }, rc;
	pid_t pid;

	if (!a)
		return vox_err_set(err, -ENOMEM, "board %d: out of memory", b);
	rc = conf = spawn_conf(s, b, err);
	if (rc < 0)
		goto out;
	if (pipe2(pipefd, O_CLOEXEC)) {
		rc = vox_err_set(err, -errno, "board %d: pipe: %s", b, strerror(errno));
		goto out;
	}
	rc = spawn_args(s, cfg, prefix, program, b, conf, pipefd[1], a);
	if (rc) {
		vox_err_set(err, rc, "board %d: command line too long", b);
		goto out;
	}
	pid = fork();
	if (pid < 0) {
		rc = vox_err_set(err, -errno, "board %d: fork: %s", b, strerror(errno));
		goto out;
	}
	if (pid == 0) {
		setpgid(0, 0);
		prctl(PR_SET_PDEATHSIG, SIGKILL);
		for (int i = 0; i < a->nkeep; i++)
			fcntl(a->keep[i], F_SETFD, 0);
		execvp(a->argv[0], a->argv);
		_exit(127);
	}
	s->pid[b] = pid;
	close(pipefd[1]);
	pipefd[1] = -1;
	rc = spawn_wait_ready(s, b, pipefd[0], program,
			      cfg->start_timeout_ms > 0 ? cfg->start_timeout_ms : 10000, err);
out:
	if (pipefd[0] >= 0)
		close(pipefd[0]);
	if (pipefd[1] >= 0)
		close(pipefd[1]);
	if (conf >= 0)
		close(conf);
	vox_free(a);
	return rc < 0 ? rc : 0;
}

/*
 * The key the boards and the root share: the description's key file if it
 * names one, else an ephemeral random key in an in-memory file (mode 0600)
 * that every board inherits and the description names as
 * /proc/self/fd/N: nothing on disk, nothing for the user to set up, a new
 * key for every cluster.  An insecure description has none.
 */
static int spawn_key(struct vox_spawn *s, struct vox_err *err)
{
	int fd;

	s->key_fd = -1;
	if (s->c->insecure)
		return 0;
	if (s->c->key[0])
		return vox_auth_key_load(s->c->key, &s->key, err);
	if (vox_auth_key_random(&s->key))
		return vox_err_set(err, -EIO, "cluster key: libsodium could not start");
	fd = vox_auth_key_memfd(&s->key, err);
	if (fd < 0)
		return fd;
	s->key_fd = fd;
	snprintf(s->c->key, sizeof(s->c->key), "/proc/self/fd/%d", fd);
	return 0;
}

/* The root's end of the hop to node 0. */
static struct vox_link *spawn_root_link(struct vox_spawn *s, const struct vox_spawn_cfg *cfg,
					struct vox_err *err)
{
	struct vox_link_opts o = { .node = VOX_NODE_ROOT, .key = s->c->insecure ? NULL : &s->key,
				   .silence_ms = cfg->silence_ms };
	struct vox_link *l = vox_hop_up(&s->c->board[0].up, 0, s->fd[0][0], &o,
					cfg->start_timeout_ms > 0 ? cfg->start_timeout_ms : 10000,
					err);

	s->fd[0][0] = -1; /* the link owns it, even on failure */
	return l;
}

struct vox_spawn *vox_spawn_start(const struct vox_cluster *c, const struct vox_spawn_cfg *cfg,
				  struct vox_link **root, struct vox_err *err)
{
	struct vox_spawn *s = vox_calloc(1, sizeof(*s));
	char program[PATH_MAX];
	const char *prefix = cfg->prefix ? cfg->prefix : getenv("QEMU_RUN");

	*root = NULL;
	if (!s) {
		vox_err_set(err, -ENOMEM, "out of memory for the cluster");
		return NULL;
	}
	memset(s->fd, -1, sizeof(s->fd));
	s->key_fd = -1;
	s->c = vox_malloc(sizeof(*s->c));
	if (!s->c) {
		vox_free(s);
		vox_err_set(err, -ENOMEM, "out of memory for the cluster");
		return NULL;
	}
	memcpy(s->c, c, sizeof(*c));
	if (vox_cluster_topo(s->c, &s->topo)) {
		vox_err_set(err, -EINVAL, "bad cluster description");
		goto err_free;
	}
	if (spawn_ptys(s, err) || spawn_key(s, err))
		goto err_free;
	if (cfg->program)
		snprintf(program, sizeof(program), "%s", cfg->program);
	else if (vox_spawn_program(program, sizeof(program))) {
		vox_err_set(err, -ENAMETOOLONG, "cannot tell where voxnode is (set VOX_BIN)");
		goto err_free;
	}
	if (!prefix || !*prefix) {
		prefix = "";
		if (access(program, X_OK)) {
			vox_err_set(err, -ENOENT, "%s: %s (set VOX_BIN to voxnode's directory)",
				    program, strerror(errno));
			goto err_free;
		}
	}
	for (int b = c->boards - 1; b >= 0; b--)
		if (spawn_board(s, cfg, prefix, program, b, err))
			goto err_kill;
	/* the boards hold their ends now: a hang-up must reach them when the peer goes */
	spawn_close_ptys(s, true);
	*root = spawn_root_link(s, cfg, err);
	if (!*root)
		goto err_kill;
	return s;

err_kill:
	spawn_kill_all(s);
err_free:
	spawn_free(s);
	return NULL;
}

const struct vox_topo *vox_spawn_topo(const struct vox_spawn *s)
{
	return &s->topo;
}

const struct vox_cluster *vox_spawn_cluster(const struct vox_spawn *s)
{
	return s->c;
}

pid_t vox_spawn_pid(const struct vox_spawn *s, int board)
{
	return board >= 0 && board < s->c->boards ? s->pid[board] : -1;
}

int vox_spawn_stop(struct vox_spawn *s, int grace_ms, int *status, struct vox_err *err)
{
	int64_t deadline = vox_now_ms() + (grace_ms > 0 ? grace_ms : 0);
	int left = 0, ret = 0;

	if (!s)
		return -EINVAL;
	for (int b = 0; b < s->c->boards; b++) {
		if (status)
			status[b] = 0;
		left += s->pid[b] > 0;
	}
	while (left > 0) {
		bool late = vox_left_ms(deadline) == 0;

		for (int b = 0; late && b < s->c->boards; b++)
			if (s->pid[b] > 0)
				kill(s->pid[b], SIGKILL);
		for (int b = 0; b < s->c->boards; b++) {
			int st;
			pid_t r;

			if (s->pid[b] <= 0)
				continue;
			r = waitpid(s->pid[b], &st, late ? 0 : WNOHANG);
			if (r == 0 || (r < 0 && errno == EINTR))
				continue;
			if (r < 0)
				st = 0x7f00; /* reaped by someone else: say so below */
			if (status)
				status[b] = st;
			if (st && !ret) {
				char how[96];
				describe_status(how, sizeof(how), st);
				ret = vox_err_set(err, -EIO, "board %d (pid %d): %s", b, (int)s->pid[b],
						  how);
			}
			s->pid[b] = -1;
			left--;
		}
		if (left > 0 && !late) {
			struct timespec ts = { 0, 10 * 1000000L };
			nanosleep(&ts, NULL);
		}
	}
	spawn_free(s);
	return ret;
}
