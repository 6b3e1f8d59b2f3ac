/*
 * heartbeat.c - a link's idle frames (heartbeat.h).
 *
 * The thread wakes every interval / 4 and asks the link to send an idle
 * frame if the link has been quiet for the interval (vox_link_idle in
 * link.c decides under its writer lock, so a frame is never sent in the
 * middle of an object); a stop request wakes it at once.
 */
#include "heartbeat.h"

#include <errno.h>
#include <pthread.h>
#include <stdbool.h>
#include <stdlib.h>
#include <time.h>

#include "common/alloc.h"
#include "link.h"

struct vox_beat {
	struct vox_link *link;
	int interval_ms;
	bool stop;
	pthread_mutex_t lock;
	pthread_cond_t wake;
	pthread_t thread;
};

int vox_silence_default_ms(void)
{
	const char *s = getenv("VOX_TIME_SCALE");
	long scale = s ? strtol(s, NULL, 10) : 1;

	if (scale < 1 || scale > 100)
		scale = 1;
	return VOX_SILENCE_DEFAULT_MS * (int)scale;
}

static void beat_deadline(struct timespec *ts, int ms)
{
	clock_gettime(CLOCK_MONOTONIC, ts);
	ts->tv_sec += ms / 1000;
	ts->tv_nsec += (long)(ms % 1000) * 1000000;
	if (ts->tv_nsec >= 1000000000) {
		ts->tv_sec++;
		ts->tv_nsec -= 1000000000;
	}
}

static void *beat_main(void *arg)
{
	struct vox_beat *b = arg;
	int look = b->interval_ms / 4 > 0 ? b->interval_ms / 4 : 1;

	pthread_mutex_lock(&b->lock);
	while (!b->stop) {
		struct timespec ts;

		beat_deadline(&ts, look);
		pthread_cond_timedwait(&b->wake, &b->lock, &ts);
		if (b->stop)
			break;
		pthread_mutex_unlock(&b->lock);
		vox_link_idle(b->link, b->interval_ms);
		pthread_mutex_lock(&b->lock);
	}
	pthread_mutex_unlock(&b->lock);
	return NULL;
}

struct vox_beat *vox_beat_start(struct vox_link *l, int silence_ms)
{
	struct vox_beat *b = vox_calloc(1, sizeof(*b));
	pthread_condattr_t ca;
	int rc;

	if (!b) {
		errno = ENOMEM;
		return NULL;
	}
	b->link = l;
	b->interval_ms = silence_ms / 3 > 0 ? silence_ms / 3 : 1;
	pthread_mutex_init(&b->lock, NULL);
	pthread_condattr_init(&ca);
	pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
	pthread_cond_init(&b->wake, &ca);
	pthread_condattr_destroy(&ca);
	rc = pthread_create(&b->thread, NULL, beat_main, b);
	if (rc) {
		pthread_cond_destroy(&b->wake);
		pthread_mutex_destroy(&b->lock);
		vox_free(b);
		errno = rc;
		return NULL;
	}
	return b;
}

void vox_beat_stop(struct vox_beat *b)
{
	if (!b)
		return;
	pthread_mutex_lock(&b->lock);
	b->stop = true;
	pthread_cond_signal(&b->wake);
	pthread_mutex_unlock(&b->lock);
	pthread_join(b->thread, NULL);
	pthread_cond_destroy(&b->wake);
	pthread_mutex_destroy(&b->lock);
	vox_free(b);
}
