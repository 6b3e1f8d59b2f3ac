/*
 * render_cli.h - voxrender's command line: parse into a job, run the job
 * (its frames go through executor.h, here or on a cluster).
 *
 * Kept out of main() so tests can parse and run jobs in-process.  This is a
 * front end: vox_render_cli_run() writes the "WxH" line of --raw to @out, nothing
 * else; errors and warnings come back in @err for main() to print.
 */
#ifndef VOX_RENDER_CLI_H
#define VOX_RENDER_CLI_H

#include <signal.h>
#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

#include "common/args.h"
#include "common/dataset.h"
#include "common/tf.h"
#include "common/error.h"
#include "common/geometry.h"
#include "common/lut.h"
#include "local.h"

struct vox_render_cli {
	const char *input;       /* volume spec (dataset.h) */
	struct vox_dataset_opts load;  /* --spacing, --window */
	FILE *note;              /* where the load's one-line account goes, each frame a lost
				    node left incomplete, and the cluster's warning at its start
				    (an insecure cluster file; NULL: nowhere, the warning in err) */
	bool strict;             /* --strict: a frame left incomplete by a lost node fails the run */
	const char *output;      /* -o */
	enum vox_mode mode;
	enum vox_method method;  /* --method, default forward */
	uint32_t rate;           /* --rate: ray casters' samples per voxel of depth, 0 = default */
	bool method_auto;        /* --method auto: chooser.h picks method and rate from --chart */
	double min_psnr;         /* --min-psnr DB: its accuracy floor (default 36) */
	const char *chart;       /* --chart CSV (default docs/figures/speed-vs-accuracy.csv) */
	uint32_t cue;            /* --cue: depth-cueing percentage of the cue mode, default 100 */
	int16_t light[3];        /* --light: lit mode's object-space light, unit VOX_LIGHT_ONE; 0 = headlight */
	uint32_t eye;            /* --eye: perspective eye distance in voxels (0 = parallel) */
	double stereo;           /* --stereo SEP: eye separation in voxels (0 = one view) */
	uint32_t upper;          /* --upper: voxels above are transparent (255 = none) */
	bool have_seed;          /* --seed: render (and measure) only the region grown from it */
	uint32_t seed[3];
	uint8_t range[2];        /* --range LO:HI (default 1:255) */
	uint32_t connect;        /* --connect 6|26 (default 6) */
	bool have_distance;      /* --distance: print the distance between two voxel positions */
	double points[2][3];
	double rot[3];           /* degrees about x, y, z */
	unsigned threshold;      /* 0..255 */
	uint32_t zcut;
	bool have_voi;
	struct vox_voi voi;
	uint32_t slabs;          /* 1 = unsplit */
	uint32_t size;           /* 0 = the volume's ID */
	const char *lut;         /* "0".."3" or a LUT file; NULL = grey */
	bool raw;                /* bare 8-bit pixels, "WxH" on @out */
	uint32_t frames;         /* 1 = a single image */
	double step[3];          /* degrees added per frame */
	bool skip_empty;         /* false with --no-skip */
	const char *display;     /* --display SPEC (display.h): every frame shown there too */
	struct vox_arg_common common;  /* --cluster/--nodes (NULL cluster: here), --help, --version */
	/* set by main() on SIGINT/SIGTERM: stop after the current frame, quit the cluster */
	const volatile sig_atomic_t *interrupted;
	/* -- issue 18 item 2: transparency -- */
	const char *tf_spec;     /* --tf FILE|ramp:... (NULL: none; alpha then takes the default) */
	struct vox_tf tf;        /* what it says (parsed with the options) */
	bool mode_set;           /* --mode given (--tf alone implies --mode alpha) */
};

/* Frame delay of an OUT.gif turntable, hundredths of a second. */
#define VOX_RENDER_GIF_DELAY 10

/*
 * --@opt X,Y,Z: a light direction, normalised to VOX_LIGHT_ONE into
 * @light.  Returns 0, or -EINVAL naming @opt (not three numbers, or all 0).
 */
int vox_render_cli_light(const char *opt, const char *arg, int16_t light[3], struct vox_err *err);

/*
 * The red-cyan anaglyph of left and right pictures @l, @r (@n pixels) as
 * indices into @out (may be @r) and the LUT @lut that shows them:
 * index = (l & 0xf0) | (r >> 4), red from the high nibble, green and blue
 * from the low one, 16 levels each.
 */
void vox_render_cli_anaglyph(const uint8_t *l, const uint8_t *r, size_t n, uint8_t *out,
			     struct vox_lut *lut);

/* Usage text for --help. */
extern const char vox_render_cli_usage[];

/* The defaults of every option (those of a command line with none). */
void vox_render_cli_defaults(struct vox_render_cli *cli);

/*
 * Parse argv into @cli (defaults first).  Returns 0, or -EINVAL with a
 * message naming the bad option or value.  Re-entrant (resets getopt).
 */
int vox_render_cli_parse(int argc, char **argv, struct vox_render_cli *cli,
			 struct vox_err *err);

/*
 * Load the input, render every frame and write it.  Returns 0 or a
 * negative errno with a message (bad input names the file or option).
 */
int vox_render_cli_run(const struct vox_render_cli *cli, FILE *out, struct vox_err *err);

/* Output file name of frame @k: OUT itself for one frame, else BASE-kkkk.EXT. */
int vox_render_cli_frame_path(const struct vox_render_cli *cli, uint32_t k, char *buf,
			      size_t len);

#endif
