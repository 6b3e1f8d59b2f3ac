#include "cli.h"

#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "common/args.h"
#include "common/dataset.h"
#include "common/image.h"
#include "common/lut.h"
#include "common/outfile.h"
#include "common/png.h"
#include "common/topology.h"
#include "common/volume.h"
#include "local.h"
#include "session.h"

const char vox_cli_usage[] =
	"usage: voxrender INPUT -o OUT.png [options]\n"
	"  INPUT                 volume: " VOX_DATASET_INPUT_HELP "\n"
	"                        (phantoms: " VOX_DATASET_PHANTOMS_HELP ")\n"
	"  -o, --output OUT      output PNG (or raw bytes with --raw)\n"
	"  --mode M              view|shade|integrate|layer|mip|minip|mean|cue (default view)\n"
	"  --method M            forward|reference|reference-linear (default forward; the\n"
	"                        reference ray caster is exact and slow)\n"
	"  --cue P               cue mode: percent dimmed from front to back, 0..100 (default 100)\n"
	"  --rot X,Y,Z           rotation in degrees about x, y, z; R = Rz*Ry*Rx (default 0,0,0)\n"
	"  --threshold T         skip voxels <= T, 0..255 (default 0)\n"
	"  --zcut Z              skip voxels nearer than depth Z pixels from the front of the ID-cube\n"
	"  --voi x0:x1,y0:y1,z0:z1  volume of interest, 0-based, half-open\n"
	"  --slabs N             render N slabs and composite them (1..DZ, default 1)\n"
	"  --size ID             image edge (default: the volume's ID, which holds it at every angle)\n"
	"  --lut 0-3|FILE        colour table: 0 grey, 1 inverse, 2 colour, 3 16-band; FILE = 768 bytes R,G,B\n"
	"  --raw                 write bare 8-bit pixels and print WxH on stdout\n"
	"  --frames N            turntable series OUT-0000.png ... (default 1)\n"
	"  --step DX,DY,DZ       degrees added per frame (default 0,10,0)\n"
	"  --no-skip             turn off the empty-space skip (same pixels, slower)\n"
	"  --cluster BxC[,tcp|uart|pair][,pipeline|tree]\n"
	"                        render on B boards of C cores: pair in this process, tcp/uart as\n"
	"                        one voxnode process per board on this machine (default tcp, pipeline)\n"
	"  --nodes N             the same as --cluster 1xN,pair,pipeline\n"
	"  --version, --help\n";

enum {
	OPT_MODE = 256, OPT_METHOD, OPT_CUE, OPT_ROT, OPT_THRESHOLD, OPT_ZCUT, OPT_VOI, OPT_SLABS,
	OPT_SIZE, OPT_LUT, OPT_RAW, OPT_FRAMES, OPT_STEP, OPT_NOSKIP, OPT_VERSION, OPT_HELP,
	OPT_CLUSTER = 400, OPT_NODES,
};

static const struct option cli_options[] = {
	{ "output", required_argument, NULL, 'o' },
	{ "mode", required_argument, NULL, OPT_MODE },
	{ "method", required_argument, NULL, OPT_METHOD },
	{ "cue", required_argument, NULL, OPT_CUE },
	{ "rot", required_argument, NULL, OPT_ROT },
	{ "threshold", required_argument, NULL, OPT_THRESHOLD },
	{ "zcut", required_argument, NULL, OPT_ZCUT },
	{ "voi", required_argument, NULL, OPT_VOI },
	{ "slabs", required_argument, NULL, OPT_SLABS },
	{ "size", required_argument, NULL, OPT_SIZE },
	{ "lut", required_argument, NULL, OPT_LUT },
	{ "raw", no_argument, NULL, OPT_RAW },
	{ "frames", required_argument, NULL, OPT_FRAMES },
	{ "step", required_argument, NULL, OPT_STEP },
	{ "no-skip", no_argument, NULL, OPT_NOSKIP },
	{ "cluster", required_argument, NULL, OPT_CLUSTER },
	{ "nodes", required_argument, NULL, OPT_NODES },
	{ "version", no_argument, NULL, OPT_VERSION },
	{ "help", no_argument, NULL, OPT_HELP },
	{ NULL, 0, NULL, 0 },
};

int vox_cli_parse(int argc, char **argv, struct vox_cli *cli, struct vox_err *err)
{
	int c, ret = 0;
	uint32_t u;

	memset(cli, 0, sizeof(*cli));
	cli->mode = VOX_MODE_VIEW;
	cli->method = VOX_METHOD_FORWARD;
	cli->cue = 100;
	cli->slabs = 1;
	cli->frames = 1;
	cli->step[1] = 10;
	cli->skip_empty = true;

	optind = 0; /* GNU: full re-initialisation, so parse can run again */
	opterr = 0;
	while (ret == 0 && (c = getopt_long(argc, argv, "o:h", cli_options, NULL)) != -1) {
		switch (c) {
		case 'o':
			cli->output = optarg;
			break;
		case OPT_MODE:
			ret = vox_mode_parse(optarg);
			if (ret < 0)
				return vox_err_set(err, -EINVAL,
						   "--mode '%s': expected view, shade, integrate, layer, mip, minip, mean or cue",
						   optarg);
			cli->mode = (enum vox_mode)ret;
			ret = 0;
			break;
		case OPT_METHOD:
			ret = vox_method_parse(optarg);
			if (ret < 0)
				return vox_err_set(err, -EINVAL,
						   "--method '%s': expected forward, reference or reference-linear",
						   optarg);
			cli->method = (enum vox_method)ret;
			ret = 0;
			break;
		case OPT_CUE:
			ret = vox_arg_uint("cue", optarg, 0, 100, &cli->cue, err);
			break;
		case OPT_ROT:
			ret = vox_arg_triple("rot", optarg, cli->rot, err);
			break;
		case OPT_THRESHOLD:
			ret = vox_arg_uint("threshold", optarg, 0, 255, &u, err);
			cli->threshold = u;
			break;
		case OPT_ZCUT:
			ret = vox_arg_uint("zcut", optarg, 0, VOX_IMAGE_MAX, &cli->zcut, err);
			break;
		case OPT_VOI:
			ret = vox_arg_voi("voi", optarg, &cli->voi, err);
			cli->have_voi = true;
			break;
		case OPT_SLABS:
			ret = vox_arg_uint("slabs", optarg, 1, VOX_DIM_MAX, &cli->slabs, err);
			break;
		case OPT_SIZE:
			ret = vox_arg_uint("size", optarg, 2, VOX_IMAGE_MAX, &cli->size, err);
			break;
		case OPT_LUT:
			cli->lut = optarg;
			break;
		case OPT_RAW:
			cli->raw = true;
			break;
		case OPT_FRAMES:
			ret = vox_arg_uint("frames", optarg, 1, 100000, &cli->frames, err);
			break;
		case OPT_STEP:
			ret = vox_arg_triple("step", optarg, cli->step, err);
			break;
		case OPT_NOSKIP:
			cli->skip_empty = false;
			break;
		case OPT_CLUSTER:
			cli->cluster = optarg;
			break;
		case OPT_NODES:
			ret = vox_arg_uint("nodes", optarg, 1, VOX_TOPO_NODES_MAX, &u, err);
			if (ret)
				break;
			snprintf(cli->nodes_spec, sizeof(cli->nodes_spec), "1x%u,pair,pipeline", u);
			cli->cluster = cli->nodes_spec;
			break;
		case OPT_VERSION:
			cli->version = true;
			return 0;
		case 'h':
		case OPT_HELP:
			cli->help = true;
			return 0;
		default:
			if (optopt && optopt < 256)
				return vox_err_set(err, -EINVAL, "unknown or incomplete option '-%c' (see --help)",
						   optopt);
			return vox_err_set(err, -EINVAL, "unknown or incomplete option '%s' (see --help)",
					   argv[optind - 1]);
		}
	}
	if (ret)
		return ret;
	if (optind >= argc)
		return vox_err_set(err, -EINVAL, "no INPUT volume given (see --help)");
	if (optind + 1 < argc)
		return vox_err_set(err, -EINVAL, "unexpected argument '%s' (one INPUT only)",
				   argv[optind + 1]);
	cli->input = argv[optind];
	if (!cli->output)
		return vox_err_set(err, -EINVAL, "no output given: use -o OUT.png");
	if (cli->cluster && cli->slabs != 1)
		return vox_err_set(err, -EINVAL,
				   "--slabs and --cluster/--nodes: a cluster renders one slab per node");
	if (cli->cluster && cli->method != VOX_METHOD_FORWARD)
		return vox_err_set(err, -EINVAL,
				   "--method %s and --cluster/--nodes: a cluster renders forward only",
				   vox_method_name(cli->method));
	return 0;
}

int vox_cli_frame_path(const struct vox_cli *cli, uint32_t k, char *buf, size_t len)
{
	const char *out = cli->output, *slash = strrchr(out, '/');
	const char *dot = strrchr(out, '.');
	int n;

	if (cli->frames == 1)
		n = snprintf(buf, len, "%s", out);
	else if (dot && (!slash || dot > slash) && dot != out)
		n = snprintf(buf, len, "%.*s-%04u%s", (int)(dot - out), out, k, dot);
	else
		n = snprintf(buf, len, "%s-%04u", out, k);
	return n < 0 || (size_t)n >= len ? -ENAMETOOLONG : 0;
}

static int cli_lut(const char *name, struct vox_lut *lut, struct vox_err *err)
{
	if (!name) {
		*lut = *vox_lut_builtin(0);
		return 0;
	}
	if (name[0] >= '0' && name[0] <= '3' && name[1] == '\0') {
		*lut = *vox_lut_builtin((unsigned)(name[0] - '0'));
		return 0;
	}
	return vox_lut_load(name, lut, err);
}

static int cli_write_raw(const char *path, const uint8_t *pix, uint32_t w, uint32_t h,
			 struct vox_err *err)
{
	struct vox_outfile f;
	int ret = vox_outfile_open(&f, path, err);

	if (ret)
		return ret;
	ret = vox_outfile_write(&f, pix, (size_t)w * h, err);
	if (ret) {
		vox_outfile_abort(&f);
		return ret;
	}
	return vox_outfile_commit(&f, err);
}

int vox_cli_run(const struct vox_cli *cli, FILE *out, struct vox_err *err)
{
	struct vox_volume *vol = NULL;
	struct vox_session *cluster = NULL;
	struct vox_image *img = NULL;
	struct vox_render_params p;
	struct vox_lut lut;
	uint8_t *pix = NULL;
	char path[4096];
	int ret;

	ret = cli_lut(cli->lut, &lut, err);
	if (ret)
		return ret;
	ret = vox_dataset_load(cli->input, &vol, err);
	if (ret)
		return ret;

	memset(&p, 0, sizeof(p));
	p.mode = cli->mode;
	p.threshold = (uint8_t)cli->threshold;
	p.cue = (uint8_t)cli->cue;
	p.zcut = cli->zcut;
	p.skip_empty = cli->skip_empty;
	p.voi = cli->have_voi ? cli->voi : vox_voi_all(vol->dx, vol->dy, vol->dz);
	ret = vox_voi_check(&p.voi, vol->dx, vol->dy, vol->dz, err);
	if (ret)
		goto out_free_vol;
	if (cli->slabs > vol->dz) {
		ret = vox_err_set(err, -EINVAL, "--slabs %u: the volume has only %u slices",
				  cli->slabs, vol->dz);
		goto out_free_vol;
	}
	if (cli->cluster) {
		cluster = vox_session_start(cli->cluster, vol, 0, err);
		if (!cluster) {
			ret = err && err->code ? err->code : -EIO;
			goto out_free_vol;
		}
	}

	for (uint32_t k = 0; k < cli->frames; k++) {
		const double rot[3] = { cli->rot[0] + k * cli->step[0], cli->rot[1] + k * cli->step[1],
					cli->rot[2] + k * cli->step[2] };

		if (cli->interrupted && *cli->interrupted) {
			ret = vox_err_set(err, -EINTR, "interrupted");
			break;
		}
		ret = vox_view_init(&p.view, vol->dx, vol->dy, vol->dz, rot[0], rot[1], rot[2],
				    cli->size, err);
		if (ret)
			break;
		if (!img) {
			img = vox_image_new(p.view.w, p.view.h, p.mode);
			pix = vox_malloc((size_t)p.view.w * p.view.h);
			if (!img || !pix) {
				ret = vox_err_set(err, -ENOMEM, "out of memory for a %ux%u image",
						  p.view.w, p.view.h);
				break;
			}
		}
		ret = cluster ? vox_ctl_render(vox_session_ctl(cluster), &p, img, err)
			      : vox_local_render_method(&p, cli->method, rot, vol, cli->slabs, img,
							err);
		if (ret)
			break;
		vox_image_final(img, pix);
		ret = vox_cli_frame_path(cli, k, path, sizeof(path));
		if (ret) {
			vox_err_set(err, ret, "%s: output name too long", cli->output);
			break;
		}
		if (cli->raw) {
			ret = cli_write_raw(path, pix, img->w, img->h, err);
			if (!ret && k == 0)
				fprintf(out, "%ux%u\n", img->w, img->h);
		} else {
			ret = vox_png_write_lut(path, pix, img->w, img->h, &lut, err);
		}
		if (ret)
			break;
	}
	vox_free(pix);
	vox_image_free(img);
	if (cluster) {
		struct vox_err serr = { 0 };
		int rc = vox_session_stop(cluster, &serr);
		if (rc && !ret)
			ret = vox_err_set(err, rc, "cluster %s: %s", cli->cluster, serr.msg);
		else if (rc)
			vox_err_warn(err, "cluster %s: %s", cli->cluster, serr.msg);
	}
out_free_vol:
	vox_volume_free(vol);
	return ret;
}
