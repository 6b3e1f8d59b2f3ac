/*
 * local.h - rendering without a cluster: the whole volume in this process,
 * split into slabs and composited exactly as a pipeline of nodes would.
 */
#ifndef VOX_LOCAL_H
#define VOX_LOCAL_H

#include <stdint.h>

#include "common/error.h"
#include "common/geometry.h"
#include "common/image.h"
#include "common/volume.h"

/*
 * Render @vol (all slices) in @nslabs balanced slabs (1 <= nslabs <= dz),
 * compositing them in pipeline order (the last slab first, each earlier
 * slab merged into the running result), into @out (p->view.w x h, mode
 * p->mode; it then covers [0, dz)).  Returns 0, -EINVAL or -ENOMEM with a
 * message.
 */
int vox_local_render(const struct vox_render_params *p, const struct vox_volume *vol,
		     uint32_t nslabs, struct vox_image *out, struct vox_err *err);

#endif
