/*
 * menus.c - the console's menu tables (menus.h).
 *
 * Each entry speaks the command language and nothing else, so a menu
 * session, a script and the autopilot do the same things with the same
 * words.  Operations that take one of a few names (a mode, an edge or a
 * grey-scale filter) ask for the name in a window rather than spending a
 * menu line on each: ten lines do not hold the seed's menus otherwise.
 */
#include "menus.h"

#include "common/geometry.h"
#include "common/volume.h"

#define ASK_FILE_READ(l, cmd, q) \
	{ .label = l, .act = VOX_MENU_ASK, .command = cmd, .ask = VOX_PROMPT_FILE_READ, .question = q }
#define ASK_FILE_WRITE(l, cmd, q) \
	{ .label = l, .act = VOX_MENU_ASK, .command = cmd, .ask = VOX_PROMPT_FILE_WRITE, .question = q }
#define ASK_STRING(l, cmd, q) \
	{ .label = l, .act = VOX_MENU_ASK, .command = cmd, .ask = VOX_PROMPT_STRING, .question = q }
#define ASK_BOOL(l, cmd, q) \
	{ .label = l, .act = VOX_MENU_ASK, .command = cmd, .ask = VOX_PROMPT_BOOL, .question = q }
#define ASK_INT(l, cmd, q, lo, hi)                                                          \
	{ .label = l, .act = VOX_MENU_ASK, .command = cmd, .ask = VOX_PROMPT_INT, .question = q, \
	  .min = lo, .max = hi }
#define RUN(l, cmd) { .label = l, .act = VOX_MENU_RUN, .command = cmd }
#define STATE(l, s) { .label = l, .act = VOX_MENU_STATE, .state = s }
#define GREY(l, why) { .label = l, .act = VOX_MENU_RUN, .command = "", .unavailable = why }

#define GRABBER_SET "the grab source is the display's: voxtfg --grab SOURCE (docs/grabber.md)"
#define N(a) (sizeof(a) / sizeof((a)[0]))

static const struct vox_menu_entry main_menu[] = {
	ASK_FILE_READ("Load Object", "load %s", "Object file (.nrrd .tif .nii DICOM folder)"),
	ASK_STRING("Load Phantom", "load phantom:%s", "Phantom (head[,noise=N][,seed=S])"),
	ASK_STRING("Load Raw Object", "load raw:%s", "Raw object (WxHxD:FILE[.gz])"),
	ASK_FILE_WRITE("Save Object", "save-object %s", "Object file to write (.nrrd[.gz])"),
	ASK_FILE_READ("Load Image", "load-image %s", "Image file to read (8-bit grey .png)"),
	ASK_FILE_WRITE("Save Result", "save %s", "Image file to write (.png)"),
	ASK_FILE_WRITE("Write Raw Result", "save-raw %s", "Raw image file to write"),
	ASK_STRING("Window (16-bit, float)", "window %s", "Window LO:HI or auto (new voxels)"),
	STATE("Shell", VOX_STATE_SHELL),
	RUN("Quit", "quit"),
};

static const struct vox_menu_entry render_menu[] = {
	RUN("Render", "render"),
	STATE("Rotate (arrows)", VOX_STATE_ROTATE),
	STATE("Z-cut (Up/Down)", VOX_STATE_ZCUT),
	STATE("Browse slices (Up/Down)", VOX_STATE_SLICE),
	ASK_STRING("Mode", "mode %s", "Mode: view shade integrate layer mip minip mean cue lit alpha"),
	ASK_STRING("Method", "method %s", "Method: forward splat shear-warp [raycast|reference][-linear]"),
	ASK_INT("Threshold", "threshold %s", "Threshold", 0, 255),
	ASK_INT("Cue", "cue %s", "Depth cue, percent", 0, 100),
	ASK_INT("Image size", "size %s", "Image edge (0: the volume's)", 0, VOX_IMAGE_MAX),
	ASK_STRING("VOI", "voi %s", "VOI x0:x1,y0:y1,z0:z1 or all"),
};

static const struct vox_menu_entry options_menu[] = {
	ASK_STRING("Cluster", "cluster %s", "Cluster (BxC[,tcp|uart|pair]) or none"),
	ASK_STRING("Angles", "rot %s", "Angles X,Y,Z (degrees)"),
	ASK_INT("Step of rotation", "step %s", "Degrees per arrow key", 1, 180),
	ASK_INT("Z-cut depth", "zcut %s", "Z-cut depth", 0, VOX_IMAGE_MAX),
	ASK_BOOL("Skip empty space", "skip %s", "Skip empty space"),
	ASK_INT("Slabs", "slabs %s", "Slabs of a local render", 1, VOX_DIM_MAX),
	ASK_BOOL("Edge adds to voxel", "add %s", "Edge filters add the edge"),
	ASK_FILE_READ("Kernel file", "kernel %s", "Conv kernel file (27 integers, divisor)"),
	ASK_STRING("Gamma", "gamma %s", "Gamma"),
	ASK_FILE_READ("Table file", "table %s", "Grey table file (256 entries)"),
};

static const struct vox_menu_entry color_menu[] = {
	RUN("LUT 0 grey", "lut 0"),
	RUN("LUT 1 inverse grey", "lut 1"),
	RUN("LUT 2 colour scale", "lut 2"),
	RUN("LUT 3 sixteen bands", "lut 3"),
	ASK_FILE_READ("Load LUT", "lut %s", "LUT file to read (768 bytes)"),
	ASK_FILE_WRITE("Save LUT", "save-lut %s", "LUT file to write (768 bytes)"),
	STATE("Edit LUT", VOX_STATE_LUT),
	ASK_STRING("Transfer function", "tf %s", "Alpha: FILE, ramp:LO:HI[:OPACITY][:RRGGBB] or off"),
	/* region growing: the region's measurements, then renders mark it in its colour */
	ASK_STRING("Region (own colour)", "region %s", "Region: X,Y,Z LO:HI [6|26], or off"),
	ASK_STRING("Distance", "distance %s", "Distance: X,Y,Z X,Y,Z"),
};

static const struct vox_menu_entry grabber_menu[] = {
	ASK_INT("Manual grab", "grab %s", "Frames to integrate", 1, 1024),
	ASK_INT("Auto grab", "grab-volume %s 8", "Slices to grab, 8 frames each", 1, VOX_DIM_MAX),
	ASK_INT("Grab to object", "grab-slice %s 8", "Slice to replace, 8 frames", 0,
		VOX_DIM_MAX - 1),
	ASK_FILE_WRITE("Save grab", "save %s", "Image file to write (.png)"),
	GREY("Grabber settings", GRABBER_SET),
	/* the display is the grabber's board (voxtfg serves both) */
	ASK_STRING("Display", "display %s", "Display: tcp:HOST:PORT png:FILE fbdev:DEV or none"),
};

static const struct vox_menu_entry object_menu[] = {
	RUN("Mean filter", "filter mean"),
	RUN("Median filter", "filter median"),
	ASK_STRING("Min / max filter", "filter %s", "Filter: min max"),
	ASK_STRING("Edge filter", "filter %s", "Edge: laplace sobel roberts"),
	RUN("Conv (kernel file)", "filter conv"),
	ASK_STRING("Grey-scale transform", "filter %s", "Grey: equalise gamma table"),
	STATE("Histogram (bars)", VOX_STATE_HISTOGRAM),
	ASK_FILE_WRITE("Histogram to file", "histogram %s", "Histogram file to write"),
	RUN("Reload original", "reload"),
	RUN("Use result as original", "result-as-orig"),
};

static const struct vox_menu_def menus[] = {
	{ "MAIN", main_menu, N(main_menu) },
	{ "RENDER", render_menu, N(render_menu) },
	{ "OPTIONS", options_menu, N(options_menu) },
	{ "COLOR", color_menu, N(color_menu) },
	{ "GRABBER", grabber_menu, N(grabber_menu) },
	{ "OBJECT", object_menu, N(object_menu) },
};

/*
 * The autopilot's demo (F9): a phantom, a turntable of renders, the
 * modes, the LUTs, a filter, and back to the original.  It starts with a
 * load, so it can run round after round.
 */
static const char *const demo[] = {
	"load phantom:head",
	"mode view; rot 0,0,0; lut 0; render",
	"turn 0,15,0; render",
	"turn 0,15,0; render",
	"turn 0,15,0; render",
	"turn 0,15,0; render",
	"mode mip; render",
	"lut 2",
	"turn 15,0,0; render",
	"mode shade; render",
	"lut 3",
	"filter median; render",
	"filter sobel; mode mip; render",
	"reload; lut 0; mode view; rot 0,0,0; render",
};

const char *const *vox_autopilot(unsigned *n)
{
	*n = N(demo);
	return demo;
}

const struct vox_menu_def *vox_menus(unsigned *n)
{
	*n = N(menus);
	return menus;
}
