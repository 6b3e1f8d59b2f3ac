/* render with only its N-th allocation failing (tests/support/nomem.c; `make faults`). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "support/nomem.h"

static void test_nomem_render_fails_cleanly_at_each_single_allocation(void **state)
{
	(void)state;
	nomem_walk(OP_RENDER, true);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_nomem_render_fails_cleanly_at_each_single_allocation),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
