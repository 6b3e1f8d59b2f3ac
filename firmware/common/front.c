/* front.c - the lines every program's main shows the user (front.h). */
#include "front.h"

#include <signal.h>
#include <stdio.h>

#include "version.h"

int vox_front_fail(const char *prog, const struct vox_err *err)
{
	fprintf(stderr, "%s: %s\n", prog, err->msg);
	return 1;
}

bool vox_front_answered(const char *prog, bool help, bool version, const char *usage)
{
	if (help)
		fputs(usage, stdout);
	else if (version)
		printf("%s %s\n", prog, VOX_VERSION);
	return help || version;
}

int vox_front_exit(const char *prog, int rc, const struct vox_err *err)
{
	if (rc)
		vox_front_fail(prog, err);
	if (err->warn[0])
		fprintf(stderr, "%s: warning: %s\n", prog, err->warn);
	return rc ? 1 : 0;
}

/* Set by SIGINT/SIGTERM: a signal handler has no argument, so the flag is the process's. */
static volatile sig_atomic_t front_stop;

static void front_on_signal(int sig)
{
	(void)sig;
	front_stop = 1;
}

const volatile sig_atomic_t *vox_front_stop_on_signals(void)
{
	struct sigaction sa = { .sa_handler = front_on_signal };

	sigemptyset(&sa.sa_mask);
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	return &front_stop;
}
