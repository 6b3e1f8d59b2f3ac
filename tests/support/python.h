/*
 * python.h - test helper: run a Python 3 script that writes or checks files
 * with independent software (Debian's python3-tifffile, python3-nibabel).
 *
 * The interpreter is /usr/bin/python3 (Debian's, where those packages
 * live; a PATH may shadow it) or $VOX_PYTHON.  It runs natively even when
 * the test runs under qemu-user (no binfmt: the shell and Python are host
 * programs).  A missing module is a failure, never a skip: make deps
 * installs them.
 */
#ifndef VOX_TEST_PYTHON_H
#define VOX_TEST_PYTHON_H

#include "common/grid.h"

/*
 * Write @script to the test directory and run it with the directory as
 * argv[1] (its working directory too).  The script's first lines should
 * import what it needs; an ImportError fails the running test naming
 * @package.  Any other non-zero exit fails it too, with the script's output.
 */
void py_run(void **state, const char *script, const char *package);

/*
 * The samples of @g are, byte for byte, the file @raw of the test directory
 * (the bare samples a script wrote beside the file it made); else the
 * running test fails.
 */
void py_expect_samples(void **state, const struct vox_grid *g, const char *raw);

#endif
