/*
 * gpio_gpiod.c - GPIO lines through libgpiod 1.6 (gpio.h), the v1 API
 * that Debian 12 and Raspberry Pi OS Bookworm both ship.  Chips are
 * looked up by name, path, label or number (gpiod_chip_open_lookup) as
 * lines ask for them, and closed when their last line goes.  libgpiod has
 * no debounce in v1: the button's edges come raw (debounce.h).
 */
#include "gpio.h"

#include <errno.h>
#include <gpiod.h>
#include <stdio.h>
#include <string.h>

#include "alloc.h"

struct gpiod_line_h {
	struct gpiod_chip *chip;
	struct gpiod_line *line;
	char where[96];
};

static int gd_request(void *priv, const struct vox_gpio_where *w, const char *consumer, int value,
		      void **out, struct vox_err *err)
{
	struct gpiod_line_h *h = vox_calloc(1, sizeof(*h));
	int flags = w->active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0, rc;

	(void)priv;
	if (!h)
		return vox_err_set(err, -ENOMEM, "gpio: no memory");
	snprintf(h->where, sizeof(h->where), "%s line %u", w->chip, w->offset);
	h->chip = gpiod_chip_open_lookup(w->chip);
	if (!h->chip) {
		rc = vox_err_set(err, -ENODEV, "gpio %s: no such chip (%s)", w->chip,
				 strerror(errno));
		goto err_free;
	}
	h->line = gpiod_chip_get_line(h->chip, w->offset);
	if (!h->line) {
		rc = vox_err_set(err, -EINVAL, "gpio %s: no such line (the chip has %u)", h->where,
				 gpiod_chip_num_lines(h->chip));
		goto err_close;
	}
	rc = value >= 0 ? gpiod_line_request_output_flags(h->line, consumer, flags, value)
			: gpiod_line_request_both_edges_events_flags(h->line, consumer, flags);
	if (rc) {
		rc = vox_err_set(err, errno == EBUSY ? -EBUSY : -errno, "gpio %s: %s", h->where,
				 errno == EBUSY ? "held by another consumer" : strerror(errno));
		goto err_close;
	}
	*out = h;
	return 0;

err_close:
	gpiod_chip_close(h->chip);
err_free:
	vox_free(h);
	return rc;
}

static int gd_set(void *priv, void *line, int value, struct vox_err *err)
{
	struct gpiod_line_h *h = line;

	(void)priv;
	if (gpiod_line_set_value(h->line, value))
		return vox_err_set(err, -errno, "gpio %s: %s", h->where, strerror(errno));
	return 0;
}

static int gd_edge(void *priv, void *line, int timeout_ms, struct vox_gpio_edge *e,
		   struct vox_err *err)
{
	struct gpiod_line_h *h = line;
	struct timespec t = { timeout_ms / 1000, (long)(timeout_ms % 1000) * 1000000L };
	struct gpiod_line_event ev;
	int rc = gpiod_line_event_wait(h->line, &t);

	(void)priv;
	if (rc < 0)
		return vox_err_set(err, -errno, "gpio %s: %s", h->where, strerror(errno));
	if (rc == 0)
		return 0;
	if (gpiod_line_event_read(h->line, &ev))
		return vox_err_set(err, -errno, "gpio %s: %s", h->where, strerror(errno));
	e->rising = ev.event_type == GPIOD_LINE_EVENT_RISING_EDGE;
	e->ns = (uint64_t)ev.ts.tv_sec * 1000000000u + (uint64_t)ev.ts.tv_nsec;
	return 1;
}

static void gd_release(void *priv, void *line)
{
	struct gpiod_line_h *h = line;

	(void)priv;
	gpiod_line_release(h->line);
	gpiod_chip_close(h->chip);
	vox_free(h);
}

static void gd_close(void *priv)
{
	(void)priv;
}

static const struct vox_gpio_ops gpiod_ops = {
	.name = "gpiod", .request = gd_request, .set = gd_set, .edge = gd_edge,
	.release = gd_release, .close = gd_close,
};

int vox_gpio_gpiod_info(const char *chip, char *label, struct vox_gpio_info *info, unsigned max,
			unsigned *count, struct vox_err *err)
{
	struct gpiod_chip *c = gpiod_chip_open_lookup(chip);

	if (!c)
		return vox_err_set(err, -ENODEV, "gpio %s: no such chip (%s)", chip, strerror(errno));
	snprintf(label, 64, "%s", gpiod_chip_label(c));
	*count = gpiod_chip_num_lines(c);
	for (unsigned i = 0; i < *count && i < max; i++) {
		struct gpiod_line *l = gpiod_chip_get_line(c, i);
		const char *name = l ? gpiod_line_name(l) : NULL, *who = l ? gpiod_line_consumer(l) : NULL;

		info[i] = (struct vox_gpio_info){ .offset = i };
		if (!l)
			continue;
		info[i].used = gpiod_line_is_used(l);
		info[i].output = gpiod_line_direction(l) == GPIOD_LINE_DIRECTION_OUTPUT;
		info[i].active_low = gpiod_line_active_state(l) == GPIOD_LINE_ACTIVE_STATE_LOW;
		snprintf(info[i].name, sizeof(info[i].name), "%s", name ? name : "");
		snprintf(info[i].consumer, sizeof(info[i].consumer), "%s", who ? who : "");
	}
	gpiod_chip_close(c);
	return 0;
}

struct vox_gpio *vox_gpio_gpiod(void)
{
	return vox_gpio_new(&gpiod_ops, NULL);
}
