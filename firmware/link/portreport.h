/*
 * portreport.h - how a board process tells the launcher that started it
 * where its nodes listen: one line "port NODE PORT" per listening node
 * (NODE a wire id, as in every message), then "ready", on a pipe that the
 * board then closes (voxnode --port-fd, read by root/spawn.c).  A report
 * without "ready" means the board did not start.
 *
 * Both sides of the report live here, so that they cannot drift apart.
 */
#ifndef VOX_PORTREPORT_H
#define VOX_PORTREPORT_H

#include <stdbool.h>
#include <stdint.h>

#include "common/error.h"
#include "common/topology.h"

#define VOX_PORTREPORT_MAX 8192   /* bytes of a whole report */

struct vox_port_report {
	int count;                          /* listening nodes, 0..VOX_TOPO_NODES_MAX */
	uint16_t node[VOX_TOPO_NODES_MAX];  /* wire ids */
	uint16_t port[VOX_TOPO_NODES_MAX];
	bool ready;                         /* read: "ready" came */
};

/*
 * Write @r (its count entries, then "ready") to @fd within @timeout_ms.
 * The caller closes @fd afterwards: the end of file completes the report.
 * Returns 0, -EINVAL (a bad count) or as vox_fd_write.
 */
int vox_portreport_write(int fd, const struct vox_port_report *r, int timeout_ms);

/*
 * Read a report from @fd (made non-blocking) until the end of file, within
 * @timeout_ms (< 0: for ever).  Returns 0 with r->ready false when the
 * writer went without "ready"; -ETIMEDOUT; -EPROTO (a line that is not
 * part of a report, too many nodes, or more than VOX_PORTREPORT_MAX bytes,
 * said in @err); or -errno.
 */
int vox_portreport_read(int fd, int timeout_ms, struct vox_port_report *r, struct vox_err *err);

#endif
