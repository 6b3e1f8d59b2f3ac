/*
 * tfg.h - starting voxtfg in a test: $QEMU_RUN $VOX_BIN/voxtfg ARGS
 * --port-fd FD, then the port it reports.
 */
#ifndef TEST_SUPPORT_TFG_H
#define TEST_SUPPORT_TFG_H

#include <stdint.h>
#include <sys/types.h>

/*
 * Start voxtfg with @args (NULL-terminated, at most 20) and --port-fd; its
 * standard output goes to the file @out unless NULL.  Sets *@pid (the caller
 * reaps it) and returns the port it listens on; fails the test if voxtfg does
 * not report one display port within 10 s (scaled).
 */
uint16_t tfg_start(const char *const *args, const char *out, pid_t *pid);

#endif
