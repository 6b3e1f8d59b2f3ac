/*
 * args.h - values of command-line options, parsed strictly, for every
 * program's front end: every integer and number on a command line goes
 * through here.  Each returns 0 or -EINVAL with a message that names the
 * option and the text: "--threshold '300': expected an integer 0..255".
 *
 * The options every front end shares (--cluster, --nodes, --version,
 * --help) are one table entry macro and one handler, so each program's
 * getopt loop only adds its own.
 */
#ifndef VOX_ARGS_H
#define VOX_ARGS_H

#include <getopt.h>
#include <stdbool.h>
#include <stdint.h>

#include "error.h"
#include "geometry.h"

/* A whole decimal number in [@min, @max] (no sign, nothing after it). */
int vox_arg_uint(const char *opt, const char *s, unsigned long min, unsigned long max,
		 uint32_t *out, struct vox_err *err);


/* A finite number in [@min, @max] ("0.7", "1e-2"; nothing after it). */
int vox_arg_double(const char *opt, const char *s, double min, double max, double *out,
		   struct vox_err *err);

/*
 * Scan a decimal number <= @max at *@s that ends at the character @stop
 * ('\0' for the end of the text): true with *@out set and *@s just past
 * @stop (at the end for '\0'); false, *@s unchanged, otherwise.  For
 * numbers inside a larger spec ("raw:64x64x32:FILE", "PORT,NODE").
 */
bool vox_arg_scan_uint(const char **s, char stop, unsigned long max, unsigned long *out);

/* Three finite numbers "X,Y,Z" (degrees, for --rot and --step). */
int vox_arg_triple(const char *opt, const char *s, double v[3], struct vox_err *err);

/* A VOI "x0:x1,y0:y1,z0:z1" (0-based, half-open; each value <= VOX_DIM_MAX). */
int vox_arg_voi(const char *opt, const char *s, struct vox_voi *voi, struct vox_err *err);

/* ---- the options every front end shares --------------------------------- */

enum {
	VOX_ARG_CLUSTER = 0x1000,   /* getopt codes, above any short option */
	VOX_ARG_CLUSTER_FILE,
	VOX_ARG_NODES,
	VOX_ARG_VERSION,
	VOX_ARG_HELP,
};

/* Their struct option entries, for a program's table. */
#define VOX_ARG_COMMON_OPTIONS                                            \
	{ "cluster", required_argument, NULL, VOX_ARG_CLUSTER },          \
	{ "cluster-file", required_argument, NULL, VOX_ARG_CLUSTER_FILE },\
	{ "nodes", required_argument, NULL, VOX_ARG_NODES },              \
	{ "version", no_argument, NULL, VOX_ARG_VERSION },                \
	{ "help", no_argument, NULL, VOX_ARG_HELP }

struct vox_arg_common {
	const char *cluster;     /* --cluster SPEC, --nodes N as "1xN,pair,pipeline", or
				    --cluster-file FILE as "file:FILE" (session.h); NULL: none */
	char spec[4100];         /* the spec of --nodes or --cluster-file, which @cluster points to */
	bool help, version;      /* --help (or -h), --version: the parser stops there */
};

/* True if getopt code @c is one of the shared options (or 'h'). */
bool vox_arg_is_common(int c);

/*
 * Take shared option @c with argument @arg into @a: --cluster keeps @arg
 * (borrowed), --nodes N (1..VOX_TOPO_NODES_MAX) becomes the spec
 * "1xN,pair,pipeline", --cluster-file FILE the spec "file:FILE" (the last
 * of the three given wins).  Returns 0 or -EINVAL with a message.
 */
int vox_arg_common(int c, const char *arg, struct vox_arg_common *a, struct vox_err *err);

/*
 * The error for getopt's '?' or ':' (an unknown option or one without its
 * value), naming it from @argv and getopt's optopt/optind.  Returns -EINVAL.
 */
int vox_arg_unknown(char **argv, struct vox_err *err);

/*
 * A program's option callback: take option @c (getopt's code) with @arg
 * into @ctx.  Returns 0, a negative errno with a message, or -ENOENT for a
 * code it does not know.
 */
typedef int (*vox_arg_option_fn)(int c, const char *arg, void *ctx, struct vox_err *err);

/*
 * The getopt loop every front end runs: resets getopt (so it can run
 * again), reads argv with @shorts and @longs (which include
 * VOX_ARG_COMMON_OPTIONS), takes the shared options into @common and gives
 * the others to @own.  Stops at --help or --version (returning 0), at the
 * first error, or after the last option; the operands then start at
 * argv[optind].  Returns 0 or -EINVAL with a message.
 */
int vox_arg_parse(int argc, char **argv, const char *shorts, const struct option *longs,
		  vox_arg_option_fn own, void *ctx, struct vox_arg_common *common,
		  struct vox_err *err);

/* As vox_arg_uint, or hexadecimal after "0x" (codes such as a message type or a node id). */
int vox_arg_uint_hex(const char *opt, const char *s, unsigned long min, unsigned long max,
		     uint32_t *out, struct vox_err *err);

#endif
