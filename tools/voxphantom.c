/* voxphantom - write a built-in dataset (phantom.h) to a volume file. */
#include <getopt.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "common/args.h"
#include "common/dataset.h"
#include "common/front.h"

static void usage(FILE *f)
{
	fputs("usage: voxphantom NAME OUT [--noise N] [--seed S] [--gzip]\n"
	      "  NAME          one of:", f);
	for (size_t i = 0; vox_phantom_names[i]; i++)
		fprintf(f, " %s", vox_phantom_names[i]);
	fputs("\n"
	      "  OUT           " VOX_DATASET_OUTPUT_HELP "\n"
	      "  --noise N     add uniform noise +-N (0..255) to non-zero voxels (default 0)\n"
	      "  --seed S      noise seed, 0..4294967295 (default 0, as phantom:NAME)\n"
	      "  --gzip        gzip-encode the NRRD data\n"
	      "  --help\n", f);
}

int main(int argc, char **argv)
{
	static const struct option opts[] = {
		{ "noise", required_argument, NULL, 'n' },
		{ "seed", required_argument, NULL, 's' },
		{ "gzip", no_argument, NULL, 'z' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	struct vox_phantom_opts po = { 0, 0 };
	struct vox_err err = { 0 };
	struct vox_volume *v;
	uint32_t noise;
	bool gzip = false;
	int c;

	opterr = 0;
	while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
		switch (c) {
		case 'n':
			if (vox_arg_uint("noise", optarg, 0, 255, &noise, &err)) {
				fprintf(stderr, "voxphantom: %s\n", err.msg);
				return 1;
			}
			po.noise = noise;
			break;
		case 's':
			if (vox_arg_uint("seed", optarg, 0, UINT32_MAX, &po.seed, &err)) {
				fprintf(stderr, "voxphantom: %s\n", err.msg);
				return 1;
			}
			break;
		case 'z':
			gzip = true;
			break;
		case 'h':
			usage(stdout);
			return 0;
		default:
			fprintf(stderr, "voxphantom: unknown or incomplete option '%s' (see --help)\n",
				argv[optind - 1]);
			return 1;
		}
	}
	if (argc - optind != 2) {
		fprintf(stderr, "voxphantom: expected NAME and OUT, got %d argument%s (see --help)\n",
			argc - optind, argc - optind == 1 ? "" : "s");
		return 1;
	}

	vox_front_clean_on_signals();
	if (vox_phantom_new(argv[optind], &po, &v, &err)) {
		fprintf(stderr, "voxphantom: %s\n", err.msg);
		return 1;
	}
	if (vox_dataset_save(v, argv[optind + 1], gzip, &err)) {
		fprintf(stderr, "voxphantom: %s\n", err.msg);
		vox_volume_free(v);
		return 1;
	}
	vox_volume_free(v);
	if (err.warn[0])
		fprintf(stderr, "voxphantom: warning: %s\n", err.warn);
	return 0;
}
