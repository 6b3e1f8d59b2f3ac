/*
 * Tests for firmware/link/hop.c: each kind of cluster-file hop made into
 * its two links, which then carry a message both ways.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <fcntl.h>
#include <pthread.h>
#include <string.h>
#include <unistd.h>

#include "common/image.h"

#include "link/hop.h"
#include "link/tcp.h"
#include "link/uart.h"

static const struct vox_link_opts up_opts = { .node = 1 }, down_opts = { .node = 2 };

/* A quit from @a arrives at @b, and one from @b at @a, each naming its sender. */
static void check_talk(struct vox_link *a, struct vox_link *b)
{
	struct vox_link *end[2] = { a, b };

	for (int i = 0; i < 2; i++) {
		struct vox_msg m = { .type = VOX_MSG_QUIT }, got;
		struct vox_link_msg raw;

		m.u.request.request = (uint32_t)(40 + i);
		assert_int_equal(vox_link_send_msg(end[i], 9, &m, 2000), 0);
		assert_int_equal(vox_link_recv_msg(end[1 - i], &raw, &got, 2000), 0);
		assert_int_equal(got.type, VOX_MSG_QUIT);
		assert_int_equal(got.u.request.request, 40 + i);
		assert_int_equal(raw.src, vox_link_node(end[i]));
	}
}

static void test_a_pair_hop_is_a_socketpair_whose_ends_become_pair_links(void **state)
{
	struct vox_cluster_hop hop = { .kind = VOX_HOP_PAIR };
	struct vox_link *up, *down;
	int fd[2];
	(void)state;

	assert_true(vox_hop_is_launchers(&hop));
	assert_int_equal(vox_hop_fds(&hop, fd, NULL), 0);
	assert_true(fcntl(fd[0], F_GETFD) & FD_CLOEXEC);
	up = vox_hop_up(&hop, 0, fd[0], &up_opts, 1000, NULL);
	down = vox_hop_down(&hop, fd[1], &down_opts, NULL);
	assert_non_null(up);
	assert_non_null(down);
	assert_string_equal(vox_link_kind(up), "pair");
	assert_string_equal(vox_link_kind(down), "pair");
	check_talk(up, down);
	vox_link_free(up);
	vox_link_free(down);
}

static void test_a_launchers_uart_hop_is_a_raw_pty_pair_at_the_hops_rate(void **state)
{
	struct vox_cluster_hop hop = { .kind = VOX_HOP_UART, .baud = 115200 };
	struct vox_uart_cfg back = { 0, true };
	struct vox_link *up, *down;
	int fd[2];
	(void)state;

	assert_true(vox_hop_is_launchers(&hop));
	assert_int_equal(vox_hop_fds(&hop, fd, NULL), 0);
	assert_true(isatty(fd[0]) && isatty(fd[1]));
	assert_int_equal(vox_uart_read_cfg(fd[1], &back), 0);
	assert_int_equal(back.baud, 115200);
	assert_false(back.rtscts);
	up = vox_hop_up(&hop, 0, fd[0], &up_opts, 1000, NULL);
	down = vox_hop_down(&hop, fd[1], &down_opts, NULL);
	assert_non_null(up);
	assert_non_null(down);
	assert_string_equal(vox_link_kind(up), "uart");
	check_talk(up, down);
	vox_link_free(up);
	vox_link_free(down);
}

static void *hello_thread(void *arg)
{
	return (void *)(intptr_t)vox_link_hello(arg, VOX_ROLE_NODE, 5000, NULL, NULL);
}

/* An image band over a UART hop crosses the line compressed; over a pair it does not. */
static void test_a_uart_hop_compresses_what_it_sends(void **state)
{
	struct vox_cluster_hop hop = { .kind = VOX_HOP_UART, .baud = 115200 };
	struct vox_image *img = vox_image_new(200, 100, VOX_MODE_VIEW);
	static uint8_t lists[2 * 100 + 4 * 100 * 100];
	struct vox_link *up, *down;
	struct vox_link_stats st;
	struct vox_link_msg raw;
	struct vox_msg m, got;
	pthread_t t;
	void *rc;
	int fd[2];
	(void)state;

	assert_non_null(img);
	vox_image_clear(img, 0, 4);
	for (size_t i = 0; i < 200 * 100; i++) {  /* a smooth, fully covered picture */
		img->mask[i] = 1;
		img->val[i] = (uint8_t)(i % 200 / 8);
	}
	assert_int_equal(vox_hop_fds(&hop, fd, NULL), 0);
	up = vox_hop_up(&hop, 0, fd[0], &up_opts, 1000, NULL);
	down = vox_hop_down(&hop, fd[1], &down_opts, NULL);
	assert_non_null(up);
	assert_non_null(down);
	assert_int_equal(pthread_create(&t, NULL, hello_thread, down), 0);
	assert_int_equal(vox_link_hello(up, VOX_ROLE_NODE, 5000, NULL, NULL), 0);
	assert_int_equal(pthread_join(t, &rc), 0);
	assert_int_equal((intptr_t)rc, 0);
	assert_int_equal(vox_msg_spans_from(&m, 7, img, NULL, 0, 100, lists), 0);
	vox_link_stats(up, &st);
	uint64_t before = st.bytes_out;
	assert_int_equal(vox_link_send_msg(up, 9, &m, 5000), 0);
	assert_int_equal(vox_link_recv_msg(down, &raw, &got, 5000), 0);
	assert_int_equal(got.type, VOX_MSG_MERGE_SPANS);
	assert_int_equal(got.u.spans.npix, 200 * 100);
	assert_memory_equal(got.u.spans.val, img->val, 200 * 100);
	vox_link_stats(up, &st);
	/* 20 000 value bytes went over the line in far fewer */
	assert_true(st.bytes_out - before < vox_msg_size(&m) / 4);
	vox_link_free(up);
	vox_link_free(down);
	vox_image_free(img);
}

static void test_a_tcp_hop_listens_at_port_plus_core_and_connects_there(void **state)
{
	struct vox_cluster_hop hop = { .kind = VOX_HOP_TCP, .host = "127.0.0.1", .port = 0 };
	const int core[3] = { 0, 2, 3 };
	int lfd[3], fd[2];
	uint16_t port[3];
	struct vox_link *up, *down;
	(void)state;

	assert_false(vox_hop_is_launchers(&hop));
	assert_int_equal(vox_hop_fds(&hop, fd, NULL), -EINVAL);
	assert_int_equal(fd[0], -1);
	/* port 0: the kernel's base, the other cores at their offsets from it */
	assert_int_equal(vox_hop_listen(&hop, 4, core, 3, lfd, port, NULL), 0);
	assert_int_equal(port[1], port[0] + 2);
	assert_int_equal(port[2], port[0] + 3);
	/* the description then names the base: core 2 is reached at PORT+2 */
	hop.port = port[0];
	up = vox_hop_up(&hop, 2, -1, &up_opts, 2000, NULL);
	assert_non_null(up);
	down = vox_tcp_accept(lfd[1], &down_opts, 2000, NULL);
	assert_non_null(down);
	check_talk(up, down);
	vox_link_free(up);
	vox_link_free(down);
	for (int j = 0; j < 3; j++)
		close(lfd[j]);
	/* a tcp hop's downstream end is never a descriptor */
	assert_null(vox_hop_down(&hop, -1, &down_opts, NULL));
	assert_int_equal(errno, EINVAL);
}

static void test_a_tcp_hop_refuses_ports_it_cannot_have(void **state)
{
	struct vox_cluster_hop hop = { .kind = VOX_HOP_TCP, .host = "127.0.0.1", .port = 65535 };
	const int core[2] = { 0, 1 };
	int lfd[2] = { -1, -1 };
	uint16_t port[2];
	struct vox_err err = { 0 };
	(void)state;

	assert_int_equal(vox_hop_listen(&hop, 4, core, 2, lfd, port, &err), -EINVAL);
	assert_string_equal(err.msg, "node 6: port 65536 is out of range");
	assert_int_equal(lfd[0], -1);
	assert_null(vox_hop_up(&hop, 1, -1, &up_opts, 100, &err));
	assert_int_equal(err.code, -EINVAL);
	hop.port = 0; /* the launcher's, not yet chosen */
	assert_null(vox_hop_up(&hop, 0, -1, &up_opts, 100, &err));
	assert_non_null(strstr(err.msg, "no port"));
}

static void test_a_launchers_hop_without_its_descriptor_says_so(void **state)
{
	struct vox_cluster_hop pair = { .kind = VOX_HOP_PAIR };
	struct vox_cluster_hop uart = { .kind = VOX_HOP_UART, .baud = 115200 };
	struct vox_err err = { 0 };
	(void)state;

	assert_null(vox_hop_down(&pair, -1, &down_opts, &err));
	assert_int_equal(errno, EINVAL);
	assert_non_null(strstr(err.msg, "link pair"));
	assert_null(vox_hop_up(&uart, 0, -1, &up_opts, 100, &err));
	assert_int_equal(err.code, -EINVAL);
	assert_non_null(strstr(err.msg, "uart device '-' is the launcher's"));
}

static void test_a_named_uart_device_that_is_missing_is_named(void **state)
{
	struct vox_cluster_hop hop = { .kind = VOX_HOP_UART, .baud = 115200,
				       .device = "/nonexistent/ttyX", .peer = "/nonexistent/ttyY" };
	struct vox_err err = { 0 };
	int fd[2];
	(void)state;

	assert_false(vox_hop_is_launchers(&hop));
	assert_int_equal(vox_hop_fds(&hop, fd, NULL), -EINVAL);
	assert_null(vox_hop_down(&hop, -1, &down_opts, &err));
	assert_non_null(strstr(err.msg, "/nonexistent/ttyX"));
	assert_null(vox_hop_up(&hop, 0, -1, &up_opts, 100, &err));
	assert_non_null(strstr(err.msg, "/nonexistent/ttyY"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_a_pair_hop_is_a_socketpair_whose_ends_become_pair_links),
		cmocka_unit_test(test_a_launchers_uart_hop_is_a_raw_pty_pair_at_the_hops_rate),
		cmocka_unit_test(test_a_uart_hop_compresses_what_it_sends),
		cmocka_unit_test(test_a_tcp_hop_listens_at_port_plus_core_and_connects_there),
		cmocka_unit_test(test_a_tcp_hop_refuses_ports_it_cannot_have),
		cmocka_unit_test(test_a_launchers_hop_without_its_descriptor_says_so),
		cmocka_unit_test(test_a_named_uart_device_that_is_missing_is_named),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
