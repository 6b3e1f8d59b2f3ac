#include "filter_cli.h"

#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/args.h"
#include "common/dataset.h"
#include "common/kernel.h"
#include "common/outfile.h"
#include "common/topology.h"
#include "common/volume.h"
#include "filter_cluster.h"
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
	OPT_HISTOGRAM, OPT_CLUSTER, OPT_NODES, OPT_VERSION, OPT_HELP,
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
	{ "cluster", required_argument, NULL, OPT_CLUSTER },
	{ "nodes", required_argument, NULL, OPT_NODES },
	{ "version", no_argument, NULL, OPT_VERSION },
	{ "help", no_argument, NULL, OPT_HELP },
	{ NULL, 0, NULL, 0 },
};

int vox_filter_cli_parse(int argc, char **argv, struct vox_filter_cli *cli,
			 struct vox_err *err)
{
	int c, ret = 0;
	char *end;

	memset(cli, 0, sizeof(*cli));
	optind = 0; /* GNU: full re-initialisation, so parse can run again */
	opterr = 0;
	while (ret == 0 && (c = getopt_long(argc, argv, "h", fcli_options, NULL)) != -1) {
		switch (c) {
		case OPT_OP:
			ret = fcli_ops(optarg, cli, err);
			break;
		case OPT_ADD:
			cli->add = true;
			break;
		case OPT_KERNEL:
			cli->kernel = optarg;
			break;
		case OPT_GAMMA:
			errno = 0;
			cli->gamma = strtod(optarg, &end);
			if (errno || end == optarg || *end || !isfinite(cli->gamma) ||
			    cli->gamma < 0.01 || cli->gamma > 100)
				return vox_err_set(err, -EINVAL,
						   "--gamma '%s': expected a number 0.01..100", optarg);
			cli->have_gamma = true;
			break;
		case OPT_TABLE:
			cli->table = optarg;
			break;
		case OPT_VOI:
			ret = vox_arg_voi("voi", optarg, &cli->voi, err);
			cli->have_voi = true;
			break;
		case OPT_THRESHOLD:
		{
			uint32_t t;
			ret = vox_arg_uint("threshold", optarg, 0, 255, &t, err);
			cli->threshold = t;
			break;
		}
		case OPT_HISTOGRAM:
			cli->histogram = optarg;
			break;
		case OPT_CLUSTER:
			cli->cluster = optarg;
			break;
		case OPT_NODES:
		{
			uint32_t u;
			ret = vox_arg_uint("nodes", optarg, 1, VOX_TOPO_NODES_MAX, &u, err);
			if (ret)
				break;
			snprintf(cli->nodes_spec, sizeof(cli->nodes_spec), "1x%u,pair,pipeline", u);
			cli->cluster = cli->nodes_spec;
			break;
		}
		case OPT_VERSION:
			cli->version = true;
			return 0;
		case 'h':
		case OPT_HELP:
			cli->help = true;
			return 0;
		default:
			if (optopt && optopt < 256)
				return vox_err_set(err, -EINVAL,
						   "unknown or incomplete option '-%c' (see --help)", optopt);
			return vox_err_set(err, -EINVAL,
					   "unknown or incomplete option '%s' (see --help)",
					   argv[optind - 1]);
		}
	}
	if (ret)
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

/* Run chain step @op on @v. */
static int fcli_step(const struct vox_filter_cli *cli, int op, struct vox_volume *v,
		     const struct vox_voi *voi, const struct vox_kernel *kernel,
		     const uint8_t *table, struct vox_err *err)
{
	struct vox_filter_params p = { (enum vox_filter_op)op, false, kernel };
	struct vox_histogram h = { { 0 } };
	uint8_t t[256];
	int ret;

	switch (op) {
	case VOX_FCLI_EQUALISE:
		ret = vox_histogram_count(&h, v->src, v->dx, v->dy, v->dz, 0, v->dz, voi,
					  (uint8_t)cli->threshold, err);
		if (ret)
			return ret;
		vox_histogram_equalise(&h, (uint8_t)cli->threshold, t);
		return vox_histogram_transform(v, voi, t, err);
	case VOX_FCLI_GAMMA:
		ret = vox_histogram_gamma(cli->gamma, t, err);
		if (ret)
			return ret;
		return vox_histogram_transform(v, voi, t, err);
	case VOX_FCLI_TABLE:
		return vox_histogram_transform(v, voi, table, err);
	default:
		p.add = cli->add && vox_filter_is_edge(p.op);
		return vox_filter_volume(&p, v, voi, err);
	}
}

/* Chain step @op on the cluster @s, as fcli_step does here. */
static int fcli_step_cluster(const struct vox_filter_cli *cli, int op, struct vox_session *s,
			     const struct vox_voi *voi, const struct vox_kernel *kernel,
			     const uint8_t *table, struct vox_err *err)
{
	struct vox_histogram h = { { 0 } };
	uint8_t t[256];
	int ret;

	switch (op) {
	case VOX_FCLI_EQUALISE:
		/* the destination set equals the source set at the start of a step */
		ret = vox_filter_cluster_histogram(s, voi, (uint8_t)cli->threshold, &h, err);
		if (ret)
			return ret;
		vox_histogram_equalise(&h, (uint8_t)cli->threshold, t);
		return vox_filter_cluster_grey(s, voi, t, err);
	case VOX_FCLI_GAMMA:
		ret = vox_histogram_gamma(cli->gamma, t, err);
		if (ret)
			return ret;
		return vox_filter_cluster_grey(s, voi, t, err);
	case VOX_FCLI_TABLE:
		return vox_filter_cluster_grey(s, voi, table, err);
	default:
		return vox_filter_cluster_filter(s, (unsigned)op,
						 cli->add && vox_filter_is_edge((enum vox_filter_op)op),
						 kernel, voi, err);
	}
}

/* The chain on cluster @cli->cluster: load @v, run, fetch the result into v->dst. */
static int fcli_run_cluster(const struct vox_filter_cli *cli, struct vox_volume *v,
			    const struct vox_voi *voi, const struct vox_kernel *kernel,
			    const uint8_t *table, struct vox_err *err)
{
	struct vox_session *s = vox_filter_cluster_start(cli->cluster, v, err);
	struct vox_err serr = { 0 };
	int ret = 0, rc;

	if (!s)
		return err && err->code ? err->code : -EIO;
	for (unsigned i = 0; i < cli->nops && ret == 0; i++) {
		if (i > 0)
			ret = vox_filter_cluster_result_as_orig(s, err);
		if (ret == 0)
			ret = fcli_step_cluster(cli, cli->ops[i], s, voi, kernel, table, err);
	}
	if (ret == 0)
		ret = vox_filter_cluster_fetch(s, v, err);
	rc = vox_filter_cluster_stop(s, &serr);
	if (rc && ret == 0)
		ret = vox_err_set(err, rc, "cluster %s: %s", cli->cluster, serr.msg);
	return ret;
}

int vox_filter_cli_run(const struct vox_filter_cli *cli, struct vox_err *err)
{
	struct vox_volume *v = NULL;
	struct vox_dataset out;
	struct vox_kernel kernel;
	struct vox_voi voi;
	uint8_t table[256];
	int ret;

	if (cli->kernel) {
		ret = vox_kernel_load(cli->kernel, &kernel, err);
		if (ret)
			return ret;
	}
	if (cli->table) {
		ret = vox_table_load(cli->table, table, err);
		if (ret)
			return ret;
	}
	ret = vox_dataset_load(cli->input, &v, err);
	if (ret)
		return ret;
	voi = cli->have_voi ? cli->voi : vox_voi_all(v->dx, v->dy, v->dz);
	ret = vox_voi_check(&voi, v->dx, v->dy, v->dz, err);
	if (ret)
		goto out_free_vol;
	ret = vox_dataset_parse(cli->output, VOX_DATASET_OUT, &out, err);
	if (ret == 0)
		ret = vox_dataset_check(&out, v, err);
	if (ret)
		goto out_free_vol;
	if (cli->cluster)
		ret = fcli_run_cluster(cli, v, &voi, cli->kernel ? &kernel : NULL, table, err);
	for (unsigned i = 0; i < cli->nops && ret == 0 && !cli->cluster; i++) {
		if (i > 0)
			vox_volume_result_as_orig(v);
		ret = fcli_step(cli, cli->ops[i], v, &voi, &kernel, table, err);
	}
	if (ret)
		goto out_free_vol;
	if (cli->histogram) {
		struct vox_histogram h = { { 0 } };

		ret = vox_histogram_count(&h, v->dst, v->dx, v->dy, v->dz, 0, v->dz, &voi,
					  (uint8_t)cli->threshold, err);
		if (ret == 0)
			ret = fcli_write_histogram(cli->histogram, &h, &voi, cli->threshold, err);
		if (ret)
			goto out_free_vol;
	}
	ret = vox_dataset_write(&out, v, err);
out_free_vol:
	vox_volume_free(v);
	return ret;
}
