/*
 * display.h - the root's end of a display (the seed's TFG; tfg/ holds the
 * display itself, docs/display.md): what the root and voxrender show
 * there, sent as tfg.* messages over a link (docs/protocol.md).
 *
 * Specs (voxroot --display, voxrender --display, the root's `display`):
 *   tcp:HOST:PORT        a voxtfg listening there (voxtfg --listen)
 *   uart:DEV[,BAUD][,rtscts]  a voxtfg on a serial cable (default 115200 baud)
 *   png:FILE[,WxH]       a display in this process, written to FILE at the
 *   fbdev:PATH           end / on a framebuffer: a pair link and a thread
 *                        running the display's server loop (tfg/server.h)
 * or a cluster file's display statement (vox_disp_hop).
 *
 * A display opened shows the layout's logo and grey reference bar at once.
 * Commands are sent without waiting for an answer (the display answers
 * only tfg.send.* and bad input); a `message` the display sent back is
 * collected before the next command and at close and returned as a
 * warning in @err (e.g. "display: tfg.load.image: rows 0..900 beyond the
 * 800-row screen").  vox_disp_close sends quit and waits for its echo,
 * so everything sent before has been drawn (and a png written) when it
 * returns.
 *
 * LUTs: the display holds four tables.  A built-in table n (0..3) is
 * selected in slot n; a table of the root's own (a LUT file, an edited
 * entry) is loaded into the slot in use and selected there; a slot so
 * overwritten is loaded with its built-in table again before it is
 * selected next.
 *
 * Every call returns 0 or a negative errno with a message naming the
 * display; after a failed send the display is broken (its link is) and
 * every later call fails at once with -ECONNRESET.
 * Threading: one thread at a time per display.
 */
#ifndef VOX_ROOT_DISPLAY_H
#define VOX_ROOT_DISPLAY_H

#include <stdint.h>

#include "common/cluster.h"
#include "common/error.h"
#include "common/geometry.h"
#include "common/lut.h"

#define VOX_DISP_BAUD_DEFAULT 115200u

struct vox_disp;

/*
 * Open the display @spec (above) and say hello.  Returns NULL with errno
 * and a message naming the spec ("display udp:x: not tcp:HOST:PORT,
 * uart:DEV[,BAUD][,rtscts], png:FILE[,WxH] or fbdev:PATH").  Free with
 * vox_disp_close.
 */
struct vox_disp *vox_disp_open(const char *spec, struct vox_err *err);

/* The display of a cluster file's display statement (tcp or uart; cluster.h). */
struct vox_disp *vox_disp_hop(const struct vox_cluster_hop *hop, struct vox_err *err);

/* The spec it was opened with ("tcp:10.0.0.20:7100" for a cluster file's). */
const char *vox_disp_spec(const struct vox_disp *d);

/* A colour result, w x h RGB pixels (3 bytes each): tfg.load.image.rgb (v2). */
int vox_disp_image_rgb(struct vox_disp *d, const uint8_t *rgb, uint32_t w, uint32_t h,
		       struct vox_err *err);

/* A rendered (or loaded) image, w x h 8-bit pixels: tfg.load.image. */
int vox_disp_image(struct vox_disp *d, const uint8_t *pix, uint32_t w, uint32_t h,
		   struct vox_err *err);

/* What the display writes beside a render. */
struct vox_disp_params {
	double rot[3];              /* degrees about x, y, z */
	enum vox_mode mode;
	uint8_t threshold;
	uint32_t zcut;
	const char *desc;           /* the object's name (cut to 64 bytes), NULL: none */
};

/* The parameter lines and the axis cross of @p (tfg.load.params; the LUT is the slot in use). */
int vox_disp_params(struct vox_disp *d, const struct vox_disp_params *p, struct vox_err *err);

/* Slice @z (dx x dy voxels) of an object being loaded: tfg.load.slice. */
int vox_disp_slice(struct vox_disp *d, uint32_t z, const uint8_t *data, uint32_t dx, uint32_t dy,
		   struct vox_err *err);

/*
 * Grab: the display integrates @frames frames of its grabber into a slice
 * (tfg.snapshot.grab, shown where a slice goes) and sends it back
 * (tfg.send.slice).  On success *@pix is a new buffer of *@w * *@h bytes
 * (caller frees with vox_free).  A display without a grabber, or whose
 * grab failed, answers with a `message`: -EIO with its text ("display
 * tcp:...: tfg.snapshot.grab: libcamera: no camera"); -ETIMEDOUT if no
 * slice came within 10 s plus 100 ms a frame.
 */
int vox_disp_grab(struct vox_disp *d, uint32_t frames, uint8_t **pix, uint32_t *w, uint32_t *h,
		  struct vox_err *err);

/*
 * The display's z-stage: @steps steps up (down if negative), then its
 * settle time (tfg.stage.move); back where it started (tfg.stage.home).
 * A display without a stage ignores both.
 */
int vox_disp_stage_move(struct vox_disp *d, int32_t steps, struct vox_err *err);
int vox_disp_stage_home(struct vox_disp *d, struct vox_err *err);

/* A histogram, plotted scaled to 255: tfg.load.histogram. */
int vox_disp_histogram(struct vox_disp *d, const uint64_t bins[256], struct vox_err *err);

/*
 * Show through @lut: @builtin 0..3 for vox_lut_builtin(@builtin) (selected
 * in its slot), -1 for a table of the caller's own (loaded into the slot
 * in use).  tfg.select.lut / tfg.load.lut, see the file comment.
 */
int vox_disp_lut(struct vox_disp *d, const struct vox_lut *lut, int builtin, struct vox_err *err);

/* The slot in use, 0..3. */
unsigned vox_disp_slot(const struct vox_disp *d);

/*
 * Send quit, wait for its echo (at most 30 s per message), stop an
 * in-process display (its png is written) and free @d.  Returns 0, or a
 * negative errno with a message when the display did not end in order;
 * messages it sent are warnings in @err.  NULL: returns 0.
 */
int vox_disp_close(struct vox_disp *d, struct vox_err *err);

#endif
