#include "args.h"

#include <stdio.h>
#include <string.h>

int args_split(const char *prog, const char *line, char **argv, int max)
{
	static char buf[4096];
	int argc = 0;

	snprintf(buf, sizeof(buf), "%s %s", prog, line);
	for (char *t = strtok(buf, " "); t && argc < max - 1; t = strtok(NULL, " "))
		argv[argc++] = t;
	argv[argc] = NULL;
	return argc;
}
