/*
 * mailbox.h - bounded FIFOs between the loops of a node, under one lock.
 *
 * A mailbox has a fixed number of sources (a node's merger: its own
 * subprocessor, each child link, and the distributor's job list).  Each
 * source is a FIFO with its own bound; a producer blocks while its FIFO
 * is full, which is how back-pressure reaches a link (its reader stops
 * reading, TCP stops the sender).  One consumer waits for any source with
 * one condition variable, so it can serve whichever is ready.
 *
 * Items are opaque pointers owned by the mailbox while queued.  Threading:
 * any number of producers, one consumer per mailbox.
 */
#ifndef VOX_MAILBOX_H
#define VOX_MAILBOX_H

#include <stdbool.h>
#include <stddef.h>

struct vox_mailbox;

/*
 * New mailbox of @nsrc (1..32) sources, source s holding at most cap[s]
 * (>= 1) items.  NULL with errno ENOMEM/EINVAL.
 */
struct vox_mailbox *vox_mailbox_new(unsigned nsrc, const unsigned *cap);

/* Free @mb (must be unused); queued items are passed to @drop (may be NULL). */
void vox_mailbox_free(struct vox_mailbox *mb, void (*drop)(void *item));

/*
 * Append @item to source @src, waiting while it is full.  Returns 0, or
 * -EPIPE once the mailbox is closed (the item is not queued).
 */
int vox_mailbox_put(struct vox_mailbox *mb, unsigned src, void *item);

/*
 * The item at the head of @src, without removing it, waiting up to
 * @timeout_ms (< 0: for ever) for one.  Returns 0 and *@item, -ETIMEDOUT,
 * or -EPIPE when closed and empty.
 */
int vox_mailbox_peek(struct vox_mailbox *mb, unsigned src, int timeout_ms, void **item);

/* Remove the head of @src (after a successful peek). */
void vox_mailbox_pop(struct vox_mailbox *mb, unsigned src);

/*
 * Wait up to @timeout_ms for any source whose bit is set in @mask to have
 * an item; returns the lowest such source, -ETIMEDOUT or -EPIPE.
 */
int vox_mailbox_wait_any(struct vox_mailbox *mb, unsigned mask, int timeout_ms);

/* Refuse new items and wake every waiter. */
void vox_mailbox_close(struct vox_mailbox *mb);

/* Most items ever queued at once in @src (for the bounded-buffering tests). */
unsigned vox_mailbox_high_water(struct vox_mailbox *mb, unsigned src);

#endif
