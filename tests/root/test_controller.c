/*
 * Tests for firmware/root/controller.c against a scripted node on an
 * in-board pair link: what the controller makes of the replies it gets.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "link/pair.h"
#include "root/controller.h"

/* A node that says hello, takes one command and fails it as a merger whose child was lost. */
struct fake {
	struct vox_link *link;
	int error;            /* merge.lost's */
	int rc;
};

static void *fake_main(void *arg)
{
	struct fake *f = arg;
	struct vox_link_msg raw;
	struct vox_msg m, r;
	uint32_t request;

	f->rc = vox_link_hello(f->link, VOX_ROLE_NODE, 5000, NULL, NULL);
	if (f->rc == 0)
		f->rc = vox_link_recv_msg(f->link, &raw, &m, 5000);
	if (f->rc)
		return NULL;
	request = m.u.request.request;
	r = (struct vox_msg){ .type = VOX_MSG_MERGE_LOST };
	r.u.lost = (struct vox_msg_lost){ 2, 4, 12, f->error };
	f->rc = vox_link_send_msg(f->link, VOX_NODE_ROOT, &r, 5000);
	r = (struct vox_msg){ .type = VOX_MSG_MERGE_DONE };
	r.u.done = (struct vox_msg_done){ request, f->error, 1 };
	if (f->rc == 0)
		f->rc = vox_link_send_msg(f->link, VOX_NODE_ROOT, &r, 5000);
	return NULL;
}

struct seen {
	int calls;
	uint16_t node;
	char text[256];
};

static void on_message(void *arg, uint16_t node, const char *sender, const char *text)
{
	struct seen *s = arg;

	(void)sender;
	s->calls++;
	s->node = node;
	snprintf(s->text, sizeof(s->text), "%s", text);
}

/* The command fails with merge.lost's text, as v1's free-text message read. */
static void check_lost(int error, const char *want)
{
	struct vox_link_opts a = { .node = VOX_NODE_ROOT }, b = { .node = 1 };
	struct vox_link *e[2];
	struct vox_err err = { 0 };
	struct seen seen = { 0 };
	struct fake f = { .error = error };
	struct vox_ctl *c;
	pthread_t t;

	assert_int_equal(vox_pair_new(&a, &b, e), 0);
	f.link = e[1];
	assert_int_equal(pthread_create(&t, NULL, fake_main, &f), 0);
	c = vox_ctl_new(e[0], 1000, &err);
	assert_non_null(c);
	vox_ctl_on_message(c, on_message, &seen);
	assert_int_equal(vox_ctl_reload_orig(c, &err), error);
	pthread_join(t, NULL);
	assert_int_equal(f.rc, 0);
	assert_string_equal(err.msg, want);
	assert_int_equal(seen.calls, 1);
	assert_int_equal(seen.node, 1);
	assert_string_equal(seen.text, want);
	vox_ctl_free(c);
	vox_link_free(e[1]);
}

static void test_controller_turns_merge_lost_into_the_lost_node_text(void **state)
{
	char want[128];
	(void)state;

	check_lost(-ETIMEDOUT, "lost node 2 (slices [4,12)): stopped answering");
	check_lost(-ECANCELED, "lost node 2 (slices [4,12)): quit before answering");
	check_lost(-ESHUTDOWN, "lost node 2 (slices [4,12)): gone during quit");
	snprintf(want, sizeof(want), "lost node 2 (slices [4,12)): %s", strerror(ECONNRESET));
	check_lost(-ECONNRESET, want);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_controller_turns_merge_lost_into_the_lost_node_text),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
