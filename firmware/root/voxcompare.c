/*
 * voxcompare - accuracy of a rendered PNG against a reference PNG
 * (common/compare.h): PSNR over the union of both covered areas, mean and
 * largest absolute error, share within one grey level, holes and extra
 * pixels, and with --shade-id the depth error of two shade pictures.
 */
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "common/alloc.h"
#include "common/args.h"
#include "common/compare.h"
#include "common/front.h"
#include "common/png.h"

static const char usage[] =
	"usage: voxcompare REF.png IMG.png [--shade-id ID]\n"
	"  prints: pixels (union of both covered areas, non-zero pixels), holes (REF only),\n"
	"  extra (IMG only), psnr dB, mean_abs, max_abs, within1 %% over the union\n"
	"  --shade-id ID   both are shade pictures of an ID-cube of edge ID: also the depth\n"
	"                  error in voxels (mean and max over the pixels both cover)\n"
	"  --help\n";

static int cmp_load(const char *path, uint8_t **pix, uint32_t *w, uint32_t *h,
		    struct vox_err *err)
{
	unsigned ch;
	int ret = vox_png_read(path, pix, w, h, &ch, err);

	if (ret == 0 && ch != 1) {
		vox_free(*pix);
		*pix = NULL;
		return vox_err_set(err, -EINVAL, "%s: RGB picture; compare grey renders (no --lut)",
				   path);
	}
	return ret;
}

static int cmp_run(const char *refp, const char *imgp, uint32_t id, struct vox_err *err)
{
	uint8_t *ref = NULL, *img = NULL;
	uint32_t rw, rh, w, h;
	struct vox_compare c;
	int ret = cmp_load(refp, &ref, &rw, &rh, err);

	if (ret)
		return ret;
	ret = cmp_load(imgp, &img, &w, &h, err);
	if (ret == 0 && (w != rw || h != rh))
		ret = vox_err_set(err, -EINVAL, "%s is %ux%u, %s is %ux%u: sizes differ", refp, rw,
				  rh, imgp, w, h);
	if (ret == 0)
		ret = vox_compare_images(ref, NULL, img, NULL, w, h, &c, err);
	if (ret == 0 && id)
		ret = vox_compare_shade_depth(ref, NULL, img, NULL, w, h, id, &c, err);
	if (ret == 0) {
		printf("pixels %zu holes %zu extra %zu psnr %.2f mean_abs %.3f max_abs %u within1 %.2f%%",
		       c.pixels, c.holes, c.extra, isinf(c.psnr) ? 999.0 : c.psnr, c.mean_abs,
		       c.max_abs, 100.0 * c.within1);
		if (id)
			printf(" depth_mean %.3f depth_max %.2f", c.depth_mean, c.depth_max);
		printf("\n");
	}
	vox_free(img);
	vox_free(ref);
	return ret;
}

int main(int argc, char **argv)
{
	static const struct option opts[] = {
		{ "shade-id", required_argument, NULL, 's' },
		{ "help", no_argument, NULL, 'h' },
		{ NULL, 0, NULL, 0 },
	};
	struct vox_err err = { 0 };
	uint32_t id = 0;
	int c;

	opterr = 0;
	while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
		if (c == 'h') {
			fputs(usage, stdout);
			return 0;
		}
		if (c != 's') {
			vox_err_set(&err, -EINVAL, "unknown option (see --help)");
			return vox_front_fail("voxcompare", &err);
		}
		if (vox_arg_uint("shade-id", optarg, 2, 65536, &id, &err))
			return vox_front_fail("voxcompare", &err);
	}
	if (argc - optind != 2) {
		vox_err_set(&err, -EINVAL, "expected REF.png and IMG.png (see --help)");
		return vox_front_fail("voxcompare", &err);
	}
	return vox_front_exit("voxcompare", cmp_run(argv[optind], argv[optind + 1], id, &err),
			      &err);
}
