/*
 * nomem.c - allocation failure along load, link, render, filter and merge
 * (issue 15 item 6), walked by tests/faults/ (`make faults`).
 *
 * For N = 1, 2, ... the N-th allocation from the start of an operation
 * fails: either it and every one after it (sticky: walked until the
 * operation succeeds), or it alone (once: every point of a clean run, so a
 * node that ran out can still report it).  At every N the operation must
 * end with 0 and a right result, or an error the root can report (a
 * negative errno and a message), never a crash or a hang; and the root
 * goes on: after the failure, with allocation working again, the same
 * cluster (reloaded) or a new one renders an image equal to a local render.
 * LeakSanitizer (the test build) fails the run on any leak at exit.
 *
 * The whole cluster runs in this process (root/launch.c, pair links), so
 * the failing allocations hit the root and the nodes alike; which thread
 * meets the N-th one depends on scheduling.  The figures are printed
 * ("nomem: ...", docs/reliability.md).
 */
#include "nomem.h"

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "common/cluster.h"
#include "common/image.h"
#include "root/controller.h"
#include "root/launch.h"
#include "support/cluster.h"
#include "support/scene.h"

#define WALK_MAX 4000   /* allocation points tried per operation at most */
#define SPEC "3x1,pair,tree"


static const char *const op_name[OP_COUNT] = { "link", "load", "render", "filter", "merge" };

struct tally {
	unsigned points;      /* N tried before the operation succeeded */
	unsigned enomem;      /* failures reported as -ENOMEM */
	unsigned other;       /* failures reported otherwise (named below) */
	int other_rc;
	char other_msg[160];
	unsigned broken;      /* failures after which the cluster could not go on (a new one did) */
	unsigned ok;          /* points at which the operation succeeded all the same */
};

struct rig {
	struct vox_launch *launch;
	struct vox_ctl *ctl;
};

static int tms(int ms)
{
	return ms * cluster_time_scale();
}

static struct vox_render_params view_of(const struct vox_volume *v)
{
	struct vox_render_params p = { .mode = VOX_MODE_MIP, .threshold = 10, .cue = 100,
				       .skip_empty = true };

	p.voi = vox_voi_all(v->dx, v->dy, v->dz);
	assert_int_equal(vox_view_init(&p.view, v->dx, v->dy, v->dz, 30, 45, 60, 0, NULL), 0);
	return p;
}

/*
 * Start, connect, set up (the link operation); -errno with @err on
 * failure.  @timeout_ms: the nodes' and the controller's (a walk's
 * clusters are short: a node that ran out of memory may go silent).
 */
static int rig_link(struct rig *r, const struct vox_volume *v, int timeout_ms, struct vox_err *err)
{
	struct vox_cluster *c = vox_cluster_shorthand(SPEC, err);
	struct vox_link *root = NULL;

	if (!c)
		return err->code ? err->code : -ENOMEM;
	r->launch = vox_launch_start(c, timeout_ms, &root, err);
	vox_cluster_free(c);
	if (!r->launch)
		return err->code ? err->code : -ENOMEM;
	r->ctl = vox_ctl_new(root, timeout_ms, err);
	if (!r->ctl)
		return err->code ? err->code : -ENOMEM;
	return vox_ctl_setup(r->ctl, v->dx, v->dy, v->dz, vox_launch_topo(r->launch), err);
}

static void rig_down(struct rig *r)
{
	struct vox_err err = { 0 };

	if (r->ctl) {
		vox_ctl_quit(r->ctl, &err);
		vox_ctl_free(r->ctl);
	}
	if (r->launch)
		vox_launch_join(r->launch, NULL);   /* must return, whatever the nodes went through */
	r->ctl = NULL;
	r->launch = NULL;
}

/*
 * A walk's cluster up (and loaded if @load) before the allocations fail:
 * its node timeout is short, so a busy machine may need a second try.
 */
static void rig_ready(struct rig *r, const struct vox_volume *v, bool load)
{
	struct vox_err err = { 0 };

	for (int tries = 0;; tries++) {
		int rc = rig_link(r, v, tms(250), &err);
		if (!rc && load)
			rc = vox_ctl_load(r->ctl, v, NULL, &err);
		if (!rc)
			return;
		rig_down(r);
		if (tries == 4)
			fail_msg("a walk's cluster did not come up: %s", err.msg);
	}
}

/* A render on @r equal to the local one: 0, else the failure. */
static int rig_render_ok(struct rig *r, const struct vox_volume *v, struct vox_err *err)
{
	struct vox_render_params p = view_of(v);
	struct scene s = { .mode = VOX_MODE_MIP, .rot = { 30, 45, 60 }, .threshold = 10 };
	uint32_t w, h;
	uint8_t *want = scene_render(v, &s, 1, &w, &h);
	struct vox_image *img = vox_image_new(p.view.w, p.view.h, p.mode);
	int rc = vox_ctl_render(r->ctl, &p, img, err);

	if (!rc) {
		uint8_t *got = malloc((size_t)w * h);
		vox_image_final(img, got);
		if (scene_diff(want, got, w, h, "after a failure"))
			rc = -EBADMSG;
		free(got);
	}
	free(want);
	vox_image_free(img);
	return rc;
}

/* @op on @r; @img: the render's image, made before the allocations fail (the caller's). */
/* @img (a render's result) equals the local render of @v. */
static void image_check(const struct vox_volume *v, const struct vox_image *img)
{
	struct scene s = { .mode = VOX_MODE_MIP, .rot = { 30, 45, 60 }, .threshold = 10 };
	uint32_t w, h;
	uint8_t *want = scene_render(v, &s, 1, &w, &h), *got = malloc((size_t)w * h);

	vox_image_final(img, got);
	if (scene_diff(want, got, w, h, "a render that succeeded"))
		fail_msg("a render that returned 0 under failing allocations is not the local image");
	free(got);
	free(want);
}

static int run_op(struct rig *r, enum op op, const struct vox_volume *v, struct vox_image *img,
		  struct vox_err *err)
{
	struct vox_render_params p = view_of(v);
	struct vox_filter_params fp = { .op = VOX_FILTER_MEDIAN };
	struct vox_voi voi = vox_voi_all(v->dx, v->dy, v->dz);
	uint64_t bins[256];
	int rc;

	switch (op) {
	case OP_LOAD:
		return vox_ctl_load(r->ctl, v, NULL, err);
	case OP_RENDER:
		return vox_ctl_render(r->ctl, &p, img, err);
	case OP_FILTER:
		rc = vox_ctl_filter(r->ctl, &fp, &voi, err);
		return rc ? rc : vox_ctl_reload_orig(r->ctl, err);
	case OP_HISTOGRAM:
		return vox_ctl_histogram(r->ctl, &voi, 10, bins, err);
	default:
		return -EINVAL;
	}
}

/* One point of the walk: 0 once the operation succeeded at @n, 1 to go on. */
static int walk_point(enum op op, unsigned long n, bool once, const struct vox_volume *v,
		      struct tally *t)
{
	struct vox_err err = { 0 };
	struct rig r = { 0 };
	int rc;

	void (*arm)(unsigned long) = once ? vox_alloc_fail_once : vox_alloc_fail_after;

	if (op == OP_LINK) {
		arm(n);
		rc = rig_link(&r, v, tms(250), &err);
		vox_alloc_fail_after(0);
	} else {
		rig_ready(&r, v, op != OP_LOAD);
		struct vox_render_params p = view_of(v);
		struct vox_image *img = vox_image_new(p.view.w, p.view.h, p.mode);
		assert_non_null(img);
		arm(n);
		rc = run_op(&r, op, v, img, &err);
		vox_alloc_fail_after(0);
		if (!rc && op == OP_RENDER)
			image_check(v, img);   /* a success is a whole, right image */
		vox_image_free(img);
	}
	t->points++;
	if (rc == 0) {
		if (op == OP_LINK)
			assert_int_equal(vox_ctl_load(r.ctl, v, NULL, &err), 0);
		assert_int_equal(rig_render_ok(&r, v, &err), 0);
		rig_down(&r);
		t->ok++;
		return 0;
	}
	/* reported: a negative errno with a message naming what failed */
	assert_true(rc < 0);
	if (!err.msg[0])
		fail_msg("%s, allocation %lu: error %d without a message", op_name[op], n, rc);
	if (rc == -ENOMEM) {
		t->enomem++;
	} else {
		if (!t->other++) {
			t->other_rc = rc;
			snprintf(t->other_msg, sizeof(t->other_msg), "%.150s", err.msg);
		}
	}
	/* the root goes on: this cluster, reloaded, or else a new one renders right */
	struct vox_err e2 = { 0 };
	if (!r.ctl || (op != OP_LINK && (vox_ctl_load(r.ctl, v, NULL, &e2) ||
					 rig_render_ok(&r, v, &e2)))) {
		t->broken++;
		rig_down(&r);
		assert_int_equal(rig_link(&r, v, tms(2000), &e2), 0);
		assert_int_equal(vox_ctl_load(r.ctl, v, NULL, &e2), 0);
		assert_int_equal(rig_render_ok(&r, v, &e2), 0);
	}
	rig_down(&r);
	return 1;
}

/* Allocations one clean @op makes (in every thread), to bound a one-shot walk. */
static unsigned long op_allocations(enum op op, const struct vox_volume *v)
{
	struct vox_err err = { 0 };
	struct rig r = { 0 };
	unsigned long before, after;

	if (op == OP_LINK) {
		before = vox_alloc_count();
		assert_int_equal(rig_link(&r, v, tms(2000), &err), 0);
		after = vox_alloc_count();
	} else {
		struct vox_render_params p = view_of(v);
		struct vox_image *img = vox_image_new(p.view.w, p.view.h, p.mode);
		assert_int_equal(rig_link(&r, v, tms(2000), &err), 0);
		assert_int_equal(op == OP_LOAD ? 0 : vox_ctl_load(r.ctl, v, NULL, &err), 0);
		before = vox_alloc_count();
		assert_int_equal(run_op(&r, op, v, img, &err), 0);
		after = vox_alloc_count();
		vox_image_free(img);
	}
	rig_down(&r);
	return after - before;
}

void nomem_walk(enum op op, bool once)
{
	struct vox_volume *v = scene_volume(24, 20, 18);
	struct tally t = { 0 };
	unsigned long n = 1, last = WALK_MAX;

	scene_fill_random(v, 15, 40);
	if (once) {
		last = op_allocations(op, v) + 8;
		last = last < WALK_MAX ? last : WALK_MAX;
	}
	/* sticky: until the operation succeeds; once: every point of a clean run */
	while (n <= last && (walk_point(op, n, once, v, &t) || once))
		n++;
	printf("nomem: %s, %s: %u allocation points walked, %u failed with -ENOMEM, %u otherwise "
	       "(first: %d %s), %u left the cluster unable to go on, %u succeeded\n",
	       op_name[op], once ? "one allocation failing" : "allocations failing from the N-th",
	       t.points, t.enomem, t.other, t.other_rc, t.other_msg, t.broken, t.ok);
	assert_true(once || n <= WALK_MAX);
	assert_true(t.points > 1);
	vox_volume_free(v);
}
