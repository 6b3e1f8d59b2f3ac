/*
 * relay.h - a noisy line for tests: copies bytes between two descriptors
 * in both directions and damages them on the way, as a bad cable or a
 * lossy hop would: per byte, with probability @rate, one error event,
 * one of
 *   a flipped byte (xor with a random non-zero value),
 *   a burst: the next 1..64 bytes replaced by random ones,
 *   a drop: the next 1..64 bytes never arrive.
 * Each direction draws from its own xorshift generator seeded from @seed,
 * so a run is the same for the same bytes.  Also a switch that drops
 * everything one way for a while (lost acks).
 *
 * Each direction is a thread; both stop at relay_stop (or when a side
 * hangs up), at most 100 ms later.  The relay owns both descriptors.
 */
#ifndef VOX_TEST_RELAY_H
#define VOX_TEST_RELAY_H

#include <stdbool.h>
#include <stdint.h>

struct relay;

struct relay_counts {
	uint64_t bytes;     /* read from the source */
	uint64_t flips, bursts, drops;
	uint64_t damaged;   /* bytes changed or dropped */
};

/* Start relaying between @a and @b at @rate errors per byte (0: a clean line). */
struct relay *relay_start(int a, int b, double rate, uint64_t seed);

/* Drop every byte from @a's side (dir 0) or @b's side (dir 1) while @on. */
void relay_blackhole(struct relay *r, int dir, bool on);

/* What each direction did so far: [0] a to b, [1] b to a. */
void relay_counts(struct relay *r, struct relay_counts out[2]);

/* Stop, close both descriptors, free; the counts in @out if not NULL. */
void relay_stop(struct relay *r, struct relay_counts out[2]);

#endif
