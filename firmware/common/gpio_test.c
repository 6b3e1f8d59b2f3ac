/*
 * gpio_test.c - the GPIO test backend (gpio.h): outputs are remembered
 * and every change logged as "offset:value " in order; inputs take edges
 * queued by vox_gpio_test_inject.  For tests and machines without GPIO.
 */
#include "gpio.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "alloc.h"

#define TEST_LINES 64u
#define TEST_EDGES 64u
#define TEST_LOG   (64u * 1024u)

struct test_line {
	uint32_t offset;
	bool input, used;
	struct vox_gpio_edge q[TEST_EDGES];
	unsigned head, count;
};

struct test_gpio {
	struct vox_gpio *g;
	struct test_line line[TEST_LINES];
	char log[TEST_LOG];
	size_t len;
};

static int test_request(void *priv, const struct vox_gpio_where *w, const char *consumer,
			int value, void **line, struct vox_err *err)
{
	struct test_gpio *t = priv;
	struct test_line *l;

	(void)consumer;
	if (w->offset >= TEST_LINES)
		return vox_err_set(err, -EINVAL, "gpio %s: no line %u (the test chip has %u)",
				   w->chip, w->offset, TEST_LINES);
	l = &t->line[w->offset];
	if (l->used)
		return vox_err_set(err, -EBUSY, "gpio %s line %u: already requested", w->chip,
				   w->offset);
	*l = (struct test_line){ .offset = w->offset, .input = value < 0, .used = true };
	*line = l;
	return 0;
}

static int test_set(void *priv, void *line, int value, struct vox_err *err)
{
	struct test_gpio *t = priv;
	struct test_line *l = line;
	int n = snprintf(t->log + t->len, sizeof(t->log) - t->len, "%u:%d ", l->offset, value);

	if (n < 0 || (size_t)n >= sizeof(t->log) - t->len)
		return vox_err_set(err, -ENOSPC, "gpio test: the log is full");
	t->len += (size_t)n;
	return 0;
}

static int test_edge(void *priv, void *line, int timeout_ms, struct vox_gpio_edge *e,
		     struct vox_err *err)
{
	struct test_line *l = line;

	(void)priv;
	(void)timeout_ms;   /* nothing comes while one waits: the queue is all there is */
	(void)err;
	if (!l->count)
		return 0;
	*e = l->q[l->head];
	l->head = (l->head + 1) % TEST_EDGES;
	l->count--;
	return 1;
}

static void test_release(void *priv, void *line)
{
	struct test_line *l = line;

	(void)priv;
	l->used = false;
}

static void test_close(void *priv)
{
	vox_free(priv);
}

static const struct vox_gpio_ops test_ops = {
	.name = "test", .request = test_request, .set = test_set, .edge = test_edge,
	.release = test_release, .close = test_close,
};

struct vox_gpio *vox_gpio_test(void)
{
	struct test_gpio *t = vox_calloc(1, sizeof(*t));

	if (!t) {
		errno = ENOMEM;
		return NULL;
	}
	t->g = vox_gpio_new(&test_ops, t);
	return t->g;
}

static struct test_gpio *test_of(const struct vox_gpio *g)
{
	return vox_gpio_priv(g, &test_ops);
}

const char *vox_gpio_test_log(const struct vox_gpio *g)
{
	struct test_gpio *t = test_of(g);

	return t ? t->log : "";
}

int vox_gpio_test_inject(struct vox_gpio *g, uint32_t offset, bool rising, uint64_t ns)
{
	struct test_gpio *t = test_of(g);
	struct test_line *l;

	if (!t || offset >= TEST_LINES || !t->line[offset].used || !t->line[offset].input)
		return -EINVAL;
	l = &t->line[offset];
	if (l->count == TEST_EDGES)
		return -ENOSPC;
	l->q[(l->head + l->count++) % TEST_EDGES] = (struct vox_gpio_edge){ rising, ns };
	return 0;
}
