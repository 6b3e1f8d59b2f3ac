/*
 * nomem.h - the allocation-failure walk of tests/faults/ (nomem.c says
 * how): one operation of an in-process cluster with its N-th allocation
 * failing, for every N.  Fails the running cmocka test on a wrong result.
 */
#ifndef VOX_TEST_NOMEM_H
#define VOX_TEST_NOMEM_H

#include <stdbool.h>

enum op { OP_LINK, OP_LOAD, OP_RENDER, OP_FILTER, OP_HISTOGRAM, OP_COUNT };

/* Walk @op: @once, only the N-th allocation fails; else it and all after it. */
void nomem_walk(enum op op, bool once);

#endif
