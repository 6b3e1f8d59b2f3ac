/* render_cli.c - voxrender's command line and its frame loop (render_cli.h). */
#include "render_cli.h"

#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "common/alloc.h"
#include "common/args.h"
#include "common/cluster.h"
#include "common/dataset.h"
#include "common/image.h"
#include "common/lut.h"
#include "common/measure.h"
#include "common/region.h"
#include "common/outfile.h"
#include "common/png.h"
#include "common/sink.h"
#include "common/gif.h"
#include "common/tiff.h"
#include "common/volume.h"
#include "chooser.h"
#include "display.h"
#include "executor.h"
#include "node/raycast.h"

const char vox_render_cli_usage[] =
	"usage: voxrender INPUT -o OUT.png [options]\n"
	"  INPUT                 volume: " VOX_DATASET_INPUT_HELP "\n"
	"                        (phantoms: " VOX_DATASET_PHANTOMS_HELP ")\n"
	"  -o, --output OUT      output PNG, OUT.png, or OUT.tif / OUT.gif (with --frames: every\n"
	"                        frame a page of one TIFF, a frame of one looping GIF);\n"
	"                        bare pixels with --raw (- is stdout)\n"
	"  --spacing X,Y,Z       voxel size, overriding the file's (anisotropic: resampled to cubic)\n"
	"  --window LO:HI        values LO..HI to voxels 0..255 (default: 0.5/99.5 percentiles)\n"
	"  --mode M              view|shade|integrate|layer|mip|minip|mean|cue|lit|alpha (default\n"
	"                        view; lit: the first surface shaded by its gradient; alpha: front-\n"
	"                        to-back compositing through --tf, docs/geometry.md)\n"
	"  --tf FILE|ramp:LO:HI[:OPACITY][:RRGGBB]\n"
	"                        alpha mode's transfer function (implies --mode alpha): opacity 0 to\n"
	"                        LO rising to OPACITY (0..1, default 1) at HI, grey or tinted RRGGBB;\n"
	"                        FILE: lines VALUE GREY ALPHA or VALUE R G B ALPHA (0..255,\n"
	"                        interpolated; default ramp:0:255); forward or raycast, not on a\n"
	"                        cluster; a colour function writes an RGB PNG\n"
	"  --method M            forward|forward-half|splat|raycast|raycast-linear|shear-warp|\n"
	"                        reference|reference-linear (default forward; forward-half every\n"
	"                        other voxel into 2x2 pixels, splat is hole-free, raycast the fast\n"
	"                        ray caster, reference the exact slow one; docs/accuracy.md)\n"
	"  --rate N              raycast methods: samples per voxel of depth, 1..64 (default 2)\n"
	"  --method auto         the fastest method whose measured PSNR at the nearest measured\n"
	"                        size and angles is >= --min-psnr DB (default 36), from --chart CSV\n"
	"                        (default docs/figures/speed-vs-accuracy.csv, written by make chart)\n"
	"  --eye D               perspective: the eye D voxels in front of the volume centre (more\n"
	"                        than half the ID-cube); ray casters and reference, not on a cluster\n"
	"  --stereo SEP          with --eye: left and right eyes SEP voxels apart; OUT.png holds\n"
	"                        them side by side, OUT-anaglyph.png a red-cyan anaglyph (one frame)\n"
	"  --light X,Y,Z         lit mode: direction towards the light in object space, turning\n"
	"                        with the object (default: a headlight, fixed to the viewer)\n"
	"  --seed X,Y,Z          grow a region from voxel X,Y,Z (0-based) over --range, render only\n"
	"                        it and print its measurements (voxels, volume, area, box, centroid)\n"
	"  --range LO:HI         the region's values, inclusive (default 1:255)\n"
	"  --connect 6|26        the region's connectivity: faces, or faces, edges and corners (default 6)\n"
	"  --distance X,Y,Z:X,Y,Z  print the distance between two voxel positions (with the spacing)\n"
	"  --cue P               cue mode: percent dimmed from front to back, 0..100 (default 100)\n"
	"  --rot X,Y,Z           rotation in degrees about x, y, z; R = Rz*Ry*Rx (default 0,0,0)\n"
	"  --threshold T         skip voxels <= T, 0..255 (default 0)\n"
	"  --upper U             transparency bounds T < value <= U: voxels above U are transparent\n"
	"                        (made 0 before rendering; default 255)\n"
	"  --zcut Z              skip voxels nearer than depth Z pixels from the front of the ID-cube\n"
	"  --voi x0:x1,y0:y1,z0:z1  volume of interest, 0-based, half-open\n"
	"  --slabs N             render N slabs and composite them (1..DZ, default 1)\n"
	"  --size ID             image edge (default: the volume's ID, which holds it at every angle)\n"
	"  --lut 0-3|FILE        colour table: 0 grey, 1 inverse, 2 colour, 3 16-band; FILE = 768 bytes R,G,B\n"
	"  --raw                 write bare 8-bit pixels and print WxH on stdout\n"
	"  --frames N            turntable series OUT-0000.png ... (default 1)\n"
	"  --step DX,DY,DZ       degrees added per frame (default 0,10,0)\n"
	"  --no-skip             turn off the empty-space skip (same pixels, slower)\n"
	"  --display SPEC        show every frame on a display too (then -o is optional; default:\n"
	"                        the --cluster-file's display statement, if it has one):\n"
	"                        tcp:HOST:PORT | uart:DEV[,BAUD][,rtscts] | png:FILE[,WxH] | fbdev:PATH\n"
	"  --cluster BxC[,tcp|uart|pair][,pipeline|tree][,mesh]\n"
	"                        render on B boards of C cores: pair in this process, tcp/uart as\n"
	"                        one voxnode process per board on this machine (default tcp, pipeline)\n"
	"  --cluster-file FILE   on the running boards a cluster file names (voxnode --serve)\n"
	"  --nodes N             the same as --cluster 1xN,pair,pipeline\n"
	"  --strict              a frame left incomplete by a lost node fails the run (exit 1);\n"
	"                        without it the series goes on over the boards left (said on\n"
	"                        stderr, exit 0)\n"
	"  --version, --help\n";

enum {
	OPT_MODE = 256, OPT_METHOD, OPT_CUE, OPT_ROT, OPT_THRESHOLD, OPT_ZCUT, OPT_VOI, OPT_SLABS,
	OPT_SIZE, OPT_LUT, OPT_RAW, OPT_FRAMES, OPT_STEP, OPT_NOSKIP, OPT_SPACING, OPT_WINDOW,
	OPT_DISPLAY, OPT_RATE, OPT_MIN_PSNR, OPT_CHART, OPT_STRICT, OPT_LIGHT, OPT_SEED, OPT_RANGE,
	OPT_CONNECT, OPT_DISTANCE, OPT_UPPER, OPT_EYE, OPT_STEREO,
	OPT_TF,   /* issue 18 item 2 */
};

static const struct option rcli_options[] = {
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
	{ "spacing", required_argument, NULL, OPT_SPACING },
	{ "window", required_argument, NULL, OPT_WINDOW },
	{ "display", required_argument, NULL, OPT_DISPLAY },
	{ "rate", required_argument, NULL, OPT_RATE },
	{ "min-psnr", required_argument, NULL, OPT_MIN_PSNR },
	{ "chart", required_argument, NULL, OPT_CHART },
	{ "strict", no_argument, NULL, OPT_STRICT },
	{ "light", required_argument, NULL, OPT_LIGHT },
	{ "seed", required_argument, NULL, OPT_SEED },
	{ "range", required_argument, NULL, OPT_RANGE },
	{ "connect", required_argument, NULL, OPT_CONNECT },
	{ "distance", required_argument, NULL, OPT_DISTANCE },
	{ "upper", required_argument, NULL, OPT_UPPER },
	{ "eye", required_argument, NULL, OPT_EYE },
	{ "stereo", required_argument, NULL, OPT_STEREO },
	{ "tf", required_argument, NULL, OPT_TF },
	VOX_ARG_COMMON_OPTIONS,
	{ NULL, 0, NULL, 0 },
};

void vox_render_cli_defaults(struct vox_render_cli *cli)
{
	memset(cli, 0, sizeof(*cli));
	cli->mode = VOX_MODE_VIEW;
	cli->method = VOX_METHOD_FORWARD;
	cli->min_psnr = 36;
	cli->chart = "docs/figures/speed-vs-accuracy.csv";
	cli->cue = 100;
	cli->slabs = 1;
	cli->frames = 1;
	cli->step[1] = 10;
	cli->skip_empty = true;
	cli->range[0] = 1;
	cli->range[1] = 255;
	cli->connect = 6;
	cli->upper = 255;
}

/* --seed X,Y,Z: three whole voxel coordinates. */
static int rcli_seed(const char *arg, uint32_t seed[3], struct vox_err *err)
{
	double v[3];
	int ret = vox_arg_triple("seed", arg, v, err);

	for (int a = 0; a < 3 && ret == 0; a++) {
		if (v[a] < 0 || v[a] >= VOX_DIM_MAX || v[a] != (double)(uint32_t)v[a])
			return vox_err_set(err, -EINVAL, "--seed '%s': expected whole voxel coordinates",
					   arg);
		seed[a] = (uint32_t)v[a];
	}
	return ret;
}

/* --distance X,Y,Z:X,Y,Z */
static int rcli_distance(const char *arg, double p[2][3], struct vox_err *err)
{
	const char *colon = strchr(arg, ':');
	char a[128];

	if (!colon || (size_t)(colon - arg) >= sizeof(a))
		return vox_err_set(err, -EINVAL, "--distance '%s': expected X,Y,Z:X,Y,Z", arg);
	memcpy(a, arg, (size_t)(colon - arg));
	a[colon - arg] = '\0';
	if (vox_arg_triple("distance", a, p[0], err) ||
	    vox_arg_triple("distance", colon + 1, p[1], err))
		return -EINVAL;
	return 0;
}

int vox_render_cli_light(const char *opt, const char *arg, int16_t light[3], struct vox_err *err)
{
	double l[3], n;
	int ret = vox_arg_triple(opt, arg, l, err);

	if (ret)
		return ret;
	n = sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
	if (!(n > 0) || !isfinite(n))
		return vox_err_set(err, -EINVAL, "--%s '%s': not a direction (all zero)", opt, arg);
	for (int k = 0; k < 3; k++)
		light[k] = (int16_t)lround(l[k] / n * VOX_LIGHT_ONE);
	return 0;
}

/* --@opt's @arg as a value of @parse's names into *@v, or -EINVAL: "expected @names". */
static int rcli_name(const char *opt, const char *arg, int (*parse)(const char *name),
		     const char *names, int *v, struct vox_err *err)
{
	*v = parse(arg);
	if (*v < 0)
		return vox_err_set(err, -EINVAL, "--%s '%s': expected %s", opt, arg, names);
	return 0;
}

/* One option @c of voxrender's own (with @arg, getopt's optarg). */
static int rcli_option(int c, const char *arg, void *ctx, struct vox_err *err)
{
	struct vox_render_cli *cli = ctx;
	uint32_t u;
	int ret, v;

	switch (c) {
	case 'o': cli->output = arg; return 0;
	case OPT_MODE:
		ret = rcli_name("mode", arg, vox_mode_parse,
				"view, shade, integrate, layer, mip, minip, mean, cue, lit or alpha", &v,
				err);
		cli->mode = ret ? cli->mode : (enum vox_mode)v;
		cli->mode_set = true;
		return ret;
	case OPT_TF:
		cli->tf_spec = arg;
		return vox_tf_parse(arg, &cli->tf, err);
	case OPT_METHOD:
		cli->method_auto = strcmp(arg, "auto") == 0;
		if (cli->method_auto)
			return 0;
		ret = rcli_name("method", arg, vox_method_parse,
				"auto, forward, forward-half, splat, raycast, raycast-linear, shear-warp, "
				"reference or reference-linear",
				&v, err);
		cli->method = ret ? cli->method : (enum vox_method)v;
		return ret;
	case OPT_CUE: return vox_arg_uint("cue", arg, 0, 100, &cli->cue, err);
	case OPT_ROT: return vox_arg_triple("rot", arg, cli->rot, err);
	case OPT_THRESHOLD:
		ret = vox_arg_uint("threshold", arg, 0, 255, &u, err);
		cli->threshold = u;
		return ret;
	case OPT_ZCUT: return vox_arg_uint("zcut", arg, 0, VOX_IMAGE_MAX, &cli->zcut, err);
	case OPT_VOI:
		cli->have_voi = true;
		return vox_arg_voi("voi", arg, &cli->voi, err);
	case OPT_SLABS: return vox_arg_uint("slabs", arg, 1, VOX_DIM_MAX, &cli->slabs, err);
	case OPT_SIZE: return vox_arg_uint("size", arg, 2, VOX_IMAGE_MAX, &cli->size, err);
	case OPT_LUT: cli->lut = arg; return 0;
	case OPT_RAW: cli->raw = true; return 0;
	case OPT_FRAMES: return vox_arg_uint("frames", arg, 1, 100000, &cli->frames, err);
	case OPT_STEP: return vox_arg_triple("step", arg, cli->step, err);
	case OPT_NOSKIP: cli->skip_empty = false; return 0;
	case OPT_SPACING: return vox_dataset_parse_spacing("spacing", arg, &cli->load, err);
	case OPT_WINDOW:
		cli->load.have_window = true;
		return vox_window_parse("window", arg, &cli->load.window, err);
	case OPT_DISPLAY: cli->display = arg; return 0;
	case OPT_MIN_PSNR: return vox_arg_double("min-psnr", arg, 0, 99, &cli->min_psnr, err);
	case OPT_CHART: cli->chart = arg; return 0;
	case OPT_RATE: return vox_arg_uint("rate", arg, 1, VOX_RAYCAST_RATE_MAX, &cli->rate, err);
	case OPT_STRICT: cli->strict = true; return 0;
	case OPT_LIGHT: return vox_render_cli_light("light", arg, cli->light, err);
	case OPT_SEED:
		cli->have_seed = true;
		return rcli_seed(arg, cli->seed, err);
	case OPT_RANGE: return vox_region_parse_range("range", arg, &cli->range[0], &cli->range[1], err);
	case OPT_CONNECT:
		ret = vox_arg_uint("connect", arg, 6, 26, &cli->connect, err);
		if (ret == 0 && cli->connect != 6 && cli->connect != 26)
			ret = vox_err_set(err, -EINVAL, "--connect '%s': expected 6 or 26", arg);
		return ret;
	case OPT_UPPER: return vox_arg_uint("upper", arg, 0, 255, &cli->upper, err);
	case OPT_EYE: return vox_arg_uint("eye", arg, 1, VOX_EYE_MAX, &cli->eye, err);
	case OPT_STEREO: return vox_arg_double("stereo", arg, 0.0625, 1000, &cli->stereo, err);
	case OPT_DISTANCE:
		cli->have_distance = true;
		return rcli_distance(arg, cli->points, err);
	default: return -ENOENT;
	}
}

/* What the options say together, once they are all read. */
static bool rcli_ends(const char *o, const char *suffix);

static int rcli_check(int argc, char **argv, struct vox_render_cli *cli, struct vox_err *err)
{
	if (optind >= argc)
		return vox_err_set(err, -EINVAL, "no INPUT volume given (see --help)");
	if (optind + 1 < argc)
		return vox_err_set(err, -EINVAL, "unexpected argument '%s' (one INPUT only)",
				   argv[optind + 1]);
	cli->input = argv[optind];
	if (!cli->output && !cli->display)
		return vox_err_set(err, -EINVAL, "no output given: use -o OUT.png (or --display SPEC)");
	if (!cli->output && cli->raw)
		return vox_err_set(err, -EINVAL, "--raw needs -o OUT");
	if (cli->common.cluster && cli->slabs != 1)
		return vox_err_set(err, -EINVAL,
				   "--slabs and --cluster/--nodes: a cluster renders one slab per node");
	if (cli->eye && !cli->method_auto && cli->method != VOX_METHOD_RAYCAST &&
	    cli->method != VOX_METHOD_RAYCAST_LINEAR && cli->method != VOX_METHOD_REFERENCE &&
	    cli->method != VOX_METHOD_REFERENCE_LINEAR)
		return vox_err_set(err, -EINVAL, "--eye with --method %s: perspective needs a ray "
				   "caster or the reference (--method raycast)", vox_method_name(cli->method));
	if (cli->stereo && (!cli->eye || cli->frames != 1 || !cli->output || cli->raw ||
			    !rcli_ends(cli->output, ".png")))
		return vox_err_set(err, -EINVAL, "--stereo needs --eye (perspective), one frame and "
				   "-o OUT.png");
	if (cli->upper < 255 && cli->upper <= cli->threshold)
		return vox_err_set(err, -EINVAL, "--upper %u: nothing is drawn unless it is above "
				   "--threshold %u", cli->upper, cli->threshold);
	if (cli->tf_spec && !cli->mode_set)
		cli->mode = VOX_MODE_ALPHA;
	if (cli->tf_spec && cli->mode != VOX_MODE_ALPHA)
		return vox_err_set(err, -EINVAL, "--tf with --mode %s: a transfer function is the "
				   "alpha mode's", vox_mode_name(cli->mode));
	if (cli->mode == VOX_MODE_ALPHA && cli->common.cluster)
		return vox_err_set(err, -EINVAL, "--mode alpha and --cluster/--nodes: alpha renders "
				   "here only (its transfer function and float partial images do not "
				   "travel yet); use --slabs N for slab compositing");
	if (cli->mode == VOX_MODE_ALPHA && !cli->method_auto && cli->method != VOX_METHOD_FORWARD &&
	    cli->method != VOX_METHOD_RAYCAST && cli->method != VOX_METHOD_RAYCAST_LINEAR)
		return vox_err_set(err, -EINVAL, "--mode alpha --method %s: alpha renders with "
				   "forward, raycast or raycast-linear", vox_method_name(cli->method));
	if (cli->mode == VOX_MODE_ALPHA && cli->method_auto)
		return vox_err_set(err, -EINVAL, "--mode alpha --method auto: the chart measures no "
				   "alpha mode; name forward, raycast or raycast-linear");
	if (cli->common.cluster && cli->mode == VOX_MODE_LIT && cli->method != VOX_METHOD_FORWARD)
		return vox_err_set(err, -EINVAL,
				   "--mode lit --method %s and --cluster/--nodes: on a cluster lit renders "
				   "forward only (the ray casters' shading reads past the one-slice halo)",
				   cli->method_auto ? "auto" : vox_method_name(cli->method));
	return 0;
}

int vox_render_cli_parse(int argc, char **argv, struct vox_render_cli *cli,
			 struct vox_err *err)
{
	int ret;

	vox_render_cli_defaults(cli);
	ret = vox_arg_parse(argc, argv, "o:h", rcli_options, rcli_option, cli, &cli->common, err);
	if (ret || cli->common.help || cli->common.version)
		return ret;
	return rcli_check(argc, argv, cli, err);
}

int vox_render_cli_frame_path(const struct vox_render_cli *cli, uint32_t k, char *buf,
			      size_t len)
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

static int rcli_lut(const char *name, struct vox_lut *lut, struct vox_err *err)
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

static int rcli_write_raw(const char *path, const uint8_t *pix, uint32_t w, uint32_t h,
			  struct vox_err *err)
{
	struct vox_sink f;
	int ret = vox_sink_open(&f, path, err);

	if (ret)
		return ret;
	ret = vox_sink_write(&f, pix, (size_t)w * h, err);
	if (ret) {
		vox_sink_abort(&f);
		return ret;
	}
	return vox_sink_commit(&f, err);
}

static bool rcli_ends(const char *o, const char *suffix)
{
	size_t n = strlen(o), k = strlen(suffix);

	return n > k && strcasecmp(o + n - k, suffix) == 0;
}

/* OUT.tif or OUT.tiff: every frame a page of one TIFF. */
static bool rcli_is_tiff(const char *o)
{
	return rcli_ends(o, ".tif") || rcli_ends(o, ".tiff");
}

/*
 * The output format follows the name: PNG for OUT.png, one multi-page TIFF
 * for OUT.tif; --raw writes bare
 * pixels under any name ("-": standard output, one frame).  Anything else is
 * refused before the work, never written in another format.
 */
static int rcli_check_output(const struct vox_render_cli *cli, struct vox_err *err)
{
	const char *o = cli->output;

	if (!o)
		return 0;       /* --display only */
	if (cli->raw)
		return vox_sink_is_stdout(o) && cli->frames > 1
		       ? vox_err_set(err, -EINVAL, "-o -: one frame only on standard output") : 0;
	if (vox_sink_is_stdout(o))
		return vox_err_set(err, -EINVAL, "-o -: standard output takes --raw pixels; "
				   "PNG images go to OUT.png");
	if (rcli_ends(o, ".png") || rcli_is_tiff(o) || rcli_ends(o, ".gif"))
		return 0;
	return vox_err_set(err, -EINVAL, "%s: cannot write an image under this name: voxrender "
			   "writes PNG (OUT.png), TIFF or GIF (OUT.tif, OUT.gif: all frames in one "
			   "file), or bare pixels with --raw", o);
}

/* Load the input as --spacing/--window say; what was done goes to cli->note. */
static int rcli_load(const struct vox_render_cli *cli, struct vox_volume **vol,
		     struct vox_err *err)
{
	struct vox_dataset_info info;
	char line[512];
	int ret = vox_dataset_load_opts(cli->input, &cli->load, vol, &info, err);

	if (ret == 0 && cli->note && (info.windowed || info.resampled || info.orient[0]))
		fprintf(cli->note, "%s\n", vox_dataset_describe(cli->input, &info, *vol, line,
								 sizeof(line)));
	return ret;
}

/* A job underway: the volume, where it renders, and the frame buffers. */
struct rcli_job {
	const struct vox_render_cli *cli;
	struct vox_volume *vol;
	struct vox_exec *exec;
	struct vox_render_params p;
	struct vox_lut lut;
	struct vox_image *img;
	uint8_t *pix;
	struct vox_tiff_pages *pages;  /* OUT.tif: the frames so far */
	struct vox_gif *gif;           /* OUT.gif: the frames so far */
	struct vox_disp *disp;   /* --display, or NULL */
	enum vox_method method;  /* --method, or what --method auto chose */
	uint32_t rate;
	uint32_t incomplete;     /* frames a lost node left incomplete */
	uint8_t *rgb;            /* alpha with a colour transfer function to OUT.png: RGB pixels */
};

/* OUT.tif / OUT.gif: the one file every frame goes to, opened before the first. */
static int rcli_stack_open(struct rcli_job *j, struct vox_err *err)
{
	const char *o = j->cli->output;

	if (!o || j->cli->raw)
		return 0;
	if (rcli_is_tiff(o) && !(j->pages = vox_tiff_pages_new()))
		return vox_err_set(err, -ENOMEM, "%s: out of memory", o);
	if (rcli_ends(o, ".gif") && !(j->gif = vox_gif_new(&j->lut, VOX_RENDER_GIF_DELAY)))
		return vox_err_set(err, -ENOMEM, "%s: out of memory", o);
	return 0;
}

/* After the last frame: write the file (@ret 0), or drop it. */
static int rcli_stack_close(struct rcli_job *j, int ret, struct vox_err *err)
{
	if (ret == 0 && j->pages)
		ret = vox_tiff_pages_save(j->pages, j->cli->output, err);
	else if (ret == 0 && j->gif)
		ret = vox_gif_save(j->gif, j->cli->output, err);
	else {
		vox_tiff_pages_free(j->pages);
		vox_gif_free(j->gif);
	}
	j->pages = NULL;
	j->gif = NULL;
	return ret;
}

/* The render parameters every frame shares, checked against the volume. */
static int rcli_params(struct rcli_job *j, struct vox_err *err)
{
	const struct vox_render_cli *cli = j->cli;
	const struct vox_volume *vol = j->vol;
	int ret;

	memset(&j->p, 0, sizeof(j->p));
	j->p.mode = cli->mode;
	j->p.threshold = (uint8_t)cli->threshold;
	j->p.cue = (uint8_t)cli->cue;
	memcpy(j->p.light, cli->light, sizeof(j->p.light));
	j->p.eye = cli->eye;
	j->p.zcut = cli->zcut;
	j->p.skip_empty = cli->skip_empty;
	j->p.tf = cli->tf_spec ? &cli->tf : NULL;
	j->p.voi = cli->have_voi ? cli->voi : vox_voi_all(vol->dx, vol->dy, vol->dz);
	ret = vox_voi_check(&j->p.voi, vol->dx, vol->dy, vol->dz, err);
	if (ret == 0 && cli->slabs > vol->dz)
		ret = vox_err_set(err, -EINVAL, "--slabs %u: the volume has only %u slices",
				  cli->slabs, vol->dz);
	return ret;
}

/* The frame just rendered on the display, with its parameter lines and axis cross. */
static int rcli_show(struct rcli_job *j, const double rot[3], struct vox_err *err)
{
	struct vox_disp_params p = { .mode = j->p.mode, .threshold = j->p.threshold,
				     .zcut = j->p.zcut, .desc = j->cli->input };
	int ret = j->rgb ? vox_disp_image_rgb(j->disp, j->rgb, j->img->w, j->img->h, err) :
			   vox_disp_image(j->disp, j->pix, j->img->w, j->img->h, err);

	memcpy(p.rot, rot, sizeof(p.rot));
	return ret ? ret : vox_disp_params(j->disp, &p, err);
}

/* The display statement of --cluster-file's file, if it has one (else NULL, no error). */
static struct vox_disp *rcli_file_display(const char *cluster, struct vox_err *err)
{
	struct vox_cluster *c;
	struct vox_disp *d = NULL;

	if (!cluster || strncmp(cluster, "file:", 5))
		return NULL;
	c = vox_cluster_load(cluster + 5, err);
	if (c && c->has_display)
		d = vox_disp_hop(&c->display, err);
	vox_cluster_free(c);
	return d;
}

/* The display of --display (or of the cluster file), showing the job's LUT. */
static int rcli_display(struct rcli_job *j, struct vox_err *err)
{
	const char *lut = j->cli->lut;
	int builtin = !lut ? 0 : lut[0] >= '0' && lut[0] <= '3' && !lut[1] ? lut[0] - '0' : -1;

	if (j->cli->display)
		j->disp = vox_disp_open(j->cli->display, err);
	else
		j->disp = rcli_file_display(j->cli->common.cluster, err);
	if (!j->disp)
		return err && err->code ? err->code : 0;
	return vox_disp_lut(j->disp, &j->lut, builtin, err);
}

/*
 * The red-cyan anaglyph of @l and @r (@n pixels) as 8-bit indices through
 * @lut: the left eye's top 4 bits high, the right's low; entry i is red
 * (i >> 4) * 17 and green and blue (i & 15) * 17 (16 levels per eye, what
 * one 8-bit LUT can show).
 */
void vox_render_cli_anaglyph(const uint8_t *l, const uint8_t *r, size_t n, uint8_t *out,
			     struct vox_lut *lut)
{
	for (unsigned i = 0; i < 256; i++) {
		lut->r[i] = (uint8_t)((i >> 4) * 17);
		lut->g[i] = lut->b[i] = (uint8_t)((i & 15) * 17);
	}
	for (size_t i = 0; i < n; i++)
		out[i] = (uint8_t)((l[i] & 0xf0) | (r[i] >> 4));
}

/* OUT.png with -anaglyph before the extension (rcli_check: OUT ends in .png). */
static int rcli_anaglyph_path(const char *out, char *buf, size_t len)
{
	int n = snprintf(buf, len, "%.*s-anaglyph.png", (int)(strlen(out) - 4), out);

	return n < 0 || (size_t)n >= len ? -ENAMETOOLONG : 0;
}

/*
 * --stereo: the left and right eyes (view x -SEP/2, +SEP/2) rendered in
 * turn, written side by side (left | right) through the job's LUT to OUT
 * and as a red-cyan anaglyph to OUT-anaglyph.png.
 */
/* The anaglyph @ana (through @lut) on the display, in its colours (tfg.load.image.rgb). */
static int rcli_show_anaglyph(struct rcli_job *j, const uint8_t *ana, const struct vox_lut *lut,
			      struct vox_err *err)
{
	const size_t n = (size_t)j->p.view.w * j->p.view.h;
	uint8_t *rgb = vox_malloc(n * 3);
	int ret;

	if (!rgb)
		return vox_err_set(err, -ENOMEM, "out of memory for the anaglyph's RGB");
	for (size_t i = 0; i < n; i++) {
		rgb[3 * i] = lut->r[ana[i]];
		rgb[3 * i + 1] = lut->g[ana[i]];
		rgb[3 * i + 2] = lut->b[ana[i]];
	}
	ret = vox_disp_image_rgb(j->disp, rgb, j->p.view.w, j->p.view.h, err);
	vox_free(rgb);
	return ret;
}

static int rcli_stereo(struct rcli_job *j, const double rot[3], struct vox_err *err)
{
	const uint32_t w = j->p.view.w, h = j->p.view.h;
	const int32_t half = (int32_t)lround(j->cli->stereo * 8);    /* SEP / 2 in 1/16 voxel */
	uint8_t *pair = vox_malloc((size_t)2 * w * h), *ana = vox_malloc((size_t)w * h);
	struct vox_lut lut;
	char path[4096];
	int ret = pair && ana ? 0 : vox_err_set(err, -ENOMEM, "out of memory for a stereo pair");

	for (int eye = 0; eye < 2 && ret == 0; eye++) {
		j->p.eye_x = eye ? half : -half;
		ret = vox_exec_render(j->exec, &j->p, rot, j->img, err);
		if (ret)
			break;
		vox_image_final(j->img, eye ? ana : j->pix);
		for (uint32_t y = 0; y < h; y++)
			memcpy(pair + ((size_t)y * 2 + (size_t)eye) * w,
			       (eye ? ana : j->pix) + (size_t)y * w, w);
	}
	j->p.eye_x = 0;
	if (ret == 0)
		ret = vox_png_write_lut(j->cli->output, pair, 2 * w, h, &j->lut, err);
	if (ret == 0) {
		vox_render_cli_anaglyph(j->pix, ana, (size_t)w * h, ana, &lut);
		ret = rcli_anaglyph_path(j->cli->output, path, sizeof(path))
		      ? vox_err_set(err, -ENAMETOOLONG, "%s: output name too long", j->cli->output)
		      : vox_png_write_lut(path, ana, w, h, &lut, err);
	}
	if (ret == 0 && j->disp)
		ret = rcli_show_anaglyph(j, ana, &lut, err);
	vox_free(pair);
	vox_free(ana);
	return ret;
}

/* Frame @k: render it where the job runs and write its file. */
static int rcli_frame(struct rcli_job *j, uint32_t k, FILE *out, struct vox_err *err)
{
	const struct vox_render_cli *cli = j->cli;
	const double rot[3] = { cli->rot[0] + k * cli->step[0], cli->rot[1] + k * cli->step[1],
				cli->rot[2] + k * cli->step[2] };
	char path[4096];
	int ret = vox_view_init(&j->p.view, j->vol->dx, j->vol->dy, j->vol->dz, rot[0], rot[1],
				rot[2], cli->size, err);

	if (ret)
		return ret;
	if (!j->img) {
		/* a colour transfer function: the PNG is RGB, and so is the display's image */
		bool want_rgb = cli->tf_spec && cli->tf.colour &&
				((cli->output && !cli->raw && rcli_ends(cli->output, ".png")) ||
				 j->disp);

		j->img = vox_image_new(j->p.view.w, j->p.view.h, j->p.mode);
		j->pix = vox_malloc((size_t)j->p.view.w * j->p.view.h);
		if (want_rgb)
			j->rgb = vox_malloc((size_t)j->p.view.w * j->p.view.h * 3);
		if (!j->img || !j->pix || (want_rgb && !j->rgb))
			return vox_err_set(err, -ENOMEM, "out of memory for a %ux%u image",
					   j->p.view.w, j->p.view.h);
	}
	if (cli->stereo)
		return rcli_stereo(j, rot, err);
	ret = vox_exec_render(j->exec, &j->p, rot, j->img, err);
	if (ret == -ENOLINK) {   /* a lost node: this frame is partial, the cluster goes on */
		j->incomplete++;
		if (j->cli->note)
			fprintf(j->cli->note, "voxrender: frame %u: %s\n", k, err ? err->msg : "");
		ret = 0;
	}
	if (ret)
		return ret;
	vox_image_final(j->img, j->pix);
	if (j->rgb)
		vox_image_final_rgb(j->img, j->rgb);
	if (j->disp && (ret = rcli_show(j, rot, err)) != 0)
		return ret;
	if (!cli->output)
		return 0;
	if (j->pages)
		return vox_tiff_pages_add(j->pages, j->pix, j->img->w, j->img->h, &j->lut, err);
	if (j->gif)
		return vox_gif_add(j->gif, j->pix, j->img->w, j->img->h, err);
	if (vox_render_cli_frame_path(cli, k, path, sizeof(path)))
		return vox_err_set(err, -ENAMETOOLONG, "%s: output name too long", cli->output);
	if (!cli->raw && j->rgb && rcli_ends(cli->output, ".png"))
		return vox_png_write_rgb(path, j->rgb, j->img->w, j->img->h, err);
	if (!cli->raw)
		return vox_png_write_lut(path, j->pix, j->img->w, j->img->h, &j->lut, err);
	ret = rcli_write_raw(path, j->pix, j->img->w, j->img->h, err);
	if (!ret && k == 0)
		fprintf(out, "%ux%u\n", j->img->w, j->img->h);
	return ret;
}

/*
 * --upper: voxels above it become 0 (never drawn).  --seed: grow the
 * region (after --upper), print its measurements, and keep only its voxels
 * (the others 0) for the render; --distance: print it.
 * Lines go to @out, or to cli->note when the pixels go to standard output.
 */
static int rcli_region(const struct vox_render_cli *cli, struct vox_volume *vol, FILE *out,
		       struct vox_err *err)
{
	FILE *to = cli->output && vox_sink_is_stdout(cli->output) ? cli->note : out;
	const size_t n = (size_t)vol->dx * vol->dy * vol->dz;
	struct vox_region_params p = { { cli->seed[0], cli->seed[1], cli->seed[2] },
				       cli->range[0], cli->range[1], cli->connect,
				       vox_voi_all(vol->dx, vol->dy, vol->dz) };
	struct vox_measure m;
	char line[512];
	uint64_t count;
	uint8_t *label;
	int ret;

	if (cli->have_distance && to)
		fprintf(to, "distance: %.6g %s\n",
			vox_measure_distance(cli->points[0], cli->points[1], vol->spacing),
			vol->unit[0] ? vol->unit : "voxels");
	if (cli->upper < 255) {
		/* transparency bounds: a voxel above U is never drawn, as a 0 is not */
		for (size_t i = 0; i < n; i++)
			vol->dst[i] = vol->dst[i] > cli->upper ? 0 : vol->dst[i];
		vox_volume_dst_changed(vol);
	}
	if (!cli->have_seed)
		return 0;
	if (!(label = vox_malloc(n)))
		return vox_err_set(err, -ENOMEM, "out of memory for the region's labels");
	ret = vox_region_grow(vol, &p, label, &count, err);
	if (ret == 0)
		ret = vox_measure_label(label, vol->dx, vol->dy, vol->dz, vol->spacing, &m, err);
	if (ret == 0 && vox_measure_format(&m, vol->unit, line, sizeof(line)) > 0 && to)
		fprintf(to, "%s\n", line);
	for (size_t i = 0; ret == 0 && i < n; i++)
		vol->dst[i] = label[i] ? vol->dst[i] : 0;
	if (ret == 0)
		vox_volume_dst_changed(vol);
	vox_free(label);
	return ret;
}

/*
 * The method: --method's, or with --method auto the chooser's for the
 * first frame's angles (said on the note stream).
 */
static int rcli_choose(struct rcli_job *j, struct vox_err *err)
{
	const struct vox_render_cli *cli = j->cli;
	struct vox_choice c;
	int ret;

	j->method = cli->method;
	j->rate = cli->rate;
	if (!cli->method_auto)
		return 0;
	ret = vox_choose_method(cli->chart, j->vol->dx, j->vol->dy, j->vol->dz, cli->mode, cli->rot,
				cli->min_psnr, &c, err);
	if (ret)
		return ret;
	j->method = c.method;
	j->rate = c.rate;
	if (cli->note)
		fprintf(cli->note, "method auto: %s%s%.0u, %.1f dB %s %.1f at %s %ux%ux%u (%g,%g,%g), "
			"%.1f ms measured\n", vox_method_name(c.method), c.rate ? " rate " : "",
			c.rate, c.psnr, c.met ? ">=" : "< (the most accurate measured)",
			cli->min_psnr, c.scene, c.dx, c.dy, c.dz, c.rot[0], c.rot[1], c.rot[2], c.ms);
	return 0;
}

/* Where the job runs: the cluster of --cluster/--nodes, or this process. */
static int rcli_open(struct rcli_job *j, struct vox_err *err)
{
	const struct vox_render_cli *cli = j->cli;
	int ret = rcli_choose(j, err);

	if (ret)
		return ret;
	if (cli->common.cluster) {
		struct vox_err e = { 0 };

		/* its warning (an insecure cluster file) is said now, at every start */
		j->exec = vox_exec_cluster(cli->common.cluster, j->vol, 0, NULL, &e);
		if (e.warn[0] && cli->note)
			fprintf(cli->note, "voxrender: warning: %s\n", e.warn);
		else if (e.warn[0])
			vox_err_warn(err, "%s", e.warn);
		if (!j->exec)
			return vox_err_set(err, e.code ? e.code : -EIO, "%s", e.msg);
		if (vox_exec_set_method(j->exec, j->method, j->rate, err)) {
			vox_exec_close(j->exec, NULL);
			j->exec = NULL;
		}
	} else
		j->exec = vox_exec_local_rate(j->vol, j->method, j->rate, cli->slabs, err);
	return j->exec ? 0 : err && err->code ? err->code : -EIO;
}

/* Close the executor; a cluster that did not stop in order fails the run or warns. */
static int rcli_close(struct rcli_job *j, int ret, struct vox_err *err)
{
	struct vox_err serr = { 0 };
	int rc = vox_exec_close(j->exec, &serr);

	if (rc && !ret)
		return vox_err_set(err, rc, "cluster %s: %s", j->cli->common.cluster, serr.msg);
	if (rc)
		vox_err_warn(err, "cluster %s: %s", j->cli->common.cluster, serr.msg);
	return ret;
}

/* No frame may overwrite the input volume (refused before any work). */
static int rcli_not_input(const struct vox_render_cli *cli, struct vox_err *err)
{
	struct vox_dataset in;
	char path[4096];
	int ret = vox_dataset_parse(cli->input, VOX_DATASET_IN, &in, err);

	if (ret || in.kind == VOX_DATASET_PHANTOM)
		return ret;
	for (uint32_t k = 0; k < cli->frames && ret == 0; k++)
		if (vox_render_cli_frame_path(cli, k, path, sizeof(path)) == 0)
			ret = vox_outfile_check_not_input(path, in.path, err);
	return ret;
}

int vox_render_cli_run(const struct vox_render_cli *cli, FILE *out, struct vox_err *err)
{
	struct rcli_job j = { .cli = cli };
	int ret = rcli_not_input(cli, err);

	if (ret == 0)
		ret = rcli_lut(cli->lut, &j.lut, err);

	if (ret == 0)
		ret = rcli_check_output(cli, err);
	if (ret)
		return ret;
	ret = rcli_load(cli, &j.vol, err);
	if (ret)
		return ret;
	ret = rcli_region(cli, j.vol, out, err);
	if (ret == 0)
		ret = rcli_params(&j, err);
	if (ret == 0)
		ret = rcli_display(&j, err);
	if (ret == 0)
		ret = rcli_stack_open(&j, err);
	if (ret == 0)
		ret = rcli_open(&j, err);
	if (ret)
		goto out_close_display;
	for (uint32_t k = 0; k < cli->frames && ret == 0; k++) {
		if (cli->interrupted && *cli->interrupted)
			ret = vox_err_set(err, -EINTR, "interrupted");
		else
			ret = rcli_frame(&j, k, out, err);
	}
	if (ret == 0 && j.incomplete && cli->strict)
		ret = vox_err_set(err, -ENOLINK, "%u of %u frames incomplete: a node was lost (--strict)",
				  j.incomplete, cli->frames);
	else if (ret == 0 && j.incomplete)
		vox_err_warn(err, "%u of %u frames incomplete: a node was lost; the others are whole",
			     j.incomplete, cli->frames);
	ret = rcli_stack_close(&j, ret, err);
	vox_free(j.pix);
	vox_free(j.rgb);
	vox_image_free(j.img);
	ret = rcli_close(&j, ret, err);
out_close_display:
	rcli_stack_close(&j, -1, err);
	if (j.disp) {
		struct vox_err derr = { 0 };
		int rc = vox_disp_close(j.disp, &derr);

		if (rc && !ret)
			ret = vox_err_set(err, rc, "%s", derr.msg);
		else if (rc || derr.warn[0])
			vox_err_warn(err, "%s", rc ? derr.msg : derr.warn);
	}
	vox_volume_free(j.vol);
	return ret;
}
