/*
 * grab.h - the display node's frame grabber: a source of 8-bit grey frames
 * of one size behind one ops table (grab_synth.c: a generated scene with a
 * known noise level; grab_files.c: a folder of images; grab_libcamera.cpp:
 * a camera through libcamera), and the frame integration the seed's
 * grabber did (the rounded mean of N frames).
 *
 * Sources, by spec (voxtfg --grab SPEC):
 *   synth[:WxH][,noise=S][,seed=N]  a fixed scene (grey 32..223) plus
 *        Gaussian noise of standard deviation S grey levels (default 8,
 *        0..40), from a seeded generator: the same seed gives the same
 *        frames.  Default 256x256, seed 1.
 *   files:DIR  the 8-bit slices of DIR (slices.h: PNG, PGM, TIFF, natural
 *        order), one per frame, round and round.
 *   libcamera[:ID]  the camera ID (default the first), its stream's Y plane.
 *
 * A frame is width * height bytes, row-major.  vox_grab_start begins a
 * capture (a camera streams from now on), vox_grab_frame waits for the next
 * frame, vox_grab_stop ends the capture; vox_grab_frame outside a capture
 * starts one first.  vox_grab_integrate is the snapshot: start, N frames
 * summed exactly, stop, and (sum + N/2) / N per pixel.
 *
 * Errors: 0 or a negative errno with a message in @err:
 *   -EINVAL   a spec that does not parse (the message names what)
 *   -ENODEV   no camera ("no camera"), or no camera of that ID
 *   -ENOENT   a folder without slices
 *   -ENOTSUP  a source not built in (libcamera without the library)
 *   -EIO      a capture that failed; -ETIMEDOUT a frame that did not come
 * A grabber is used by one thread at a time.
 */
#ifndef VOX_TFG_GRAB_H
#define VOX_TFG_GRAB_H

#include <stdint.h>

#include "common/error.h"

#define VOX_GRAB_FRAMES_MAX 1024u   /* frames one snapshot may integrate */
#define VOX_GRAB_DIM_MAX    4096u

struct vox_grab;

/* What a backend provides; @priv is its own state. */
struct vox_grab_ops {
	const char *name;
	int (*start)(void *priv, struct vox_err *err);
	/* the next frame into @out (w * h bytes) */
	int (*frame)(void *priv, uint8_t *out, struct vox_err *err);
	void (*stop)(void *priv);
	void (*close)(void *priv);
};

/*
 * A grabber on @ops with state @priv (closed with ops->close on failure
 * too) giving @w x @h frames.  NULL with errno ENOMEM (or EINVAL for a
 * size of 0 or above VOX_GRAB_DIM_MAX) and a message.
 */
struct vox_grab *vox_grab_new(const struct vox_grab_ops *ops, void *priv, uint32_t w, uint32_t h,
			      struct vox_err *err);

/* A grabber for @spec (above).  NULL with errno set and a message. */
struct vox_grab *vox_grab_open(const char *spec, struct vox_err *err);

/* The backends' constructors, for vox_grab_open (and tests).  @args: the spec after "name:". */
struct vox_grab *vox_grab_synth_open(const char *args, struct vox_err *err);
struct vox_grab *vox_grab_files_open(const char *dir, struct vox_err *err);
struct vox_grab *vox_grab_libcamera_open(const char *id, struct vox_err *err);

/* Stop any capture and free @g.  NULL: no-op. */
void vox_grab_free(struct vox_grab *g);

uint32_t vox_grab_width(const struct vox_grab *g);
uint32_t vox_grab_height(const struct vox_grab *g);
const char *vox_grab_name(const struct vox_grab *g);
/* Frames delivered so far (every vox_grab_frame, and those of integrations). */
uint64_t vox_grab_frames(const struct vox_grab *g);

int vox_grab_start(struct vox_grab *g, struct vox_err *err);
int vox_grab_frame(struct vox_grab *g, uint8_t *out, struct vox_err *err);
void vox_grab_stop(struct vox_grab *g);

/*
 * tfg.snapshot.grab: the rounded mean of @n frames (1..VOX_GRAB_FRAMES_MAX;
 * -EINVAL otherwise) into @out (w * h bytes): (sum + n / 2) / n exactly.
 * Starts and stops a capture unless one is running.
 */
int vox_grab_integrate(struct vox_grab *g, unsigned n, uint8_t *out, struct vox_err *err);

#endif
