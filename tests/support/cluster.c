#include "cluster.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/cluster.h"
#include "common/image.h"
#include "link/auth.h"
#include "scene.h"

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

void cluster_check_render(struct cluster *cl, const struct vox_volume *v, const struct scene *s,
			  const char *spec)
{
	struct vox_render_params p = { .mode = s->mode, .threshold = s->threshold, .zcut = s->zcut,
				       .cue = s->cue ? s->cue : 100, .skip_empty = true };
	struct vox_err err = { 0 };
	struct vox_image *img;
	uint32_t w, h;
	uint8_t *want = scene_render(v, s, 1, &w, &h), *got;

	p.voi = vox_voi_all(v->dx, v->dy, v->dz);
	assert_int_equal(vox_view_init(&p.view, v->dx, v->dy, v->dz, s->rot[0], s->rot[1],
				       s->rot[2], 0, NULL), 0);
	img = vox_image_new(p.view.w, p.view.h, p.mode);
	if (vox_ctl_render(cl->ctl, &p, img, &err))
		fail_msg("%s: render: %s", spec, err.msg);
	got = malloc((size_t)w * h);
	assert_non_null(got);
	vox_image_final(img, got);
	if (scene_diff(want, got, w, h, spec))
		fail_msg("%s: %s at (%g,%g,%g) differs from the single-process image", spec,
			 vox_mode_name(s->mode), s->rot[0], s->rot[1], s->rot[2]);
	free(got);
	free(want);
	vox_image_free(img);
}

uint64_t cluster_check_views(struct cluster *cl, const struct vox_volume *v, const char *spec,
			     bool all_modes)
{
	static const double rot[][3] = { { 0, 0, 0 }, { 30, 45, 60 }, { 0, 90, 0 },
					 { 200, 10, 100 } };
	uint64_t renders = 0;

	for (size_t a = 0; a < sizeof(rot) / sizeof(rot[0]); a++)
		for (int m = 0; m < VOX_MODE_COUNT; m++) {
			if ((!all_modes && (m + (int)a) % 2) || m == VOX_MODE_ALPHA)
				continue;       /* alpha renders locally (no wire form) */
			struct scene s = { .mode = (enum vox_mode)m,
					   .rot = { rot[a][0], rot[a][1], rot[a][2] },
					   .threshold = (uint8_t)(a * 30), .cue = (uint8_t)(40 + 20 * a) };
			cluster_check_render(cl, v, &s, spec);
			renders++;
		}
	return renders;
}
