/*
 * roots.c - the root's command language and the batch tools in a test
 * (roots.h).
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "roots.h"

#include "args.h"
#include "fixture.h"
#include "root/filter_cli.h"
#include "root/render_cli.h"

#define LINE_ARGS 48

void root_line(struct vox_root *r, const char *line)
{
	struct vox_err err = { 0 };

	if (vox_root_run(r, line, &err))
		fail_msg("voxroot -c '%s': %s", line, err.msg);
}

void run_voxrender(const char *line)
{
	struct vox_render_cli cli;
	struct vox_err err = { 0 };
	char *argv[LINE_ARGS];
	int argc = args_split("voxrender", line, argv, LINE_ARGS);

	if (vox_render_cli_parse(argc, argv, &cli, &err) || vox_render_cli_run(&cli, stdout, &err))
		fail_msg("voxrender %s: %s", line, err.msg);
}

void run_voxfilter(const char *line)
{
	struct vox_filter_cli cli;
	struct vox_err err = { 0 };
	char *argv[LINE_ARGS];
	int argc = args_split("voxfilter", line, argv, LINE_ARGS);

	if (vox_filter_cli_parse(argc, argv, &cli, &err) || vox_filter_cli_run(&cli, &err))
		fail_msg("voxfilter %s: %s", line, err.msg);
}

void same_files(const char *a, const char *b)
{
	size_t na, nb;
	uint8_t *x = fx_read_file(a, &na), *y = fx_read_file(b, &nb);

	if (na != nb || memcmp(x, y, na))
		fail_msg("%s and %s differ (%zu and %zu bytes)", a, b, na, nb);
	free(x);
	free(y);
}
