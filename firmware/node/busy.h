/*
 * busy.h - a board's busy LED: one GPIO output (common/gpio.h) lit while
 * any node of the board renders or filters (docs/cluster.md, the
 * `gpio board B busy` statement).  The board's nodes share it: the line
 * goes high when the first of them starts and low when the last one
 * ends, so one node's render is exactly two toggles.
 *
 * A failed gpio write does not stop a render: the first error is kept
 * and vox_busy_error() gives it (voxnode says so at the end).
 * Threading: vox_busy_enter/leave from any thread (one mutex); new and
 * free from one.
 */
#ifndef VOX_BUSY_H
#define VOX_BUSY_H

#include <stdint.h>

#include "common/error.h"
#include "common/gpio.h"

struct vox_busy;

/* A busy LED on @line (borrowed: it must outlive the result).  NULL with errno ENOMEM. */
struct vox_busy *vox_busy_new(struct vox_gpio_line *line);
void vox_busy_free(struct vox_busy *b);   /* NULL: no-op */

/* A node starts / ends work.  NULL @b (no busy line configured): no-op. */
void vox_busy_enter(struct vox_busy *b);
void vox_busy_leave(struct vox_busy *b);

/* The first gpio error so far: 0, or its negative errno with its message in @err. */
int vox_busy_error(struct vox_busy *b, struct vox_err *err);

#endif
