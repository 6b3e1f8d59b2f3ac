/* front.c - the lines every program's main shows the user (front.h). */
#include "front.h"

#include <signal.h>
#include <stdio.h>

#include "outfile.h"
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

static const int front_signals[] = { SIGINT, SIGTERM, SIGHUP };

/* Set by SIGINT/SIGTERM/SIGHUP: a signal handler has no argument, so the flag is the process's. */
static volatile sig_atomic_t front_stop;

/* Only async-signal-safe calls: unlink, signal, raise. */
static void front_on_fatal(int sig)
{
	vox_outfile_unlink_all();
	signal(sig, SIG_DFL);
	raise(sig);
}

static void front_on_signal(int sig)
{
	if (front_stop)
		front_on_fatal(sig);   /* asked twice: the orderly end is not coming */
	front_stop = 1;
}

static void front_install(void (*handler)(int))
{
	struct sigaction sa = { .sa_handler = handler };

	sigemptyset(&sa.sa_mask);
	for (unsigned i = 0; i < sizeof(front_signals) / sizeof(front_signals[0]); i++)
		sigaction(front_signals[i], &sa, NULL);
}

void vox_front_clean_on_signals(void)
{
	front_install(front_on_fatal);
}

const volatile sig_atomic_t *vox_front_stop_on_signals(void)
{
	front_install(front_on_signal);
	return &front_stop;
}
