/*
 * cluster.h - test helpers: a whole cluster in the test process
 * (root/launch.c) with its controller, set up and loaded with a volume.
 * Every helper fails the running cmocka test on error.
 */
#ifndef VOX_TEST_CLUSTER_H
#define VOX_TEST_CLUSTER_H

#include <stdbool.h>
#include <stdint.h>

#include "common/volume.h"
#include "root/controller.h"
#include "root/launch.h"

struct cluster {
	struct vox_launch *launch;
	struct vox_ctl *ctl;
	int nodes;
};

/* VOX_TIME_SCALE (tests/run.sh), at least 1. */
int cluster_time_scale(void);

/* A new random cluster key in the key file @path (mode 0600; link/auth.h), also into *@key if not NULL. */
struct vox_auth_key;
void cluster_write_key(const char *path, struct vox_auth_key *key);

/* Start the cluster @spec ("BxC[,tcp|uart|pair][,pipeline|tree][,mesh]"), set it up for @v and load it. */
void cluster_up(struct cluster *cl, const char *spec, const struct vox_volume *v);

/* Render @s on the cluster: the single-process render's bytes, or the test fails naming @spec. */
struct scene;
void cluster_check_render(struct cluster *cl, const struct vox_volume *v, const struct scene *s,
			  const char *spec);

/*
 * cluster_check_render for every mode the wire carries (@all_modes false:
 * every other one, alternating by view) at four views (one past 180
 * degrees); returns the renders made.
 */
uint64_t cluster_check_views(struct cluster *cl, const struct vox_volume *v, const char *spec,
			     bool all_modes);

/* Quit in order and join every node (each must have quit cleanly). */
void cluster_down(struct cluster *cl, const char *spec);

#endif
