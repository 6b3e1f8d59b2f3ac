/*
 * stage.h - a z-stage: a stepper driver's step and direction inputs on two
 * GPIO output lines (common/gpio.h), so a camera on a focus stage takes a
 * z-stack unattended.
 *
 * A move of N steps sets the direction line (1: up, N > 0; 0: down), then
 * gives N pulses on the step line (high @pulse_us, low @pulse_us), then
 * waits @settle_ms for the stage to come to rest before anything is
 * grabbed.  The stage counts its position from where it started (home,
 * 0); vox_stage_home moves back there.  Moves are bounded to
 * +-VOX_STAGE_RANGE steps from home (-ERANGE beyond).
 *
 * Errors: 0 or the line's negative errno with a message.  One thread at a
 * time.
 */
#ifndef VOX_TFG_STAGE_H
#define VOX_TFG_STAGE_H

#include <stdint.h>

#include "common/error.h"
#include "common/gpio.h"

#define VOX_STAGE_RANGE        100000
#define VOX_STAGE_PULSE_US     500u    /* default: 1000 steps/s */
#define VOX_STAGE_SETTLE_MS    50u

struct vox_stage;

/*
 * A stage on the lines @step and @dir (the caller's; they must outlive
 * the stage).  NULL with errno ENOMEM.
 */
struct vox_stage *vox_stage_new(struct vox_gpio_line *step, struct vox_gpio_line *dir,
				uint32_t pulse_us, uint32_t settle_ms);
void vox_stage_free(struct vox_stage *s);

int vox_stage_move(struct vox_stage *s, int32_t steps, struct vox_err *err);
int vox_stage_home(struct vox_stage *s, struct vox_err *err);
int32_t vox_stage_position(const struct vox_stage *s);
/* Steps given since the start, either way. */
uint64_t vox_stage_steps(const struct vox_stage *s);

#endif
