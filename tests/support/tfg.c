#include "support/tfg.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "common/error.h"
#include "link/message.h"
#include "link/portreport.h"
#include "support/cluster.h"
#include "support/fixture.h"
#include "support/program.h"

uint16_t tfg_start(const char *const *args, const char *out, pid_t *pid)
{
	char path[PATH_LEN], fdarg[16];
	struct vox_port_report r = { 0 };
	struct vox_err err = { 0 };
	int p[2];

	program_path("voxtfg", path);
	assert_int_equal(pipe(p), 0);
	snprintf(fdarg, sizeof(fdarg), "%d", p[1]);
	*pid = fork();
	assert_true(*pid >= 0);
	if (*pid == 0) {
		const char *qemu = getenv("QEMU_RUN");
		const char *argv[26];
		int n = 0;

		close(p[0]);
		if (out && !freopen(out, "w", stdout))
			_exit(126);
		if (qemu && qemu[0])
			argv[n++] = qemu;
		argv[n++] = path;
		for (int i = 0; args[i] && i < 20; i++)
			argv[n++] = args[i];
		argv[n++] = "--port-fd";
		argv[n++] = fdarg;
		argv[n] = NULL;
		execvp(argv[0], (char **)argv);
		_exit(127);
	}
	close(p[1]);
	if (vox_portreport_read(p[0], 10000 * cluster_time_scale(), &r, &err))
		fail_msg("voxtfg's port report: %s", err.msg);
	close(p[0]);
	assert_true(r.ready);
	assert_int_equal(r.count, 1);
	assert_int_equal(r.node[0], VOX_NODE_DISPLAY);
	return r.port[0];
}
