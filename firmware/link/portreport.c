/*
 * portreport.c - the board's port report (portreport.h).
 */
#include "portreport.h"

#include <stdio.h>
#include <string.h>

#include "common/alloc.h"
#include "common/args.h"
#include "fdio.h"

int vox_portreport_write(int fd, const struct vox_port_report *r, int timeout_ms)
{
	char buf[VOX_PORTREPORT_MAX];
	size_t len = 0;

	if (r->count < 0 || r->count > VOX_TOPO_NODES_MAX)
		return -EINVAL;
	for (int i = 0; i < r->count; i++)
		len += (size_t)snprintf(buf + len, sizeof(buf) - len, "port %u %u\n", r->node[i],
					r->port[i]);
	len += (size_t)snprintf(buf + len, sizeof(buf) - len, "ready\n");
	return vox_fd_write(fd, buf, len, timeout_ms, false);
}

/* One line of a report (NUL-terminated, no newline) into @r. */
static int report_line(char *line, struct vox_port_report *r, struct vox_err *err)
{
	char *save = NULL, *word[4];
	uint32_t node, port;
	int n = 0;

	for (char *w = strtok_r(line, " ", &save); w && n < 4; w = strtok_r(NULL, " ", &save))
		word[n++] = w;
	if (n == 1 && strcmp(word[0], "ready") == 0 && !r->ready) {
		r->ready = true;
		return 0;
	}
	if (n != 3 || strcmp(word[0], "port") || r->ready || r->count >= VOX_TOPO_NODES_MAX ||
	    vox_arg_uint("port NODE", word[1], 1, UINT16_MAX, &node, NULL) ||
	    vox_arg_uint("port PORT", word[2], 1, UINT16_MAX, &port, NULL))
		return vox_err_set(err, -EPROTO, "port report: line %d is not 'port NODE PORT'",
				   r->count + 1);
	r->node[r->count] = (uint16_t)node;
	r->port[r->count++] = (uint16_t)port;
	return 0;
}

int vox_portreport_read(int fd, int timeout_ms, struct vox_port_report *r, struct vox_err *err)
{
	int64_t deadline = vox_now_ms() + timeout_ms;
	char *buf = vox_malloc(VOX_PORTREPORT_MAX + 1), *line, *save = NULL;
	size_t len = 0;
	int rc = vox_fd_nonblock(fd);

	memset(r, 0, sizeof(*r));
	if (!buf)
		return vox_err_set(err, -ENOMEM, "port report: out of memory");
	while (rc == 0) {
		long n = vox_fd_read(fd, buf + len, VOX_PORTREPORT_MAX + 1 - len,
				     timeout_ms < 0 ? -1 : vox_left_ms(deadline), false);

		if (n == -ECONNRESET)
			break; /* the end of the report */
		if (n < 0)
			rc = vox_err_set(err, (int)n, "port report: %s", strerror((int)-n));
		else if ((len += (size_t)n) > VOX_PORTREPORT_MAX)
			rc = vox_err_set(err, -EPROTO, "port report: longer than %d bytes",
					 VOX_PORTREPORT_MAX);
	}
	buf[len] = '\0';
	for (line = strtok_r(buf, "\n", &save); line && rc == 0; line = strtok_r(NULL, "\n", &save))
		rc = report_line(line, r, err);
	vox_free(buf);
	return rc;
}
