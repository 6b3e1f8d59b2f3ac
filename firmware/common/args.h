/*
 * args.h - values of command-line options, parsed strictly, for every
 * program's front end.  Each returns 0 or -EINVAL with a message that names
 * the option and the text: "--threshold '300': expected an integer 0..255".
 */
#ifndef VOX_ARGS_H
#define VOX_ARGS_H

#include <stdint.h>

#include "error.h"
#include "geometry.h"

/* A whole decimal number in [@min, @max] (no sign, nothing after it). */
int vox_arg_uint(const char *opt, const char *s, unsigned long min, unsigned long max,
		 uint32_t *out, struct vox_err *err);

/* Three finite numbers "X,Y,Z" (degrees, for --rot and --step). */
int vox_arg_triple(const char *opt, const char *s, double v[3], struct vox_err *err);

/* A VOI "x0:x1,y0:y1,z0:z1" (0-based, half-open; each value <= VOX_DIM_MAX). */
int vox_arg_voi(const char *opt, const char *s, struct vox_voi *voi, struct vox_err *err);

/* As vox_arg_uint, or hexadecimal after "0x" (codes such as a message type or a node id). */
int vox_arg_uint_hex(const char *opt, const char *s, unsigned long min, unsigned long max,
		     uint32_t *out, struct vox_err *err);

#endif
