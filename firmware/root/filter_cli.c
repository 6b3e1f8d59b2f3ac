/* filter_cli.c - voxfilter's command line and its chain (filter_cli.h). */
#include "filter_cli.h"

#include <getopt.h>
#include <stdio.h>
#include <string.h>

#include "common/args.h"
#include "common/dataset.h"
#include "common/kernel.h"
#include "common/outfile.h"
#include "common/volume.h"
#include "executor.h"
#include "node/histogram.h"

const char vox_filter_cli_usage[] =
	"usage: voxfilter INPUT OUTPUT --op OP[,OP...] [options]\n"
	"  INPUT                 volume: " VOX_DATASET_INPUT_HELP "\n"
	"  OUTPUT                " VOX_DATASET_OUTPUT_HELP "\n"
	"  --op OP[,OP...]       one operation or a chain (each works on the previous result):\n"
	"                        mean median min max       3x3x3 smoothing / rank filters\n"
	"                        laplace sobel roberts     3x3x3 edge detectors (see --add)\n"
	"                        conv                      3x3x3 kernel from --kernel\n"
	"                        equalise gamma table      grey-scale transform of the VOI\n"
	"  --add                 edge detectors add the edge to the voxel (edge enhancement), clipped 255\n"
	"  --kernel FILE         conv: 27 integers (planes z-1,z,z+1; rows y-1,y,y+1; x-1,x,x+1) and a\n"
	"                        divisor; applied as a correlation (not flipped)\n"
	"  --gamma G             gamma: new = 255 (old/255)^G, rounded; G 0.01..100\n"
	"  --table FILE          table: 256 integers 0..255, entry v replacing value v\n"
	"  --voi x0:x1,y0:y1,z0:z1  volume of interest, 0-based, half-open (default: all); only\n"
	"                        its voxels change; histograms count only its voxels\n"
	"  --threshold T         histogram and equalise count only values > T, 0..255 (default 0)\n"
	"  --histogram FILE      write the result's VOI histogram (values > T): 256 lines 'V COUNT'\n"
	"  --cluster BxC[,tcp|uart|pair][,pipeline|tree]\n"
	"                        run the chain on a cluster of B boards x C cores (docs/cluster.md);\n"
	"                        the output is the same file as without it\n"
	"  --nodes N             the same as --cluster 1xN,pair,pipeline\n"
	"  --version, --help\n"
	"Definitions of every operation: docs/filters.md.\n";

static const char *const fcli_extra_names[] = { "equalise", "gamma", "table" };

const char *vox_filter_cli_op_name(int op)
{
	if (op >= 0 && op < VOX_FILTER_COUNT)
		return vox_filter_name((enum vox_filter_op)op);
	if (op >= VOX_FCLI_EQUALISE && op < VOX_FCLI_OP_END)
		return fcli_extra_names[op - VOX_FCLI_EQUALISE];
	return NULL;
}

static int fcli_op_parse(const char *name, size_t len)
{
	for (int op = 0; op < VOX_FCLI_OP_END; op++) {
		const char *n = vox_filter_cli_op_name(op);

		if (strlen(n) == len && strncmp(n, name, len) == 0)
			return op;
	}
	if (len == 8 && strncmp(name, "equalize", 8) == 0)
		return VOX_FCLI_EQUALISE;
	return -EINVAL;
}

static int fcli_ops(const char *s, struct vox_filter_cli *cli, struct vox_err *err)
{
	const char *p = s;

	cli->nops = 0;
	for (;;) {
		size_t len = strcspn(p, ",");
		int op = fcli_op_parse(p, len);

		if (op < 0)
			return vox_err_set(err, -EINVAL,
					   "--op '%.*s': unknown operation (mean, median, min, max, laplace, sobel, roberts, conv, equalise, gamma, table)",
					   (int)len, p);
		if (cli->nops == VOX_FCLI_OPS_MAX)
			return vox_err_set(err, -EINVAL, "--op '%s': more than %d operations", s,
					   VOX_FCLI_OPS_MAX);
		cli->ops[cli->nops++] = op;
		if (p[len] == '\0')
			return 0;
		p += len + 1;
	}
}

static bool fcli_has(const struct vox_filter_cli *cli, int op)
{
	for (unsigned i = 0; i < cli->nops; i++)
		if (cli->ops[i] == op)
			return true;
	return false;
}

/* Options that only make sense with some operation, and operations that need an option. */
static int fcli_check(const struct vox_filter_cli *cli, struct vox_err *err)
{
	bool edge = fcli_has(cli, VOX_FILTER_LAPLACE) || fcli_has(cli, VOX_FILTER_SOBEL) ||
		    fcli_has(cli, VOX_FILTER_ROBERTS);

	if (cli->nops == 0)
		return vox_err_set(err, -EINVAL, "no --op given (see --help)");
	if (cli->add && !edge)
		return vox_err_set(err, -EINVAL, "--add needs an edge operation (laplace, sobel or roberts)");
	if (fcli_has(cli, VOX_FILTER_CONV) != (cli->kernel != NULL))
		return vox_err_set(err, -EINVAL, cli->kernel ? "--kernel is only for --op conv"
							      : "--op conv needs --kernel FILE");
	if (fcli_has(cli, VOX_FCLI_GAMMA) != cli->have_gamma)
		return vox_err_set(err, -EINVAL, cli->have_gamma ? "--gamma is only for --op gamma"
								 : "--op gamma needs --gamma G");
	if (fcli_has(cli, VOX_FCLI_TABLE) != (cli->table != NULL))
		return vox_err_set(err, -EINVAL, cli->table ? "--table is only for --op table"
							     : "--op table needs --table FILE");
	return 0;
}

enum {
	OPT_OP = 256, OPT_ADD, OPT_KERNEL, OPT_GAMMA, OPT_TABLE, OPT_VOI, OPT_THRESHOLD,
	OPT_HISTOGRAM,
};

static const struct option fcli_options[] = {
	{ "op", required_argument, NULL, OPT_OP },
	{ "add", no_argument, NULL, OPT_ADD },
	{ "kernel", required_argument, NULL, OPT_KERNEL },
	{ "gamma", required_argument, NULL, OPT_GAMMA },
	{ "table", required_argument, NULL, OPT_TABLE },
	{ "voi", required_argument, NULL, OPT_VOI },
	{ "threshold", required_argument, NULL, OPT_THRESHOLD },
	{ "histogram", required_argument, NULL, OPT_HISTOGRAM },
	VOX_ARG_COMMON_OPTIONS,
	{ NULL, 0, NULL, 0 },
};

/* One option @c of voxfilter's own (with @arg, getopt's optarg). */
static int fcli_option(int c, const char *arg, void *ctx, struct vox_err *err)
{
	struct vox_filter_cli *cli = ctx;
	uint32_t t;
	int ret;

	switch (c) {
	case OPT_OP: return fcli_ops(arg, cli, err);
	case OPT_ADD: cli->add = true; return 0;
	case OPT_KERNEL: cli->kernel = arg; return 0;
	case OPT_GAMMA:
		cli->have_gamma = true;
		return vox_arg_double("gamma", arg, 0.01, 100, &cli->gamma, err);
	case OPT_TABLE: cli->table = arg; return 0;
	case OPT_VOI:
		cli->have_voi = true;
		return vox_arg_voi("voi", arg, &cli->voi, err);
	case OPT_THRESHOLD:
		ret = vox_arg_uint("threshold", arg, 0, 255, &t, err);
		cli->threshold = t;
		return ret;
	case OPT_HISTOGRAM: cli->histogram = arg; return 0;
	default: return -ENOENT;
	}
}

int vox_filter_cli_parse(int argc, char **argv, struct vox_filter_cli *cli,
			 struct vox_err *err)
{
	int ret;

	memset(cli, 0, sizeof(*cli));
	ret = vox_arg_parse(argc, argv, "h", fcli_options, fcli_option, cli, &cli->common, err);
	if (ret || cli->common.help || cli->common.version)
		return ret;
	if (optind + 2 > argc)
		return vox_err_set(err, -EINVAL, "expected INPUT and OUTPUT (see --help)");
	if (optind + 2 < argc)
		return vox_err_set(err, -EINVAL, "unexpected argument '%s'", argv[optind + 2]);
	cli->input = argv[optind];
	cli->output = argv[optind + 1];
	return fcli_check(cli, err);
}

static int fcli_write_histogram(const char *path, const struct vox_histogram *h,
				const struct vox_voi *voi, unsigned threshold,
				struct vox_err *err)
{
	struct vox_outfile f;
	char line[128];
	int ret, n;

	ret = vox_outfile_open(&f, path, err);
	if (ret)
		return ret;
	n = snprintf(line, sizeof(line),
		     "# voxfilter histogram: voi %u:%u,%u:%u,%u:%u, values > %u, %llu voxels\n",
		     voi->x0, voi->x1, voi->y0, voi->y1, voi->z0, voi->z1, threshold,
		     (unsigned long long)vox_histogram_total(h));
	ret = vox_outfile_write(&f, line, (size_t)n, err);
	for (int v = 0; v < 256 && ret == 0; v++) {
		n = snprintf(line, sizeof(line), "%d %llu\n", v, (unsigned long long)h->bin[v]);
		ret = vox_outfile_write(&f, line, (size_t)n, err);
	}
	if (ret) {
		vox_outfile_abort(&f);
		return ret;
	}
	return vox_outfile_commit(&f, err);
}

/* What every step of a chain reads: the VOI, the kernel and the table files. */
struct fcli_inputs {
	struct vox_voi voi;
	struct vox_kernel kernel;
	uint8_t table[256];
};

/* Chain step @op through @x (here or on a cluster: the same calls). */
static int fcli_step(const struct vox_filter_cli *cli, int op, struct vox_exec *x,
		     const struct fcli_inputs *in, struct vox_err *err)
{
	struct vox_histogram h = { { 0 } };
	struct vox_filter_params p;
	uint8_t t[256];
	int ret;

	switch (op) {
	case VOX_FCLI_EQUALISE:
		/* the destination set equals the source set at the start of a step */
		ret = vox_exec_histogram(x, &in->voi, (uint8_t)cli->threshold, h.bin, err);
		if (ret)
			return ret;
		vox_histogram_equalise(&h, (uint8_t)cli->threshold, t);
		return vox_exec_grey(x, &in->voi, t, err);
	case VOX_FCLI_GAMMA:
		ret = vox_histogram_gamma(cli->gamma, t, err);
		return ret ? ret : vox_exec_grey(x, &in->voi, t, err);
	case VOX_FCLI_TABLE:
		return vox_exec_grey(x, &in->voi, in->table, err);
	default:
		p = (struct vox_filter_params){ (enum vox_filter_op)op, false, in->kernel };
		p.add = cli->add && vox_filter_is_edge(p.op);
		return vox_exec_filter(x, &p, &in->voi, err);
	}
}

/*
 * The chain on @v, here or on cluster @cli->common.cluster: each step
 * after the first starts with result.as.orig; the result ends in v->dst.
 */
static int fcli_chain(const struct vox_filter_cli *cli, struct vox_volume *v,
		      const struct fcli_inputs *in, struct vox_err *err)
{
	const char *cluster = cli->common.cluster;
	struct vox_exec *x = cluster ? vox_exec_cluster(cluster, v, 0, err)
				     : vox_exec_local(v, VOX_METHOD_FORWARD, 1, err);
	struct vox_err serr = { 0 };
	int ret = 0, rc;

	if (!x)
		return err && err->code ? err->code : -EIO;
	for (unsigned i = 0; i < cli->nops && ret == 0; i++) {
		if (i > 0)
			ret = vox_exec_result_as_orig(x, err);
		if (ret == 0)
			ret = fcli_step(cli, cli->ops[i], x, in, err);
	}
	if (ret == 0)
		ret = vox_exec_fetch(x, v, err);
	rc = vox_exec_close(x, &serr);
	if (rc && ret == 0)
		ret = vox_err_set(err, rc, "cluster %s: %s", cluster, serr.msg);
	return ret;
}

/* The kernel and table files the chain names. */
static int fcli_load_files(const struct vox_filter_cli *cli, struct fcli_inputs *in,
			   struct vox_err *err)
{
	int ret = 0;

	memset(in, 0, sizeof(*in));
	if (cli->kernel)
		ret = vox_kernel_load(cli->kernel, &in->kernel, err);
	if (ret == 0 && cli->table)
		ret = vox_table_load(cli->table, in->table, err);
	return ret;
}

int vox_filter_cli_run(const struct vox_filter_cli *cli, struct vox_err *err)
{
	struct vox_volume *v = NULL;
	struct fcli_inputs in;
	struct vox_dataset out;
	int ret = fcli_load_files(cli, &in, err);

	if (ret)
		return ret;
	ret = vox_dataset_load(cli->input, &v, err);
	if (ret)
		return ret;
	in.voi = cli->have_voi ? cli->voi : vox_voi_all(v->dx, v->dy, v->dz);
	ret = vox_voi_check(&in.voi, v->dx, v->dy, v->dz, err);
	/* a wrong output is refused before any work */
	if (ret == 0)
		ret = vox_dataset_parse(cli->output, VOX_DATASET_OUT, &out, err);
	if (ret == 0)
		ret = vox_dataset_check(&out, v, err);
	if (ret == 0)
		ret = fcli_chain(cli, v, &in, err);
	if (ret == 0 && cli->histogram) {
		struct vox_histogram h = { { 0 } };

		ret = vox_histogram_count(&h, v->dst, v->dx, v->dy, v->dz, 0, v->dz, &in.voi,
					  (uint8_t)cli->threshold, err);
		if (ret == 0)
			ret = fcli_write_histogram(cli->histogram, &h, &in.voi, cli->threshold, err);
	}
	if (ret == 0)
		ret = vox_dataset_write(&out, v, err);
	vox_volume_free(v);
	return ret;
}
