/* front.c - the lines every program's main shows the user (front.h). */
#include "front.h"

#include <stdio.h>

#include "version.h"

int vox_front_fail(const char *prog, const struct vox_err *err)
{
	fprintf(stderr, "%s: %s\n", prog, err->msg);
	return 1;
}

bool vox_front_answered(const char *prog, bool help, bool version, const char *usage)
{
	if (help)
		fputs(usage, stdout);
	else if (version)
		printf("%s %s\n", prog, VOX_VERSION);
	return help || version;
}

int vox_front_exit(const char *prog, int rc, const struct vox_err *err)
{
	if (rc)
		vox_front_fail(prog, err);
	if (err->warn[0])
		fprintf(stderr, "%s: warning: %s\n", prog, err->warn);
	return rc ? 1 : 0;
}
