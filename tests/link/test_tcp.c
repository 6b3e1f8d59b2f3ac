/* Tests for firmware/link/tcp.c on 127.0.0.1, ports chosen by the kernel. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "common/alloc.h"
#include "common/image.h"
#include "link/fdio.h"
#include "link/tcp.h"

static int scale(void)
{
	const char *s = getenv("VOX_TIME_SCALE");
	int v = s ? atoi(s) : 1;

	return v < 1 ? 1 : v;
}

static struct vox_link_opts opts(uint16_t node)
{
	return (struct vox_link_opts){ .node = node, .timeout_ms = 2000 * scale() };
}

/* A connected pair over loopback: *@srv accepted, *@cli connected. */
static void connect_pair(struct vox_link **srv, struct vox_link **cli)
{
	uint16_t port = 0;
	struct vox_err err = { 0 };
	struct vox_link_opts o0 = opts(0), o1 = opts(1);
	int lfd = vox_tcp_listen("127.0.0.1", 0, &port, &err);

	assert_true(lfd >= 0);
	assert_true(port != 0);
	*cli = vox_tcp_connect("127.0.0.1", port, &o1, NULL, 1000 * scale(), &err);
	assert_non_null(*cli);
	*srv = vox_tcp_accept(lfd, &o0, 1000 * scale(), &err);
	assert_non_null(*srv);
	close(lfd);
}

/* A raw client socket to @port (no link). */
static int raw_client(uint16_t port)
{
	struct sockaddr_in a = { .sin_family = AF_INET, .sin_port = htons(port) };
	int fd = socket(AF_INET, SOCK_STREAM, 0);

	a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	assert_true(fd >= 0);
	assert_int_equal(connect(fd, (struct sockaddr *)&a, sizeof(a)), 0);
	return fd;
}

static void test_tcp_carries_a_merge_image_both_ways(void **state)
{
	struct vox_link *srv, *cli;
	struct vox_image *img = vox_image_new(256, 256, VOX_MODE_VIEW), *back;
	struct vox_msg m, got;
	struct vox_link_msg raw;
	(void)state;

	connect_pair(&srv, &cli);
	assert_string_equal(vox_link_kind(srv), "tcp");
	vox_image_clear(img, 0, 16);
	for (size_t i = 0; i < 256 * 256; i++) {
		img->mask[i] = i % 3 == 0;
		img->val[i] = (uint8_t)i;
	}
	assert_int_equal(vox_msg_image_from(&m, 42, img, NULL, 0, 256), 0);
	assert_int_equal(vox_link_send_msg(cli, 0, &m, -1), 0);
	assert_int_equal(vox_link_recv_msg(srv, &raw, &got, -1), 0);
	assert_int_equal(got.type, VOX_MSG_MERGE_IMAGE);
	assert_int_equal(got.u.image.request, 42);
	assert_int_equal(raw.src, 1);
	back = vox_image_new(256, 256, VOX_MODE_VIEW);
	assert_int_equal(vox_msg_image_apply(&got.u.image, back, NULL), 0);
	assert_memory_equal(back->val, img->val, 256 * 256);
	assert_memory_equal(back->mask, img->mask, 256 * 256);
	/* and the other way */
	struct vox_msg q = { .type = VOX_MSG_QUIT };
	assert_int_equal(vox_link_send_msg(srv, 1, &q, -1), 0);
	assert_int_equal(vox_link_recv_msg(cli, &raw, &got, -1), 0);
	assert_int_equal(got.type, VOX_MSG_QUIT);
	vox_image_free(img);
	vox_image_free(back);
	vox_link_free(srv);
	vox_link_free(cli);
}

static void test_tcp_sockets_are_tuned(void **state)
{
	struct vox_link *srv, *cli;
	int v;
	unsigned ut;
	socklen_t l = sizeof(v);
	(void)state;

	connect_pair(&srv, &cli);
	for (int k = 0; k < 2; k++) {
		int fd = vox_link_fd(k ? cli : srv);
		l = sizeof(v);
		assert_int_equal(getsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &v, &l), 0);
		assert_int_not_equal(v, 0);
		l = sizeof(v);
		assert_int_equal(getsockopt(fd, SOL_SOCKET, SO_KEEPALIVE, &v, &l), 0);
		assert_int_not_equal(v, 0);
		l = sizeof(ut);
		assert_int_equal(getsockopt(fd, IPPROTO_TCP, TCP_USER_TIMEOUT, &ut, &l), 0);
		assert_int_equal(ut, 2000 * scale());
	}
	vox_link_free(srv);
	vox_link_free(cli);
}

static void test_tcp_peer_that_disconnects_mid_frame(void **state)
{
	uint16_t port;
	struct vox_link_opts o = opts(0);
	struct vox_link_msg got;
	struct vox_link_stats st;
	int lfd = vox_tcp_listen("127.0.0.1", 0, &port, NULL);
	(void)state;

	int fd = raw_client(port);
	struct vox_link *srv = vox_tcp_accept(lfd, &o, 1000 * scale(), NULL);
	assert_non_null(srv);
	/* one whole frame, then half of the next, then gone */
	uint8_t f[128], p[40] = { 1, 2, 3 };
	struct vox_frame_hdr h = { .tag = 5, .type = 1, .src = 3, .len = 8 };
	long n = vox_frame_encode(&h, p, 8, false, NULL, f, sizeof(f));
	assert_int_equal(write(fd, f, (size_t)n), n);
	h.len = 40;
	n = vox_frame_encode(&h, p, 40, false, NULL, f, sizeof(f));
	assert_int_equal(write(fd, f, (size_t)n / 2), n / 2);
	close(fd);
	assert_int_equal(vox_link_recv(srv, &got, -1), 0);
	assert_int_equal(got.type, VOX_MSG_QUIT);
	assert_int_equal(vox_link_recv(srv, &got, -1), -ECONNRESET);
	vox_link_stats(srv, &st);
	assert_int_equal(st.objects_in, 1);
	vox_link_free(srv);
	close(lfd);
}

static void test_tcp_peer_that_stops_answering_times_out(void **state)
{
	uint16_t port;
	struct vox_link_opts o = opts(0);
	struct vox_link_msg got;
	int lfd = vox_tcp_listen("127.0.0.1", 0, &port, NULL);
	(void)state;

	int fd = raw_client(port);   /* connects, then never reads or writes */
	struct vox_link *srv = vox_tcp_accept(lfd, &o, 1000 * scale(), NULL);
	assert_non_null(srv);
	int64_t t0 = vox_now_ms();
	assert_int_equal(vox_link_recv(srv, &got, 100 * scale()), -ETIMEDOUT);
	assert_true(vox_now_ms() - t0 >= 90 * scale());
	/* sending more than the socket buffers hold to a peer that reads nothing */
	size_t len = 64u << 20;
	uint8_t *big = calloc(1, len);
	struct vox_link_msg m = { .type = VOX_MSG_DATA_SLICE, .payload = big, .len = len };
	assert_int_equal(vox_link_send(srv, &m, 200 * scale()), -ETIMEDOUT);
	free(big);
	close(fd);
	vox_link_free(srv);
	close(lfd);
}

static void test_tcp_write_to_a_dead_peer_returns_an_error_and_we_live(void **state)
{
	struct vox_link *srv, *cli;
	uint8_t p[1000] = { 0 };
	struct vox_link_msg m = { .type = VOX_MSG_DATA_SLICE, .payload = p, .len = sizeof(p) };
	int rc = 0;
	(void)state;

	connect_pair(&srv, &cli);
	vox_link_free(cli);
	/* the first sends may still land in the kernel's buffer; the RST then fails them */
	for (int i = 0; i < 200 && rc == 0; i++) {
		rc = vox_link_send(srv, &m, -1);
		if (rc == 0)
			usleep(2000);
	}
	assert_int_equal(rc, -ECONNRESET);
	assert_int_equal(vox_link_send(srv, &m, -1), -ECONNRESET);
	vox_link_free(srv);
}

static void test_tcp_connect_retries_with_jittered_backoff(void **state)
{
	struct vox_tcp_retry r = { .attempts = 3, .base_ms = 20, .max_ms = 60, .seed = 7 };
	struct vox_err err = { 0 };
	uint16_t port;
	(void)state;

	/* a port that was just free: nobody listens there */
	int lfd = vox_tcp_listen("127.0.0.1", 0, &port, NULL);
	close(lfd);
	int64_t t0 = vox_now_ms();
	assert_null(vox_tcp_connect("127.0.0.1", port, NULL, &r, 500, &err));
	assert_int_equal(errno, ECONNREFUSED);
	assert_non_null(strstr(err.msg, "127.0.0.1"));
	/* waits of at least 10 + 20 ms between the three attempts */
	assert_true(vox_now_ms() - t0 >= 30);
	/* back-off: doubling, capped, drawn from [d/2, d] */
	uint32_t seed = 1;
	for (int trial = 0; trial < 200; trial++)
		for (unsigned a = 0; a < 6; a++) {
			int d = 20 << a > 60 ? 60 : 20 << a;
			int w = vox_tcp_backoff_ms(&r, a, &seed);
			assert_true(w >= d / 2 && w <= d);
		}
	assert_int_equal(vox_tcp_listen("256.1.1.1", 0, NULL, &err) < 0, 1);
}

static void test_tcp_accept_times_out(void **state)
{
	uint16_t port;
	struct vox_err err = { 0 };
	int lfd = vox_tcp_listen("127.0.0.1", 0, &port, NULL);
	(void)state;

	assert_null(vox_tcp_accept(lfd, NULL, 30, &err));
	assert_int_equal(errno, ETIMEDOUT);
	close(lfd);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_tcp_carries_a_merge_image_both_ways),
		cmocka_unit_test(test_tcp_sockets_are_tuned),
		cmocka_unit_test(test_tcp_peer_that_disconnects_mid_frame),
		cmocka_unit_test(test_tcp_peer_that_stops_answering_times_out),
		cmocka_unit_test(test_tcp_write_to_a_dead_peer_returns_an_error_and_we_live),
		cmocka_unit_test(test_tcp_connect_retries_with_jittered_backoff),
		cmocka_unit_test(test_tcp_accept_times_out),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
