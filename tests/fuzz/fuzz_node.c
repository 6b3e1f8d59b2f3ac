/*
 * fuzz_node - the node state machine fed message sequences from its
 * parent over a pair link: one node instance (node/node.h, no children,
 * a 64 MiB memory budget) per input, hello first, then the input's
 * messages in order, then a hang-up, after which the node must stop and
 * be joined.  Whatever the messages say (setups, loads, renders, filters,
 * sizes, divisors, steps), the node must not crash, leak, hang or allocate
 * past its budget.
 *
 * Input: records of u16 type (tag << 8 | type, any value), u16 length,
 * then that many payload bytes (cut at the end of the input); at most
 * FUZZ_MSGS records.  The payloads go out as whole objects, so they reach
 * the parsers whatever the frame's CRC (the fuzz build skips it anyway).
 */
#include <pthread.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <sys/socket.h>

#include "link/link.h"
#include "link/message.h"
#include "link/pair.h"
#include "node/node.h"

#define FUZZ_MSGS 64
#define FUZZ_BUDGET (64u << 20)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Everything the node says goes here until it hangs up. */
static void *drain(void *arg)
{
	struct vox_link *l = arg;
	struct vox_link_msg m;

	while (vox_link_recv(l, &m, 10000) == 0)
		;
	return NULL;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct vox_link_opts root = { .node = VOX_NODE_ROOT, .timeout_ms = 2000 },
			     me = { .node = 1, .timeout_ms = 2000 };
	struct vox_node_cfg cfg = { .id = 1, .child_timeout_ms = 500, .pin_cpu = -1,
				    .mem_limit = FUZZ_BUDGET };
	struct vox_link *ends[2];
	struct vox_node *n;
	pthread_t t;
	size_t pos = 0;

	if (vox_pair_new(&root, &me, ends))
		return 0;
	cfg.up = ends[1];
	n = vox_node_start(&cfg, NULL);
	if (!n) {
		vox_link_free(ends[0]);
		return 0;
	}
	if (vox_link_hello(ends[0], VOX_ROLE_ROOT, 2000, NULL, NULL) == 0 &&
	    pthread_create(&t, NULL, drain, ends[0]) == 0) {
		for (int k = 0; k < FUZZ_MSGS && pos + 4 <= size; k++) {
			struct vox_link_msg m = { .type = (uint16_t)(data[pos] | data[pos + 1] << 8),
						  .src = VOX_NODE_ROOT, .dst = VOX_NODE_BROADCAST };
			size_t len = (size_t)(data[pos + 2] | data[pos + 3] << 8);

			pos += 4;
			if (len > size - pos)
				len = size - pos;
			m.payload = data + pos;
			m.len = len;
			pos += len;
			if (vox_link_send(ends[0], &m, 2000))
				break;
		}
		/* the root hangs up: the node stops as when its upstream goes away */
		shutdown(vox_link_fd(ends[0]), SHUT_WR);
		vox_node_join(n, NULL);   /* its link closed: the drain ends */
		pthread_join(t, NULL);
	} else {
		shutdown(vox_link_fd(ends[0]), SHUT_WR);
		vox_node_join(n, NULL);
	}
	vox_link_free(ends[0]);
	return 0;
}
