/*
 * gif.h - an animated GIF of rendered frames (a voxrender --frames
 * turntable), through giflib.
 *
 * The frames are 8-bit images shown through one LUT, which becomes the
 * GIF's 256-colour palette exactly (no quantisation: a pixel value is its
 * palette index).  Every frame is shown for the same delay, and the
 * animation loops forever (the NETSCAPE2.0 extension).  Built in memory
 * and written whole.
 *
 * Threading: reentrant; an animation belongs to one thread.
 */
#ifndef VOX_GIF_H
#define VOX_GIF_H

#include <stdint.h>

#include "error.h"
#include "lut.h"

struct vox_gif;

/*
 * A new animation shown through @lut (NULL: grey), each frame for @delay_cs
 * hundredths of a second.  NULL with errno ENOMEM.  Free with vox_gif_free.
 */
struct vox_gif *vox_gif_new(const struct vox_lut *lut, unsigned delay_cs);

/*
 * Append the @w x @h frame @pix; every frame has the first one's size.
 * Returns 0 or -EINVAL (size 0, above 65535, or another size than the first),
 * -ENOMEM, -EIO (giflib) with a message.
 */
int vox_gif_add(struct vox_gif *g, const uint8_t *pix, uint32_t w, uint32_t h,
		struct vox_err *err);

/*
 * Finish and write the animation to @path (whole or not at all; "-":
 * standard output).  -EINVAL if no frame was added.  @g is freed either way.
 */
int vox_gif_save(struct vox_gif *g, const char *path, struct vox_err *err);

/* Free without writing; NULL is a no-op. */
void vox_gif_free(struct vox_gif *g);

#endif
