#include "cluster.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <stdlib.h>

#include "common/cluster.h"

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
