#include "relay.h"

#include <errno.h>
#include <poll.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "link/fdio.h"

struct dir {
	struct relay *r;
	int from, to;
	bool sock_from, sock_to;  /* sockets: MSG_NOSIGNAL, never SIGPIPE */
	uint64_t rng;
	unsigned burst, drop;     /* bytes of the current event left */
	atomic_bool hole;
	pthread_mutex_t mu;
	struct relay_counts c;
	pthread_t t;
};

struct relay {
	double rate;
	atomic_bool stop;
	struct dir d[2];
};

static uint64_t rng_next(uint64_t *s)
{
	uint64_t x = *s;

	x ^= x << 13;
	x ^= x >> 7;
	x ^= x << 17;
	return *s = x;
}

static double rng_unit(uint64_t *s)
{
	return (double)(rng_next(s) >> 11) / 9007199254740992.0;
}

/* Damage @n bytes of @b in place; returns how many remain (drops shorten it). */
static size_t dir_damage(struct dir *d, uint8_t *b, size_t n)
{
	size_t out = 0;

	for (size_t i = 0; i < n; i++) {
		uint8_t v = b[i];
		if (d->drop) {
			d->drop--;
			d->c.damaged++;
			continue;
		}
		if (d->burst) {
			d->burst--;
			v = (uint8_t)rng_next(&d->rng);
			d->c.damaged++;
		} else if (d->r->rate > 0 && rng_unit(&d->rng) < d->r->rate) {
			unsigned kind = (unsigned)(rng_next(&d->rng) % 3);
			unsigned len = 1 + (unsigned)(rng_next(&d->rng) % 64);
			d->c.damaged++;
			if (kind == 0) {
				d->c.flips++;
				v ^= (uint8_t)(1 + rng_next(&d->rng) % 255);
			} else if (kind == 1) {
				d->c.bursts++;
				d->burst = len - 1;
				v = (uint8_t)rng_next(&d->rng);
			} else {
				d->c.drops++;
				d->drop = len - 1;
				continue;
			}
		}
		b[out++] = v;
	}
	return out;
}

static bool is_sock(int fd)
{
	int type;
	socklen_t len = sizeof(type);

	return getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &len) == 0;
}

static void *dir_main(void *arg)
{
	struct dir *d = arg;
	uint8_t buf[4096];

	while (!atomic_load(&d->r->stop)) {
		long n = vox_fd_read(d->from, buf, sizeof(buf), 50, d->sock_from);
		if (n == -ETIMEDOUT)
			continue;
		if (n < 0)
			break;
		pthread_mutex_lock(&d->mu);
		d->c.bytes += (uint64_t)n;
		size_t k = atomic_load(&d->hole) ? 0 : dir_damage(d, buf, (size_t)n);
		pthread_mutex_unlock(&d->mu);
		int rc = -ETIMEDOUT;
		/* a full far side: retry until told to stop (bounded by relay_stop) */
		while (k && rc == -ETIMEDOUT && !atomic_load(&d->r->stop))
			rc = vox_fd_write(d->to, buf, k, 100, d->sock_to);
		if (k && rc)
			break;
	}
	return NULL;
}

struct relay *relay_start(int a, int b, double rate, uint64_t seed)
{
	struct relay *r = calloc(1, sizeof(*r));

	if (!r)
		return NULL;
	r->rate = rate;
	vox_fd_nonblock(a);
	vox_fd_nonblock(b);
	for (int i = 0; i < 2; i++) {
		struct dir *d = &r->d[i];
		d->r = r;
		d->from = i ? b : a;
		d->to = i ? a : b;
		d->sock_from = is_sock(d->from);
		d->sock_to = is_sock(d->to);
		d->rng = (seed ^ (0x9e3779b97f4a7c15ull * (uint64_t)(i + 1))) | 1;
		pthread_mutex_init(&d->mu, NULL);
	}
	for (int i = 0; i < 2; i++)
		pthread_create(&r->d[i].t, NULL, dir_main, &r->d[i]);
	return r;
}

void relay_blackhole(struct relay *r, int dir, bool on)
{
	atomic_store(&r->d[dir & 1].hole, on);
}

void relay_counts(struct relay *r, struct relay_counts out[2])
{
	for (int i = 0; i < 2; i++) {
		pthread_mutex_lock(&r->d[i].mu);
		out[i] = r->d[i].c;
		pthread_mutex_unlock(&r->d[i].mu);
	}
}

void relay_stop(struct relay *r, struct relay_counts out[2])
{
	if (!r)
		return;
	atomic_store(&r->stop, true);
	for (int i = 0; i < 2; i++)
		pthread_join(r->d[i].t, NULL);
	if (out)
		relay_counts(r, out);
	for (int i = 0; i < 2; i++)
		pthread_mutex_destroy(&r->d[i].mu);
	close(r->d[0].from);
	close(r->d[0].to);
	free(r);
}
