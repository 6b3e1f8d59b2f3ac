/*
 * outfile.c - outputs that appear whole and lose nothing (outfile.h).
 *
 * The rename trick is only right for a regular file: renaming over a
 * device node or FIFO (as root) replaces the node with a plain file, and
 * renaming over a symlink replaces the link.  So the path is resolved
 * first, link by link, and only a regular file (or nothing) at the end of
 * it is written through a temporary; everything else is written in place.
 *
 * The live list holds the temporary names for the signal path.  A slot is
 * filled before the file exists and emptied before its name is freed, so
 * a handler running between any two statements finds either no name or a
 * valid one (unlink of a name not yet created is harmless).
 */
#include "outfile.h"

#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "alloc.h"

#define OUTFILE_LINKS_MAX 40
#define OUTFILE_SUFFIX    ".tmp.XXXXXX"

static char *volatile outfile_live[VOX_OUTFILE_LIVE_MAX];

void vox_outfile_unlink_all(void)
{
	for (int i = 0; i < VOX_OUTFILE_LIVE_MAX; i++) {
		char *p = outfile_live[i];
		if (p)
			unlink(p);
	}
}

static int live_add(char *tmp)
{
	for (int i = 0; i < VOX_OUTFILE_LIVE_MAX; i++)
		if (!outfile_live[i]) {
			outfile_live[i] = tmp;
			return 0;
		}
	return -EMFILE;
}

static void live_remove(const char *tmp)
{
	for (int i = 0; i < VOX_OUTFILE_LIVE_MAX; i++)
		if (outfile_live[i] == tmp)
			outfile_live[i] = NULL;
}

/* The length of @path's last component, and of the part before it (its directory, slash kept). */
static size_t base_len(const char *path, size_t *dir)
{
	const char *slash = strrchr(path, '/');

	*dir = slash ? (size_t)(slash - path) + 1 : 0;
	return strlen(path) - *dir;
}

static int check_name(const char *path, const char *shown, struct vox_err *err)
{
	size_t dir, base = base_len(path, &dir);

	if (strlen(path) >= PATH_MAX)
		return vox_err_set(err, -ENAMETOOLONG, "%.200s...: the path is longer than PATH_MAX "
				   "(%d bytes)", shown, PATH_MAX);
	if (base > NAME_MAX)
		return vox_err_set(err, -ENAMETOOLONG, "%.200s...: the file name is %zu bytes, longer "
				   "than NAME_MAX (%d)", shown, base, NAME_MAX);
	return 0;
}

/*
 * Follow @path's symlinks into *@target (owned by the caller); @st gets
 * what is there (st_mode 0: nothing).  Returns 0 or a negative errno.
 */
static int resolve(const char *path, char **target, struct stat *st, struct vox_err *err)
{
	char *cur = vox_malloc(PATH_MAX), *link = vox_malloc(PATH_MAX);
	int rc = 0;

	if (!cur || !link) {
		rc = vox_err_set(err, -ENOMEM, "%s: out of memory", path);
		goto out;
	}
	snprintf(cur, PATH_MAX, "%s", path);
	for (int hops = 0;; hops++) {
		ssize_t n;
		size_t dir;

		if (lstat(cur, st) < 0) {
			if (errno != ENOENT) {
				rc = vox_err_set(err, -errno, "%s: %s", cur, strerror(errno));
				goto out;
			}
			memset(st, 0, sizeof(*st));
			break;
		}
		if (!S_ISLNK(st->st_mode))
			break;
		if (hops == OUTFILE_LINKS_MAX) {
			rc = vox_err_set(err, -ELOOP, "%s: more than %d symbolic links", path,
					 OUTFILE_LINKS_MAX);
			goto out;
		}
		n = readlink(cur, link, PATH_MAX - 1);
		if (n < 0) {
			rc = vox_err_set(err, -errno, "%s: readlink: %s", cur, strerror(errno));
			goto out;
		}
		link[n] = '\0';
		base_len(cur, &dir);
		if (link[0] == '/')
			dir = 0;
		if (dir + (size_t)n >= PATH_MAX) {
			rc = vox_err_set(err, -ENAMETOOLONG, "%s: its link target is longer than "
					 "PATH_MAX (%d bytes)", path, PATH_MAX);
			goto out;
		}
		memcpy(cur + dir, link, (size_t)n + 1);
		rc = check_name(cur, path, err);
		if (rc)
			goto out;
	}
	*target = cur;
	cur = NULL;
out:
	vox_free(cur);
	vox_free(link);
	return rc;
}

/* The process's umask, read without changing it where Linux says it. */
static mode_t current_umask(void)
{
	FILE *s = fopen("/proc/self/status", "re");
	char line[128];
	unsigned m;
	mode_t old;

	if (s) {
		while (fgets(line, sizeof(line), s))
			if (sscanf(line, "Umask: %o", &m) == 1) {
				fclose(s);
				return (mode_t)m & 0777;
			}
		fclose(s);
	}
	old = umask(022);
	umask(old);
	return old;
}

/* Direct output: stdout, or the device, FIFO or socket at f->target. */
static int open_direct(struct vox_outfile *f, struct vox_err *err)
{
	f->direct = true;
	if (strcmp(f->path, "-") == 0)
		f->fd = fcntl(STDOUT_FILENO, F_DUPFD_CLOEXEC, 0);
	else
		f->fd = open(f->target, O_WRONLY | O_NOCTTY | O_CLOEXEC);
	if (f->fd < 0)
		return vox_err_set(err, -errno, "%s: cannot open it for writing: %s", f->path,
				   strerror(errno));
	return 0;
}

/* The temporary next to f->target: NAME cut so that NAME.tmp.XXXXXX fits NAME_MAX. */
static int open_tmp(struct vox_outfile *f, const struct stat *st, struct vox_err *err)
{
	size_t dir, base = base_len(f->target, &dir), keep, len;
	mode_t mode = st->st_mode ? st->st_mode & 0777 : 0666 & ~current_umask();
	int e;

	keep = base + sizeof(OUTFILE_SUFFIX) - 1 > NAME_MAX ? NAME_MAX - (sizeof(OUTFILE_SUFFIX) - 1)
							     : base;
	len = dir + keep + sizeof(OUTFILE_SUFFIX);
	f->tmp = vox_malloc(len);
	if (!f->tmp)
		return vox_err_set(err, -ENOMEM, "%s: out of memory", f->path);
	snprintf(f->tmp, len, "%.*s%s", (int)(dir + keep), f->target, OUTFILE_SUFFIX);
	if (live_add(f->tmp)) {
		vox_free(f->tmp);
		f->tmp = NULL;
		return vox_err_set(err, -EMFILE, "%s: more than %d outputs open at once", f->path,
				   VOX_OUTFILE_LIVE_MAX);
	}
	f->fd = mkostemp(f->tmp, O_CLOEXEC);
	if (f->fd < 0) {
		e = errno;
		vox_outfile_abort(f);
		return vox_err_set(err, -e, "%s: cannot create a temporary file next to it: %s",
				   f->path, strerror(e));
	}
	/* mkstemp makes the file 0600 */
	if (fchmod(f->fd, mode) < 0) {
		e = errno;
		vox_outfile_abort(f);
		return vox_err_set(err, -e, "%s: chmod: %s", f->path, strerror(e));
	}
	return 0;
}

int vox_outfile_open(struct vox_outfile *f, const char *path, struct vox_err *err)
{
	struct stat st;
	int rc;

	memset(f, 0, sizeof(*f));
	f->path = path;
	f->fd = -1;
	if (!path || !path[0])
		return vox_err_set(err, -EINVAL, "no output file name");
	if (strcmp(path, "-") == 0)
		return open_direct(f, err);
	rc = check_name(path, path, err);
	if (rc == 0)
		rc = resolve(path, &f->target, &st, err);
	if (rc)
		return rc;
	if (S_ISDIR(st.st_mode))
		rc = vox_err_set(err, -EISDIR, "%s: is a directory", path);
	else if (st.st_mode && !S_ISREG(st.st_mode))
		rc = open_direct(f, err);
	else
		rc = open_tmp(f, &st, err);
	if (rc)
		vox_outfile_abort(f);
	return rc;
}

int vox_outfile_write(struct vox_outfile *f, const void *buf, size_t len, struct vox_err *err)
{
	const char *p = buf;

	while (len > 0) {
		ssize_t n = write(f->fd, p, len);

		if (n < 0) {
			if (errno == EINTR)
				continue;
			return vox_err_set(err, -errno, "%s: write failed: %s", f->path,
					   strerror(errno));
		}
		if (n == 0)
			return vox_err_set(err, -EIO, "%s: write wrote nothing", f->path);
		p += n;
		len -= (size_t)n;
	}
	return 0;
}

/*
 * Make the rename itself durable.  Best effort: the new file is in place
 * already, and some file systems refuse fsync on a directory.
 */
static void outfile_sync_dir(const char *path)
{
	size_t dir;
	char *d;
	int fd;

	base_len(path, &dir);
	d = vox_malloc(dir + 2);
	if (!d)
		return;
	if (dir == 0)
		snprintf(d, 2, ".");
	else
		snprintf(d, dir + 1, "%s", path);   /* the slash kept: "/" stays the root */
	fd = open(d, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
	vox_free(d);
	if (fd < 0)
		return;
	fsync(fd);
	close(fd);
}

static int commit_direct(struct vox_outfile *f, struct vox_err *err)
{
	/* pipes, terminals and many devices cannot fsync: that is not a failed write */
	int e = fsync(f->fd) < 0 && errno != EINVAL && errno != EROFS && errno != ENOTSUP ?
			errno : 0;

	if (close(f->fd) < 0 && !e)
		e = errno;
	f->fd = -1;
	vox_outfile_abort(f);
	return e ? vox_err_set(err, -e, "%s: %s", f->path, strerror(e)) : 0;
}

int vox_outfile_commit(struct vox_outfile *f, struct vox_err *err)
{
	int e, ret = 0;

	if (f->direct)
		return commit_direct(f, err);
	if (fsync(f->fd) < 0) {
		e = errno;
		ret = vox_err_set(err, -e, "%s: fsync: %s", f->path, strerror(e));
		goto err_abort;
	}
	e = close(f->fd) < 0 ? errno : 0;
	f->fd = -1;
	if (e) {
		ret = vox_err_set(err, -e, "%s: close: %s", f->path, strerror(e));
		goto err_abort;
	}
	if (rename(f->tmp, f->target) < 0) {
		e = errno;
		ret = vox_err_set(err, -e, "%s: cannot replace it with %s: %s", f->path, f->tmp,
				  strerror(e));
		goto err_abort;
	}
	live_remove(f->tmp);
	vox_free(f->tmp);
	f->tmp = NULL;
	outfile_sync_dir(f->target);
	vox_outfile_abort(f);
	return 0;

err_abort:
	vox_outfile_abort(f);
	return ret;
}

void vox_outfile_abort(struct vox_outfile *f)
{
	if (f->fd >= 0)
		close(f->fd);
	f->fd = -1;
	if (f->tmp) {
		unlink(f->tmp);
		live_remove(f->tmp);
		vox_free(f->tmp);
		f->tmp = NULL;
	}
	vox_free(f->target);
	f->target = NULL;
}

int vox_outfile_check_not_input(const char *out, const char *in, struct vox_err *err)
{
	struct stat so, si;

	if (!out || !in || strcmp(out, "-") == 0 || stat(out, &so) < 0 || stat(in, &si) < 0)
		return 0;
	if (so.st_dev == si.st_dev && so.st_ino == si.st_ino)
		return vox_err_set(err, -EINVAL, "%s: the output is the input %s: refused, it "
				   "would be overwritten", out, in);
	return 0;
}
