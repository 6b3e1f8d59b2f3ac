/*
 * Tests for firmware/link/heartbeat.c and its hook in link.c: idle frames
 * keep a quiet link alive and never reach a caller, a peer that falls
 * silent is lost (-EHOSTDOWN) within the bound, a reader that paused is
 * not fooled by its own pause, a peer that does not read is not flooded,
 * and a peer that did not announce heartbeats is never taken for dead.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "link/fdio.h"
#include "link/heartbeat.h"
#include "link/link.h"
#include "link/pair.h"

static int scale(void)
{
	const char *s = getenv("VOX_TIME_SCALE");
	int v = s ? atoi(s) : 1;

	return v < 1 ? 1 : v;
}

static void sleep_ms(int ms)
{
	struct timespec ts = { ms / 1000, (long)(ms % 1000) * 1000000 };

	while (nanosleep(&ts, &ts) < 0 && errno == EINTR)
		;
}

struct greet {
	struct vox_link *l;
	int rc;
};

static void *answer_main(void *arg)
{
	struct greet *g = arg;

	g->rc = vox_link_hello_answer(g->l, VOX_ROLE_NODE, 2000 * scale(), NULL, NULL);
	return NULL;
}

/* Both hellos over @a (upstream) and @b. */
static void greet(struct vox_link *a, struct vox_link *b)
{
	struct greet g = { .l = b };
	pthread_t t;

	assert_int_equal(pthread_create(&t, NULL, answer_main, &g), 0);
	assert_int_equal(vox_link_hello(a, VOX_ROLE_ROOT, 2000 * scale(), NULL, NULL), 0);
	pthread_join(t, NULL);
	assert_int_equal(g.rc, 0);
}

/* Two links over one socketpair, each with its own silence bound; @fd keeps a spare of b's end. */
static void make(struct vox_link *e[2], int silence_a, int silence_b, int *spare_b)
{
	struct vox_link_opts a = { .node = 0, .timeout_ms = 2000 * scale(),
				   .silence_ms = silence_a };
	struct vox_link_opts b = { .node = 1, .timeout_ms = 2000 * scale(),
				   .silence_ms = silence_b };
	int sv[2];

	assert_int_equal(socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv), 0);
	if (spare_b)
		*spare_b = fcntl(sv[1], F_DUPFD_CLOEXEC, 0);
	e[0] = vox_link_new(&vox_pair_ops, sv[0], NULL, &a);
	e[1] = vox_link_new(&vox_pair_ops, sv[1], NULL, &b);
	assert_non_null(e[0]);
	assert_non_null(e[1]);
	greet(e[0], e[1]);
}

static void test_heartbeat_keeps_a_quiet_link_alive_unseen_by_callers(void **state)
{
	int bound = 300 * scale();
	struct vox_link *e[2];
	struct vox_link_msg m;
	struct vox_link_stats st;
	int64_t end;
	(void)state;

	make(e, bound, bound, NULL);
	assert_int_equal(vox_link_silence_ms(e[0]), bound);
	assert_int_equal(vox_link_silence_ms(e[1]), bound);
	assert_true(vox_link_features(e[0]) & VOX_FEATURE_IDLE);
	/* five bounds of quiet, both ends reading: nothing comes out, nothing is lost */
	end = vox_now_ms() + 5 * bound;
	while (vox_now_ms() < end) {
		assert_int_equal(vox_link_recv(e[0], &m, bound / 6), -ETIMEDOUT);
		assert_int_equal(vox_link_recv(e[1], &m, bound / 6), -ETIMEDOUT);
	}
	vox_link_stats(e[0], &st);
	assert_true(st.idle_in >= 5);   /* about one a third of the bound */
	assert_int_equal(st.frames_in, 1);   /* the hello only */
	assert_int_equal(st.objects_in, 1);
	vox_link_free(e[0]);
	vox_link_free(e[1]);
}

static void test_heartbeat_a_peer_fallen_silent_is_lost_within_the_bound(void **state)
{
	int bound = 300 * scale(), spare;
	struct vox_link *e[2];
	struct vox_link_msg m;
	int64_t t0, took;
	int rc;
	(void)state;

	make(e, bound, bound, &spare);
	/* b's end stops sending (its heartbeat with it) but its socket stays open: silence */
	vox_link_free(e[1]);
	t0 = vox_now_ms();
	do
		rc = vox_link_recv(e[0], &m, 10 * bound);
	while (rc == -ETIMEDOUT && vox_now_ms() - t0 < 10 * bound);
	took = vox_now_ms() - t0;
	assert_int_equal(rc, -EHOSTDOWN);
	print_message("silent peer lost after %lld ms (bound %d)\n", (long long)took, bound);
	assert_true(took <= bound + 100 * scale());
	close(spare);
	vox_link_free(e[0]);
}

static void test_heartbeat_a_reader_that_paused_is_not_fooled_nor_flooded(void **state)
{
	int bound = 300 * scale();
	struct vox_link *e[2];
	struct vox_link_msg m;
	struct vox_link_stats st;
	(void)state;

	make(e, bound, bound, NULL);
	/* end 0 reads nothing for six bounds (a root idle at its menu) */
	sleep_ms(6 * bound);
	vox_link_stats(e[1], &st);
	/* the peer stopped sending once its first idle frame sat unread */
	assert_true(st.idle_out <= 3);
	/* the live peer is still alive to the reader that comes back */
	assert_int_equal(vox_link_recv(e[0], &m, bound / 3), -ETIMEDOUT);
	assert_int_equal(vox_link_recv(e[0], &m, bound), -ETIMEDOUT);
	vox_link_stats(e[0], &st);
	assert_true(st.idle_in >= 1);
	vox_link_free(e[0]);
	vox_link_free(e[1]);
}

static void test_heartbeat_a_peer_without_it_is_never_taken_for_dead(void **state)
{
	int bound = 200 * scale();
	struct vox_link *e[2];
	struct vox_link_msg m;
	struct vox_link_stats st;
	int64_t end;
	(void)state;

	make(e, bound, -1, NULL);   /* b: no heartbeat (a tool, a script) */
	assert_int_equal(vox_link_silence_ms(e[0]), 0);
	assert_false(vox_link_features(e[0]) & VOX_FEATURE_IDLE);
	end = vox_now_ms() + 4 * bound;
	while (vox_now_ms() < end)
		assert_int_equal(vox_link_recv(e[0], &m, bound / 2), -ETIMEDOUT);
	vox_link_stats(e[1], &st);
	assert_int_equal(st.idle_in, 0);   /* nothing sent towards it either */
	vox_link_free(e[0]);
	vox_link_free(e[1]);
}

static void test_heartbeat_default_bound_scales_with_vox_time_scale(void **state)
{
	const char *old = getenv("VOX_TIME_SCALE");
	(void)state;

	setenv("VOX_TIME_SCALE", "7", 1);
	assert_int_equal(vox_silence_default_ms(), 7 * VOX_SILENCE_DEFAULT_MS);
	setenv("VOX_TIME_SCALE", "junk", 1);
	assert_int_equal(vox_silence_default_ms(), VOX_SILENCE_DEFAULT_MS);
	unsetenv("VOX_TIME_SCALE");
	assert_int_equal(vox_silence_default_ms(), VOX_SILENCE_DEFAULT_MS);
	if (old)
		setenv("VOX_TIME_SCALE", old, 1);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_heartbeat_keeps_a_quiet_link_alive_unseen_by_callers),
		cmocka_unit_test(test_heartbeat_a_peer_fallen_silent_is_lost_within_the_bound),
		cmocka_unit_test(test_heartbeat_a_reader_that_paused_is_not_fooled_nor_flooded),
		cmocka_unit_test(test_heartbeat_a_peer_without_it_is_never_taken_for_dead),
		cmocka_unit_test(test_heartbeat_default_bound_scales_with_vox_time_scale),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
