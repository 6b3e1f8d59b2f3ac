/*
 * noderig.h - test helpers: one node instance in the test process with a
 * fake parent and fake children over pair links (link/pair.h), so a test
 * plays the root and the child nodes around one distributor and merger.
 * Every helper fails the running cmocka test on error; every wait is
 * bounded by r->ms (5 s, times VOX_TIME_SCALE).
 */
#ifndef VOX_TEST_NODERIG_H
#define VOX_TEST_NODERIG_H

#include <stdbool.h>
#include <stdint.h>

#include "link/link.h"
#include "link/message.h"
#include "node/node.h"

struct rig {
	struct vox_node *node;
	struct vox_link *parent;                      /* our end of the node's upstream */
	struct vox_link *child[VOX_NODE_CHILDREN_MAX];/* our ends of its downstream links */
	bool lost[VOX_NODE_CHILDREN_MAX];             /* children the node will have given up */
	struct vox_node_stats final;                  /* the node's statistics after its quit */
	unsigned nchild;
	int ms;                                       /* the longest any wait here may take */
};

/*
 * Start node @id (child timeout @timeout_ms) with @nchild children
 * announcing @child_ids, and say hello on every link (each peer must be @id).
 */
void rig_start(struct rig *r, uint16_t id, unsigned nchild, const uint16_t *child_ids,
	       int timeout_ms);

/* rig_start with the node's memory budget @mem_limit bytes (node.h; 0: none). */
void rig_start_limited(struct rig *r, uint16_t id, unsigned nchild, const uint16_t *child_ids,
		       int timeout_ms, uint64_t mem_limit);

/* The next message on @l, which must be of @type. */
void rig_expect(struct rig *r, struct vox_link *l, uint16_t type, struct vox_link_msg *raw,
		struct vox_msg *m);

/* The next message on @l is a text saying @words, from @src (< 0: any sender). */
void rig_expect_text(struct rig *r, struct vox_link *l, const char *words, int src);

/* The next message on @l is merge.done {@request, @status, @nodes}. */
void rig_expect_done(struct rig *r, struct vox_link *l, uint32_t request, int status,
		     uint32_t nodes);

void rig_send(struct rig *r, struct vox_link *l, uint16_t dst, const struct vox_msg *m);

/* A fake child's answer: merge.done for @request. */
void rig_child_done(struct rig *r, unsigned k, uint32_t request, int status, uint32_t nodes);

/*
 * Quit: every live fake child sees it and echoes it, the node echoes it up
 * and ends cleanly (its final counters in r->final); the links are freed.
 */
void rig_quit(struct rig *r);

#endif
