/*
 * test_prompt.c - the parameter windows: editing, the checks on Return
 * (files for reading and writing, integers in a range, yes/no), cancel,
 * and what the window draws.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include <string.h>
#include <unistd.h>

#include "root/prompt.h"
#include "support/fixture.h"

static bool key(struct vox_prompt *p, enum vox_key_code code)
{
	struct vox_key k = { code, 0 };

	return vox_prompt_key(p, &k);
}

static void type(struct vox_prompt *p, const char *text)
{
	for (; *text; text++) {
		struct vox_key k = { VOX_KEY_CHAR, (uint8_t)*text };
		assert_true(vox_prompt_key(p, &k));
	}
}

static void test_prompt_edits_the_line(void **state)
{
	struct vox_prompt p;

	(void)state;
	vox_prompt_open(&p, VOX_PROMPT_STRING, "Descriptor", "head");
	type(&p, "12");
	assert_string_equal(p.text, "head12");
	assert_true(key(&p, VOX_KEY_LEFT));
	assert_true(key(&p, VOX_KEY_LEFT));
	type(&p, "-");
	assert_string_equal(p.text, "head-12");
	assert_true(key(&p, VOX_KEY_HOME));
	assert_false(key(&p, VOX_KEY_BACKSPACE));   /* nothing before the caret: beep */
	assert_true(key(&p, VOX_KEY_DELETE));
	assert_string_equal(p.text, "ead-12");
	assert_true(key(&p, VOX_KEY_END));
	assert_false(key(&p, VOX_KEY_DELETE));
	assert_true(key(&p, VOX_KEY_BACKSPACE));
	assert_string_equal(p.text, "ead-1");
	assert_false(key(&p, VOX_KEY_F1 + 1));      /* an F-key means nothing here */
	assert_true(key(&p, VOX_KEY_RETURN));
	assert_int_equal(p.state, VOX_PROMPT_DONE);
	assert_string_equal(p.text, "ead-1");
	assert_false(key(&p, VOX_KEY_RETURN));      /* closed */
}

static void test_prompt_holds_at_most_its_buffer(void **state)
{
	struct vox_prompt p;
	struct vox_key k = { VOX_KEY_CHAR, 'x' };
	unsigned accepted = 0;

	(void)state;
	vox_prompt_open(&p, VOX_PROMPT_STRING, "Long", NULL);
	for (int i = 0; i < VOX_PROMPT_MAX + 10; i++)
		accepted += vox_prompt_key(&p, &k);
	assert_int_equal(accepted, VOX_PROMPT_MAX - 1);
	assert_int_equal(strlen(p.text), VOX_PROMPT_MAX - 1);
}

static void test_prompt_integer_is_checked_against_its_range(void **state)
{
	struct vox_prompt p;
	struct vox_key letter = { VOX_KEY_CHAR, 'a' };

	(void)state;
	vox_prompt_open_int(&p, "Threshold", 0, 255, 40);
	assert_string_equal(p.text, "40");
	assert_false(vox_prompt_key(&p, &letter));
	type(&p, "0");
	assert_true(key(&p, VOX_KEY_RETURN));
	assert_int_equal(p.state, VOX_PROMPT_OPEN);
	assert_non_null(strstr(p.error, "'400'"));
	assert_non_null(strstr(p.error, "0..255"));
	assert_true(key(&p, VOX_KEY_BACKSPACE));
	assert_true(key(&p, VOX_KEY_RETURN));
	assert_int_equal(p.state, VOX_PROMPT_DONE);
	assert_int_equal(p.value, 40);
	assert_string_equal(p.error, "");
	/* empty is not a number */
	vox_prompt_open_int(&p, "Z-cut", 0, 10, 0);
	assert_true(key(&p, VOX_KEY_BACKSPACE));
	assert_true(key(&p, VOX_KEY_RETURN));
	assert_int_equal(p.state, VOX_PROMPT_OPEN);
	assert_string_not_equal(p.error, "");
}

static void test_prompt_file_to_read_must_be_a_readable_file(void **state)
{
	char path[PATH_LEN];
	struct vox_prompt p;

	fx_path(state, "missing.nrrd", path);
	vox_prompt_open(&p, VOX_PROMPT_FILE_READ, "Load object", path);
	assert_true(key(&p, VOX_KEY_RETURN));
	assert_int_equal(p.state, VOX_PROMPT_OPEN);
	assert_non_null(strstr(p.error, "missing.nrrd"));
	assert_non_null(strstr(p.error, "No such file"));
	/* a folder */
	fx_path(state, "", path);
	vox_prompt_open(&p, VOX_PROMPT_FILE_READ, "Load object", path);
	assert_true(key(&p, VOX_KEY_RETURN));
	assert_non_null(strstr(p.error, "is a directory"));
	/* no name at all */
	vox_prompt_open(&p, VOX_PROMPT_FILE_READ, "Load object", NULL);
	assert_true(key(&p, VOX_KEY_RETURN));
	assert_string_equal(p.error, "no file name");
	/* a file */
	fx_path(state, "head.nrrd", path);
	fx_write_file(path, "NRRD0004\n", 9);
	vox_prompt_open(&p, VOX_PROMPT_FILE_READ, "Load object", path);
	assert_true(key(&p, VOX_KEY_RETURN));
	assert_int_equal(p.state, VOX_PROMPT_DONE);
	assert_string_equal(p.text, path);
}

static void test_prompt_file_to_write_needs_a_writable_folder(void **state)
{
	char path[PATH_LEN], cwd[PATH_LEN];
	struct vox_prompt p;

	fx_path(state, "no-such-folder/out.png", path);
	vox_prompt_open(&p, VOX_PROMPT_FILE_WRITE, "Save result", path);
	assert_true(key(&p, VOX_KEY_RETURN));
	assert_int_equal(p.state, VOX_PROMPT_OPEN);
	assert_non_null(strstr(p.error, "folder"));
	fx_path(state, "", path);
	vox_prompt_open(&p, VOX_PROMPT_FILE_WRITE, "Save result", path);
	assert_true(key(&p, VOX_KEY_RETURN));
	assert_non_null(strstr(p.error, "is a directory"));
	fx_path(state, "out.png", path);
	vox_prompt_open(&p, VOX_PROMPT_FILE_WRITE, "Save result", path);
	assert_true(key(&p, VOX_KEY_RETURN));
	assert_int_equal(p.state, VOX_PROMPT_DONE);
	/* a bare name: its folder is the current one */
	assert_non_null(getcwd(cwd, sizeof(cwd)));
	assert_int_equal(chdir(((struct fx *)*state)->dir), 0);
	vox_prompt_open(&p, VOX_PROMPT_FILE_WRITE, "Save result", "out.png");
	assert_true(key(&p, VOX_KEY_RETURN));
	assert_int_equal(chdir(cwd), 0);
	assert_int_equal(p.state, VOX_PROMPT_DONE);
}

static void test_prompt_yes_no_and_cancel(void **state)
{
	struct vox_prompt p;
	struct vox_key y = { VOX_KEY_CHAR, 'Y' }, q = { VOX_KEY_CHAR, 'q' };

	(void)state;
	vox_prompt_open(&p, VOX_PROMPT_BOOL, "Add edges", "n");
	assert_false(vox_prompt_key(&p, &q));
	assert_true(vox_prompt_key(&p, &y));
	assert_int_equal(p.state, VOX_PROMPT_DONE);
	assert_int_equal(p.value, 1);
	vox_prompt_open(&p, VOX_PROMPT_BOOL, "Add edges", "y");
	assert_true(key(&p, VOX_KEY_RETURN));      /* the default */
	assert_int_equal(p.value, 1);
	vox_prompt_open(&p, VOX_PROMPT_BOOL, "Add edges", NULL);
	assert_true(key(&p, VOX_KEY_RETURN));
	assert_int_equal(p.value, 0);
	vox_prompt_open(&p, VOX_PROMPT_STRING, "Name", "abc");
	assert_true(key(&p, VOX_KEY_ESC));
	assert_int_equal(p.state, VOX_PROMPT_CANCELLED);
}

/* The text at @row from column @col, trailing blanks cut. */
static void row_text(struct vox_screen *s, unsigned row, char *out, unsigned n)
{
	unsigned c, end = 0;

	for (c = 0; c < vox_screen_cols(s) && c + 1 < n; c++) {
		out[c] = vox_screen_char(s, row, c, NULL);
		if (out[c] != ' ')
			end = c + 1;
	}
	out[end] = '\0';
}

static void test_prompt_draws_question_answer_and_error(void **state)
{
	struct vox_screen *s = vox_screen_new(24, 80);
	struct vox_prompt p;
	char line[100];
	bool found_q = false, found_a = false, found_e = false;

	(void)state;
	vox_prompt_open_int(&p, "Threshold", 0, 255, 300);
	assert_true(key(&p, VOX_KEY_RETURN));
	vox_prompt_draw(&p, s);
	for (unsigned r = 0; r < 24; r++) {
		row_text(s, r, line, sizeof(line));
		found_q |= strstr(line, "Threshold (0..255)") != NULL;
		found_a |= strstr(line, "| 300") != NULL;
		found_e |= strstr(line, "0..255") != NULL && strstr(line, "'300'") != NULL;
	}
	assert_true(found_q);
	assert_true(found_a);
	assert_true(found_e);
	vox_screen_free(s);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_prompt_edits_the_line),
		cmocka_unit_test(test_prompt_holds_at_most_its_buffer),
		cmocka_unit_test(test_prompt_integer_is_checked_against_its_range),
		cmocka_unit_test_setup_teardown(test_prompt_file_to_read_must_be_a_readable_file,
						fx_setup, fx_teardown),
		cmocka_unit_test_setup_teardown(test_prompt_file_to_write_needs_a_writable_folder,
						fx_setup, fx_teardown),
		cmocka_unit_test(test_prompt_yes_no_and_cancel),
		cmocka_unit_test(test_prompt_draws_question_answer_and_error),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
