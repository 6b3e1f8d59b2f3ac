/*
 * grab_source.c - a grab source by its spec (grab.h, vox_grab_open).
 *
 * Apart from grab.c so that what only integrates frames (the display's
 * server, and the root's in-process display with it) does not pull the
 * camera library in; the programs that open sources by name link it.
 */
#include "grab.h"

#include <errno.h>
#include <string.h>

struct vox_grab *vox_grab_open(const char *spec, struct vox_err *err)
{
	static const struct { const char *name; struct vox_grab *(*open)(const char *, struct vox_err *); }
		kinds[] = { { "synth", vox_grab_synth_open }, { "files", vox_grab_files_open },
			    { "libcamera", vox_grab_libcamera_open } };
	const char *colon = strchr(spec, ':');
	size_t n = colon ? (size_t)(colon - spec) : strlen(spec);

	for (size_t i = 0; i < sizeof(kinds) / sizeof(kinds[0]); i++)
		if (strlen(kinds[i].name) == n && !strncmp(spec, kinds[i].name, n))
			return kinds[i].open(colon ? colon + 1 : "", err);
	vox_err_set(err, -EINVAL, "grab source '%s': use synth[:WxH][,noise=S][,seed=N], "
		    "files:DIR or libcamera[:ID]", spec);
	errno = EINVAL;
	return NULL;
}
