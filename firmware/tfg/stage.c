/*
 * stage.c - the z-stage (stage.h).  Pulses are timed with
 * clock_nanosleep: a stepper driver needs a minimum width (a few us for
 * common drivers), not an exact one, so a late wake-up only slows a move.
 */
#include "stage.h"

#include <errno.h>
#include <time.h>

#include "common/alloc.h"

struct vox_stage {
	struct vox_gpio_line *step, *dir;
	uint32_t pulse_us, settle_ms;
	int32_t pos;
	uint64_t steps;
};

struct vox_stage *vox_stage_new(struct vox_gpio_line *step, struct vox_gpio_line *dir,
				uint32_t pulse_us, uint32_t settle_ms)
{
	struct vox_stage *s = vox_calloc(1, sizeof(*s));

	if (!s) {
		errno = ENOMEM;
		return NULL;
	}
	*s = (struct vox_stage){ step, dir, pulse_us, settle_ms, 0, 0 };
	return s;
}

void vox_stage_free(struct vox_stage *s)
{
	vox_free(s);
}

static void wait_us(uint64_t us)
{
	struct timespec t = { (time_t)(us / 1000000u), (long)(us % 1000000u) * 1000L };

	while (us && clock_nanosleep(CLOCK_MONOTONIC, 0, &t, &t) == EINTR)
		;
}

int vox_stage_move(struct vox_stage *s, int32_t steps, struct vox_err *err)
{
	int64_t to = (int64_t)s->pos + steps;
	uint32_t n = (uint32_t)(steps < 0 ? -(int64_t)steps : steps);
	int rc;

	if (to > VOX_STAGE_RANGE || to < -VOX_STAGE_RANGE)
		return vox_err_set(err, -ERANGE, "stage: %d steps from %d leave the range +-%d",
				   steps, s->pos, VOX_STAGE_RANGE);
	if (n == 0)
		return 0;
	rc = vox_gpio_set(s->dir, steps > 0, err);
	for (uint32_t i = 0; rc == 0 && i < n; i++) {
		rc = vox_gpio_set(s->step, 1, err);
		wait_us(s->pulse_us);
		if (rc == 0)
			rc = vox_gpio_set(s->step, 0, err);
		wait_us(s->pulse_us);
		if (rc == 0) {
			s->pos += steps > 0 ? 1 : -1;
			s->steps++;
		}
	}
	wait_us((uint64_t)s->settle_ms * 1000u);
	return rc;
}

int vox_stage_home(struct vox_stage *s, struct vox_err *err)
{
	return vox_stage_move(s, -s->pos, err);
}

int32_t vox_stage_position(const struct vox_stage *s) { return s->pos; }
uint64_t vox_stage_steps(const struct vox_stage *s) { return s->steps; }
