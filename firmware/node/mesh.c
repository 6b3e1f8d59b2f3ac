/*
 * mesh.c - a full mesh of links inside one process (mesh.h).
 *
 * A TCP link is made by listening on a kernel-chosen loopback port,
 * connecting, and accepting the connection, which the kernel has already
 * completed in the backlog; the two ends' handshakes must then run at
 * once (each waits for the other's hello), so the connecting end's runs
 * on a short-lived thread.
 */
#include "mesh.h"

#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "compose.h"
#include "link/pair.h"
#include "link/tcp.h"

#define MESH_HANDSHAKE_MS 5000

struct mesh_up {
	struct vox_link *l;
	const struct vox_auth_key *key;
	int rc;
	struct vox_err err;
};

static void *mesh_up_main(void *arg)
{
	struct mesh_up *u = arg;

	u->rc = vox_auth_handshake(u->l, u->key, VOX_AUTH_UP, MESH_HANDSHAKE_MS, &u->err);
	return NULL;
}

/* Both ends' handshakes at once: 0 or the first error, with @err. */
static int mesh_auth(struct vox_link *up, struct vox_link *down, const struct vox_auth_key *key,
		     struct vox_err *err)
{
	struct mesh_up u = { .l = up, .key = key };
	pthread_t t;
	int rc = -pthread_create(&t, NULL, mesh_up_main, &u);

	if (rc)
		return vox_err_set(err, rc, "mesh: no thread for a handshake");
	rc = vox_auth_handshake(down, key, VOX_AUTH_DOWN, MESH_HANDSHAKE_MS, err);
	pthread_join(t, NULL);
	if (!rc && u.rc)
		rc = vox_err_set(err, u.rc, "%s", u.err.msg);
	return rc;
}

/* One authenticated TCP loopback link: ends[0] connected, ends[1] accepted. */
static int mesh_tcp(const struct vox_link_opts *a, const struct vox_link_opts *b,
		    const struct vox_auth_key *key, struct vox_link *ends[2], struct vox_err *err)
{
	uint16_t port = 0;
	int lfd = vox_tcp_listen("127.0.0.1", 0, &port, err), rc = 0;

	ends[0] = ends[1] = NULL;
	if (lfd < 0)
		return lfd;
	ends[0] = vox_tcp_connect("127.0.0.1", port, a, NULL, MESH_HANDSHAKE_MS, err);
	if (ends[0])
		ends[1] = vox_tcp_accept(lfd, b, MESH_HANDSHAKE_MS, err);
	close(lfd);
	if (!ends[0] || !ends[1])
		rc = err && err->code ? err->code : -EIO;
	else if (key)
		rc = mesh_auth(ends[0], ends[1], key, err);
	if (rc) {
		vox_link_free(ends[0]);
		vox_link_free(ends[1]);
		ends[0] = ends[1] = NULL;
	}
	return rc;
}

int vox_mesh_links_local(unsigned n, const uint16_t *ids, bool tcp,
			 const struct vox_auth_key *key, int timeout_ms, struct vox_link **links,
			 struct vox_err *err)
{
	if (n < 1 || n > VOX_COMPOSE_MAX)
		return vox_err_set(err, -EINVAL, "mesh of %u members (1..%u)", n, VOX_COMPOSE_MAX);
	memset(links, 0, (size_t)n * n * sizeof(*links));
	for (unsigned i = 0; i < n; i++)
		for (unsigned j = i + 1; j < n; j++) {
			struct vox_link_opts a = { .node = ids ? ids[i] : (uint16_t)i,
						   .timeout_ms = timeout_ms };
			struct vox_link_opts b = { .node = ids ? ids[j] : (uint16_t)j,
						   .timeout_ms = timeout_ms };
			struct vox_link *ends[2];
			int rc = tcp ? mesh_tcp(&a, &b, key, ends, err) : vox_pair_new(&a, &b, ends);

			if (rc) {
				char why[VOX_ERR_LEN];

				snprintf(why, sizeof(why), "%s",
					 tcp && err && err->msg[0] ? err->msg : strerror(-rc));
				vox_mesh_links_free(n, links);
				return vox_err_set(err, rc, "mesh link %u-%u: %s", i, j, why);
			}
			links[i * n + j] = ends[0];
			links[j * n + i] = ends[1];
		}
	return 0;
}

void vox_mesh_links_free(unsigned n, struct vox_link **links)
{
	for (size_t k = 0; k < (size_t)n * n; k++) {
		vox_link_free(links[k]);
		links[k] = NULL;
	}
}
