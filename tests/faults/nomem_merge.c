/* merge with its N-th and every later allocation failing (tests/support/nomem.c; `make faults`). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <stdio.h>

#include "support/nomem.h"

static void test_nomem_merge_fails_cleanly_at_every_allocation(void **state)
{
	(void)state;
	nomem_walk(OP_HISTOGRAM, false);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_nomem_merge_fails_cleanly_at_every_allocation),
	};

	return cmocka_run_group_tests(tests, NULL, NULL);
}
