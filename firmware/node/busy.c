/*
 * busy.c - a board's busy LED (busy.h): a count of busy nodes under a
 * mutex; the line follows "count > 0".
 */
#include "busy.h"

#include <errno.h>
#include <pthread.h>
#include <string.h>

#include "common/alloc.h"

struct vox_busy {
	pthread_mutex_t lock;
	struct vox_gpio_line *line;
	unsigned busy;          /* nodes at work now */
	struct vox_err first;   /* the first failed write; code 0: none */
};

struct vox_busy *vox_busy_new(struct vox_gpio_line *line)
{
	struct vox_busy *b = vox_calloc(1, sizeof(*b));

	if (!b) {
		errno = ENOMEM;
		return NULL;
	}
	pthread_mutex_init(&b->lock, NULL);
	b->line = line;
	return b;
}

void vox_busy_free(struct vox_busy *b)
{
	if (!b)
		return;
	pthread_mutex_destroy(&b->lock);
	vox_free(b);
}

/* The line to @value; the first failure kept.  Called with the lock held. */
static void busy_set(struct vox_busy *b, int value)
{
	struct vox_err err = { 0 };

	if (vox_gpio_set(b->line, value, &err) && !b->first.code)
		b->first = err;
}

void vox_busy_enter(struct vox_busy *b)
{
	if (!b)
		return;
	pthread_mutex_lock(&b->lock);
	if (b->busy++ == 0)
		busy_set(b, 1);
	pthread_mutex_unlock(&b->lock);
}

void vox_busy_leave(struct vox_busy *b)
{
	if (!b)
		return;
	pthread_mutex_lock(&b->lock);
	if (b->busy && --b->busy == 0)
		busy_set(b, 0);
	pthread_mutex_unlock(&b->lock);
}

int vox_busy_error(struct vox_busy *b, struct vox_err *err)
{
	int code;

	if (!b)
		return 0;
	pthread_mutex_lock(&b->lock);
	code = b->first.code;
	if (code && err)
		*err = b->first;
	pthread_mutex_unlock(&b->lock);
	return code;
}
