/*
 * error.h - the project's one error rule.
 *
 * Actions return 0 on success or a negative errno (-EINVAL, -EPROTO, -ENOMEM,
 * -ETIMEDOUT ...).  Predicates return bool.  Constructors return NULL and set
 * errno.  Modules never print and never exit: when the caller needs words for
 * a person, it passes a struct vox_err, which the module fills with one line
 * naming what was wrong (the file, the field, the value).  main() and the
 * tools decide what the user sees.
 *
 * A warning (something accepted but not fully honoured, such as an NRRD
 * voxel spacing we ignore) goes in .warn and does not change the return code.
 */
#ifndef VOX_ERROR_H
#define VOX_ERROR_H

#include <errno.h>

#define VOX_ERR_LEN 256

struct vox_err {
	int code;               /* last negative errno set, 0 if none */
	char msg[VOX_ERR_LEN];  /* one line, no trailing newline */
	char warn[VOX_ERR_LEN]; /* last warning, "" if none */
};

/*
 * Record an error and return @code (a negative errno) so callers can write
 * `return vox_err_set(err, -EINVAL, "%s: bad size", path);`.  @err may be
 * NULL, then only @code is returned.
 */
int vox_err_set(struct vox_err *err, int code, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

/* Record a warning; @err may be NULL. */
void vox_err_warn(struct vox_err *err, const char *fmt, ...)
	__attribute__((format(printf, 2, 3)));

/* Reset @err to "no error, no warning". */
void vox_err_clear(struct vox_err *err);

#endif
