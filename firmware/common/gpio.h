/*
 * gpio.h - GPIO lines behind one ops table: libgpiod 1.6 (gpio_gpiod.c,
 * the v1 API on a /dev/gpiochipN) or a test backend (gpio_test.c) that
 * records every change and takes injected edges.
 *
 * A line is requested once, as an output (a busy LED, a stepper driver's
 * step or direction input) or as an input with edge events (a push
 * button), with its consumer name ("voxproc-busy") shown by gpioinfo.
 * Values are logical: an active-low line reads 1 when it is pulled low.
 * Every change of an output is counted (vox_gpio_toggles), for the
 * program's --stats.
 *
 * Errors: 0 or a negative errno with a message naming the chip and line:
 *   -ENODEV  no such chip; -EINVAL no such line (offset beyond the chip)
 *   -EBUSY   the line is held by another consumer
 *   others   from the kernel.
 * A gpio and its lines are used by one thread at a time.
 */
#ifndef VOX_GPIO_H
#define VOX_GPIO_H

#include <stdbool.h>
#include <stdint.h>

#include "error.h"

struct vox_gpio;
struct vox_gpio_line;

/* A line's place: the chip ("gpiochip0", or a path or label as libgpiod looks it up) and offset. */
struct vox_gpio_where {
	char chip[64];
	uint32_t offset;
	bool active_low;
};

/* An edge of an input line: rising (logical 0 -> 1) or falling, and when (CLOCK_MONOTONIC ns). */
struct vox_gpio_edge {
	bool rising;
	uint64_t ns;
};

struct vox_gpio_ops {
	const char *name;
	/* request @w as an output (initial value @value) or, @value < 0, an input with edges */
	int (*request)(void *priv, const struct vox_gpio_where *w, const char *consumer, int value,
		       void **line, struct vox_err *err);
	int (*set)(void *priv, void *line, int value, struct vox_err *err);
	/* the next edge within @timeout_ms: 1 (in *@e), 0 none, or a negative errno */
	int (*edge)(void *priv, void *line, int timeout_ms, struct vox_gpio_edge *e,
		    struct vox_err *err);
	void (*release)(void *priv, void *line);
	void (*close)(void *priv);
};

/* A gpio on @ops with state @priv (closed by vox_gpio_free).  NULL with errno ENOMEM. */
struct vox_gpio *vox_gpio_new(const struct vox_gpio_ops *ops, void *priv);

/* A backend's own state, when @g is on @ops; else NULL. */
void *vox_gpio_priv(const struct vox_gpio *g, const struct vox_gpio_ops *ops);

/* The real one (libgpiod).  Chips are opened as lines ask for them. */
struct vox_gpio *vox_gpio_gpiod(void);

/* One line of a chip as the kernel describes it to anyone (gpioinfo's columns). */
struct vox_gpio_info {
	uint32_t offset;
	bool used;                 /* requested by some process */
	bool output;
	bool active_low;
	char name[32];             /* the line's name, "" if it has none */
	char consumer[32];         /* who requested it, "" if unused */
};

/*
 * What the kernel says of every line of @chip (looked up as requests do),
 * through libgpiod, whoever holds the lines: its label (@label, 64 bytes),
 * its line count (*@count) and up to @max lines into @info.  Returns 0 or
 * -ENODEV (no such chip) / -errno, with a message.
 */
int vox_gpio_gpiod_info(const char *chip, char *label, struct vox_gpio_info *info, unsigned max,
			unsigned *count, struct vox_err *err);

/* Release every line still requested and free @g.  NULL: no-op. */
void vox_gpio_free(struct vox_gpio *g);

/*
 * Request an output line (@value 0 or 1 at once) or an input with edge
 * events (@value -1).  The line is @g's (released by vox_gpio_release or
 * vox_gpio_free).  NULL with errno set and a message.
 */
struct vox_gpio_line *vox_gpio_request(struct vox_gpio *g, const struct vox_gpio_where *w,
				       const char *consumer, int value, struct vox_err *err);
void vox_gpio_release(struct vox_gpio_line *l);

/* Set an output to @value (0/1); counted as a toggle when it changes. */
int vox_gpio_set(struct vox_gpio_line *l, int value, struct vox_err *err);

/* The next edge of an input within @timeout_ms (0: only what is there): 1, 0, or -errno. */
int vox_gpio_edge(struct vox_gpio_line *l, int timeout_ms, struct vox_gpio_edge *e,
		  struct vox_err *err);

/* Changes of an output so far; its consumer name. */
uint64_t vox_gpio_toggles(const struct vox_gpio_line *l);
const char *vox_gpio_consumer(const struct vox_gpio_line *l);

/*
 * The test backend: lines on any chip name, offsets below 64.  Every
 * output change is appended to a log of events "offset:value" that
 * vox_gpio_test_log returns (owned by the gpio, valid until the next
 * change); vox_gpio_test_inject queues an edge on an input line.
 */
struct vox_gpio *vox_gpio_test(void);
const char *vox_gpio_test_log(const struct vox_gpio *g);
int vox_gpio_test_inject(struct vox_gpio *g, uint32_t offset, bool rising, uint64_t ns);

#endif
