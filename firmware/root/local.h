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
#include "common/method.h"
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

/*
 * As vox_local_render with @method; @rot are the angles in degrees that
 * p->view was made from (the reference casts its rays with them).
 */
int vox_local_render_method(const struct vox_render_params *p, enum vox_method method,
			    const double rot[3], const struct vox_volume *vol, uint32_t nslabs,
			    struct vox_image *out, struct vox_err *err);

/*
 * As vox_local_render_method with the ray casters' sampling rate @rate
 * (samples per unit of depth, 1..VOX_RAYCAST_RATE_MAX; 0 = the default;
 * ignored by the other methods).  With p->skip_empty the ray casters build
 * a brick grid (node/bricks.h) of @vol for this call.
 */
int vox_local_render_rate(const struct vox_render_params *p, enum vox_method method,
			  uint32_t rate, const double rot[3], const struct vox_volume *vol,
			  uint32_t nslabs, struct vox_image *out, struct vox_err *err);

#endif
