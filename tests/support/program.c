#include "program.h"

#include <setjmp.h>
#include <stdarg.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

void program_path(const char *name, char *buf)
{
	const char *bin = getenv("VOX_BIN");
	int n = snprintf(buf, PATH_LEN, "%s/%s", bin && *bin ? bin : "build/host-test/bin", name);

	assert_true(n > 0 && n < PATH_LEN);
	if (access(buf, X_OK))
		fail_msg("%s: not built (make test-build, or set VOX_BIN)", buf);
}

void program_command(char *buf, size_t len, const char *name, const char *args)
{
	const char *qemu = getenv("QEMU_RUN");
	char path[PATH_LEN];
	int n;

	program_path(name, path);
	n = snprintf(buf, len, "%s %s %s", qemu ? qemu : "", path, args);
	assert_true(n > 0 && (size_t)n < len);
}
