/*
 * root.h - the root controller's state and its one command language
 * (docs/root.md): what the menus, scripts (`voxroot -c`, `--script`) and
 * the autopilot all speak.
 *
 * A root holds the current object (a volume, as loaded, on the executor:
 * this process or a cluster), the settings every render and filter uses,
 * and the last rendered image with the active LUT.  A command line is one
 * or more commands separated by ';' (a '#' starts a comment; arguments
 * with blanks are "quoted", with \" and \\ inside).  Each command is
 * checked whole before it acts, and a failed command leaves the state as
 * it was: the object held, the settings, the image.
 *
 * Messages that nodes send on their own reach the message callback.
 * Threading: one thread at a time per root.
 */
#ifndef VOX_ROOT_H
#define VOX_ROOT_H

#include <signal.h>
#include <stdbool.h>
#include <stdint.h>

#include "common/error.h"
#include "common/geometry.h"
#include "common/lut.h"
#include "common/progress.h"
#include "common/window.h"
#include "local.h"

struct vox_root;

#define VOX_ROOT_SPEC_MAX 512

/* The settings, for the console to show (read-only to callers). */
struct vox_root_settings {
	char object[VOX_ROOT_SPEC_MAX];  /* the loaded object's spec, "" if none */
	uint32_t dx, dy, dz;             /* its size (0 if none) */
	bool windowed;                   /* its voxels are its values through a window: */
	struct vox_window window;        /* that window (load --window, window LO:HI|auto) */
	bool have_orig;                  /* the root keeps its original samples (window.h) */
	char cluster[VOX_ROOT_SPEC_MAX]; /* where work runs: a cluster spec, "" for this process */
	char display[VOX_ROOT_SPEC_MAX]; /* where results are shown (display.h), "" for nowhere */
	enum vox_mode mode;
	enum vox_method method;
	uint32_t rate;                   /* ray casters' samples per unit of depth, 0 = the default */
	bool lod;                        /* the console's rotate state renders coarse while keys repeat */
	bool coarse;                     /* the last frame is a coarse one (`render coarse`, lod.h) */
	double rot[3];                   /* degrees about x, y, z */
	double step;                     /* degrees per arrow key in the rotate state */
	uint32_t threshold;              /* renders, histograms and equalisation */
	uint32_t zcut, cue, size, slabs;
	uint32_t eye;                    /* perspective eye distance (ray casters), 0 = parallel */
	int16_t light[3];                /* lit mode's light, unit VOX_LIGHT_ONE; 0,0,0 = the viewer's */
	bool skip_empty;
	bool have_voi;
	struct vox_voi voi;
	unsigned lut;                    /* 0..3 the seed's tables; 4 one loaded from a file */
	bool add;                        /* edge filters add to the voxel */
	double gamma;
	char kernel[VOX_ROOT_SPEC_MAX];  /* conv kernel file, "" if none */
	char table[VOX_ROOT_SPEC_MAX];   /* grey table file, "" if none */
	double last_ms;                  /* the last render's time */
	/* -- issue 18 item 2: transparency -- */
	char tf[VOX_ROOT_SPEC_MAX];      /* alpha mode's transfer function spec, "" the default */
};

/*
 * Progress of a long command on a cluster, slice by slice (common/progress.h):
 * `load` sends the slices ("load"), `save-object` fetches them ("fetch").
 * Called from the thread running the command.
 */
typedef vox_progress_fn vox_root_progress_fn;

/* Called for each text a node sends on its own: its wire id, sender name and text. */
typedef void (*vox_root_message_fn)(void *arg, uint16_t node, const char *sender,
				    const char *text);

/*
 * Called with the warning of a cluster the root starts or connects to (an
 * insecure cluster file: docs/reliability.md), at each start, instead of
 * keeping it in the command's error.
 */
typedef void (*vox_root_warning_fn)(void *arg, const char *text);

/*
 * Called with each line of results a command reports (`region`'s
 * measurements, `distance`), without a newline.  NULL: not reported.
 */
typedef void (*vox_root_result_fn)(void *arg, const char *line);
void vox_root_on_result(struct vox_root *r, vox_root_result_fn fn, void *arg);

/*
 * The last image's region mark (docs/geometry.md "The region in its
 * colour"): w*h bytes, 1 where the grown region projects, or NULL when no
 * region is grown; its colour into @colour (3 bytes) if not NULL.
 */
const uint8_t *vox_root_region_mark(const struct vox_root *r, uint8_t colour[3]);

/* A root with nothing loaded, everything at the batch tools' defaults; NULL with errno. */
struct vox_root *vox_root_new(void);

/* Quit the cluster (if any) and free; NULL is a no-op. */
void vox_root_free(struct vox_root *r);

void vox_root_on_message(struct vox_root *r, vox_root_message_fn fn, void *arg);

void vox_root_on_progress(struct vox_root *r, vox_root_progress_fn fn, void *arg);

/* Where cluster warnings go as they happen (NULL: into the command's error, as before). */
void vox_root_on_warning(struct vox_root *r, vox_root_warning_fn fn, void *arg);

/*
 * Aborting a long command (docs/grabber.md): @fn is asked, without
 * blocking, between the slices of a `grab-volume` (the console: was Esc
 * or q pressed?); true stops it there.  @flag (main's, from
 * vox_front_stop_on_signals: SIGINT/SIGTERM/SIGHUP) is looked at in the
 * same places and also between the commands of a line and the lines of
 * a script, which stop when it is set.  An aborted grab-volume still
 * sends the stage home and fails with -ECANCELED ("aborted after K of DZ
 * slices; the stage is home"), leaving the object as it was; an
 * interrupted line fails with -EINTR.  NULL: not asked.
 */
typedef bool (*vox_root_abort_fn)(void *arg);
void vox_root_on_abort(struct vox_root *r, vox_root_abort_fn fn, void *arg);
void vox_root_abort_flag(struct vox_root *r, const volatile sig_atomic_t *flag);

/* The abort flag is set (a signal came): the console ends, the program stops in order. */
bool vox_root_interrupted(const struct vox_root *r);

/*
 * Run one command line.  Stops at the first failing command: returns its
 * negative errno with @err naming the command and what was wrong.  After
 * `quit`, the rest of the line is not run and vox_root_quitting is true.
 */
int vox_root_run(struct vox_root *r, const char *line, struct vox_err *err);

/*
 * Run a script file: every line, stopping at the first error, which is
 * named with its line ("demo.vox:3: render: ...").
 */
int vox_root_run_file(struct vox_root *r, const char *path, struct vox_err *err);

/*
 * From now on write every command that succeeds to @path (truncated), one
 * a line, its words quoted as needed: a script that replays the session
 * to the same files (`voxroot --script`).  NULL stops recording.  Returns
 * 0 or a negative errno naming the file.
 */
int vox_root_record(struct vox_root *r, const char *path, struct vox_err *err);

bool vox_root_quitting(const struct vox_root *r);

const struct vox_root_settings *vox_root_settings(const struct vox_root *r);

/*
 * The last rendered image as 8-bit pixels (w x h; NULL if none yet) and
 * the active LUT, for previews and the display.
 */
const uint8_t *vox_root_image(const struct vox_root *r, uint32_t *w, uint32_t *h);
const struct vox_lut *vox_root_lut(const struct vox_root *r);

/* The last histogram (`histogram [FILE]`), 256 bins; NULL if none yet. */
const uint64_t *vox_root_histogram(const struct vox_root *r);

/*
 * Frames and bytes on the root's link to the cluster so far (link.h's
 * counters).  Returns 0, or -ENOENT when work runs in this process.
 */
struct vox_link_stats;
int vox_root_link_stats(const struct vox_root *r, struct vox_link_stats *st);

/*
 * Quit the cluster in order and reap its boards, if one runs, and close
 * the display, if one is attached.  Returns 0, or a negative errno with
 * @err saying what did not stop in order.
 */
int vox_root_stop(struct vox_root *r, struct vox_err *err);

#endif
