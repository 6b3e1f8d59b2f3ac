/*
 * root.c - the root controller's state and command language (root.h,
 * docs/root.md).
 *
 * Every command is a row of one table: its name, how many arguments it
 * takes and its handler.  A handler parses and checks all its arguments
 * into locals before it changes anything, so a failed command leaves the
 * root as it was; work that can fail after that (a load, a render) builds
 * its result beside the current one and swaps it in only on success.
 * Renders, filters and saves are the batch tools' own calls (executor.h,
 * dataset.h, png.h), which is what makes `voxroot -c` write the same
 * bytes as voxrender and voxfilter.
 */
#include "root.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <fcntl.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/args.h"
#include "common/cluster.h"
#include "common/dataset.h"
#include "common/image.h"
#include "common/infile.h"
#include "common/kernel.h"
#include "common/outfile.h"
#include "common/png.h"
#include "common/tf.h"
#include "common/volume.h"
#include "controller.h"
#include "display.h"
#include "executor.h"
#include "node/histogram.h"
#include "lod.h"
#include "render_cli.h"

#define ARGS_MAX   6
#define LINE_MAX_  4096
#define SCRIPT_MAX (1u << 20)   /* a script file's size limit */

struct vox_root {
	struct vox_root_settings s;
	struct vox_volume *vol;
	struct vox_exec *x;
	struct vox_image *img;
	uint8_t *pix;
	uint32_t w, h;
	struct vox_lut lut;
	bool have_kernel;
	struct vox_kernel kernel;
	bool have_table;
	uint8_t table[256];
	bool quitting;
	int record_fd;                  /* --record: the script being written, or -1 */
	vox_root_message_fn on_message;
	void *on_message_arg;
	vox_root_warning_fn on_warning;
	void *on_warning_arg;
	struct vox_progress progress;
	struct vox_tf tf;               /* what s.tf says (when it is not "") */
	bool img_colour;                /* img is alpha through a colour function: saved as RGB */
	vox_root_abort_fn on_abort;
	void *on_abort_arg;
	const volatile sig_atomic_t *abort_flag;
	bool have_hist;
	uint64_t hist[256];             /* the last `histogram` */
	struct vox_disp *disp;          /* the display results are shown on, or NULL */
	struct vox_disp_params shown;   /* the last render's parameters, for its lines */
	char shown_desc[VOX_ROOT_SPEC_MAX];
	struct vox_grid orig;           /* the object's original samples, empty if none */
	struct vox_dataset_info info;   /* how they became its voxels */
	/* region growing: the label set of the last `region` (in dst), the last image's mark */
	struct vox_volume *region;      /* NULL: none grown (or `region off`, or a new load) */
	uint8_t *mark;                  /* w*h: 1 where the region projects; NULL without */
	vox_root_result_fn on_result;
	void *on_result_arg;
};

/* The region's colour in saved images (docs/geometry.md "The region in its colour"). */
static const uint8_t root_region_colour[3] = { 255, 96, 0 };

/* The batch tools' defaults: voxrender's with no options (voxfilter's agree: threshold 0). */
static void root_defaults(struct vox_root_settings *s)
{
	struct vox_render_cli d;

	vox_render_cli_defaults(&d);
	memset(s, 0, sizeof(*s));
	s->mode = d.mode;
	s->method = d.method;
	s->cue = d.cue;
	s->slabs = d.slabs;
	s->skip_empty = d.skip_empty;
	s->threshold = d.threshold;
	s->step = 10;
	s->lod = true;
}

struct vox_root *vox_root_new(void)
{
	struct vox_root *r = vox_calloc(1, sizeof(*r));

	if (!r)
		return NULL;
	root_defaults(&r->s);
	r->lut = *vox_lut_builtin(0);
	r->record_fd = -1;
	vox_grid_init(&r->orig);
	return r;
}

/* Close the display (its quit answered: everything shown); a failure is a warning. */
static void root_detach(struct vox_root *r, struct vox_err *err)
{
	struct vox_err e = { 0 };

	if (vox_disp_close(r->disp, &e))
		vox_err_warn(err, "%.300s", e.msg);
	else if (e.warn[0])
		vox_err_warn(err, "%.300s", e.warn);
	r->disp = NULL;
	r->s.display[0] = '\0';
}

int vox_root_stop(struct vox_root *r, struct vox_err *err)
{
	int rc = vox_exec_close(r->x, err);

	r->x = NULL;
	root_detach(r, err);
	return rc;
}

void vox_root_free(struct vox_root *r)
{
	if (!r)
		return;
	vox_root_stop(r, NULL);
	vox_root_record(r, NULL, NULL);
	vox_volume_free(r->vol);
	vox_grid_release(&r->orig);
	vox_image_free(r->img);
	vox_free(r->pix);
	vox_volume_free(r->region);
	vox_free(r->mark);
	vox_free(r);
}

void vox_root_on_result(struct vox_root *r, vox_root_result_fn fn, void *arg)
{
	r->on_result = fn;
	r->on_result_arg = arg;
}

const uint8_t *vox_root_region_mark(const struct vox_root *r, uint8_t colour[3])
{
	if (colour)
		memcpy(colour, root_region_colour, sizeof(root_region_colour));
	return r->mark;
}

void vox_root_on_progress(struct vox_root *r, vox_root_progress_fn fn, void *arg)
{
	r->progress = (struct vox_progress){ fn, arg };
}

void vox_root_on_abort(struct vox_root *r, vox_root_abort_fn fn, void *arg)
{
	r->on_abort = fn;
	r->on_abort_arg = arg;
}

void vox_root_abort_flag(struct vox_root *r, const volatile sig_atomic_t *flag)
{
	r->abort_flag = flag;
}

bool vox_root_interrupted(const struct vox_root *r)
{
	return r->abort_flag && *r->abort_flag;
}

/* Between the slices of a long command: a key (on_abort) or a signal asks it to stop. */
static bool root_aborted(struct vox_root *r)
{
	return vox_root_interrupted(r) || (r->on_abort && r->on_abort(r->on_abort_arg));
}

const uint64_t *vox_root_histogram(const struct vox_root *r)
{
	return r->have_hist ? r->hist : NULL;
}

int vox_root_link_stats(const struct vox_root *r, struct vox_link_stats *st)
{
	struct vox_ctl *c = r->x ? vox_exec_ctl(r->x) : NULL;

	if (!c)
		return -ENOENT;
	vox_ctl_link_stats(c, st);
	return 0;
}

void vox_root_on_message(struct vox_root *r, vox_root_message_fn fn, void *arg)
{
	r->on_message = fn;
	r->on_message_arg = arg;
	if (r->x && vox_exec_ctl(r->x))
		vox_ctl_on_message(vox_exec_ctl(r->x), fn, arg);
}

void vox_root_on_warning(struct vox_root *r, vox_root_warning_fn fn, void *arg)
{
	r->on_warning = fn;
	r->on_warning_arg = arg;
}

bool vox_root_quitting(const struct vox_root *r)
{
	return r->quitting;
}

const struct vox_root_settings *vox_root_settings(const struct vox_root *r)
{
	return &r->s;
}

const uint8_t *vox_root_image(const struct vox_root *r, uint32_t *w, uint32_t *h)
{
	*w = r->w;
	*h = r->h;
	return r->pix;
}

const struct vox_lut *vox_root_lut(const struct vox_root *r)
{
	return &r->lut;
}

/* ---- where work runs ------------------------------------------------------ */

/* An executor for @vol where the settings say (a cluster, or here with method and slabs). */
static struct vox_exec *root_exec(const struct vox_root *r, const char *cluster,
				  struct vox_volume *vol, const struct vox_progress *progress,
				  struct vox_err *err)
{
	struct vox_err e = { 0 };
	struct vox_exec *x = cluster[0] ? vox_exec_cluster(cluster, vol, 0, progress, &e)
					: vox_exec_local_rate(vol, r->s.method, r->s.rate, r->s.slabs, err);

	/* a cluster's warning at its start (an insecure cluster file) is said at once */
	if (e.warn[0] && r->on_warning)
		r->on_warning(r->on_warning_arg, e.warn);
	else if (e.warn[0])
		vox_err_warn(err, "%.300s", e.warn);
	if (!x && cluster[0]) {
		vox_err_set(err, e.code ? e.code : -EIO, "%s", e.msg);
		return NULL;
	}
	if (x && cluster[0] && vox_exec_set_method(x, r->s.method, r->s.rate, err)) {
		vox_exec_close(x, NULL);
		return NULL;
	}
	if (x && vox_exec_ctl(x) && r->on_message)
		vox_ctl_on_message(vox_exec_ctl(x), r->on_message, r->on_message_arg);
	return x;
}

/* Swap in executor @x, closing the old one (its failure to stop in order is a warning). */
static void root_use(struct vox_root *r, struct vox_exec *x, struct vox_err *err)
{
	struct vox_err e = { 0 };

	if (vox_exec_close(r->x, &e))
		vox_err_warn(err, "the previous cluster did not stop in order: %s", e.msg);
	r->x = x;
}

/* The object's name for the display's parameter lines, with its window if it has one. */
static void root_desc(struct vox_root *r)
{
	char win[64] = "";

	if (r->s.windowed)
		snprintf(win, sizeof(win), " window %g:%g", r->s.window.lo, r->s.window.hi);
	/* the name is cut so that the window fits the 64 bytes the display shows */
	snprintf(r->shown_desc, sizeof(r->shown_desc), "%.*s%s",
		 (int)(64 > strlen(win) ? 64 - strlen(win) : 0), r->s.object, win);
}

static int need_object(const struct vox_root *r, struct vox_err *err)
{
	return r->vol ? 0 : vox_err_set(err, -ENOENT, "no object loaded (load SPEC first)");
}

/* ---- the display ------------------------------------------------------------ */

/*
 * After a display call: its complaints are warnings; a display that
 * failed is detached with a warning, and the root goes on without it.
 */
static void root_shown(struct vox_root *r, int rc, struct vox_err *e, struct vox_err *err)
{
	if (e->warn[0])
		vox_err_warn(err, "%.300s", e->warn);
	if (rc) {
		vox_err_warn(err, "%.300s (display detached)", e->msg);
		root_detach(r, NULL);
	}
}

/* The parameter lines and axis cross of the last render (they name the LUT in use). */
static int root_show_params(struct vox_root *r, struct vox_err *e)
{
	r->shown.desc = r->shown_desc;
	return vox_disp_params(r->disp, &r->shown, e);
}

/* The last image, and with a render its parameter lines and axis cross. */
static void root_show_image(struct vox_root *r, bool rendered, struct vox_err *err)
{
	struct vox_err e = { 0 };
	int rc;

	if (!r->disp || !r->pix)
		return;
	if (rendered && r->img && r->img_colour) {
		/* a colour transfer function's picture: in its own colours */
		uint8_t *rgb = vox_malloc((size_t)r->w * r->h * 3);

		rc = rgb ? 0 : vox_err_set(&e, -ENOMEM, "out of memory for a %ux%u RGB image", r->w,
					   r->h);
		if (rgb) {
			vox_image_final_rgb(r->img, rgb);
			rc = vox_disp_image_rgb(r->disp, rgb, r->w, r->h, &e);
			vox_free(rgb);
		}
	} else {
		rc = vox_disp_image(r->disp, r->pix, r->w, r->h, &e);
	}
	if (rc == 0 && rendered)
		rc = root_show_params(r, &e);
	root_shown(r, rc, &e, err);
}

/* The LUT in use: a built-in one selected, the root's own loaded; the lines name it. */
static void root_show_lut(struct vox_root *r, struct vox_err *err)
{
	struct vox_err e = { 0 };
	int rc;

	if (!r->disp)
		return;
	rc = vox_disp_lut(r->disp, &r->lut, r->s.lut < 4 ? (int)r->s.lut : -1, &e);
	if (rc == 0 && r->img)
		rc = root_show_params(r, &e);
	root_shown(r, rc, &e, err);
}

/*
 * A load under way: each slice goes to the display as the cluster takes
 * it, as the seed showed a load (here, where nothing is sent, all of them
 * once the object is in).
 */
struct root_loading {
	struct vox_root *r;
	const struct vox_volume *v;
	uint32_t shown;              /* slices shown so far */
	int rc;                      /* the display's failure */
	struct vox_err e;
};

static void root_show_slices(struct root_loading *ld, uint32_t upto)
{
	const struct vox_volume *v = ld->v;

	for (; ld->r->disp && ld->rc == 0 && ld->shown < upto; ld->shown++)
		ld->rc = vox_disp_slice(ld->r->disp, ld->shown,
					v->dst + (size_t)ld->shown * v->dx * v->dy, v->dx, v->dy,
					&ld->e);
}

static void root_loading_progress(void *arg, const char *what, uint32_t done, uint32_t total)
{
	struct root_loading *ld = arg;

	if (!strcmp(what, "load"))
		root_show_slices(ld, done);
	vox_progress_say(&ld->r->progress, what, done, total);
}

static int root_attach(struct vox_root *r, struct vox_disp *d, struct vox_err *err)
{
	root_detach(r, err);
	r->disp = d;
	snprintf(r->s.display, sizeof(r->s.display), "%s", vox_disp_spec(d));
	root_show_lut(r, err);
	root_show_image(r, r->img != NULL, err);
	return 0;
}

static int cmd_display(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	struct vox_disp *d;

	(void)argc;
	if (!strcmp(argv[1], "none")) {
		root_detach(r, err);
		return 0;
	}
	if (strlen(argv[1]) >= sizeof(r->s.display))
		return vox_err_set(err, -EINVAL, "'%.40s...': too long for a display spec", argv[1]);
	d = vox_disp_open(argv[1], err);
	return d ? root_attach(r, d, err) : err && err->code ? err->code : -EIO;
}

/* A cluster file's display statement, when no display is attached yet. */
static void root_file_display(struct vox_root *r, const char *spec, struct vox_err *err)
{
	struct vox_cluster *c;
	struct vox_disp *d;
	struct vox_err e = { 0 };

	if (r->disp || strncmp(spec, "file:", 5))
		return;
	c = vox_cluster_load(spec + 5, &e);
	if (c && c->has_display) {
		d = vox_disp_hop(&c->display, &e);
		if (d)
			root_attach(r, d, err);
		else
			vox_err_warn(err, "%.300s (no display)", e.msg);
	}
	vox_cluster_free(c);
}

/* Bring the destination set home from a cluster (the local backend works in place). */
static int root_fetch(struct vox_root *r, struct vox_err *err)
{
	return vox_exec_ctl(r->x) ? vox_exec_fetch(r->x, r->vol, &r->progress, err) : 0;
}

/*
 * Running boards (`cluster file:F`, voxnode --serve) serve one root session
 * at a time: a new session to them needs the old one ended first.  Its
 * results come home before (the object stays whole here).
 */
static int root_free_boards(struct vox_root *r, bool *freed, struct vox_err *err)
{
	struct vox_err e = { 0 };
	int ret;

	*freed = false;
	if (!r->x || strncmp(r->s.cluster, "file:", 5) != 0)
		return 0;
	ret = root_fetch(r, err);
	if (ret)
		return ret;
	if (vox_exec_close(r->x, &e))
		vox_err_warn(err, "the previous cluster did not stop in order: %s", e.msg);
	r->x = NULL;
	*freed = true;
	return 0;
}

/* After a failed new session: the object held goes back onto the boards, or stays here. */
static void root_rejoin_boards(struct vox_root *r, struct vox_err *err)
{
	struct vox_err e = { 0 };

	r->x = root_exec(r, r->s.cluster, r->vol, &r->progress, &e);
	if (r->x)
		return;
	vox_err_warn(err, "cluster %s: %s; the object stays in this process", r->s.cluster,
		     e.msg);
	r->s.cluster[0] = '\0';
	r->x = root_exec(r, "", r->vol, &r->progress, &e);
}

/*
 * @v becomes the object, sent to where the settings say (its slices shown on
 * the display as they go); @v is freed on failure and the object held stays.
 */
static int root_install(struct vox_root *r, struct vox_volume *v, struct vox_err *err)
{
	struct root_loading ld = { .r = r, .v = v };
	struct vox_progress shown = { root_loading_progress, &ld };
	struct vox_exec *x;
	bool freed;
	int ret = root_free_boards(r, &freed, err);

	if (ret) {
		vox_volume_free(v);
		return ret;
	}
	x = root_exec(r, r->s.cluster, v, &shown, err);
	root_show_slices(&ld, x ? v->dz : 0);
	if (r->disp)
		root_shown(r, ld.rc, &ld.e, err);
	if (!x) {
		vox_volume_free(v);
		if (freed)
			root_rejoin_boards(r, err);
		return err && err->code ? err->code : -EIO;
	}
	root_use(r, x, err);
	vox_volume_free(r->vol);
	vox_volume_free(r->region);   /* a new object: its region is to be grown again */
	r->region = NULL;
	r->vol = v;
	r->s.dx = v->dx;
	r->s.dy = v->dy;
	r->s.dz = v->dz;
	return 0;
}

/* The original samples @keep (may be empty) and how they became voxels, kept with the object. */
static void root_keep(struct vox_root *r, struct vox_grid *keep,
		      const struct vox_dataset_info *info)
{
	vox_grid_release(&r->orig);
	r->orig = *keep;
	vox_grid_init(keep);
	r->info = *info;
	r->s.windowed = info->windowed;
	r->s.window = info->window;
	r->s.have_orig = r->orig.data != NULL;
}

/* load's options after the spec: --spacing X,Y,Z and --window LO:HI, as voxrender's. */
static int load_opts(int argc, char **argv, struct vox_dataset_opts *o, struct vox_err *err)
{
	int ret = 0;

	memset(o, 0, sizeof(*o));
	for (int i = 2; ret == 0 && i < argc; i += 2) {
		if (i + 1 >= argc)
			return vox_err_set(err, -EINVAL, "load: %s wants a value", argv[i]);
		if (strcmp(argv[i], "--spacing") == 0) {
			ret = vox_dataset_parse_spacing("spacing", argv[i + 1], o, err);
		} else if (strcmp(argv[i], "--window") == 0) {
			ret = vox_window_parse("window", argv[i + 1], &o->window, err);
			o->have_window = ret == 0;
		} else {
			return vox_err_set(err, -EINVAL, "load: unknown option '%s' (--spacing X,Y,Z, "
					   "--window LO:HI)", argv[i]);
		}
	}
	return ret;
}

/* `load SPEC [--spacing X,Y,Z] [--window LO:HI]` */
static int cmd_load(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	struct vox_dataset_opts o;
	struct vox_dataset_info info;
	struct vox_dataset ds;
	struct vox_volume *v = NULL;
	struct vox_grid keep;
	int ret = load_opts(argc, argv, &o, err);

	vox_grid_init(&keep);
	if (ret == 0 && strlen(argv[1]) >= sizeof(r->s.object))
		ret = vox_err_set(err, -ENAMETOOLONG, "%s: name too long", argv[1]);
	if (ret == 0)
		ret = vox_dataset_parse(argv[1], VOX_DATASET_IN, &ds, err);
	if (ret == 0)
		ret = vox_dataset_read_keep(&ds, &o, &v, &info, &keep, err);
	if (ret == 0)
		ret = root_install(r, v, err);
	if (ret) {
		vox_grid_release(&keep);
		return ret;
	}
	root_keep(r, &keep, &info);
	snprintf(r->s.object, sizeof(r->s.object), "%s", argv[1]);
	return 0;
}

/*
 * `window LO:HI` or `window auto`: the object's voxels made again from the
 * original samples the root keeps, and sent to the nodes as a load is (what
 * was filtered since is gone: the voxels are the new window's).
 */
static int cmd_window(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	struct vox_dataset_info info;
	struct vox_volume *v = NULL;
	struct vox_window w;
	bool automatic = strcmp(argv[1], "auto") == 0;
	int ret = need_object(r, err);

	(void)argc;
	if (ret == 0 && !automatic)
		ret = vox_window_parse("window", argv[1], &w, err);
	if (ret)
		return ret;
	if (!r->orig.data)
		return vox_err_set(err, -EINVAL, "%s: its voxels are its values (8-bit samples, "
				   "raw, phantom or grabbed): no window to change", r->s.object);
	info = r->info;
	ret = vox_dataset_rewindow(&r->orig, automatic ? NULL : &w, &info, &v, err);
	if (ret == 0)
		ret = root_install(r, v, err);
	if (ret == 0) {
		r->info = info;
		r->s.windowed = true;
		r->s.window = info.window;
	}
	return ret;
}

/* `save-original FILE`: the original samples (16-bit stays 16-bit) with the file's spacing. */
static int cmd_save_original(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	struct vox_dataset out;
	int ret = need_object(r, err);

	(void)argc;
	if (ret == 0 && !r->orig.data)
		ret = vox_err_set(err, -EINVAL, "%s: its voxels are its values; save-object writes "
				  "them", r->s.object);
	if (ret == 0)
		ret = vox_dataset_parse(argv[1], VOX_DATASET_OUT, &out, err);
	return ret ? ret : vox_dataset_write_grid(&out, &r->orig, r->info.spacing, r->info.unit,
						    err);
}

/* The full-range histogram as text: a comment line, then "LOW-EDGE COUNT" a bin. */
static int root_hist_save(const char *path, const uint64_t bin[256], double lo, double hi,
			  struct vox_err *err)
{
	struct vox_outfile f;
	char line[128];
	int ret = vox_outfile_open(&f, path, err), n;

	if (ret)
		return ret;
	n = snprintf(line, sizeof(line), "# original values %.9g to %.9g, 256 bins of %.9g\n",
		     lo, hi, (hi - lo) / 256);
	ret = vox_outfile_write(&f, line, (size_t)n, err);
	for (int k = 0; k < 256 && ret == 0; k++) {
		n = snprintf(line, sizeof(line), "%.9g %llu\n", lo + (hi - lo) * k / 256,
			     (unsigned long long)bin[k]);
		ret = vox_outfile_write(&f, line, (size_t)n, err);
	}
	if (ret) {
		vox_outfile_abort(&f);
		return ret;
	}
	return vox_outfile_commit(&f, err);
}

/*
 * `histogram-original [FILE]`: 256 bins over the whole range of the original
 * values (the voxels' histogram sees only the window), shown like a
 * histogram and written as text.
 */
static int cmd_histogram_original(struct vox_root *r, int argc, char **argv,
				  struct vox_err *err)
{
	double lo, hi;
	int ret = need_object(r, err);

	if (ret == 0 && !r->orig.data)
		ret = vox_err_set(err, -EINVAL, "%s: its voxels are its values; histogram counts "
				  "them", r->s.object);
	if (ret == 0)
		ret = vox_window_histogram(&r->orig, r->hist, &lo, &hi, err);
	if (ret)
		return ret;
	r->have_hist = true;
	if (r->disp) {
		struct vox_err e = { 0 };

		root_shown(r, vox_disp_histogram(r->disp, r->hist, &e), &e, err);
	}
	return argc > 1 ? root_hist_save(argv[1], r->hist, lo, hi, err) : 0;
}

static int cmd_save_object(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	struct vox_dataset out;
	int ret = need_object(r, err);

	(void)argc;
	if (ret == 0)
		ret = vox_dataset_parse(argv[1], VOX_DATASET_OUT, &out, err);
	if (ret == 0)
		ret = vox_dataset_check(&out, r->vol, err);
	if (ret == 0)
		ret = root_fetch(r, err);
	return ret ? ret : vox_dataset_write(&out, r->vol, err);
}

/* Move the object to where @cluster says (its destination set goes with it). */
static int root_move(struct vox_root *r, const char *cluster, enum vox_method method,
		     uint32_t slabs, struct vox_err *err)
{
	struct vox_root_settings keep = r->s;
	struct vox_exec *x;
	int ret;

	if (!r->vol)
		return 0;
	ret = root_fetch(r, err);
	if (ret)
		return ret;
	r->s.method = method;
	r->s.slabs = slabs;
	x = root_exec(r, cluster, r->vol, &r->progress, err);
	r->s = keep;
	if (!x)
		return err && err->code ? err->code : -EIO;
	root_use(r, x, err);
	return 0;
}

static int cmd_cluster(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	const char *spec = strcmp(argv[1], "none") ? argv[1] : "";
	int ret;

	(void)argc;
	if (strlen(spec) >= sizeof(r->s.cluster))
		return vox_err_set(err, -EINVAL, "'%s': too long for a cluster spec", spec);
	if (spec[0] && r->s.slabs != 1)
		return vox_err_set(err, -EINVAL, "a cluster renders one slab per node (slabs %u)",
				   r->s.slabs);
	ret = root_move(r, spec, r->s.method, r->s.slabs, err);
	if (ret == 0) {
		snprintf(r->s.cluster, sizeof(r->s.cluster), "%s", spec);
		root_file_display(r, spec, err);
	}
	return ret;
}

/* ---- settings --------------------------------------------------------------- */

static int cmd_mode(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	int m = vox_mode_parse(argv[1]);

	(void)argc;
	if (m < 0)
		return vox_err_set(err, -EINVAL,
				   "'%s': not a mode (view, shade, integrate, layer, mip, minip, mean, cue, lit, "
				   "alpha)",
				   argv[1]);
	r->s.mode = (enum vox_mode)m;
	return 0;
}

/* tf FILE|ramp:LO:HI[:OPACITY][:RRGGBB] (and mode alpha) or tf off (the default function). */
static int cmd_tf(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	struct vox_tf tf;
	int ret;

	(void)argc;
	if (!strcmp(argv[1], "off")) {
		r->s.tf[0] = '\0';
		return 0;
	}
	if (strlen(argv[1]) >= sizeof(r->s.tf))
		return vox_err_set(err, -ENAMETOOLONG, "tf '%.40s...': too long", argv[1]);
	ret = vox_tf_parse(argv[1], &tf, err);
	if (ret)
		return ret;
	r->tf = tf;
	strcpy(r->s.tf, argv[1]);
	r->s.mode = VOX_MODE_ALPHA;
	return 0;
}

/* light X,Y,Z (towards the light, in object space) or light viewer (a headlight). */
static int cmd_light(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	(void)argc;
	if (!strcmp(argv[1], "viewer")) {
		memset(r->s.light, 0, sizeof(r->s.light));
		return 0;
	}
	return vox_render_cli_light("light", argv[1], r->s.light, err);
}

static int cmd_method(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	int m = vox_method_parse(argv[1]);
	int ret;

	(void)argc;
	if (m < 0)
		return vox_err_set(err, -EINVAL,
				   "'%s': not a method (forward, forward-half, splat, raycast, "
				   "raycast-linear, shear-warp, reference, reference-linear)", argv[1]);
	if (r->s.cluster[0])
		ret = r->x ? vox_exec_set_method(r->x, (enum vox_method)m, r->s.rate, err) : 0;
	else
		ret = root_move(r, "", (enum vox_method)m, r->s.slabs, err);
	if (ret == 0)
		r->s.method = (enum vox_method)m;
	return ret;
}

/* rate N: the ray casters' samples per unit of depth (0: the default), on either backend. */
static int cmd_rate(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	uint32_t n;
	int ret = vox_arg_uint("rate", argv[1], 0, VOX_METHOD_RATE_MAX, &n, err);

	(void)argc;
	if (ret == 0 && r->x)
		ret = vox_exec_set_method(r->x, r->s.method, n, err);
	if (ret == 0)
		r->s.rate = n;
	return ret;
}

static int cmd_slabs(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	uint32_t n;
	int ret = vox_arg_uint("slabs", argv[1], 1, VOX_DIM_MAX, &n, err);

	(void)argc;
	if (ret)
		return ret;
	if (r->s.cluster[0] && n != 1)
		return vox_err_set(err, -EINVAL, "%u: a cluster renders one slab per node", n);
	if (r->vol && n > r->vol->dz)
		return vox_err_set(err, -EINVAL, "%u: the volume has only %u slices", n, r->vol->dz);
	ret = r->s.cluster[0] ? 0 : root_move(r, "", r->s.method, n, err);
	if (ret == 0)
		r->s.slabs = n;
	return ret;
}

static int cmd_rot(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	double v[3];
	int ret = vox_arg_triple(argv[0], argv[1], v, err);

	(void)argc;
	if (ret)
		return ret;
	for (int i = 0; i < 3; i++)
		r->s.rot[i] = argv[0][0] == 't' ? r->s.rot[i] + v[i] : v[i];
	return 0;
}

static int cmd_step(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	(void)argc;
	return vox_arg_double("step", argv[1], 0.01, 180, &r->s.step, err);
}

/* threshold, zcut, cue, size: one unsigned setting each, in its range. */
static int cmd_uint(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	static const struct { const char *name; unsigned long max; } rows[] = {
		{ "threshold", 255 }, { "zcut", 2 * VOX_DIM_MAX }, { "cue", 100 },
		{ "size", 2 * VOX_DIM_MAX }, { "eye", VOX_EYE_MAX },
	};
	uint32_t *fields[] = { &r->s.threshold, &r->s.zcut, &r->s.cue, &r->s.size, &r->s.eye };

	(void)argc;
	for (size_t i = 0; i < sizeof(rows) / sizeof(rows[0]); i++)
		if (!strcmp(rows[i].name, argv[0]))
			return vox_arg_uint(rows[i].name, argv[1], 0, rows[i].max, fields[i], err);
	return -ENOENT;
}

static int yes_no(const char *what, const char *arg, bool *out, struct vox_err *err)
{
	if (!strcmp(arg, "yes") || !strcmp(arg, "on") || !strcmp(arg, "1"))
		*out = true;
	else if (!strcmp(arg, "no") || !strcmp(arg, "off") || !strcmp(arg, "0"))
		*out = false;
	else
		return vox_err_set(err, -EINVAL, "%s '%s': expected yes or no", what, arg);
	return 0;
}

static int cmd_flag(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	bool *flag = argv[0][0] == 'a' ? &r->s.add : argv[0][0] == 'l' ? &r->s.lod
				      : &r->s.skip_empty;

	(void)argc;
	return yes_no(argv[0], argv[1], flag, err);
}

static int cmd_voi(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	struct vox_voi voi;

	(void)argc;
	if (!strcmp(argv[1], "all")) {
		r->s.have_voi = false;
		return 0;
	}
	if (vox_arg_voi("voi", argv[1], &voi, err))
		return -EINVAL;
	r->s.voi = voi;
	r->s.have_voi = true;
	return 0;
}

/* The VOI of the settings on the loaded object, checked. */
static int root_voi(const struct vox_root *r, struct vox_voi *voi, struct vox_err *err)
{
	const struct vox_volume *v = r->vol;

	*voi = r->s.have_voi ? r->s.voi : vox_voi_all(v->dx, v->dy, v->dz);
	return vox_voi_check(voi, v->dx, v->dy, v->dz, err);
}

/* ---- images ---------------------------------------------------------------- */

static double now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

/*
 * Render @p by the settings' method, or when @coarse by its coarse one
 * (lod.h: the executor's method is switched for this one render and back;
 * a method without a coarse step renders in full).
 */
static int root_exec_render(struct vox_root *r, const struct vox_render_params *p, bool coarse,
			    struct vox_image *img, struct vox_err *err)
{
	enum vox_method cm;
	uint32_t crate;
	int ret;

	if (!coarse || !vox_lod_coarse(r->s.method, r->s.rate, p->mode, &cm, &crate))
		return vox_exec_render(r->x, p, r->s.rot, img, err);
	ret = vox_exec_set_method(r->x, cm, crate, err);
	if (ret)
		return ret;
	ret = vox_exec_render(r->x, p, r->s.rot, img, err);
	vox_exec_set_method(r->x, r->s.method, r->s.rate, NULL);   /* was accepted before */
	return ret;
}

/*
 * The region's mark for the image of @p (docs/geometry.md "The region in
 * its colour"): the label set rendered here, by the same method and view,
 * as a MIP above 0, so a pixel is marked where a ray of the render meets a
 * region voxel.  Replaces r->mark (NULL without a region or after a failed
 * render @rc); -ENOMEM if it could not be made.
 */
static int root_region_mark(struct vox_root *r, const struct vox_render_params *p, int rc)
{
	struct vox_render_params q = *p;
	struct vox_image *img;
	uint8_t *mark;
	int ret;

	vox_free(r->mark);
	r->mark = NULL;
	if (!r->region || rc)
		return 0;
	q.mode = VOX_MODE_MIP;
	q.threshold = 0;
	img = vox_image_new(q.view.w, q.view.h, q.mode);
	mark = vox_malloc((size_t)q.view.w * q.view.h);
	ret = img && mark ? 0 : -ENOMEM;
	if (ret == 0)
		ret = vox_local_render_rate(&q, r->s.method, r->s.rate, r->s.rot, r->region, 1, img,
					    NULL);
	if (ret == 0) {
		vox_image_final(img, mark);
		r->mark = mark;
		mark = NULL;
	}
	vox_image_free(img);
	vox_free(mark);
	return ret;
}

/*
 * Render with the settings into a new image; swapped in when it worked, or
 * when a lost node left it incomplete (-ENOLINK: shown, and the error says
 * which slices are missing; the session went on, the next frame is whole).
 */
static int root_render(struct vox_root *r, bool coarse, struct vox_err *err)
{
	struct vox_render_params p = { 0 };
	struct vox_image *img;
	uint8_t *pix;
	double t0;
	int ret = need_object(r, err);

	if (ret)
		return ret;
	p.mode = r->s.mode;
	p.threshold = (uint8_t)r->s.threshold;
	p.cue = (uint8_t)r->s.cue;
	memcpy(p.light, r->s.light, sizeof(p.light));
	p.eye = r->s.eye;
	p.zcut = r->s.zcut;
	p.skip_empty = r->s.skip_empty;
	p.tf = r->s.tf[0] ? &r->tf : NULL;
	ret = root_voi(r, &p.voi, err);
	if (ret == 0 && p.mode == VOX_MODE_ALPHA && r->s.cluster[0])
		ret = vox_err_set(err, -EINVAL, "mode alpha on a cluster: alpha renders here only "
				  "(cluster none; slabs N for slab compositing)");
	if (ret == 0 && p.mode == VOX_MODE_LIT && r->s.cluster[0] &&
	    r->s.method != VOX_METHOD_FORWARD)
		ret = vox_err_set(err, -EINVAL, "mode lit, method %s on a cluster: on a cluster lit "
				  "renders forward only (the ray casters' shading reads past the "
				  "one-slice halo)", vox_method_name(r->s.method));
	if (ret == 0)
		ret = vox_view_init(&p.view, r->vol->dx, r->vol->dy, r->vol->dz, r->s.rot[0],
				    r->s.rot[1], r->s.rot[2], r->s.size, err);
	if (ret)
		return ret;
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	pix = vox_malloc((size_t)p.view.w * p.view.h);
	if (!img || !pix) {
		vox_image_free(img);
		vox_free(pix);
		return vox_err_set(err, -ENOMEM, "out of memory for a %ux%u image", p.view.w,
				   p.view.h);
	}
	t0 = now_ms();
	ret = root_exec_render(r, &p, coarse, img, err);
	if (ret && ret != -ENOLINK) {
		vox_image_free(img);
		vox_free(pix);
		return ret;
	}
	vox_image_final(img, pix);
	r->s.last_ms = now_ms() - t0;
	if (root_region_mark(r, &p, ret) && ret == 0)
		ret = vox_err_set(err, -ENOMEM, "out of memory for the region's mark");
	r->s.coarse = coarse && vox_lod_coarse(r->s.method, r->s.rate, p.mode,
					       &(enum vox_method){ 0 }, &(uint32_t){ 0 });
	r->shown = (struct vox_disp_params){ .mode = p.mode, .threshold = p.threshold,
					     .zcut = p.zcut };
	memcpy(r->shown.rot, r->s.rot, sizeof(r->shown.rot));
	root_desc(r);
	vox_image_free(r->img);
	vox_free(r->pix);
	r->img = img;
	r->pix = pix;
	r->img_colour = p.mode == VOX_MODE_ALPHA && p.tf && p.tf->colour;
	r->w = p.view.w;
	r->h = p.view.h;
	return ret;
}

/* render [coarse] [MODE [ANGLES]]: coarse renders by the method's coarse step (lod.h). */
static int cmd_render(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	struct vox_root_settings keep = r->s;
	bool coarse = argc > 1 && !strcmp(argv[1], "coarse");
	int ret = 0;

	if (coarse) {
		argc--;
		argv++;
	}
	if (argc > 2 && !strcmp(argv[2], "coarse"))
		return vox_err_set(err, -EINVAL, "'coarse' comes first (render coarse [MODE [ANGLES]])");
	if (argc > 1)
		ret = cmd_mode(r, 2, argv, err);
	if (ret == 0 && argc > 2) {
		char *rot[2] = { "rot", argv[2] };
		ret = cmd_rot(r, 2, rot, err);
	}
	if (ret == 0 && argc > 3)
		ret = vox_err_set(err, -EINVAL, "'%s': too many arguments (render [coarse] [MODE [ANGLES]])",
				  argv[3]);
	if (ret == 0)
		ret = root_render(r, coarse, err);
	if (ret == -ENOLINK) {   /* incomplete, and said so: shown all the same */
		struct vox_err shown = { 0 };

		root_show_image(r, true, &shown);
	} else if (ret) {
		r->s = keep;
	} else {
		root_show_image(r, true, err);
	}
	return ret;
}

static int need_image(const struct vox_root *r, struct vox_err *err)
{
	return r->pix ? 0 : vox_err_set(err, -ENOENT, "no image rendered yet (render first)");
}

static int cmd_save(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	struct vox_outfile f;
	int ret = need_image(r, err);

	(void)argc;
	if (ret)
		return ret;
	if (strcmp(argv[0], "save-raw") && r->img && r->img_colour) {
		uint8_t *rgb = vox_malloc((size_t)r->w * r->h * 3);

		if (!rgb)
			return vox_err_set(err, -ENOMEM, "out of memory for a %ux%u RGB image", r->w,
					   r->h);
		vox_image_final_rgb(r->img, rgb);
		ret = vox_png_write_rgb(argv[1], rgb, r->w, r->h, err);
		vox_free(rgb);
		return ret;
	}
	if (strcmp(argv[0], "save-raw") && r->mark)
		return vox_png_write_marked(argv[1], r->pix, r->w, r->h, &r->lut, r->mark,
					    root_region_colour, err);
	if (strcmp(argv[0], "save-raw"))
		return vox_png_write_lut(argv[1], r->pix, r->w, r->h, &r->lut, err);
	ret = vox_outfile_open(&f, argv[1], err);
	if (ret == 0)
		ret = vox_outfile_write(&f, r->pix, (size_t)r->w * r->h, err);
	if (ret) {
		vox_outfile_abort(&f);
		return ret;
	}
	return vox_outfile_commit(&f, err);
}

static int cmd_lut(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	struct vox_lut lut;
	int ret;

	(void)argc;
	if (!strcmp(argv[0], "save-lut"))
		return vox_lut_save(argv[1], &r->lut, err);
	if (argv[1][0] >= '0' && argv[1][0] <= '3' && argv[1][1] == '\0') {
		r->lut = *vox_lut_builtin((unsigned)(argv[1][0] - '0'));
		r->s.lut = (unsigned)(argv[1][0] - '0');
		root_show_lut(r, err);
		return 0;
	}
	ret = vox_lut_load(argv[1], &lut, err);
	if (ret == 0) {
		r->lut = lut;
		r->s.lut = 4;
		root_show_lut(r, err);
	}
	return ret;
}

static int cmd_lut_entry(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	uint32_t i, c[3];
	const char *p = argv[2];
	unsigned long v;

	(void)argc;
	if (vox_arg_uint("lut-entry", argv[1], 0, 255, &i, err))
		return -EINVAL;
	for (int k = 0; k < 3; k++) {
		if (!vox_arg_scan_uint(&p, k < 2 ? ',' : '\0', 255, &v))
			return vox_err_set(err, -EINVAL, "'%s': expected R,G,B, each 0..255", argv[2]);
		c[k] = (uint32_t)v;
	}
	r->lut.r[i] = (uint8_t)c[0];
	r->lut.g[i] = (uint8_t)c[1];
	r->lut.b[i] = (uint8_t)c[2];
	r->s.lut = 4;
	root_show_lut(r, err);
	return 0;
}

static int cmd_load_image(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	uint8_t *pix;
	uint32_t w, h;
	unsigned channels;
	int ret = vox_png_read(argv[1], &pix, &w, &h, &channels, err);

	(void)argc;
	if (ret)
		return ret;
	if (channels != 1) {
		vox_free(pix);
		return vox_err_set(err, -EINVAL, "%s: an RGB PNG; the image is 8-bit grey values",
				   argv[1]);
	}
	vox_image_free(r->img);
	vox_free(r->pix);
	r->img = NULL;
	r->pix = pix;
	r->w = w;
	r->h = h;
	root_show_image(r, false, err);
	return 0;
}

/* ---- the grabber ------------------------------------------------------------- */

#define GRAB_FRAMES_MAX 1024u   /* as the display's grabber takes (tfg/grab.h) */

/* The display's grabber: @frames integrated into a new slice (*@pix, caller frees). */
static int root_grab(struct vox_root *r, const char *frames, uint8_t **pix, uint32_t *w,
		     uint32_t *h, struct vox_err *err)
{
	uint32_t n;

	if (vox_arg_uint("frames", frames, 1, GRAB_FRAMES_MAX, &n, err))
		return -EINVAL;
	if (!r->disp)
		return vox_err_set(err, -ENOENT, "no display attached (display SPEC first; "
				   "the grabber is the display's, voxtfg --grab)");
	return vox_disp_grab(r->disp, n, pix, w, h, err);
}

/*
 * @pix (w x h) fitted to a @dx x @dy slice @out: centre-cropped when it is
 * at least that large both ways, else scaled to it (nearest neighbour).
 */
static void fit_slice(const uint8_t *pix, uint32_t w, uint32_t h, uint8_t *out, uint32_t dx,
		      uint32_t dy)
{
	bool crop = w >= dx && h >= dy;
	uint32_t x0 = crop ? (w - dx) / 2 : 0, y0 = crop ? (h - dy) / 2 : 0;

	for (uint32_t y = 0; y < dy; y++)
		for (uint32_t x = 0; x < dx; x++) {
			uint32_t sx = crop ? x0 + x : (uint32_t)((uint64_t)x * w / dx);
			uint32_t sy = crop ? y0 + y : (uint32_t)((uint64_t)y * h / dy);

			out[(size_t)y * dx + x] = pix[(size_t)sy * w + sx];
		}
}

/* Slice @z of @v from a grab, fitted, shown on the display. */
static int root_grab_into(struct vox_root *r, struct vox_volume *v, uint32_t z, const char *frames,
			  struct vox_err *err)
{
	size_t at = (size_t)z * v->dx * v->dy;
	struct vox_err e = { 0 };
	uint8_t *pix;
	uint32_t w, h;
	int rc = root_grab(r, frames, &pix, &w, &h, err);

	if (rc)
		return rc;
	fit_slice(pix, w, h, v->src + at, v->dx, v->dy);
	memcpy(v->dst + at, v->src + at, (size_t)v->dx * v->dy);
	vox_free(pix);
	rc = vox_disp_slice(r->disp, z, v->src + at, v->dx, v->dy, &e);
	root_shown(r, rc, &e, err);
	return 0;
}

/* `grab N`: a slice of N frames becomes the image (save FILE writes it). */
static int cmd_grab(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	uint8_t *pix;
	uint32_t w, h;
	int rc = root_grab(r, argv[1], &pix, &w, &h, err);

	(void)argc;
	if (rc)
		return rc;
	vox_image_free(r->img);
	vox_free(r->pix);
	r->img = NULL;
	r->pix = pix;
	r->w = w;
	r->h = h;
	return 0;
}

/*
 * The object becomes @v where the settings say; @v is freed on failure.
 * Running boards are freed of the old session first (root_free_boards),
 * as `load` does.
 */
static int root_take(struct vox_root *r, struct vox_volume *v, const char *name,
		     struct vox_err *err)
{
	struct vox_exec *x;
	bool freed;
	int ret = root_free_boards(r, &freed, err);

	x = ret ? NULL : root_exec(r, r->s.cluster, v, &r->progress, err);
	if (!x) {
		if (v != r->vol)
			vox_volume_free(v);
		if (freed)
			root_rejoin_boards(r, err);
		return ret ? ret : err && err->code ? err->code : -EIO;
	}
	root_use(r, x, err);
	if (v != r->vol)
		vox_volume_free(r->vol);
	r->vol = v;
	/* grabbed voxels are their own values: the original samples no longer match */
	vox_grid_release(&r->orig);
	r->s.have_orig = false;
	r->s.windowed = false;
	snprintf(r->s.object, sizeof(r->s.object), "%s", name);
	r->s.dx = v->dx;
	r->s.dy = v->dy;
	r->s.dz = v->dz;
	return 0;
}

/* `grab-slice Z N`: slice Z of the object replaced by a grab of N frames. */
static int cmd_grab_slice(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	uint32_t z;
	int rc = need_object(r, err);

	(void)argc;
	if (rc)
		return rc;
	if (vox_arg_uint("slice", argv[1], 0, r->vol->dz - 1, &z, err))
		return -EINVAL;
	rc = root_fetch(r, err);
	if (rc == 0)
		rc = root_grab_into(r, r->vol, z, argv[2], err);
	return rc ? rc : root_take(r, r->vol, r->s.object, err);
}

/* The stage @steps further (between slices), or home (@home); a failure is the grab's. */
static int root_stage(struct vox_root *r, bool home, int32_t steps, struct vox_err *err)
{
	if (!r->disp)
		return vox_err_set(err, -ENOENT, "the display went");
	return home ? vox_disp_stage_home(r->disp, err) : vox_disp_stage_move(r->disp, steps, err);
}

/* The first grab of a volume: its slice size (the loaded object's, else the grabber's). */
static int grab_first(struct vox_root *r, const char *frames, uint32_t dz, struct vox_volume **out,
		      struct vox_err *err)
{
	struct vox_err e = { 0 };
	uint8_t *first = NULL;
	uint32_t w, h, dx, dy;
	int rc = root_grab(r, frames, &first, &w, &h, err);

	if (rc)
		return rc;
	dx = r->vol ? r->vol->dx : w;
	dy = r->vol ? r->vol->dy : h;
	rc = vox_volume_check_dims(dx, dy, dz, "grabbed volume", err);
	if (rc == 0 && !(*out = vox_volume_new(dx, dy, dz)))
		rc = vox_err_set(err, -ENOMEM, "no memory for a %ux%ux%u volume", dx, dy, dz);
	if (rc == 0) {
		fit_slice(first, w, h, (*out)->src, dx, dy);
		memcpy((*out)->dst, (*out)->src, (size_t)dx * dy);
		root_shown(r, vox_disp_slice(r->disp, 0, (*out)->src, dx, dy, &e), &e, err);
	}
	vox_free(first);
	return rc;
}

/*
 * `grab-volume DZ N [STEPS]`: a new object of DZ grabbed slices of N
 * frames each, shown as they come; the display's z-stage (if it has one)
 * moves STEPS (default 1) between slices and home at the end, also when
 * the acquisition fails half-way or is aborted (root_aborted, asked
 * before each move).
 */
static int cmd_grab_volume(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	struct vox_volume *v = NULL;
	uint32_t dz, steps = 1, aborted = 0;
	struct vox_err e = { 0 };
	char name[32];
	int rc, hrc;

	if (vox_arg_uint("slices", argv[1], 1, VOX_DIM_MAX, &dz, err) ||
	    (argc > 3 && vox_arg_uint("steps", argv[3], 0, 1000, &steps, err)))
		return -EINVAL;
	rc = grab_first(r, argv[2], dz, &v, err);
	for (uint32_t z = 1; rc == 0 && z < dz; z++) {
		vox_progress_say(&r->progress, "grab", z, dz);
		if (root_aborted(r)) {
			aborted = z;
			break;
		}
		rc = root_stage(r, false, (int32_t)steps, err);
		if (rc == 0)
			rc = root_grab_into(r, v, z, argv[2], err);
	}
	hrc = r->disp ? root_stage(r, true, 0, &e) : 0;
	if (rc == 0 && hrc)
		rc = vox_err_set(err, hrc, "the stage did not go home: %s", e.msg);
	if (rc == 0 && aborted)
		rc = vox_err_set(err, -ECANCELED, "aborted after %u of %u slices; the stage is home",
				 aborted, dz);
	if (rc) {
		vox_volume_free(v);
		return rc;
	}
	snprintf(name, sizeof(name), "grab:%u", dz);
	return root_take(r, v, name, err);
}

/* ---- filters ----------------------------------------------------------------- */

static int cmd_kernel(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	struct vox_kernel k;
	uint8_t t[256];
	int ret;

	(void)argc;
	if (strlen(argv[1]) >= sizeof(r->s.kernel))
		return vox_err_set(err, -ENAMETOOLONG, "%s: name too long", argv[1]);
	if (argv[0][0] == 'k') {
		ret = vox_kernel_load(argv[1], &k, err);
		if (ret)
			return ret;
		r->kernel = k;
		r->have_kernel = true;
		snprintf(r->s.kernel, sizeof(r->s.kernel), "%s", argv[1]);
		return 0;
	}
	ret = vox_table_load(argv[1], t, err);
	if (ret)
		return ret;
	memcpy(r->table, t, sizeof(t));
	r->have_table = true;
	snprintf(r->s.table, sizeof(r->s.table), "%s", argv[1]);
	return 0;
}

static int cmd_gamma(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	(void)argc;
	return vox_arg_double("gamma", argv[1], 0.01, 100, &r->s.gamma, err);
}

/* Every operation of @c has what it needs. */
static int chain_check(const struct vox_root *r, const struct vox_exec_chain *c,
		       struct vox_err *err)
{
	for (unsigned i = 0; i < c->nops; i++) {
		if (c->ops[i] == VOX_FILTER_CONV && !r->have_kernel)
			return vox_err_set(err, -EINVAL, "conv needs a kernel (kernel FILE)");
		if (c->ops[i] == VOX_EXEC_GAMMA && r->s.gamma == 0)
			return vox_err_set(err, -EINVAL, "gamma needs its value (gamma G)");
		if (c->ops[i] == VOX_EXEC_TABLE && !r->have_table)
			return vox_err_set(err, -EINVAL, "table needs a table file (table FILE)");
	}
	return 0;
}

static int cmd_filter(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	struct vox_exec_chain c = { .add = r->s.add, .gamma = r->s.gamma,
				    .threshold = (uint8_t)r->s.threshold };
	int ret = need_object(r, err);

	(void)argc;
	if (ret == 0)
		ret = vox_exec_parse_ops("filter", argv[1], &c, err);
	if (ret == 0)
		ret = chain_check(r, &c, err);
	if (ret == 0)
		ret = root_voi(r, &c.voi, err);
	if (ret)
		return ret;
	if (r->have_kernel)
		c.kernel = r->kernel;
	memcpy(c.table, r->table, sizeof(c.table));
	return vox_exec_run_chain(r->x, &c, err);
}

static int cmd_histogram(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	struct vox_histogram h = { { 0 } };
	struct vox_voi voi;
	int ret = need_object(r, err);

	if (ret == 0)
		ret = root_voi(r, &voi, err);
	if (ret == 0)
		ret = vox_exec_histogram(r->x, &voi, (uint8_t)r->s.threshold, h.bin, err);
	if (ret)
		return ret;
	memcpy(r->hist, h.bin, sizeof(r->hist));
	r->have_hist = true;
	if (r->disp) {
		struct vox_err e = { 0 };
		root_shown(r, vox_disp_histogram(r->disp, r->hist, &e), &e, err);
	}
	return argc > 1 ? vox_histogram_save(argv[1], &h, &voi, r->s.threshold, err) : 0;
}

/* ---- region growing and measurements --------------------------------------- */

static void root_result(struct vox_root *r, const char *line)
{
	if (r->on_result)
		r->on_result(r->on_result_arg, line);
}

#define ANSWER_WORDS 4

/*
 * A menu's answer comes as one quoted word ("12,30,40 100:255 26"): @out
 * gets @argv, or argv[0] and the answer's blank-separated words (copied
 * into @buf, so the command line stays as it was for --record), at most
 * ANSWER_WORDS - 1.  Returns the new argc.
 */
static int root_split_answer(int argc, char **argv, char *buf, size_t len,
			     char *out[ANSWER_WORDS])
{
	char *save = NULL;
	int n = 1;

	out[0] = argv[0];
	if (argc != 2 || !strpbrk(argv[1], " \t")) {
		for (int i = 1; i < argc && i < ANSWER_WORDS; i++)
			out[i] = argv[i];
		return argc < ANSWER_WORDS ? argc : ANSWER_WORDS;
	}
	snprintf(buf, len, "%s", argv[1]);
	for (char *w = strtok_r(buf, " \t", &save); w; w = strtok_r(NULL, " \t", &save)) {
		if (n == ANSWER_WORDS)
			return n + 1;   /* too many: the command says so */
		out[n++] = w;
	}
	return n;
}

/* "X,Y,Z": three whole voxel coordinates inside the object. */
static int root_point(const struct vox_root *r, const char *what, const char *arg,
		      uint32_t out[3], struct vox_err *err)
{
	const uint32_t d[3] = { r->vol->dx, r->vol->dy, r->vol->dz };
	double v[3];
	int ret = vox_arg_triple(what, arg, v, err);

	for (int a = 0; ret == 0 && a < 3; a++) {
		if (v[a] != (double)(uint32_t)v[a] || v[a] >= d[a])
			return vox_err_set(err, -EINVAL, "%s '%s': expected whole voxel coordinates "
					   "inside the %ux%ux%u object", what, arg, d[0], d[1], d[2]);
		out[a] = (uint32_t)v[a];
	}
	return ret;
}

/*
 * region X,Y,Z LO:HI [6|26]: grow the region where the object is (here or
 * on the cluster), report its measurements, and mark it in the renders
 * from now on; region off: no region.
 */
static int cmd_region(struct vox_root *r, int argc, char **words, struct vox_err *err)
{
	char buf[256], *argv[ANSWER_WORDS];
	struct vox_region_params p = { .connectivity = 6 };
	struct vox_measure_sums s;
	struct vox_volume *lab;
	struct vox_measure m;
	char line[512];
	uint32_t rounds;
	size_t len;
	double t0;
	int ret = need_object(r, err);

	if (ret)
		return ret;
	argc = root_split_answer(argc, words, buf, sizeof(buf), argv);
	if (argc > 4)
		return vox_err_set(err, -EINVAL, "too many arguments (X,Y,Z LO:HI [6|26], or off)");
	if (argc == 2 && !strcmp(argv[1], "off")) {
		vox_volume_free(r->region);
		r->region = NULL;
		return 0;
	}
	if (argc < 3)
		return vox_err_set(err, -EINVAL, "expected X,Y,Z LO:HI [6|26], or off");
	ret = root_point(r, "region", argv[1], p.seed, err);
	if (ret == 0)
		ret = vox_region_parse_range("region", argv[2], &p.lo, &p.hi, err);
	if (ret == 0 && argc > 3 && strcmp(argv[3], "6") && strcmp(argv[3], "26"))
		ret = vox_err_set(err, -EINVAL, "connectivity '%s': 6 or 26", argv[3]);
	if (ret == 0 && argc > 3)
		p.connectivity = (unsigned)atoi(argv[3]);
	if (ret == 0)
		ret = root_voi(r, &p.voi, err);
	if (ret)
		return ret;
	lab = vox_volume_new(r->vol->dx, r->vol->dy, r->vol->dz);
	if (!lab)
		return vox_err_set(err, -ENOMEM, "out of memory for the region's labels");
	t0 = now_ms();
	ret = vox_exec_region(r->x, &p, lab->dst, &s, &rounds, err);
	if (ret == 0)
		ret = vox_measure_finish(&s, r->vol->spacing, &m, err);
	if (ret) {
		vox_volume_free(lab);
		return ret;
	}
	vox_volume_dst_changed(lab);
	vox_volume_free(r->region);
	r->region = lab;
	if (vox_measure_format(&m, r->vol->unit, line, sizeof(line)) > 0) {
		len = strlen(line);
		snprintf(line + len, sizeof(line) - len, ", %u round%s, %.1f ms", rounds,
			 rounds == 1 ? "" : "s", now_ms() - t0);
		root_result(r, line);
	}
	return 0;
}

/* distance X,Y,Z X,Y,Z: between two voxel positions, in the object's unit. */
static int cmd_distance(struct vox_root *r, int argc, char **words, struct vox_err *err)
{
	char buf[256], *argv[ANSWER_WORDS];
	double a[3], b[3];
	char line[128];
	int ret = need_object(r, err);

	argc = root_split_answer(argc, words, buf, sizeof(buf), argv);
	if (ret == 0 && argc != 3)
		ret = vox_err_set(err, -EINVAL, "expected X,Y,Z X,Y,Z");
	if (ret == 0)
		ret = vox_arg_triple("distance", argv[1], a, err);
	if (ret == 0)
		ret = vox_arg_triple("distance", argv[2], b, err);
	if (ret)
		return ret;
	snprintf(line, sizeof(line), "distance: %.6g %s",
		 vox_measure_distance(a, b, r->vol->spacing), r->vol->unit[0] ? r->vol->unit : "voxels");
	root_result(r, line);
	return 0;
}

static int cmd_sets(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	int ret = need_object(r, err);

	(void)argc;
	if (ret)
		return ret;
	return argv[0][0] == 'r' && argv[0][2] == 'l' ? vox_exec_reload_orig(r->x, err)
						      : vox_exec_result_as_orig(r->x, err);
}

static int cmd_quit(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	(void)argc;
	(void)argv;
	r->quitting = true;
	return vox_root_stop(r, err);
}

/* ---- the language ----------------------------------------------------------- */

struct root_cmd {
	const char *name;
	int min, max;                 /* arguments after the name */
	int (*run)(struct vox_root *r, int argc, char **argv, struct vox_err *err);
};

static const struct root_cmd root_cmds[] = {
	{ "load", 1, 5, cmd_load },          { "save-object", 1, 1, cmd_save_object },
	{ "window", 1, 1, cmd_window },      { "save-original", 1, 1, cmd_save_original },
	{ "histogram-original", 0, 1, cmd_histogram_original },
	{ "cluster", 1, 1, cmd_cluster },    { "mode", 1, 1, cmd_mode },
	{ "method", 1, 1, cmd_method },      { "rot", 1, 1, cmd_rot },
	{ "turn", 1, 1, cmd_rot },           { "step", 1, 1, cmd_step },
	{ "threshold", 1, 1, cmd_uint },     { "zcut", 1, 1, cmd_uint },
	{ "cue", 1, 1, cmd_uint },           { "size", 1, 1, cmd_uint },
	{ "light", 1, 1, cmd_light },        { "eye", 1, 1, cmd_uint },
	{ "tf", 1, 1, cmd_tf },              /* issue 18 item 2 */
	{ "slabs", 1, 1, cmd_slabs },        { "skip", 1, 1, cmd_flag },
	{ "voi", 1, 1, cmd_voi },            { "render", 0, 3, cmd_render },
	{ "rate", 1, 1, cmd_rate },          { "lod", 1, 1, cmd_flag },
	{ "save", 1, 1, cmd_save },          { "save-raw", 1, 1, cmd_save },
	{ "lut", 1, 1, cmd_lut },            { "save-lut", 1, 1, cmd_lut },
	{ "add", 1, 1, cmd_flag },           { "kernel", 1, 1, cmd_kernel },
	{ "gamma", 1, 1, cmd_gamma },        { "table", 1, 1, cmd_kernel },
	{ "filter", 1, 1, cmd_filter },      { "histogram", 0, 1, cmd_histogram },
	{ "lut-entry", 2, 2, cmd_lut_entry }, { "load-image", 1, 1, cmd_load_image },
	{ "reload", 0, 0, cmd_sets },        { "result-as-orig", 0, 0, cmd_sets },
	{ "display", 1, 1, cmd_display },    { "quit", 0, 0, cmd_quit },
	{ "grab", 1, 1, cmd_grab },          { "grab-slice", 2, 2, cmd_grab_slice },
	{ "grab-volume", 2, 3, cmd_grab_volume },
	/* region growing and measurements */
	{ "region", 1, 3, cmd_region },      { "distance", 1, 2, cmd_distance },
};

int vox_root_record(struct vox_root *r, const char *path, struct vox_err *err)
{
	int fd = -1;

	if (path) {
		fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
		if (fd < 0)
			return vox_err_set(err, -errno, "%s: %s", path, strerror(errno));
	}
	if (r->record_fd >= 0)
		close(r->record_fd);
	r->record_fd = fd;
	return 0;
}

/* Append @argv as one line of the recorded script, each word quoted where it needs it. */
static void root_note(struct vox_root *r, int argc, char **argv)
{
	char line[LINE_MAX_ + 64];
	size_t n = 0;

	for (int i = 0; i < argc && n + 8 < sizeof(line); i++) {
		bool quote = !argv[i][0] || strpbrk(argv[i], " \t;#\"\\") != NULL;

		if (i)
			line[n++] = ' ';
		if (quote)
			line[n++] = '"';
		for (const char *p = argv[i]; *p && n + 4 < sizeof(line); p++) {
			if (quote && (*p == '"' || *p == '\\'))
				line[n++] = '\\';
			line[n++] = *p;
		}
		if (quote)
			line[n++] = '"';
	}
	line[n++] = '\n';
	if (write(r->record_fd, line, n) != (ssize_t)n)
		vox_root_record(r, NULL, NULL);   /* a full disk: stop recording, keep working */
}

static int root_exec_cmd(struct vox_root *r, int argc, char **argv, struct vox_err *err)
{
	struct vox_err e = { 0 };
	int ret;

	for (size_t i = 0; i < sizeof(root_cmds) / sizeof(root_cmds[0]); i++) {
		const struct root_cmd *c = &root_cmds[i];

		if (strcmp(c->name, argv[0]))
			continue;
		if ((argc - 1 < c->min || argc - 1 > c->max) && c->min == c->max)
			return vox_err_set(err, -EINVAL, "%s: takes %d argument%s, not %d", c->name,
					   c->max, c->max == 1 ? "" : "s", argc - 1);
		if (argc - 1 < c->min || argc - 1 > c->max)
			return vox_err_set(err, -EINVAL, "%s: takes %d to %d arguments, not %d",
					   c->name, c->min, c->max, argc - 1);
		ret = c->run(r, argc, argv, &e);
		if (e.warn[0])
			vox_err_warn(err, "%s: %.200s", c->name, e.warn);
		if (ret)
			return vox_err_set(err, ret, "%s: %.220s", c->name,
					   e.msg[0] ? e.msg : strerror(-ret));
		if (r->record_fd >= 0)
			root_note(r, argc, argv);
		return 0;
	}
	return vox_err_set(err, -EINVAL, "'%s': unknown command (docs/root.md)", argv[0]);
}

/*
 * Cut the next command off *@p into @buf as @argv words: blanks separate,
 * "quotes" keep blanks, ';' and '#' (with \" and \\ inside), ';' ends the
 * command, '#' the line.  Returns the word count (0 for an empty command),
 * -1 at the end of the line, or -EINVAL.
 */
static int root_words(const char **p, char *buf, size_t len, char **argv, struct vox_err *err)
{
	const char *s = *p;
	size_t n = 0;
	int argc = 0;

	if (!*s || *s == '#')
		return -1;
	while (*s && *s != ';' && *s != '#') {
		if (*s == ' ' || *s == '\t' || *s == '\r' || *s == '\n') {
			s++;
			continue;
		}
		if (argc == ARGS_MAX)
			return vox_err_set(err, -EINVAL, "more than %d words in one command",
					   ARGS_MAX - 1);
		argv[argc++] = buf + n;
		while (*s && *s != ' ' && *s != '\t' && *s != '\r' && *s != '\n' &&
		       *s != ';' && *s != '#') {
			if (*s == '"') {
				for (s++; *s && *s != '"'; s++) {
					if (*s == '\\' && (s[1] == '"' || s[1] == '\\'))
						s++;
					if (n + 1 < len)
						buf[n++] = *s;
				}
				if (*s != '"')
					return vox_err_set(err, -EINVAL, "unterminated quote");
				s++;
			} else if (n + 1 < len) {
				buf[n++] = *s++;
			} else {
				s++;
			}
		}
		if (n + 1 >= len)
			return vox_err_set(err, -E2BIG, "command longer than %zu bytes", len - 1);
		buf[n++] = '\0';
	}
	*p = *s == ';' ? s + 1 : s;
	return argc;
}

int vox_root_run(struct vox_root *r, const char *line, struct vox_err *err)
{
	const char *p = line;

	while (!r->quitting) {
		char buf[LINE_MAX_], *argv[ARGS_MAX];
		int argc = root_words(&p, buf, sizeof(buf), argv, err), ret;

		if (argc < 0)
			return argc == -1 ? 0 : argc;
		if (argc == 0)
			continue;
		if (vox_root_interrupted(r))
			return vox_err_set(err, -EINTR, "%s: interrupted (a signal came)", argv[0]);
		ret = root_exec_cmd(r, argc, argv, err);
		if (ret)
			return ret;
	}
	return 0;
}

int vox_root_run_file(struct vox_root *r, const char *path, struct vox_err *err)
{
	char *text, *line, *next;
	size_t len;
	unsigned no = 0;
	int ret = vox_infile_read(path, SCRIPT_MAX, &text, &len, err);

	if (ret)
		return ret;
	for (line = text; line && !r->quitting; line = next) {
		struct vox_err e = { 0 };

		next = strchr(line, '\n');
		if (next)
			*next++ = '\0';
		no++;
		ret = vox_root_run(r, line, &e);
		if (e.warn[0])
			vox_err_warn(err, "%.100s:%u: %.140s", path, no, e.warn);
		if (ret) {
			vox_err_set(err, ret, "%.100s:%u: %.140s", path, no, e.msg);
			break;
		}
	}
	vox_free(text);
	return ret;
}
