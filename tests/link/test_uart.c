/* Tests for firmware/link/uart.c over pseudo-terminal pairs (openpty). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <pty.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <unistd.h>

#include "link/fdio.h"
#include "link/uart.h"

static int scale(void)
{
	const char *s = getenv("VOX_TIME_SCALE");
	int v = s ? atoi(s) : 1;

	return v < 1 ? 1 : v;
}

/* Under qemu-user, termios rates above 460800 do not read back. */
static bool emulated(void)
{
	const char *q = getenv("QEMU_RUN");

	return (q && *q) || scale() > 1;
}

static void test_uart_rates_and_flow_control_are_applied_and_read_back(void **state)
{
	static const uint32_t rates[] = { 9600, 115200, 230400, 460800, 921600, 1000000,
					  1500000, 2000000, 3000000 };
	int m, s;
	(void)state;

	assert_int_equal(openpty(&m, &s, NULL, NULL, NULL), 0);
	for (size_t i = 0; i < sizeof(rates) / sizeof(rates[0]); i++) {
		if (emulated() && rates[i] > 460800)
			continue;
		for (int fc = 0; fc < 2; fc++) {
			struct vox_uart_cfg cfg = { rates[i], fc }, back = { 0, 0 };
			assert_int_equal(vox_uart_configure(s, &cfg, NULL), 0);
			assert_int_equal(vox_uart_read_cfg(s, &back), 0);
			assert_int_equal(back.baud, rates[i]);
			assert_int_equal(back.rtscts, fc);
		}
	}
	/* raw mode: no echo, no canonical input, no output processing, 8N1 */
	struct termios t;
	assert_int_equal(tcgetattr(s, &t), 0);
	assert_int_equal(t.c_lflag & (ECHO | ICANON | ISIG | IEXTEN), 0);
	assert_int_equal(t.c_oflag & OPOST, 0);
	assert_int_equal(t.c_iflag & (ICRNL | IXON | ISTRIP), 0);
	assert_int_equal(t.c_cflag & CSIZE, CS8);
	assert_int_equal(t.c_cflag & (PARENB | CSTOPB), 0);
	struct vox_err err = { 0 };
	struct vox_uart_cfg bad = { 12345, false };
	assert_int_equal(vox_uart_configure(s, &bad, &err), -EINVAL);
	assert_non_null(strstr(err.msg, "12345"));
	assert_false(vox_uart_baud_ok(12345));
	assert_true(vox_uart_baud_ok(3000000));
	close(m);
	close(s);
}

/* Two links over one pty pair: the master side and the configured slave side. */
static void pty_links(struct vox_link **a, struct vox_link **b, int *master_fd)
{
	struct vox_link_opts oa = { .node = 0, .timeout_ms = 3000 * scale() };
	struct vox_link_opts ob = { .node = 2, .timeout_ms = 3000 * scale() };
	struct vox_uart_cfg cfg = { 115200, false };
	int m, s;

	assert_int_equal(openpty(&m, &s, NULL, NULL, NULL), 0);
	assert_int_equal(vox_uart_configure(s, &cfg, NULL), 0);
	*master_fd = m;
	*a = vox_uart_link(m, &oa);
	*b = vox_uart_link(s, &ob);
	assert_non_null(*a);
	assert_non_null(*b);
	assert_string_equal(vox_link_kind(*a), "uart");
}

struct sender {
	struct vox_link *l;
	const uint8_t *p;
	size_t len;
	int rc;
};

static void *send_main(void *arg)
{
	struct sender *s = arg;
	struct vox_link_msg m = { .type = VOX_MSG_DATA_SLICE, .src = 0, .dst = 2,
				  .payload = s->p, .len = s->len };

	s->rc = vox_link_send(s->l, &m, -1);
	return NULL;
}

static void test_uart_carries_stuffed_frames_and_a_chunked_object(void **state)
{
	struct vox_link *a, *b;
	struct vox_msg m = { .type = VOX_MSG_MESSAGE }, got;
	struct vox_link_msg raw;
	int mfd;
	(void)state;

	pty_links(&a, &b, &mfd);
	memcpy(m.u.text.sender, "root", 4);
	m.u.text.text = "\0zero\0bytes\0";
	m.u.text.len = 12;
	assert_int_equal(vox_link_send_msg(a, 2, &m, -1), 0);
	assert_int_equal(vox_link_recv_msg(b, &raw, &got, -1), 0);
	assert_int_equal(got.type, VOX_MSG_MESSAGE);
	assert_memory_equal(got.u.text.text, "\0zero\0bytes\0", 12);
	/* 200 KB: four chunks; a pty buffers only a few KB, so a thread sends */
	size_t len = 200000;
	uint8_t *obj = malloc(len);
	for (size_t i = 0; i < len; i++)
		obj[i] = (uint8_t)(i % 251);
	struct sender s = { a, obj, len, -1 };
	pthread_t t;
	pthread_create(&t, NULL, send_main, &s);
	assert_int_equal(vox_link_recv(b, &raw, -1), 0);
	pthread_join(t, NULL);
	assert_int_equal(s.rc, 0);
	assert_int_equal(raw.len, len);
	assert_memory_equal(raw.payload, obj, len);
	free(obj);
	vox_link_free(a);
	vox_link_free(b);
}

static void *edge_sender(void *arg)
{
	struct sender *s = arg;
	uint16_t types[64];
	size_t nt = vox_msg_types(types, 64);
	static const size_t lens[] = { 0, 1, 254, 255, VOX_FRAME_PAYLOAD_MAX,
				       VOX_FRAME_PAYLOAD_MAX + 1 };

	for (size_t t = 0; t < nt && !s->rc; t++)
		for (size_t k = 0; k < 6 && !s->rc; k++) {
			struct vox_link_msg m = { .type = types[t], .dst = 2, .payload = s->p + t,
						  .len = lens[k] };
			s->rc = vox_link_send(s->l, &m, -1);
		}
	return NULL;
}

static void test_uart_every_type_at_edge_lengths_stuffed(void **state)
{
	static const size_t lens[] = { 0, 1, 254, 255, VOX_FRAME_PAYLOAD_MAX,
				       VOX_FRAME_PAYLOAD_MAX + 1 };
	struct vox_link *a, *b;
	uint16_t types[64];
	size_t nt = vox_msg_types(types, 64);
	uint8_t *p = malloc(VOX_FRAME_PAYLOAD_MAX + 64);
	pthread_t t;
	int mfd;
	(void)state;

	for (size_t i = 0; i < VOX_FRAME_PAYLOAD_MAX + 64; i++)
		p[i] = (uint8_t)(i % 3 ? i : 0);    /* zeros to stuff */
	pty_links(&a, &b, &mfd);
	struct sender s = { a, p, 0, 0 };
	pthread_create(&t, NULL, edge_sender, &s);
	for (size_t ty = 0; ty < nt; ty++)
		for (size_t k = 0; k < 6; k++) {
			struct vox_link_msg got;
			assert_int_equal(vox_link_recv(b, &got, -1), 0);
			assert_int_equal(got.type, types[ty]);
			assert_int_equal(got.len, lens[k]);
			if (got.len)
				assert_memory_equal(got.payload, p + ty, got.len);
		}
	pthread_join(t, NULL);
	assert_int_equal(s.rc, 0);
	free(p);
	vox_link_free(a);
	vox_link_free(b);
}

static void test_uart_line_noise_loses_at_most_the_damaged_frame(void **state)
{
	struct vox_link *a, *b;
	struct vox_msg m = { .type = VOX_MSG_QUIT }, got;
	struct vox_link_msg raw;
	struct vox_link_stats st;
	int mfd;
	(void)state;

	pty_links(&a, &b, &mfd);
	/* noise on the line before anything: no delimiter, a fake one, a 'VX' */
	const uint8_t noise[] = { 0x56, 0x58, 0x01, 0x33, 0x00, 0x12, 0x56, 0x58, 0x01 };
	assert_int_equal(vox_fd_write(mfd, noise, sizeof(noise), 1000, false), 0);
	for (uint32_t i = 0; i < 5; i++) {
		m.u.request.request = i;
		assert_int_equal(vox_link_send_msg(a, 2, &m, -1), 0);
	}
	for (uint32_t i = 0; i < 5; i++) {
		assert_int_equal(vox_link_recv_msg(b, &raw, &got, -1), 0);
		assert_int_equal(got.u.request.request, i);
	}
	vox_link_stats(b, &st);
	assert_true(st.decoder.garbage + st.decoder.bad_header > 0);
	/* the far end hangs up: the reader hears it */
	vox_link_free(a);
	assert_int_equal(vox_link_recv(b, &raw, 1000 * scale()) < 0, 1);
	vox_link_free(b);
}

static void test_uart_open_names_a_missing_device(void **state)
{
	struct vox_err err = { 0 };
	struct vox_uart_cfg cfg = { 115200, false };
	(void)state;

	assert_null(vox_uart_open("/dev/nonexistent-tty", &cfg, NULL, &err));
	assert_int_equal(errno, ENOENT);
	assert_non_null(strstr(err.msg, "/dev/nonexistent-tty"));
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_uart_rates_and_flow_control_are_applied_and_read_back),
		cmocka_unit_test(test_uart_carries_stuffed_frames_and_a_chunked_object),
		cmocka_unit_test(test_uart_every_type_at_edge_lengths_stuffed),
		cmocka_unit_test(test_uart_line_noise_loses_at_most_the_damaged_frame),
		cmocka_unit_test(test_uart_open_names_a_missing_device),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
