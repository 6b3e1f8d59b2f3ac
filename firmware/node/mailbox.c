#include "mailbox.h"

#include <errno.h>
#include <pthread.h>
#include <time.h>

#include "common/alloc.h"

struct mb_fifo {
	void **item;
	unsigned head, len, high, cap;
};

struct vox_mailbox {
	pthread_mutex_t lock;
	pthread_cond_t changed;     /* an item arrived, left, or the box closed */
	unsigned nsrc;
	bool closed;
	struct mb_fifo fifo[];
};

struct vox_mailbox *vox_mailbox_new(unsigned nsrc, const unsigned *cap)
{
	struct vox_mailbox *mb;
	pthread_condattr_t ca;

	if (nsrc == 0 || nsrc > 32) {
		errno = EINVAL;
		return NULL;
	}
	for (unsigned s = 0; s < nsrc; s++) {
		if (cap[s] == 0) {
			errno = EINVAL;
			return NULL;
		}
	}
	mb = vox_calloc(1, sizeof(*mb) + nsrc * sizeof(mb->fifo[0]));
	if (!mb)
		return NULL;
	for (unsigned s = 0; s < nsrc; s++) {
		mb->fifo[s].cap = cap[s];
		mb->fifo[s].item = vox_calloc(cap[s], sizeof(void *));
		if (!mb->fifo[s].item) {
			for (unsigned t = 0; t < s; t++)
				vox_free(mb->fifo[t].item);
			vox_free(mb);
			errno = ENOMEM;
			return NULL;
		}
	}
	mb->nsrc = nsrc;
	pthread_mutex_init(&mb->lock, NULL);
	pthread_condattr_init(&ca);
	pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
	pthread_cond_init(&mb->changed, &ca);
	pthread_condattr_destroy(&ca);
	return mb;
}

void vox_mailbox_free(struct vox_mailbox *mb, void (*drop)(void *item))
{
	if (!mb)
		return;
	for (unsigned s = 0; s < mb->nsrc; s++) {
		struct mb_fifo *f = &mb->fifo[s];
		for (unsigned i = 0; drop && i < f->len; i++)
			drop(f->item[(f->head + i) % f->cap]);
		vox_free(f->item);
	}
	pthread_cond_destroy(&mb->changed);
	pthread_mutex_destroy(&mb->lock);
	vox_free(mb);
}

/* Wait on the condition until @deadline (NULL: for ever); false on timeout. */
static bool mb_wait(struct vox_mailbox *mb, const struct timespec *deadline)
{
	if (!deadline) {
		pthread_cond_wait(&mb->changed, &mb->lock);
		return true;
	}
	return pthread_cond_timedwait(&mb->changed, &mb->lock, deadline) != ETIMEDOUT;
}

static const struct timespec *mb_deadline(int timeout_ms, struct timespec *ts)
{
	if (timeout_ms < 0)
		return NULL;
	clock_gettime(CLOCK_MONOTONIC, ts);
	ts->tv_sec += timeout_ms / 1000;
	ts->tv_nsec += (long)(timeout_ms % 1000) * 1000000L;
	if (ts->tv_nsec >= 1000000000L) {
		ts->tv_sec++;
		ts->tv_nsec -= 1000000000L;
	}
	return ts;
}

int vox_mailbox_put(struct vox_mailbox *mb, unsigned src, void *item)
{
	struct mb_fifo *f = &mb->fifo[src];

	pthread_mutex_lock(&mb->lock);
	while (!mb->closed && f->len == f->cap)
		pthread_cond_wait(&mb->changed, &mb->lock);
	if (mb->closed) {
		pthread_mutex_unlock(&mb->lock);
		return -EPIPE;
	}
	f->item[(f->head + f->len) % f->cap] = item;
	f->len++;
	if (f->len > f->high)
		f->high = f->len;
	pthread_cond_broadcast(&mb->changed);
	pthread_mutex_unlock(&mb->lock);
	return 0;
}

int vox_mailbox_wait_any(struct vox_mailbox *mb, unsigned mask, int timeout_ms)
{
	struct timespec ts;
	const struct timespec *deadline = mb_deadline(timeout_ms, &ts);
	int ret = -ETIMEDOUT;

	pthread_mutex_lock(&mb->lock);
	for (;;) {
		for (unsigned s = 0; s < mb->nsrc; s++) {
			if ((mask >> s & 1) && mb->fifo[s].len) {
				ret = (int)s;
				goto out;
			}
		}
		if (mb->closed) {
			ret = -EPIPE;
			break;
		}
		if (!mb_wait(mb, deadline)) {
			ret = -ETIMEDOUT;
			break;
		}
	}
out:
	pthread_mutex_unlock(&mb->lock);
	return ret;
}

int vox_mailbox_peek(struct vox_mailbox *mb, unsigned src, int timeout_ms, void **item)
{
	int ret = vox_mailbox_wait_any(mb, 1u << src, timeout_ms);

	if (ret < 0)
		return ret;
	pthread_mutex_lock(&mb->lock);
	*item = mb->fifo[src].item[mb->fifo[src].head];
	pthread_mutex_unlock(&mb->lock);
	return 0;
}

void vox_mailbox_pop(struct vox_mailbox *mb, unsigned src)
{
	struct mb_fifo *f = &mb->fifo[src];

	pthread_mutex_lock(&mb->lock);
	if (f->len) {
		f->head = (f->head + 1) % f->cap;
		f->len--;
		pthread_cond_broadcast(&mb->changed);
	}
	pthread_mutex_unlock(&mb->lock);
}

void vox_mailbox_close(struct vox_mailbox *mb)
{
	pthread_mutex_lock(&mb->lock);
	mb->closed = true;
	pthread_cond_broadcast(&mb->changed);
	pthread_mutex_unlock(&mb->lock);
}

unsigned vox_mailbox_high_water(struct vox_mailbox *mb, unsigned src)
{
	unsigned h;

	pthread_mutex_lock(&mb->lock);
	h = mb->fifo[src].high;
	pthread_mutex_unlock(&mb->lock);
	return h;
}
