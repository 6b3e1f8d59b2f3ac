#include "cluster.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <fcntl.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/cluster.h"
#include "link/auth.h"

int cluster_time_scale(void)
{
	const char *s = getenv("VOX_TIME_SCALE");
	int v = s ? atoi(s) : 1;

	return v > 0 ? v : 1;
}

void cluster_up(struct cluster *cl, const char *spec, const struct vox_volume *v)
{
	struct vox_err err = { 0 };
	struct vox_cluster *c = vox_cluster_shorthand(spec, &err);
	struct vox_link *root;

	if (!c)
		fail_msg("%s: %s", spec, err.msg);
	cl->nodes = c->nodes;
	cl->launch = vox_launch_start(c, 2000 * cluster_time_scale(), &root, &err);
	vox_cluster_free(c);
	if (!cl->launch)
		fail_msg("%s: launch: %s", spec, err.msg);
	cl->ctl = vox_ctl_new(root, 2000 * cluster_time_scale(), &err);
	if (!cl->ctl)
		fail_msg("%s: controller: %s", spec, err.msg);
	if (vox_ctl_setup(cl->ctl, v->dx, v->dy, v->dz, vox_launch_topo(cl->launch), &err))
		fail_msg("%s: setup: %s", spec, err.msg);
	if (vox_ctl_load(cl->ctl, v, NULL, &err))
		fail_msg("%s: load: %s", spec, err.msg);
}

void cluster_down(struct cluster *cl, const char *spec)
{
	struct vox_err err = { 0 };

	if (vox_ctl_quit(cl->ctl, &err))
		fail_msg("%s: quit: %s", spec, err.msg);
	vox_ctl_free(cl->ctl);
	assert_int_equal(vox_launch_join(cl->launch, NULL), 0);
}

void cluster_write_key(const char *path, struct vox_auth_key *key)
{
	struct vox_auth_key k;
	char text[66];
	int fd;

	assert_int_equal(vox_auth_key_random(&k), 0);
	vox_auth_key_format(&k, text);
	fd = open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
	assert_true(fd >= 0);
	assert_int_equal(fchmod(fd, 0600), 0);
	assert_int_equal(write(fd, text, 65), 65);
	close(fd);
	if (key)
		*key = k;
}
