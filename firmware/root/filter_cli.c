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
	"  --spacing X,Y,Z       voxel size, overriding the file's (anisotropic: resampled to cubic)\n"
	"  --window LO:HI        values LO..HI to voxels 0..255 (default: 0.5/99.5 percentiles)\n"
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
	"  --cluster BxC[,tcp|uart|pair][,pipeline|tree][,mesh]\n"
	"                        run the chain on a cluster of B boards x C cores (docs/cluster.md);\n"
	"                        the output is the same file as without it\n"
	"  --cluster-file FILE   on the running boards a cluster file names (voxnode --serve)\n"
	"  --nodes N             the same as --cluster 1xN,pair,pipeline\n"
	"  --version, --help\n"
	"Definitions of every operation: docs/filters.md.\n";

static int fcli_ops(const char *s, struct vox_filter_cli *cli, struct vox_err *err)
{
	struct vox_exec_chain c;
	int ret = vox_exec_parse_ops("--op", s, &c, err);

	if (ret == 0) {
		memcpy(cli->ops, c.ops, sizeof(cli->ops));
		cli->nops = c.nops;
	}
	return ret;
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
	if (fcli_has(cli, VOX_EXEC_GAMMA) != cli->have_gamma)
		return vox_err_set(err, -EINVAL, cli->have_gamma ? "--gamma is only for --op gamma"
								 : "--op gamma needs --gamma G");
	if (fcli_has(cli, VOX_EXEC_TABLE) != (cli->table != NULL))
		return vox_err_set(err, -EINVAL, cli->table ? "--table is only for --op table"
							     : "--op table needs --table FILE");
	return 0;
}

enum {
	OPT_OP = 256, OPT_ADD, OPT_KERNEL, OPT_GAMMA, OPT_TABLE, OPT_VOI, OPT_THRESHOLD,
	OPT_HISTOGRAM, OPT_SPACING, OPT_WINDOW,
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
	{ "spacing", required_argument, NULL, OPT_SPACING },
	{ "window", required_argument, NULL, OPT_WINDOW },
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
	case OPT_SPACING: return vox_dataset_parse_spacing("spacing", arg, &cli->load, err);
	case OPT_WINDOW:
		cli->load.have_window = true;
		return vox_window_parse("window", arg, &cli->load.window, err);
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

/* Run the chain where --cluster/--nodes says (or here), and bring the result home. */
static int fcli_chain(const struct vox_filter_cli *cli, struct vox_volume *v,
		      const struct vox_exec_chain *c, struct vox_err *err)
{
	const char *cluster = cli->common.cluster;
	struct vox_err serr = { 0 };
	struct vox_exec *x = cluster ? vox_exec_cluster(cluster, v, 0, NULL, &serr)
				     : vox_exec_local(v, VOX_METHOD_FORWARD, 1, err);
	int ret, rc;

	/* its warning (an insecure cluster file) is said now, at every start */
	if (serr.warn[0] && cli->note)
		fprintf(cli->note, "voxfilter: warning: %s\n", serr.warn);
	else if (serr.warn[0])
		vox_err_warn(err, "%s", serr.warn);
	if (!x && cluster)
		return vox_err_set(err, serr.code ? serr.code : -EIO, "%s", serr.msg);
	if (!x)
		return err && err->code ? err->code : -EIO;
	serr = (struct vox_err){ 0 };
	ret = vox_exec_run_chain(x, c, err);
	/* a signal: the chain's operation has finished; quit the cluster in order, write nothing */
	if (ret == 0 && cli->interrupted && *cli->interrupted)
		ret = vox_err_set(err, -EINTR, "interrupted");
	if (ret == 0)
		ret = vox_exec_fetch(x, v, NULL, err);
	rc = vox_exec_close(x, &serr);
	if (rc && ret == 0)
		ret = vox_err_set(err, rc, "cluster %s: %s", cluster, serr.msg);
	return ret;
}

/* The chain of @cli, with its kernel and table files read. */
static int fcli_load_chain(const struct vox_filter_cli *cli, struct vox_exec_chain *c,
			   struct vox_err *err)
{
	int ret = 0;

	memset(c, 0, sizeof(*c));
	memcpy(c->ops, cli->ops, sizeof(c->ops));
	c->nops = cli->nops;
	c->add = cli->add;
	c->gamma = cli->gamma;
	c->threshold = (uint8_t)cli->threshold;
	if (cli->kernel)
		ret = vox_kernel_load(cli->kernel, &c->kernel, err);
	if (ret == 0 && cli->table)
		ret = vox_table_load(cli->table, c->table, err);
	return ret;
}

/* Load the input as --spacing/--window say; what was done goes to cli->note. */
static int fcli_load(const struct vox_filter_cli *cli, struct vox_volume **v, struct vox_err *err)
{
	struct vox_dataset_info info;
	char line[512];
	int ret = vox_dataset_load_opts(cli->input, &cli->load, v, &info, err);

	if (ret == 0 && cli->note && (info.windowed || info.resampled || info.orient[0]))
		fprintf(cli->note, "%s\n", vox_dataset_describe(cli->input, &info, *v, line,
								 sizeof(line)));
	return ret;
}

/* The output and the histogram file may not be the input (refused before any work). */
static int fcli_not_input(const struct vox_filter_cli *cli, struct vox_err *err)
{
	struct vox_dataset in, out;
	int ret = vox_dataset_parse(cli->input, VOX_DATASET_IN, &in, err);

	if (ret == 0)
		ret = vox_dataset_parse(cli->output, VOX_DATASET_OUT, &out, err);
	if (ret || in.kind == VOX_DATASET_PHANTOM)
		return ret;
	ret = vox_outfile_check_not_input(out.path, in.path, err);
	if (ret == 0)
		ret = vox_outfile_check_not_input(cli->histogram, in.path, err);
	return ret;
}

int vox_filter_cli_run(const struct vox_filter_cli *cli, struct vox_err *err)
{
	struct vox_volume *v = NULL;
	struct vox_exec_chain c;
	struct vox_dataset out;
	int ret = fcli_not_input(cli, err);

	if (ret == 0)
		ret = fcli_load_chain(cli, &c, err);
	if (ret)
		return ret;
	/* a name no writer takes is refused before the input is read */
	ret = vox_dataset_parse(cli->output, VOX_DATASET_OUT, &out, err);
	if (ret == 0)
		ret = fcli_load(cli, &v, err);
	if (ret)
		return ret;
	c.voi = cli->have_voi ? cli->voi : vox_voi_all(v->dx, v->dy, v->dz);
	ret = vox_voi_check(&c.voi, v->dx, v->dy, v->dz, err);
	/* a wrong output is refused before any work */
	if (ret == 0)
		ret = vox_dataset_check(&out, v, err);
	if (ret == 0)
		ret = fcli_chain(cli, v, &c, err);
	if (ret == 0 && cli->histogram) {
		struct vox_histogram h = { { 0 } };

		ret = vox_histogram_count(&h, v->dst, v->dx, v->dy, v->dz, 0, v->dz, &c.voi,
					  c.threshold, err);
		if (ret == 0)
			ret = vox_histogram_save(cli->histogram, &h, &c.voi, cli->threshold, err);
	}
	if (ret == 0 && cli->interrupted && *cli->interrupted)
		ret = vox_err_set(err, -EINTR, "interrupted");
	if (ret == 0)
		ret = vox_dataset_write(&out, v, err);
	vox_volume_free(v);
	return ret;
}
