/*
 * mesh.h - the direct links of a mesh (node/compose.h) made inside one
 * process: every member linked to every other, over in-board pairs or
 * over TCP on the loopback, each TCP link authenticated with the cluster
 * key as every board link is (link/auth.h; the lower member's end
 * connects and is the UP side).  The whole mesh of an in-process cluster,
 * a test or a bench; a mesh across boards is not made here.
 */
#ifndef VOX_MESH_H
#define VOX_MESH_H

#include <stdbool.h>

#include "common/error.h"
#include "link/auth.h"
#include "link/link.h"

/*
 * Links of a full mesh of @n (1..VOX_COMPOSE_MAX) members into @links (n*n
 * entries, links[i * n + j]: member i's end towards member j; the diagonal
 * NULL).  Member i's ends carry node id @ids[i] (NULL: i).  @tcp: TCP over
 * 127.0.0.1 authenticated with @key (NULL: not), else pairs.  Each link
 * waits @timeout_ms by default (0: the link's default).  Returns 0, or a
 * negative errno with @err saying which link failed and nothing left
 * open.  Free with vox_mesh_links_free().
 */
int vox_mesh_links_local(unsigned n, const uint16_t *ids, bool tcp,
			 const struct vox_auth_key *key, int timeout_ms, struct vox_link **links,
			 struct vox_err *err);

/* Free every link of a mesh of @n (NULL entries are skipped) and set them NULL. */
void vox_mesh_links_free(unsigned n, struct vox_link **links);

#endif
