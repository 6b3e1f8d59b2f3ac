#include "python.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

#include "fixture.h"

void py_run(void **state, const char *script, const char *package)
{
	static const char prologue[] =
		"import sys, os\n"
		"try:\n"
		"    import numpy\n";
	const char *py = getenv("VOX_PYTHON");
	char path[PATH_LEN], log[PATH_LEN], cmd[3 * PATH_LEN];
	struct fx *f = *state;
	uint8_t *out;
	size_t n;
	FILE *fp;
	int st;

	if (!py || !*py)
		py = access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
	fx_path(state, "script.py", path);
	fx_path(state, "script.log", log);
	fp = fopen(path, "w");
	assert_non_null(fp);
	fputs(prologue, fp);
	fputs(strstr(script, "import ") == script ? "    " : "    pass\n", fp);
	/* the script's first line is its import line: indented into the try */
	fwrite(script, 1, strcspn(script, "\n") + 1, fp);
	fputs("except ImportError as e:\n    print(e)\n    sys.exit(77)\nos.chdir(sys.argv[1])\n", fp);
	fputs(script + strcspn(script, "\n") + 1, fp);
	assert_int_equal(fclose(fp), 0);
	snprintf(cmd, sizeof(cmd), "%s %s %s >%s 2>&1", py, path, f->dir, log);
	st = system(cmd);
	assert_true(WIFEXITED(st));
	if (WEXITSTATUS(st) == 0)
		return;
	out = fx_read_file(log, &n);
	out[n] = 0;
	if (WEXITSTATUS(st) == 77)
		fail_msg("%s is not installed (make deps installs it): %s", package, (char *)out);
	fail_msg("python script failed (%d): %.1500s", WEXITSTATUS(st), (char *)out);
}

void py_expect_samples(void **state, const struct vox_grid *g, const char *raw)
{
	char path[PATH_LEN];
	uint8_t *want;
	size_t n;

	fx_path(state, raw, path);
	want = fx_read_file(path, &n);
	assert_int_equal(n, vox_grid_count(g) * vox_sample_size(g->type));
	assert_memory_equal(g->data, want, n);
	free(want);
}
