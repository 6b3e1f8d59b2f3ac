/*
 * bench_cluster - the seed's table (view, integrate, layer, shade,
 * histogram, and the filters mean, median, sobel, conv with their halo
 * exchange, on 128^3) for 1, 2, 4, 8 and 16 nodes, measured on one machine
 * (a cluster of node instances in this process, in-board pair links).
 * For a filter the transfer in the model is its halo slices.
 *
 * This machine has 2 cores, so wall time says little about 16 nodes: the
 * bench reports, per frame, the CPU time of the slowest node's compute
 * (subprocessor), and the largest merge (merger) and link (distributor) CPU
 * time of any node, and from those a stated model of a Pi cluster:
 *   frame = compute_max * PI_SLOWDOWN + (merge + link) * PI_SLOWDOWN
 *           + image bytes / link rate + depth * band bytes / link rate
 * (the image streams in bands through the mergers, so each level of the
 * topology adds one band's transfer, not one image's).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "common/cluster.h"
#include "common/dataset.h"
#include "node/histogram.h"
#include "root/controller.h"
#include "root/launch.h"

#define FRAMES 8
#define PI_SLOWDOWN 2.5          /* a Cortex-A72 core at 1.5 GHz vs this machine's core, assumed */
#define GBE_BYTES_S 110e6        /* Gigabit Ethernet payload rate */
#define UART_BYTES_S 300e3       /* 3 Mbaud, 8N1 */

static double now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

#define OP_HISTOGRAM (-1)
#define OP_FILTER(op) (-10 - (op))   /* a pe.filter op (enum vox_filter_op) */

static const char *op_name(int mode)
{
	static const char *const filters[] = { "f:mean", "f:median", "f:min", "f:max",
					       "f:laplace", "f:sobel", "f:roberts", "f:conv" };

	if (mode == OP_HISTOGRAM)
		return "histogram";
	if (mode <= OP_FILTER(0))
		return filters[-10 - mode];
	return vox_mode_name((enum vox_mode)mode);
}

/* One row of the table: N nodes, one mode, the histogram or a filter. */
static int bench_row(const struct vox_volume *vol, int nodes, int mode)
{
	struct vox_node_stats st0[16], st[16];
	struct vox_err err = { 0 };
	struct vox_render_params p = { .threshold = 40, .skip_empty = true };
	struct vox_link *root;
	struct vox_image *img = NULL;
	char spec[32];
	double wall;
	uint64_t bins[256];

	snprintf(spec, sizeof(spec), "1x%d,pair", nodes);
	struct vox_cluster *c = vox_cluster_shorthand(spec, &err);
	struct vox_launch *l = c ? vox_launch_start(c, 10000, &root, &err) : NULL;
	struct vox_ctl *ctl = l ? vox_ctl_new(root, 10000, &err) : NULL;

	vox_cluster_free(c);
	if (!ctl || vox_ctl_setup(ctl, vol->dx, vol->dy, vol->dz, vox_launch_topo(l), &err) ||
	    vox_ctl_load(ctl, vol, NULL, &err)) {
		fprintf(stderr, "bench: %s\n", err.msg);
		return 1;
	}
	struct vox_filter_params flt = { .op = VOX_FILTER_MEAN };
	struct vox_voi all = vox_voi_all(vol->dx, vol->dy, vol->dz);

	if (mode <= OP_FILTER(0)) {
		flt.op = (enum vox_filter_op)(-10 - mode);
		if (flt.op == VOX_FILTER_CONV) {
			flt.kernel.divisor = 27;
			for (int i = 0; i < 27; i++)
				flt.kernel.w[i] = 1;
		}
	}
	p.mode = mode < 0 ? VOX_MODE_VIEW : (enum vox_mode)mode;
	p.voi = vox_voi_all(vol->dx, vol->dy, vol->dz);
	img = vox_image_new(vox_image_id(vol->dx, vol->dy, vol->dz),
			    vox_image_id(vol->dx, vol->dy, vol->dz), p.mode);
	vox_launch_stats(l, st0);
	wall = now_ms();
	for (int f = 0; f < FRAMES; f++) {
		int rc;
		if (mode == OP_HISTOGRAM) {
			rc = vox_ctl_histogram(ctl, &p.voi, 40, bins, &err);
		} else if (mode < 0) {
			rc = vox_ctl_filter(ctl, &flt, &all, &err);
		} else {
			vox_view_init(&p.view, vol->dx, vol->dy, vol->dz, 30, 10.0 * f, 0, 0, NULL);
			rc = vox_ctl_render(ctl, &p, img, &err);
		}
		if (rc) {
			fprintf(stderr, "bench: %s\n", err.msg);
			return 1;
		}
	}
	wall = (now_ms() - wall) / FRAMES;
	vox_launch_stats(l, st);
	vox_ctl_quit(ctl, &err);
	vox_ctl_free(ctl);
	vox_launch_join(l, NULL);

	double comp = 0, merge = 0, link = 0;
	for (int i = 0; i < nodes; i++) {
		double cpu = (st[i].cpu_ns_compute - st0[i].cpu_ns_compute) / 1e6 / FRAMES;
		comp = cpu > comp ? cpu : comp;
		cpu = (st[i].cpu_ns_merge - st0[i].cpu_ns_merge) / 1e6 / FRAMES;
		merge = cpu > merge ? cpu : merge;
		cpu = (st[i].cpu_ns_link - st0[i].cpu_ns_link) / 1e6 / FRAMES;
		link = cpu > link ? cpu : link;
	}
	/* the image (mask + value, or + 32-bit counts) and its band, over the first hop */
	double bytes = mode == OP_HISTOGRAM ? 256 * 8
		       : mode < 0 ? 2.0 * vol->dx * vol->dy /* one halo slice each way per border */
				  : (double)img->w * img->h * vox_image_pixel_bytes(p.mode);
	double band = bytes < 65536 ? bytes : 65536;
	int depth = nodes; /* pipeline: every node a level */
	double cpu_pi = (comp + merge + link) * PI_SLOWDOWN;
	double gbe = cpu_pi + 1e3 * (bytes + depth * band) / GBE_BYTES_S;
	double uart = cpu_pi + 1e3 * (bytes + depth * band) / UART_BYTES_S;

	printf("%-10s %3d %9.2f %9.2f %9.2f %9.2f %7.1f%% %9.1f %10.0f\n",
	       op_name(mode), nodes, wall, comp,
	       merge, link, comp > 0 ? 100 * (merge + link) / comp : 0, gbe, uart);
	vox_image_free(img);
	return 0;
}

int main(void)
{
	static const int modes[] = { VOX_MODE_VIEW, VOX_MODE_INTEGRATE, VOX_MODE_LAYER,
				     VOX_MODE_SHADE, OP_HISTOGRAM, OP_FILTER(VOX_FILTER_MEAN),
				     OP_FILTER(VOX_FILTER_MEDIAN), OP_FILTER(VOX_FILTER_SOBEL),
				     OP_FILTER(VOX_FILTER_CONV) };
	static const int counts[] = { 1, 2, 4, 8, 16 };
	struct vox_volume *vol = NULL;
	struct vox_err err = { 0 };

	if (vox_dataset_load("phantom:head", &vol, &err)) {
		fprintf(stderr, "bench: %s\n", err.msg);
		return 1;
	}
	printf("cluster bench: 128^3 head, threshold 40, pipeline of in-board pairs, %d frames;\n"
	       "CPU ms per frame (slowest node's compute, largest merge and link of any node);\n"
	       "model: Pi 4 cores %.1fx slower, GbE %.0f MB/s, UART %.0f kB/s\n",
	       FRAMES, PI_SLOWDOWN, GBE_BYTES_S / 1e6, UART_BYTES_S / 1e3);
	printf("%-10s %3s %9s %9s %9s %9s %8s %9s %10s\n", "op", "N", "wall ms", "compute",
	       "merge", "link", "m+l/c", "Pi GbE", "Pi UART");
	for (size_t m = 0; m < sizeof(modes) / sizeof(modes[0]); m++)
		for (size_t k = 0; k < sizeof(counts) / sizeof(counts[0]); k++)
			if (bench_row(vol, counts[k], modes[m]))
				return 1;
	vox_volume_free(vol);
	return 0;
}
