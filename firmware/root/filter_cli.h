/*
 * filter_cli.h - voxfilter's command line: parse into a job, run the job.
 *
 * Kept out of main() so tests can parse and run jobs in-process.  Nothing
 * is printed here: errors and warnings come back in @err for main().
 *
 * A job is a chain of one or more operations (--op median,sobel): each
 * after the first starts with result.as.orig (dst -> src), so it works on
 * the previous result, as the seed chained its operations.  The chain is
 * written once against executor.h and runs here or, with --cluster or
 * --nodes, on a cluster, with the same result.
 */
#ifndef VOX_FILTER_CLI_H
#define VOX_FILTER_CLI_H

#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "common/args.h"
#include "common/dataset.h"
#include "common/error.h"
#include "common/geometry.h"
#include "node/filter.h"
#include "root/executor.h"

struct vox_filter_cli {
	const char *input;        /* volume spec (dataset.h) */
	struct vox_dataset_opts load;  /* --spacing, --window */
	FILE *note;               /* where the load's one-line account goes, and the cluster's
				     warning at its start (an insecure cluster file; NULL:
				     nowhere, the warning in err) */
	const char *output;       /* output spec (dataset.h) */
	int ops[VOX_EXEC_OPS_MAX];/* enum vox_filter_op or enum vox_exec_op (executor.h) */
	unsigned nops;
	bool add;                 /* edge ops add to the voxel */
	const char *kernel;       /* --kernel FILE (conv) */
	double gamma;             /* --gamma G */
	bool have_gamma;
	const char *table;        /* --table FILE */
	bool have_voi;
	struct vox_voi voi;
	unsigned threshold;       /* histogram and equalisation count values above it */
	const char *histogram;    /* --histogram FILE: of the result's VOI */
	struct vox_arg_common common;  /* --cluster/--nodes (NULL cluster: here), --help, --version */
	/* set by main() on SIGINT/SIGTERM/SIGHUP: stop after the current operation, quit the
	   cluster in order, write nothing */
	const volatile sig_atomic_t *interrupted;
};

/* Usage text for --help. */
extern const char vox_filter_cli_usage[];

/*
 * Parse argv into @cli (defaults first).  Returns 0, or -EINVAL with a
 * message naming the bad option or value.  Re-entrant (resets getopt).
 */
int vox_filter_cli_parse(int argc, char **argv, struct vox_filter_cli *cli,
			 struct vox_err *err);

/*
 * Load the kernel/table files and the input, run the chain, write the
 * histogram file if asked and the output volume.  Returns 0 or a negative
 * errno with a message naming the file or option at fault.
 */
int vox_filter_cli_run(const struct vox_filter_cli *cli, struct vox_err *err);

#endif
