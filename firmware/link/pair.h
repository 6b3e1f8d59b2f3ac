/*
 * pair.h - the in-board transport: two linked ends (a socketpair) for two
 * cores of one board, or for a whole cluster inside one test process.
 *
 * A stream: frames are not stuffed.  Writes use MSG_NOSIGNAL; an end whose
 * peer is freed reads -ECONNRESET.
 */
#ifndef VOX_PAIR_H
#define VOX_PAIR_H

#include "link.h"

extern const struct vox_link_ops vox_pair_ops;

/*
 * Make two connected links: ends[0] with @a, ends[1] with @b (either may
 * be NULL for defaults).  Returns 0, or -errno with both ends NULL.  Free
 * each with vox_link_free().
 */
int vox_pair_new(const struct vox_link_opts *a, const struct vox_link_opts *b,
		 struct vox_link *ends[2]);

#endif
