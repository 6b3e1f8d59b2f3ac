/*
 * gpio.c - the generic half of the GPIO lines (gpio.h): requests, values
 * and the toggle counters; the backends do the hardware.
 */
#include "gpio.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "alloc.h"

struct vox_gpio {
	const struct vox_gpio_ops *ops;
	void *priv;
	struct vox_gpio_line *lines;   /* requested, newest first */
};

struct vox_gpio_line {
	struct vox_gpio *g;
	struct vox_gpio_line *next;
	void *h;                        /* the backend's */
	char consumer[32];
	int value;                      /* -1: an input */
	uint64_t toggles;
};

struct vox_gpio *vox_gpio_new(const struct vox_gpio_ops *ops, void *priv)
{
	struct vox_gpio *g = vox_calloc(1, sizeof(*g));

	if (!g) {
		ops->close(priv);
		errno = ENOMEM;
		return NULL;
	}
	g->ops = ops;
	g->priv = priv;
	return g;
}

void *vox_gpio_priv(const struct vox_gpio *g, const struct vox_gpio_ops *ops)
{
	return g->ops == ops ? g->priv : NULL;
}

void vox_gpio_free(struct vox_gpio *g)
{
	if (!g)
		return;
	while (g->lines)
		vox_gpio_release(g->lines);
	g->ops->close(g->priv);
	vox_free(g);
}

struct vox_gpio_line *vox_gpio_request(struct vox_gpio *g, const struct vox_gpio_where *w,
				       const char *consumer, int value, struct vox_err *err)
{
	struct vox_gpio_line *l = vox_calloc(1, sizeof(*l));
	int rc;

	if (!l) {
		vox_err_set(err, -ENOMEM, "gpio: no memory");
		errno = ENOMEM;
		return NULL;
	}
	rc = g->ops->request(g->priv, w, consumer, value, &l->h, err);
	if (rc) {
		vox_free(l);
		errno = -rc;
		return NULL;
	}
	l->g = g;
	snprintf(l->consumer, sizeof(l->consumer), "%s", consumer);
	l->value = value;
	l->next = g->lines;
	g->lines = l;
	return l;
}

void vox_gpio_release(struct vox_gpio_line *l)
{
	struct vox_gpio_line **p;

	if (!l)
		return;
	for (p = &l->g->lines; *p && *p != l; p = &(*p)->next)
		;
	if (*p)
		*p = l->next;
	l->g->ops->release(l->g->priv, l->h);
	vox_free(l);
}

int vox_gpio_set(struct vox_gpio_line *l, int value, struct vox_err *err)
{
	int rc;

	if (l->value < 0)
		return vox_err_set(err, -EINVAL, "gpio %s: an input line", l->consumer);
	value = !!value;
	if (value == l->value)
		return 0;
	rc = l->g->ops->set(l->g->priv, l->h, value, err);
	if (rc == 0) {
		l->value = value;
		l->toggles++;
	}
	return rc;
}

int vox_gpio_edge(struct vox_gpio_line *l, int timeout_ms, struct vox_gpio_edge *e,
		  struct vox_err *err)
{
	if (l->value >= 0)
		return vox_err_set(err, -EINVAL, "gpio %s: an output line", l->consumer);
	return l->g->ops->edge(l->g->priv, l->h, timeout_ms, e, err);
}

uint64_t vox_gpio_toggles(const struct vox_gpio_line *l) { return l->toggles; }
const char *vox_gpio_consumer(const struct vox_gpio_line *l) { return l->consumer; }
