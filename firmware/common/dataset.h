/*
 * dataset.h - where a volume comes from and goes to: the spec strings of
 * every front end, parsed in one place.
 *
 * Input (load), chosen by the spec string:
 *   raw:WxHxD:PATH       raw bytes, exactly W*H*D of them (rawvol.h)
 *   raw:WxHxD:PATH.gz    the same, gzip-compressed (exact decompressed length)
 *   phantom:NAME[,noise=N][,seed=S]   a built-in dataset (phantom.h);
 *                        noise 0..255 (default 0), seed 0..2^32-1 (default 0)
 *   PATH                 anything else: NRRD with attached data (nrrd.h),
 *                        raw or gzip encoding as its header says
 *
 * Output (save), the rules of voxfilter's OUTPUT:
 *   PATH                 NRRD; the data gzip-encoded when PATH ends in
 *                        ".nrrd.gz" (or gzip is asked for)
 *   raw:PATH             raw bytes (dimensions not stored), gzip-compressed
 *                        when PATH ends in ".gz": a raw load decides by the
 *                        suffix, so asking for gzip without it is refused
 *   raw:WxHxD:PATH       the same as raw:PATH, and the dimensions must be the
 *                        volume's (so an input spec can name the output); a
 *                        PATH that merely starts like "12x3" stays a name
 *   phantom:...          refused: a phantom is an input only
 *
 * Errors name the spec or the file and the problem in @err->msg; a failed
 * load returns no volume and touches nothing the caller already holds.
 * @err is never cleared here; only .code/.msg or .warn are overwritten.
 *
 * Threading: reentrant.
 */
#ifndef VOX_DATASET_H
#define VOX_DATASET_H

#include <stdbool.h>
#include <stdint.h>

#include "error.h"
#include "phantom.h"
#include "volume.h"

/* The spec grammar in one line each, for usage texts. */
#define VOX_DATASET_INPUT_HELP  "FILE.nrrd, raw:WxHxD:FILE[.gz], phantom:NAME[,noise=N][,seed=S]"
#define VOX_DATASET_OUTPUT_HELP "FILE.nrrd (FILE.nrrd.gz: gzip-encoded), raw:FILE or raw:WxHxD:FILE"
/* vox_phantom_names, space-separated (a test holds the two equal). */
#define VOX_DATASET_PHANTOMS_HELP "head ic pollen ct512 marker"

enum vox_dataset_kind {
	VOX_DATASET_NRRD,
	VOX_DATASET_RAW,
	VOX_DATASET_PHANTOM,
};

enum vox_dataset_dir {
	VOX_DATASET_IN,   /* a spec to load */
	VOX_DATASET_OUT,  /* a spec to save to */
};

/* A parsed spec; the strings point into the spec, which must outlive it. */
struct vox_dataset {
	const char *spec;           /* as given, for messages */
	enum vox_dataset_kind kind;
	const char *path;           /* NRRD, raw: the file */
	bool gzip;                  /* raw: PATH ends in ".gz"; NRRD out: gzip-encode
				       (an NRRD load goes by its header) */
	bool have_dims;             /* raw: WxHxD given (always, for a load) */
	uint64_t dims[3];           /* W, H, D as written (checked for a load) */
	char name[32];              /* phantom */
	struct vox_phantom_opts phantom;
};

/*
 * Parse @spec for @dir into *@ds.  Nothing is opened.  Returns 0, or
 * -EINVAL with a message naming @spec (or the file):
 *   no spec; raw: without WxHxD or PATH (loading), raw: without PATH;
 *   dimensions out of range (-EOVERFLOW for a product above VOX_VOXELS_MAX,
 *   loading); a phantom name that is empty or too long, a bad or unknown
 *   phantom option; a phantom as output.
 * An unknown phantom NAME is found by vox_dataset_read().
 */
int vox_dataset_parse(const char *spec, enum vox_dataset_dir dir, struct vox_dataset *ds,
		      struct vox_err *err);

/*
 * Load the input @ds into a new volume whose src and dst both hold the data
 * and whose row summary is built.  Returns 0 and *@out (caller frees with
 * vox_volume_free), or a negative errno with *@out untouched: those of
 * vox_nrrd_load, vox_rawvol_load or vox_phantom_new.
 */
int vox_dataset_read(const struct vox_dataset *ds, struct vox_volume **out,
		     struct vox_err *err);

/*
 * 0 if @v can be written to the output @ds; -EINVAL with a message naming
 * the spec if raw:WxHxD gives dimensions other than @v's.  Lets a front end
 * refuse a wrong output before it does the work.
 */
int vox_dataset_check(const struct vox_dataset *ds, const struct vox_volume *v,
		      struct vox_err *err);

/*
 * Write .dst of @v to the output @ds (after vox_dataset_check).  The file
 * appears whole or not at all (outfile.h, mode 0644), so a failed save
 * leaves any previous file intact and no temporary behind.  Returns 0 or a
 * negative errno (-EINVAL, -ENOMEM, or that of the failing system call)
 * with a message naming the file.
 */
int vox_dataset_write(const struct vox_dataset *ds, const struct vox_volume *v,
		      struct vox_err *err);

/* Parse @spec as an input and read it: the two calls above in one. */
int vox_dataset_load(const char *spec, struct vox_volume **out, struct vox_err *err);

/*
 * Parse @spec as an output and write @v to it.  @gzip asks for gzip data
 * whatever the name (NRRD), and is -EINVAL for a raw PATH without ".gz".
 */
int vox_dataset_save(const struct vox_volume *v, const char *spec, bool gzip,
		     struct vox_err *err);

#endif
