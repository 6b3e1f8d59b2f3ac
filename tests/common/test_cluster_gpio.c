/*
 * test_cluster_gpio.c - the cluster file's gpio and stage statements
 * (firmware/common/cluster.c, docs/grabber.md): parsed, formatted back to
 * an equal description, off by default, and every bad form named.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <stdio.h>
#include <string.h>

#include "common/cluster.h"

#define BASE "board 0 cores 1 link tcp 127.0.0.1:0\ninsecure\n"

static struct vox_cluster *parse(const char *text, struct vox_err *err)
{
	return vox_cluster_parse(text, strlen(text), "test.conf", err);
}

static void test_cluster_gpio_lines_parse_and_format_back(void **state)
{
	static const char text[] = BASE "gpio busy gpiochip0 17\ngpio button gpiochip0 27\n"
				   "gpio step gpiochip1 5 active-low\ngpio dir gpiochip1 6\n"
				   "stage pulse 250 settle 80\n";
	struct vox_err err = { 0 };
	struct vox_cluster *c = parse(text, &err), *back;
	char buf[4096];

	(void)state;
	if (!c)
		fail_msg("%s", err.msg);
	assert_true(c->gpio[VOX_CLUSTER_GPIO_BUSY].set);
	assert_string_equal(c->gpio[VOX_CLUSTER_GPIO_BUSY].chip, "gpiochip0");
	assert_int_equal(c->gpio[VOX_CLUSTER_GPIO_BUTTON].line, 27);
	assert_true(c->gpio[VOX_CLUSTER_GPIO_STEP].active_low);
	assert_false(c->gpio[VOX_CLUSTER_GPIO_DIR].active_low);
	assert_int_equal(c->stage_pulse_us, 250);
	assert_int_equal(c->stage_settle_ms, 80);
	assert_true(vox_cluster_format(c, buf, sizeof(buf)) < sizeof(buf));
	assert_non_null(strstr(buf, "gpio step gpiochip1 5 active-low\n"));
	back = parse(buf, &err);
	assert_non_null(back);
	assert_true(vox_cluster_equal(c, back));
	back->gpio[VOX_CLUSTER_GPIO_DIR].line = 7;
	assert_false(vox_cluster_equal(c, back));
	vox_cluster_free(back);
	vox_cluster_free(c);
	c = parse(BASE, &err);   /* off by default */
	for (int r = 0; r < VOX_CLUSTER_GPIO_ROLES; r++)
		assert_false(c->gpio[r].set);
	assert_int_equal(c->stage_pulse_us, 0);
	vox_cluster_free(c);
}

/* A node board's busy LED: gpio board B busy CHIP LINE [active-low], per board, off by default. */
static void test_cluster_gpio_board_busy_lines_parse_and_format_back(void **state)
{
	static const char text[] = "gpio board 1 busy gpiochip0 4 active-low\n"
				   "board 0 cores 2 link tcp 127.0.0.1:0\n"
				   "board 1 cores 1 link tcp 127.0.0.1:0\ninsecure\n"
				   "gpio busy gpiochip0 3\n";
	struct vox_err err = { 0 };
	struct vox_cluster *c = parse(text, &err), *back;
	char buf[4096];

	(void)state;
	if (!c)
		fail_msg("%s", err.msg);
	assert_false(c->board[0].busy.set);
	assert_true(c->board[1].busy.set);
	assert_string_equal(c->board[1].busy.chip, "gpiochip0");
	assert_int_equal(c->board[1].busy.line, 4);
	assert_true(c->board[1].busy.active_low);
	assert_true(c->gpio[VOX_CLUSTER_GPIO_BUSY].set);   /* the display's, apart */
	assert_int_equal(c->gpio[VOX_CLUSTER_GPIO_BUSY].line, 3);
	assert_true(vox_cluster_format(c, buf, sizeof(buf)) < sizeof(buf));
	assert_non_null(strstr(buf, "gpio board 1 busy gpiochip0 4 active-low\n"));
	back = parse(buf, &err);
	assert_non_null(back);
	assert_true(vox_cluster_equal(c, back));
	back->board[1].busy.line = 5;
	assert_false(vox_cluster_equal(c, back));
	vox_cluster_free(back);
	vox_cluster_free(c);
}

static void test_cluster_gpio_bad_statements_are_named(void **state)
{
	static const struct { const char *line, *words; } bad[] = {
		{ "gpio led gpiochip0 1", "busy|button|step|dir" },
		{ "gpio busy gpiochip0", "busy|button|step|dir" },
		{ "gpio busy gpiochip0 1 inverted", "busy|button|step|dir" },
		{ "gpio busy gpiochip0 5000", "gpio line" },
		{ "gpio busy gpiochip0 1\ngpio busy gpiochip0 2", "already given on line 3" },
		{ "stage pulse 0 settle 1", "at least 1 us" },
		{ "stage pulse 10", "pulse US settle MS" },
		{ "stage pulse 10 settle 1\nstage pulse 10 settle 1", "stage already given" },
		{ "gpio board 0 led gpiochip0 1", "board takes B busy CHIP LINE" },
		{ "gpio board 0 busy gpiochip0", "board takes B busy CHIP LINE" },
		{ "gpio board x busy gpiochip0 1", "gpio board" },
		{ "gpio board 0 busy gpiochip0 1\ngpio board 0 busy gpiochip0 2",
		  "gpio board 0 busy already given on line 3" },
		{ "gpio board 3 busy gpiochip0 1", "gpio board 3: no such board (boards go up to 0)" },
	};
	char text[512];

	(void)state;
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		struct vox_err err = { 0 };
		struct vox_cluster *c;

		snprintf(text, sizeof(text), BASE "%s\n", bad[i].line);
		c = parse(text, &err);
		if (c)
			fail_msg("'%s' parsed", bad[i].line);
		if (!strstr(err.msg, bad[i].words))
			fail_msg("'%s': \"%s\" does not say \"%s\"", bad[i].line, err.msg,
				 bad[i].words);
	}
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_cluster_gpio_lines_parse_and_format_back),
		cmocka_unit_test(test_cluster_gpio_board_busy_lines_parse_and_format_back),
		cmocka_unit_test(test_cluster_gpio_bad_statements_are_named),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
