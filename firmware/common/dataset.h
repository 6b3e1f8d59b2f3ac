/*
 * dataset.h - where a volume comes from and goes to: the spec strings of
 * every front end, parsed in one place, and the way from a file's samples
 * to the 8-bit cubic voxels the renderer and the filters work on.
 *
 * Input (load), chosen by the spec string:
 *   raw:WxHxD:PATH       raw bytes, exactly W*H*D of them (rawvol.h)
 *   raw:WxHxD:PATH.gz    the same, gzip-compressed (exact decompressed length)
 *   phantom:NAME[,noise=N][,seed=S]   a built-in dataset (phantom.h);
 *                        noise 0..255 (default 0), seed 0..2^32-1 (default 0)
 *   slices:DIR|GLOB      a folder (or a glob pattern) of numbered PNG, PGM or
 *                        TIFF slices, in natural number order (slices.h)
 *   dicom:DIR|GLOB|FILE  a DICOM series: a folder's DICOM files, a pattern's,
 *                        or the series one file belongs to (dicom.h)
 *   PATH                 anything else: a file whose content says what it is:
 *                        NRRD (.nrrd, .nhdr + data file; nrrd.h), TIFF stack
 *                        (tiff.h), NIfTI-1 (.nii, .nii.gz; nifti.h), DICOM
 *                        ('DICM' at offset 128: its series; dicom.h); a
 *                        folder is a DICOM series
 *
 * From samples to voxels (vox_dataset_read_opts):
 *   1. spacing: the file's, an axis the file says nothing about takes x's;
 *      opts->spacing overrides all three (--spacing X,Y,Z);
 *   2. window: 8-bit samples without scaling are the voxels; anything else
 *      goes through a window (window.h): opts->window (--window LO:HI) or
 *      the automatic 0.5/99.5 percentiles;
 *   3. cubic voxels: anisotropic spacing is resampled to the finest one
 *      (resample.h).  Raw and phantom volumes are 8-bit and cubic unless
 *      --spacing says otherwise.
 * The info says what was done (vox_dataset_describe words it for a person).
 *
 * Output (save), the format from the name; a name no writer takes is an
 * error, never a file of another format:
 *   PATH.nrrd            NRRD, raw data; PATH.nrrd.gz: gzip-encoded data
 *   PATH.tif, PATH.tiff  a multi-page 8-bit TIFF stack with ImageJ's voxel
 *                        size (tiff.h: Fiji opens it calibrated)
 *   PATH.nii, PATH.nii.gz  NIfTI-1 (nifti.h)
 *   -                    NRRD on standard output
 *   raw:PATH             raw bytes (dimensions not stored), gzip-compressed
 *                        when PATH ends in ".gz": a raw load decides by the
 *                        suffix, so asking for gzip without it is refused
 *   raw:WxHxD:PATH       the same as raw:PATH, and the dimensions must be the
 *                        volume's (so an input spec can name the output); a
 *                        PATH that merely starts like "12x3" stays a name
 *   phantom:..., slices:..., dicom:...  refused: inputs only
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
#include <stddef.h>
#include <stdint.h>

#include "error.h"
#include "grid.h"
#include "phantom.h"
#include "volume.h"
#include "window.h"

/* The spec grammar in one line each, for usage texts. */
#define VOX_DATASET_INPUT_HELP \
	"FILE (NRRD .nrrd/.nhdr, TIFF stack, NIfTI-1 .nii[.gz], DICOM: by content),\n" \
	"                        DIR or dicom:DIR|GLOB (a DICOM series), slices:DIR|GLOB,\n" \
	"                        raw:WxHxD:FILE[.gz], phantom:NAME[,noise=N][,seed=S]"
#define VOX_DATASET_OUTPUT_HELP \
	"FILE.nrrd[.gz], FILE.tif[f], FILE.nii[.gz], - (NRRD on stdout),\n" \
	"                        raw:FILE or raw:WxHxD:FILE"
/* vox_phantom_names, space-separated (a test holds the two equal). */
#define VOX_DATASET_PHANTOMS_HELP "head ic pollen ct512 marker"

enum vox_dataset_kind {
	VOX_DATASET_NRRD,
	VOX_DATASET_RAW,
	VOX_DATASET_PHANTOM,
	VOX_DATASET_TIFF,
	VOX_DATASET_NIFTI,
	VOX_DATASET_SLICES,
	VOX_DATASET_DICOM,
	VOX_DATASET_FILE,     /* an input PATH: its content decides (vox_dataset_read) */
};

enum vox_dataset_dir {
	VOX_DATASET_IN,   /* a spec to load */
	VOX_DATASET_OUT,  /* a spec to save to */
};

/* A parsed spec; the strings point into the spec, which must outlive it. */
struct vox_dataset {
	const char *spec;           /* as given, for messages */
	enum vox_dataset_kind kind;
	const char *path;           /* file, slices DIR|GLOB */
	bool gzip;                  /* raw: PATH ends in ".gz"; NRRD/NIfTI out: gzip-encode
				       (a load goes by the content) */
	bool have_dims;             /* raw: WxHxD given (always, for a load) */
	uint64_t dims[3];           /* W, H, D as written (checked for a load) */
	char name[32];              /* phantom */
	struct vox_phantom_opts phantom;
};

/* How to turn samples into voxels; all false: the file's spacing, the automatic window. */
struct vox_dataset_opts {
	bool have_spacing;
	double spacing[3];          /* --spacing X,Y,Z: overrides the file's */
	bool have_window;
	struct vox_window window;   /* --window LO:HI */
};

/* What a load found and did. */
struct vox_dataset_info {
	char format[16];            /* "NRRD", "TIFF", "NIfTI-1", "DICOM", "slices", "raw", "phantom" */
	enum vox_sample type;       /* the file's samples */
	uint32_t file_dim[3];       /* as the file holds them */
	double spacing[3];          /* the file's (or --spacing) */
	bool spacing_from_file[3];
	bool spacing_given;         /* --spacing */
	char unit[VOX_UNIT_LEN];
	bool windowed;              /* false: 8-bit samples taken as they are */
	struct vox_window window;
	bool resampled;             /* to cubic voxels of volume->spacing */
	char orient[VOX_ORIENT_LEN];
};

/*
 * Parse @spec for @dir into *@ds.  Nothing is opened.  Returns 0, or
 * -EINVAL with a message naming @spec (or the file):
 *   no spec; raw: without WxHxD or PATH (loading), raw: without PATH;
 *   dimensions out of range (-EOVERFLOW for a product above VOX_VOXELS_MAX,
 *   loading); a phantom name that is empty or too long, a bad or unknown
 *   phantom option; a phantom or slices as output; an output name whose
 *   format no writer has (the message lists the names that are written).
 * An unknown phantom NAME is found by vox_dataset_read().
 */
int vox_dataset_parse(const char *spec, enum vox_dataset_dir dir, struct vox_dataset *ds,
		      struct vox_err *err);

/*
 * Load the input @ds into a new volume whose src and dst both hold the data,
 * whose row summary is built and whose voxels are cubic, turning samples
 * into voxels as @opts says (NULL: the defaults).  *@info (may be NULL)
 * says what was found and done.  Returns 0 and *@out (caller frees with
 * vox_volume_free), or a negative errno with *@out untouched: those of the
 * readers (nrrd.h, tiff.h, nifti.h, slices.h, rawvol.h, phantom.h),
 * vox_window_auto, vox_resample_cubic, or -EINVAL for a file of no format
 * we read (no NRRD, TIFF or NIfTI-1 magic) or a --spacing that is not
 * positive.
 */
int vox_dataset_read_opts(const struct vox_dataset *ds, const struct vox_dataset_opts *opts,
			  struct vox_volume **out, struct vox_dataset_info *info,
			  struct vox_err *err);

/*
 * vox_dataset_read_opts that also hands the file's samples to the caller:
 * when the load windowed them (info->windowed, a file of 16-bit, scaled or
 * float samples), *@keep holds them (caller releases with
 * vox_grid_release); otherwise (8-bit voxels that are their own values,
 * raw, phantom) *@keep is empty.  On failure *@keep is empty.
 */
int vox_dataset_read_keep(const struct vox_dataset *ds, const struct vox_dataset_opts *opts,
			  struct vox_volume **out, struct vox_dataset_info *info,
			  struct vox_grid *keep, struct vox_err *err);

/*
 * New voxels from the kept samples @orig through window @w (NULL: the
 * automatic one), with the spacing and resampling *@info (of the load that
 * kept them) says; on success *@info gets the new window.  Returns 0 and
 * *@out (caller frees), or -EINVAL (no samples), -ENOMEM, those of
 * vox_window_auto and vox_resample_cubic, with *@info and *@out untouched.
 */
int vox_dataset_rewindow(const struct vox_grid *orig, const struct vox_window *w,
			 struct vox_dataset_info *info, struct vox_volume **out,
			 struct vox_err *err);

/* vox_dataset_read_opts with the defaults. */
int vox_dataset_read(const struct vox_dataset *ds, struct vox_volume **out,
		     struct vox_err *err);

/*
 * One line for a person about a load of @spec into @v: format, sample type,
 * the file's size and spacing, window, resampling, orientation.  Returns
 * @buf (always NUL-terminated).
 */
char *vox_dataset_describe(const char *spec, const struct vox_dataset_info *info,
			   const struct vox_volume *v, char *buf, size_t len);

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
 * leaves any previous file intact and no temporary behind ("-" writes to
 * standard output).  Returns 0 or a negative errno (-EINVAL, -ENOMEM, or
 * that of the failing system call) with a message naming the file.
 */
int vox_dataset_write(const struct vox_dataset *ds, const struct vox_volume *v,
		      struct vox_err *err);

/*
 * Write the samples @g (kept by vox_dataset_read_keep: the original values)
 * with @spacing and @unit to the output @ds: NRRD, TIFF or NIfTI in the
 * samples' own type (16-bit stays 16-bit).  A scaled grid is written as
 * float32 values to NRRD and TIFF (they have no scaling), as its samples
 * and scl_slope/scl_inter to NIfTI.  Returns 0 or a negative errno:
 * -EINVAL for raw: and "-" (volumes only), those of the writers.
 */
int vox_dataset_write_grid(const struct vox_dataset *ds, const struct vox_grid *g,
			   const double spacing[3], const char *unit, struct vox_err *err);

/* Parse @spec as an input and read it: the two calls above in one. */
int vox_dataset_load(const char *spec, struct vox_volume **out, struct vox_err *err);

/* The same with @opts and @info (both may be NULL). */
int vox_dataset_load_opts(const char *spec, const struct vox_dataset_opts *opts,
			  struct vox_volume **out, struct vox_dataset_info *info,
			  struct vox_err *err);

/*
 * Parse @spec as an output and write @v to it.  @gzip asks for gzip data
 * whatever the name (NRRD, NIfTI), and is -EINVAL for a raw PATH without
 * ".gz" or a TIFF.
 */
int vox_dataset_save(const struct vox_volume *v, const char *spec, bool gzip,
		     struct vox_err *err);

/*
 * Parse "X,Y,Z" (three positive numbers) for option --@opt into @opts.
 * Returns 0 or -EINVAL with a message naming the option.
 */
int vox_dataset_parse_spacing(const char *opt, const char *s, struct vox_dataset_opts *opts,
			      struct vox_err *err);

#endif
