/*
 * grab.c - the grabber's generic half (grab.h): the spec, the capture's
 * state, and frame integration.
 *
 * Integration sums into 32-bit counters: 1024 frames of 255 fit with room
 * to spare, so the mean is exact and rounded once, at the end.
 */
#include "grab.h"

#include <errno.h>
#include <stdbool.h>
#include <string.h>

#include "common/alloc.h"

struct vox_grab {
	const struct vox_grab_ops *ops;
	void *priv;
	uint32_t w, h;
	bool running;
	uint64_t frames;
	uint32_t *sum;      /* w * h, for integration */
	uint8_t *frame;     /* w * h, one frame being added */
};

struct vox_grab *vox_grab_new(const struct vox_grab_ops *ops, void *priv, uint32_t w, uint32_t h,
			      struct vox_err *err)
{
	struct vox_grab *g;

	if (!w || !h || w > VOX_GRAB_DIM_MAX || h > VOX_GRAB_DIM_MAX) {
		ops->close(priv);
		vox_err_set(err, -EINVAL, "grab: frame size %ux%u (1..%u each)", w, h,
			    VOX_GRAB_DIM_MAX);
		errno = EINVAL;
		return NULL;
	}
	g = vox_calloc(1, sizeof(*g));
	if (g) {
		g->sum = vox_malloc((size_t)w * h * sizeof(*g->sum));
		g->frame = vox_malloc((size_t)w * h);
	}
	if (!g || !g->sum || !g->frame) {
		if (g) {
			vox_free(g->sum);
			vox_free(g->frame);
		}
		vox_free(g);
		ops->close(priv);
		vox_err_set(err, -ENOMEM, "grab: no memory for %ux%u frames", w, h);
		errno = ENOMEM;
		return NULL;
	}
	*g = (struct vox_grab){ ops, priv, w, h, false, 0, g->sum, g->frame };
	return g;
}

void vox_grab_free(struct vox_grab *g)
{
	if (!g)
		return;
	vox_grab_stop(g);
	g->ops->close(g->priv);
	vox_free(g->sum);
	vox_free(g->frame);
	vox_free(g);
}

uint32_t vox_grab_width(const struct vox_grab *g) { return g->w; }
uint32_t vox_grab_height(const struct vox_grab *g) { return g->h; }
const char *vox_grab_name(const struct vox_grab *g) { return g->ops->name; }
uint64_t vox_grab_frames(const struct vox_grab *g) { return g->frames; }

int vox_grab_start(struct vox_grab *g, struct vox_err *err)
{
	int rc;

	if (g->running)
		return 0;
	rc = g->ops->start(g->priv, err);
	g->running = rc == 0;
	return rc;
}

int vox_grab_frame(struct vox_grab *g, uint8_t *out, struct vox_err *err)
{
	int rc = vox_grab_start(g, err);

	if (rc == 0)
		rc = g->ops->frame(g->priv, out, err);
	if (rc == 0)
		g->frames++;
	return rc;
}

void vox_grab_stop(struct vox_grab *g)
{
	if (g->running)
		g->ops->stop(g->priv);
	g->running = false;
}

int vox_grab_integrate(struct vox_grab *g, unsigned n, uint8_t *out, struct vox_err *err)
{
	size_t px = (size_t)g->w * g->h;
	bool was_running = g->running;
	int rc = 0;

	if (n < 1 || n > VOX_GRAB_FRAMES_MAX)
		return vox_err_set(err, -EINVAL, "grab: %u frames to integrate (1..%u)", n,
				   VOX_GRAB_FRAMES_MAX);
	memset(g->sum, 0, px * sizeof(*g->sum));
	for (unsigned f = 0; f < n && rc == 0; f++) {
		rc = vox_grab_frame(g, g->frame, err);
		for (size_t i = 0; rc == 0 && i < px; i++)
			g->sum[i] += g->frame[i];
	}
	if (!was_running)
		vox_grab_stop(g);
	if (rc)
		return rc;
	for (size_t i = 0; i < px; i++)
		out[i] = (uint8_t)((g->sum[i] + n / 2) / n);
	return 0;
}
