/*
 * test_menu.c - the menu state machine: F-keys and arrows between menus,
 * first letters, Return, parameter windows that complete a command line,
 * greyed-out entries, beeps, limits, and what an arrow key costs on the
 * wire.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "root/menu.h"
#include "support/fixture.h"

enum { STATE_ROTATE = 1 };

static const struct vox_menu_entry main_entries[] = {
	{ .label = "Load Object", .act = VOX_MENU_ASK, .command = "load %s",
	  .ask = VOX_PROMPT_FILE_READ, .question = "Object file" },
	{ .label = "Save Object", .act = VOX_MENU_ASK, .command = "save-object %s",
	  .ask = VOX_PROMPT_FILE_WRITE, .question = "Object file" },
	{ .label = "Save Result", .act = VOX_MENU_ASK, .command = "save %s",
	  .ask = VOX_PROMPT_FILE_WRITE, .question = "PNG file" },
	{ .label = "Shell", .act = VOX_MENU_RUN, .command = "shell" },
	{ .label = "Quit", .act = VOX_MENU_RUN, .command = "quit" },
};
static const struct vox_menu_entry render_entries[] = {
	{ .label = "Render", .act = VOX_MENU_RUN, .command = "render" },
	{ .label = "Threshold", .act = VOX_MENU_ASK, .command = "threshold %s",
	  .ask = VOX_PROMPT_INT, .question = "Threshold", .min = 0, .max = 255 },
	{ .label = "Add edges", .act = VOX_MENU_ASK, .command = "add %s",
	  .ask = VOX_PROMPT_BOOL, .question = "Add the edge" },
	{ .label = "Rotate", .act = VOX_MENU_STATE, .state = STATE_ROTATE },
};
static const struct vox_menu_entry grab_entries[] = {
	{ .label = "Snapshot", .act = VOX_MENU_RUN, .command = "grab 8",
	  .unavailable = "no grabber on this display" },
};
static const struct vox_menu_def menus[] = {
	{ "Main", main_entries, 5 },
	{ "Render", render_entries, 4 },
	{ "Grabber", grab_entries, 1 },
};

static struct vox_menu_event press(struct vox_menu *m, enum vox_key_code code, uint8_t ch)
{
	struct vox_key k = { code, ch };

	return vox_menu_key(m, &k);
}

static void typed(struct vox_menu *m, const char *text)
{
	for (; *text; text++)
		assert_int_equal(press(m, VOX_KEY_CHAR, (uint8_t)*text).kind, VOX_MENU_NOTHING);
}

static void test_menu_f_keys_and_arrows_move_between_menus_and_entries(void **state)
{
	struct vox_menu m;

	(void)state;
	assert_int_equal(vox_menu_init(&m, menus, 3), 0);
	assert_int_equal(press(&m, VOX_KEY_F1 + 2, 0).kind, VOX_MENU_NOTHING);   /* F3 */
	assert_int_equal(m.cur, 1);
	assert_int_equal(press(&m, VOX_KEY_F1 + 5, 0).kind, VOX_MENU_BEEP);      /* F6: none */
	assert_int_equal(press(&m, VOX_KEY_RIGHT, 0).kind, VOX_MENU_NOTHING);
	assert_int_equal(m.cur, 2);
	press(&m, VOX_KEY_RIGHT, 0);
	assert_int_equal(m.cur, 0);                                                /* wraps */
	press(&m, VOX_KEY_UP, 0);
	assert_int_equal(m.sel[0], 4);                                             /* wraps */
	press(&m, VOX_KEY_DOWN, 0);
	assert_int_equal(m.sel[0], 0);
	/* each menu keeps its own highlight */
	press(&m, VOX_KEY_DOWN, 0);
	press(&m, VOX_KEY_F1 + 2, 0);
	assert_int_equal(m.sel[1], 0);
	press(&m, VOX_KEY_F1 + 1, 0);
	assert_int_equal(m.sel[0], 1);
}

static void test_menu_first_letters_select_and_other_keys_beep(void **state)
{
	struct vox_menu m;

	(void)state;
	assert_int_equal(vox_menu_init(&m, menus, 3), 0);
	press(&m, VOX_KEY_CHAR, 's');
	assert_int_equal(m.sel[0], 1);   /* Save Object */
	press(&m, VOX_KEY_CHAR, 'S');
	assert_int_equal(m.sel[0], 2);   /* Save Result */
	press(&m, VOX_KEY_CHAR, 's');
	assert_int_equal(m.sel[0], 3);   /* Shell */
	press(&m, VOX_KEY_CHAR, 's');
	assert_int_equal(m.sel[0], 1);   /* around again */
	assert_int_equal(press(&m, VOX_KEY_CHAR, 'z').kind, VOX_MENU_BEEP);
	assert_int_equal(press(&m, VOX_KEY_TAB, 0).kind, VOX_MENU_BEEP);
	assert_int_equal(press(&m, VOX_KEY_UNKNOWN, 0).kind, VOX_MENU_BEEP);
	assert_int_equal(press(&m, VOX_KEY_CHAR, ' ').kind, VOX_MENU_BEEP);
	assert_int_equal(m.sel[0], 1);
}

static void test_menu_return_runs_enters_or_asks(void **state)
{
	struct vox_menu m;
	struct vox_menu_event ev;

	(void)state;
	assert_int_equal(vox_menu_init(&m, menus, 3), 0);
	press(&m, VOX_KEY_CHAR, 'q');
	ev = press(&m, VOX_KEY_RETURN, 0);
	assert_int_equal(ev.kind, VOX_MENU_COMMAND);
	assert_string_equal(ev.command, "quit");
	/* an integer parameter */
	press(&m, VOX_KEY_F1 + 2, 0);
	press(&m, VOX_KEY_CHAR, 't');
	assert_int_equal(press(&m, VOX_KEY_RETURN, 0).kind, VOX_MENU_NOTHING);
	assert_true(m.asking);
	assert_int_equal(press(&m, VOX_KEY_CHAR, 'x').kind, VOX_MENU_BEEP);   /* not a digit */
	press(&m, VOX_KEY_BACKSPACE, 0);
	typed(&m, "300");
	assert_int_equal(press(&m, VOX_KEY_RETURN, 0).kind, VOX_MENU_NOTHING); /* out of range */
	assert_true(m.asking);
	press(&m, VOX_KEY_BACKSPACE, 0);
	press(&m, VOX_KEY_BACKSPACE, 0);
	typed(&m, "2");
	ev = press(&m, VOX_KEY_RETURN, 0);
	assert_int_equal(ev.kind, VOX_MENU_COMMAND);
	assert_string_equal(ev.command, "threshold 32");
	assert_false(m.asking);
	/* yes/no */
	press(&m, VOX_KEY_CHAR, 'a');
	press(&m, VOX_KEY_RETURN, 0);
	ev = press(&m, VOX_KEY_CHAR, 'y');
	assert_int_equal(ev.kind, VOX_MENU_COMMAND);
	assert_string_equal(ev.command, "add yes");
	/* an interactive state */
	press(&m, VOX_KEY_CHAR, 'r');       /* the next 'r' after Add edges: Rotate */
	ev = press(&m, VOX_KEY_RETURN, 0);
	assert_int_equal(ev.kind, VOX_MENU_ENTER);
	assert_int_equal(ev.state, STATE_ROTATE);
	/* greyed out: refused with the reason */
	press(&m, VOX_KEY_F1 + 3, 0);
	ev = press(&m, VOX_KEY_RETURN, 0);
	assert_int_equal(ev.kind, VOX_MENU_REFUSED);
	assert_non_null(strstr(ev.command, "no grabber"));
}

static void test_menu_file_answers_are_quoted_and_esc_cancels(void **state)
{
	char path[PATH_LEN], want[PATH_LEN + 16];
	struct vox_menu m;
	struct vox_menu_event ev;

	fx_path(state, "a \"b\".nrrd", path);
	fx_write_file(path, "x", 1);
	assert_int_equal(vox_menu_init(&m, menus, 3), 0);
	press(&m, VOX_KEY_RETURN, 0);
	assert_true(m.asking);
	assert_int_equal(press(&m, VOX_KEY_ESC, 0).kind, VOX_MENU_NOTHING);
	assert_false(m.asking);
	press(&m, VOX_KEY_RETURN, 0);
	typed(&m, path);
	ev = press(&m, VOX_KEY_RETURN, 0);
	assert_int_equal(ev.kind, VOX_MENU_COMMAND);
	snprintf(want, sizeof(want), "load \"%s/a \\\"b\\\".nrrd\"", ((struct fx *)*state)->dir);
	assert_string_equal(ev.command, want);
}

static void test_menu_refuses_more_than_ten_entries_or_long_labels(void **state)
{
	struct vox_menu_entry many[11], longer = { .label = "0123456789012345678901234567890" };
	struct vox_menu_def d = { "Big", many, 11 }, l = { "Long", &longer, 1 };
	struct vox_menu m;

	(void)state;
	for (int i = 0; i < 11; i++)
		many[i] = (struct vox_menu_entry){ .label = "Entry", .command = "x" };
	assert_int_equal(vox_menu_init(&m, &d, 1), -EINVAL);
	d.n = 10;
	assert_int_equal(vox_menu_init(&m, &d, 1), 0);
	assert_int_equal(vox_menu_init(&m, &l, 1), -EINVAL);
	assert_int_equal(vox_menu_init(&m, menus, 0), -EINVAL);
	assert_int_equal(vox_menu_init(&m, menus, 7), -EINVAL);
}

static void test_menu_draws_and_an_arrow_key_costs_under_256_bytes(void **state)
{
	struct vox_screen *s = vox_screen_new(24, 80);
	struct vox_menu m;
	size_t len;
	uint8_t attr;
	char bar[81];

	(void)state;
	assert_int_equal(vox_menu_init(&m, menus, 3), 0);
	vox_menu_draw(&m, s);
	assert_non_null(vox_screen_flush(s, &len));
	for (unsigned c = 0; c < 80; c++)
		bar[c] = vox_screen_char(s, 0, c, NULL);
	bar[80] = '\0';
	assert_non_null(strstr(bar, "F2 Main"));
	assert_non_null(strstr(bar, "F4 Grabber"));
	assert_int_equal(vox_screen_char(s, 3, 3, &attr), 'L');
	assert_int_equal(attr, VOX_ATTR_REVERSE);
	for (int i = 0; i < 8; i++) {
		press(&m, VOX_KEY_DOWN, 0);
		vox_menu_draw(&m, s);
		assert_non_null(vox_screen_flush(s, &len));
		assert_true(len > 0);
		assert_true(len <= 256);
	}
	/* drawing again without a key sends nothing */
	vox_menu_draw(&m, s);
	vox_screen_flush(s, &len);
	assert_int_equal(len, 0);
	/* the greyed-out entry is drawn in parentheses */
	press(&m, VOX_KEY_F1 + 3, 0);
	vox_menu_draw(&m, s);
	assert_int_equal(vox_screen_char(s, 3, 3, NULL), '(');
	vox_screen_free(s);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_menu_f_keys_and_arrows_move_between_menus_and_entries),
		cmocka_unit_test(test_menu_first_letters_select_and_other_keys_beep),
		cmocka_unit_test(test_menu_return_runs_enters_or_asks),
		cmocka_unit_test_setup_teardown(test_menu_file_answers_are_quoted_and_esc_cancels,
						fx_setup, fx_teardown),
		cmocka_unit_test(test_menu_refuses_more_than_ten_entries_or_long_labels),
		cmocka_unit_test(test_menu_draws_and_an_arrow_key_costs_under_256_bytes),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
