/*
 * test_gpio_info.c - voxtfg --gpio-info CHIP (firmware/tfg/tfg_cli.c,
 * vox_gpio_gpiod_info in firmware/common/gpio_gpiod.c): a chip that is not
 * there is named and the program exits 1 at once.  The lines of a real chip
 * (the emulated board's PL061) are checked by make qemu-test.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "common/gpio.h"
#include "support/fixture.h"
#include "support/program.h"

static void test_gpio_info_names_a_chip_that_is_not_there(void **state)
{
	char cmd[1024], errfile[PATH_LEN], words[PATH_LEN + 64], label[64], msg[512];
	struct vox_gpio_info info[8];
	struct vox_err err = { 0 };
	unsigned n = 99;
	uint8_t *text;
	size_t len;
	int st;

	assert_int_equal(vox_gpio_gpiod_info("vox-no-such-chip", label, info, 8, &n, &err), -ENODEV);
	assert_non_null(strstr(err.msg, "gpio vox-no-such-chip: no such chip"));
	fx_path(state, "stderr.txt", errfile);
	snprintf(words, sizeof(words), "--gpio-info vox-no-such-chip >/dev/null 2>%s", errfile);
	program_command(cmd, sizeof(cmd), "voxtfg", words);
	st = system(cmd);
	assert_true(WIFEXITED(st));
	assert_int_equal(WEXITSTATUS(st), 1);
	text = fx_read_file(errfile, &len);
	snprintf(msg, sizeof(msg), "%.*s", (int)len, (const char *)text);
	free(text);
	if (!strstr(msg, "voxtfg: gpio vox-no-such-chip: no such chip"))
		fail_msg("voxtfg said: %s", msg);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test_setup_teardown(test_gpio_info_names_a_chip_that_is_not_there,
						fx_setup, fx_teardown),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
