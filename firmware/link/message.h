/*
 * message.h - every message of the protocol as a plain struct, and its
 * payload encoding.  docs/protocol.md lists each layout byte by byte.
 *
 * A message is named by (tag, type), the two bytes of the frame header;
 * enum vox_msg_type packs them as tag << 8 | type.  Several messages share
 * one payload layout (a "kind"): pe.load.slice, tfg.load.slice and
 * data.slice all carry a slice.  All integers are little-endian and fixed
 * width; there is no padding and no float.
 *
 * Parsing never allocates: bulk data (slice bytes, image planes, text) is
 * returned as pointers into the payload, valid as long as the payload is.
 * A parser accepts exactly the length its layout implies (a newer layout
 * comes with a new protocol version) and rejects values that would make a
 * consumer overrun (sizes against the limits below) with -EBADMSG.  Every
 * size product is computed in 64 bits before it is compared.
 *
 * All functions are reentrant.
 */
#ifndef VOX_MESSAGE_H
#define VOX_MESSAGE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "common/error.h"
#include "common/filter_params.h"
#include "common/geometry.h"
#include "common/image.h"
#include "common/measure.h"
#include "common/method.h"
#include "common/region.h"

/* Main tags (the seed's command, message, data, quit, plus link control). */
enum vox_tag {
	VOX_TAG_LINK = 1,
	VOX_TAG_COMMAND = 2,
	VOX_TAG_MESSAGE = 3,
	VOX_TAG_DATA = 4,
	VOX_TAG_QUIT = 5,
};

#define VOX_MSG(tag, type) ((tag) << 8 | (type))

enum vox_msg_type {
	VOX_MSG_HELLO              = VOX_MSG(VOX_TAG_LINK, 0x01),
	VOX_MSG_SETUP              = VOX_MSG(VOX_TAG_COMMAND, 0x01),
	VOX_MSG_PE_LOAD_SLICE      = VOX_MSG(VOX_TAG_COMMAND, 0x10),
	VOX_MSG_PE_SEND_SLICE      = VOX_MSG(VOX_TAG_COMMAND, 0x11),
	VOX_MSG_PE_RELOAD_ORIG     = VOX_MSG(VOX_TAG_COMMAND, 0x12),
	VOX_MSG_PE_RESULT_AS_ORIG  = VOX_MSG(VOX_TAG_COMMAND, 0x13),
	VOX_MSG_PE_RENDER          = VOX_MSG(VOX_TAG_COMMAND, 0x14),
	VOX_MSG_PE_HISTOGRAM       = VOX_MSG(VOX_TAG_COMMAND, 0x15),
	VOX_MSG_PE_FILTER          = VOX_MSG(VOX_TAG_COMMAND, 0x16),
	VOX_MSG_PE_GREY_TRANSFORM  = VOX_MSG(VOX_TAG_COMMAND, 0x17),
	VOX_MSG_PE_RENDER_METHOD   = VOX_MSG(VOX_TAG_COMMAND, 0x18),   /* v2 */
	VOX_MSG_PE_RENDER_EYE      = VOX_MSG(VOX_TAG_COMMAND, 0x19),   /* v2: with the eye */
	VOX_MSG_MERGE_IMAGE        = VOX_MSG(VOX_TAG_COMMAND, 0x30),
	VOX_MSG_MERGE_HISTOGRAM    = VOX_MSG(VOX_TAG_COMMAND, 0x31),
	VOX_MSG_MERGE_DONE         = VOX_MSG(VOX_TAG_COMMAND, 0x32),
	VOX_MSG_MERGE_LOST         = VOX_MSG(VOX_TAG_COMMAND, 0x33),   /* v2 */
	VOX_MSG_MERGE_SPANS        = VOX_MSG(VOX_TAG_COMMAND, 0x34),   /* v2 */
	/* region growing on the slabs (v2, docs/protocol.md "pe.region") */
	VOX_MSG_PE_REGION          = VOX_MSG(VOX_TAG_COMMAND, 0x20),   /* v2 */
	VOX_MSG_MERGE_REGION       = VOX_MSG(VOX_TAG_COMMAND, 0x40),   /* v2 */
	VOX_MSG_TFG_LOAD_SLICE     = VOX_MSG(VOX_TAG_COMMAND, 0x50),
	VOX_MSG_TFG_SEND_SLICE     = VOX_MSG(VOX_TAG_COMMAND, 0x51),
	VOX_MSG_TFG_SEND_IMAGE     = VOX_MSG(VOX_TAG_COMMAND, 0x52),
	VOX_MSG_TFG_LOAD_IMAGE     = VOX_MSG(VOX_TAG_COMMAND, 0x53),
	VOX_MSG_TFG_MEM_PRESET     = VOX_MSG(VOX_TAG_COMMAND, 0x54),
	VOX_MSG_TFG_LOAD_HISTOGRAM = VOX_MSG(VOX_TAG_COMMAND, 0x55),
	VOX_MSG_TFG_SLICE_BORDER   = VOX_MSG(VOX_TAG_COMMAND, 0x56),
	VOX_MSG_TFG_LOAD_STRING    = VOX_MSG(VOX_TAG_COMMAND, 0x57),
	VOX_MSG_TFG_LOGO           = VOX_MSG(VOX_TAG_COMMAND, 0x58),
	VOX_MSG_TFG_DRAW_LINE      = VOX_MSG(VOX_TAG_COMMAND, 0x59),
	VOX_MSG_TFG_GREY_REF_BAR   = VOX_MSG(VOX_TAG_COMMAND, 0x5a),
	VOX_MSG_TFG_TEST_PATTERN   = VOX_MSG(VOX_TAG_COMMAND, 0x5b),
	VOX_MSG_TFG_CONTINUOUS_GRAB = VOX_MSG(VOX_TAG_COMMAND, 0x5c),
	VOX_MSG_TFG_SNAPSHOT_GRAB  = VOX_MSG(VOX_TAG_COMMAND, 0x5d),
	VOX_MSG_TFG_SELECT_LUT     = VOX_MSG(VOX_TAG_COMMAND, 0x5e),
	VOX_MSG_TFG_LOAD_LUT       = VOX_MSG(VOX_TAG_COMMAND, 0x5f),
	VOX_MSG_TFG_LOAD_PARAMS    = VOX_MSG(VOX_TAG_COMMAND, 0x60),   /* v2 */
	VOX_MSG_TFG_STOP_GRAB      = VOX_MSG(VOX_TAG_COMMAND, 0x61),   /* v2 */
	VOX_MSG_TFG_STAGE_MOVE     = VOX_MSG(VOX_TAG_COMMAND, 0x62),   /* v2 */
	VOX_MSG_TFG_STAGE_HOME     = VOX_MSG(VOX_TAG_COMMAND, 0x63),   /* v2 */
	VOX_MSG_TFG_LOAD_IMAGE_RGB = VOX_MSG(VOX_TAG_COMMAND, 0x64),   /* v2: a colour image */
	VOX_MSG_MESSAGE            = VOX_MSG(VOX_TAG_MESSAGE, 0x01),
	VOX_MSG_DATA_SLICE         = VOX_MSG(VOX_TAG_DATA, 0x01),
	VOX_MSG_DATA_IMAGE         = VOX_MSG(VOX_TAG_DATA, 0x02),
	VOX_MSG_QUIT               = VOX_MSG(VOX_TAG_QUIT, 0x01),
};

/* Payload layouts.  Each message type has exactly one. */
enum vox_msg_kind {
	VOX_KIND_HELLO,
	VOX_KIND_SETUP,
	VOX_KIND_REQUEST,     /* request id + one argument */
	VOX_KIND_SLICE,
	VOX_KIND_RENDER,
	VOX_KIND_HISTREQ,
	VOX_KIND_FILTER,
	VOX_KIND_GREY,
	VOX_KIND_IMAGE,
	VOX_KIND_HISTOGRAM,
	VOX_KIND_DONE,
	VOX_KIND_LINES,
	VOX_KIND_BYTE,
	VOX_KIND_BOX,
	VOX_KIND_STRING,
	VOX_KIND_LINE,
	VOX_KIND_LUT,
	VOX_KIND_TEXT,
	VOX_KIND_LOST,        /* v2 */
	VOX_KIND_PARAMS,      /* v2 */
	VOX_KIND_SPANS,       /* v2 */
	VOX_KIND_RENDER_METHOD, /* v2 */
	/* region growing (v2) */
	VOX_KIND_REGION,        /* v2 */
	VOX_KIND_REGION_SUMS,   /* v2 */
	VOX_KIND_RENDER_EYE,    /* v2: pe.render.method's, then the eye (perspective, stereo) */
	VOX_KIND_LINES_RGB,     /* v2: LINES with 3 bytes (R, G, B) a pixel */
	VOX_KIND_COUNT
};

/* Limits, checked by the parsers before anything is used. */
#define VOX_NODES_MAX     256u      /* entries of a setup's node table */
#define VOX_TEXT_MAX      1024u     /* bytes of message / tfg.load.string text */
#define VOX_KERNEL_EDGE_MAX 7u      /* filter kernel edge per axis */
#define VOX_KERNEL_MAX    (VOX_KERNEL_EDGE_MAX * VOX_KERNEL_EDGE_MAX * VOX_KERNEL_EDGE_MAX)
#define VOX_HIST_BINS     256u
#define VOX_PLANES_MAX    4u        /* planes of one merge.image */
#define VOX_MSG_MAX       (256u << 20) /* largest payload of any message (before chunking) */

/* Roles announced in hello. */
enum vox_role {
	VOX_ROLE_ROOT = 1,
	VOX_ROLE_NODE = 2,
	VOX_ROLE_DISPLAY = 3,
	VOX_ROLE_TOOL = 4,
};

/*
 * The protocol version hello announces; both ends must speak the same
 * (docs/protocol.md, "Versions").  The frame header's version byte is the
 * frame format, VOX_PROTO_VERSION (frame.h), which v2 left as it was.
 */
#define VOX_HELLO_VERSION 2

/* Feature bits announced in hello; a link uses those both ends announce. */
#define VOX_FEATURE_ZLIB 0x1u
#define VOX_FEATURES     VOX_FEATURE_ZLIB   /* what this build offers */

struct vox_msg_hello {
	uint16_t version;      /* VOX_HELLO_VERSION of the sender */
	uint16_t node;         /* sender's node id */
	uint8_t role;          /* enum vox_role */
	uint32_t max_payload;  /* largest frame payload the sender accepts */
	uint32_t features;     /* VOX_FEATURE_* */
	uint32_t mem_mib;      /* v2: the sender's memory budget in MiB, 0..2^24-1 (0: none stated) */
};

enum vox_topology { VOX_TOPO_PIPELINE = 0, VOX_TOPO_TREE = 1 };

struct vox_msg_node {
	uint16_t node;     /* node id */
	uint16_t parent;   /* where its results go (VOX_NODE_ROOT for the first) */
	uint32_t z0, z1;   /* its slab, half-open */
};

struct vox_msg_setup {
	uint32_t request;
	uint32_t dx, dy, dz;
	uint8_t topology;  /* enum vox_topology */
	uint16_t count;    /* 1..VOX_NODES_MAX */
	struct vox_msg_node nodes[VOX_NODES_MAX];
};

/* pe.send.slice (arg = z), pe.reload.orig, pe.result.as.orig, quit, tfg.* without data. */
struct vox_msg_request {
	uint32_t request;
	uint32_t arg;
};

/* One slice of dx*dy voxels: pe.load.slice, tfg.load.slice, data.slice. */
struct vox_msg_slice {
	uint32_t request;
	uint32_t z;
	uint32_t dx, dy;           /* 1..VOX_DIM_MAX */
	const uint8_t *data;       /* dx*dy bytes, row-major */
};

struct vox_msg_render {
	uint32_t request;
	struct vox_render_params p;
};

/*
 * pe.render.method (v2): pe.render's fields and how to render them.  The
 * angles travel as exact integers (each double as m * 2^e), so every node
 * casts the very rays of a local render.
 */
struct vox_msg_render_method {
	struct vox_msg_render r;
	struct vox_render_method how;
};

struct vox_msg_histreq {
	uint32_t request;
	struct vox_voi voi;
	uint8_t threshold;   /* count voxels > threshold */
};

/*
 * pe.filter: the filter's own parameters (common/filter_params.h).  The
 * codec alone knows the wire's values (docs/protocol.md, FILTER): op code
 * = op + 1, flag bit 0 = add, and for conv a 3x3x3 kernel of 16-bit
 * weights with bias 0 (a weight outside -32768..32767 does not encode; a
 * conv of another size or with a bias does not parse).
 */
struct vox_msg_filter {
	uint32_t request;
	struct vox_filter_params p;
	struct vox_voi voi;
};

struct vox_msg_grey {
	uint32_t request;
	struct vox_voi voi;
	uint8_t table[256];
};

/* merge.image planes. */
enum vox_plane_kind {
	VOX_PLANE_MASK = 1,    /* u8 0/1 coverage */
	VOX_PLANE_VALUE = 2,   /* u8 values */
	VOX_PLANE_COUNT = 3,   /* u32 counts (integrate; mean's sample count) */
	VOX_PLANE_SUM = 4,     /* u32 sums (mean, depth-cueing accumulations) */
	VOX_PLANE_DEPTH = 5,   /* u8 or u32 depth */
};

struct vox_msg_plane {
	uint8_t kind;          /* enum vox_plane_kind; unknown kinds are carried and ignored */
	uint8_t bytes;         /* 1, 2 or 4 per sample */
	const uint8_t *data;   /* nrows*w*bytes, little-endian samples */
};

#define VOX_IMAGE_NEAR_HIGH 0x1u  /* the higher-z range is nearer (vox_view_forward(view, 2)) */

struct vox_msg_image {
	uint32_t request;
	uint32_t w, h;             /* whole image */
	uint8_t mode;              /* enum vox_mode */
	uint8_t flags;             /* VOX_IMAGE_NEAR_HIGH, informative */
	uint32_t z0, z1;           /* slices covered, half-open */
	uint32_t row0, nrows;      /* the band carried: rows [row0, row0 + nrows) */
	uint8_t nplanes;
	struct vox_msg_plane planes[VOX_PLANES_MAX];
};

struct vox_msg_histogram {
	uint32_t request;
	uint64_t bins[VOX_HIST_BINS];
};

struct vox_msg_done {
	uint32_t request;
	int32_t status;            /* 0 or a negative errno */
	uint32_t nodes;            /* how many nodes' results this reply merges */
};

/* Image rows (tfg.load.image, data.image). */
struct vox_msg_lines {
	uint32_t request;
	uint32_t w, h;             /* whole image */
	uint32_t row0, nrows;
	const uint8_t *data;       /* nrows*w bytes */
};

struct vox_msg_byte {
	uint8_t value;             /* tfg.mem.preset: colour; tfg.select.lut: 0..3 */
};

struct vox_msg_box {
	int32_t x, y;
	uint32_t w, h;
	uint8_t colour;
};

struct vox_msg_string {
	int32_t x, y;
	uint8_t bg, fg;
	uint16_t len;              /* 0..VOX_TEXT_MAX */
	const char *text;          /* not NUL-terminated */
};

struct vox_msg_line {
	int32_t x0, y0, x1, y1;
	uint8_t colour;
};

struct vox_msg_lut {
	uint8_t lut;               /* 0..3 */
	uint8_t r[256], g[256], b[256];
};

struct vox_msg_text {
	char sender[8];            /* the seed's 8-byte sender id, NUL-padded */
	uint16_t len;              /* 0..VOX_TEXT_MAX */
	const char *text;          /* not NUL-terminated */
};

/*
 * merge.lost (v2): a node's parent reports that the node's subtree stopped
 * answering, in place of v1's free-text message.
 */
struct vox_msg_lost {
	uint16_t node;             /* the lost node's wire id */
	uint32_t z0, z1;           /* the slices its subtree held, half-open */
	int32_t error;             /* negative errno: -ETIMEDOUT silent, -ECANCELED quit
				      before answering, -ESHUTDOWN gone during quit, else
				      its link's failure (-ECONNRESET, ...) */
};

/*
 * tfg.load.params (v2): the seed's parameter lines and the axis cross of
 * the render on the display.  The display converts it to its own struct
 * vox_tfg_params (tfg/layout.h); link/ does not depend on tfg/.
 */
#define VOX_PARAMS_ANGLE_MAX 36000   /* |angle_cdeg|: one turn, in hundredths of a degree */
#define VOX_PARAMS_UNIT      16384   /* axis components: unit length, |component| <= it */
#define VOX_PARAMS_DESC_MAX  64      /* descriptor bytes on the wire, NUL-padded */

struct vox_msg_params {
	int32_t angle_cdeg[3];     /* rotation about x, y, z, -36000..36000 */
	uint8_t mode;              /* enum vox_mode */
	uint8_t threshold;
	uint8_t lut;               /* the LUT in use, 0..3 */
	uint32_t zcut;             /* 0..2 * VOX_DIM_MAX */
	int16_t axis[3][3];        /* object axis a in view space: [a][0] right, [a][1] down,
				      [a][2] towards the viewer; unit VOX_PARAMS_UNIT */
	char desc[VOX_PARAMS_DESC_MAX + 1];  /* the descriptor, NUL-terminated; no NUL inside */
};

/*
 * merge.spans (v2): one band of a partial image, only its runs of covered
 * pixels (struct vox_image_patch says what the fields mean;
 * docs/protocol.md gives the layout).  Parsed, the pointers point into
 * the payload; to encode, vox_msg_spans_from sets @src and the samples
 * are gathered from its rows while the payload is written (with @src NULL
 * they are taken from the packed pointers, so a parsed message re-encodes
 * as it came).
 */
struct vox_msg_spans {
	uint32_t request;
	uint32_t w, h;             /* whole image */
	uint8_t mode;              /* enum vox_mode */
	uint8_t flags;             /* VOX_IMAGE_NEAR_HIGH, informative */
	uint8_t count_bytes;       /* 1, 2 or 4 (integrate, mean), else 0 */
	uint8_t sum_bytes;         /* 1, 2 or 4 (mean), else 0 */
	uint32_t z0, z1;           /* slices covered, half-open */
	uint32_t row0, nrows;      /* the band: rows [row0, row0 + nrows) */
	uint32_t y0, ny;           /* rows [y0, y0 + ny) of the band have runs */
	uint32_t nruns, npix;      /* runs, and the pixels in them */
	const uint8_t *rowruns;    /* ny x u16: runs of each row */
	const uint8_t *runs;       /* nruns x (u16 x0, u16 x1) */
	const uint8_t *val, *count, *sum;          /* npix samples each (parsed) */
	const struct vox_image *src;               /* encoding: the image the samples are in */
};

/*
 * pe.region (v2): one round of region growing on every node (docs/protocol.md
 * "pe.region"): round 0 clears the labels and grows from the seed, each
 * round sends the slab's border slices of labels to the neighbours first
 * and grows from theirs.
 */
#define VOX_REGION_MEASURE 0x1u    /* flags: measure the slab after the round */
#define VOX_REGION_LABELS  0x2u    /* flags: send the slab's labels to the root (data.slice) */

struct vox_msg_region {
	uint32_t request;
	uint32_t round;            /* 0: start again */
	struct vox_region_params p;   /* seed, range, connectivity, VOI */
	uint8_t flags;             /* VOX_REGION_* */
};

/* merge.region (v2): the merged answer of a round, summed over the nodes. */
struct vox_msg_region_sums {
	uint32_t request;
	uint32_t nodes;            /* how many nodes' answers this one sums */
	uint64_t added;            /* voxels labelled in this round */
	struct vox_measure_sums s; /* with VOX_REGION_MEASURE, else zero (lo all 0xffffffff) */
};

struct vox_msg {
	uint16_t type;             /* enum vox_msg_type */
	union {
		struct vox_msg_hello hello;
		struct vox_msg_setup setup;
		struct vox_msg_request request;
		struct vox_msg_slice slice;
		struct vox_msg_render render;
		struct vox_msg_render_method render_method;
		struct vox_msg_histreq histreq;
		struct vox_msg_filter filter;
		struct vox_msg_grey grey;
		struct vox_msg_image image;
		struct vox_msg_histogram histogram;
		struct vox_msg_done done;
		struct vox_msg_lines lines;
		struct vox_msg_byte byte;
		struct vox_msg_box box;
		struct vox_msg_string string;
		struct vox_msg_line line;
		struct vox_msg_lut lut;
		struct vox_msg_text text;
		struct vox_msg_lost lost;
		struct vox_msg_params params;
		struct vox_msg_spans spans;
		struct vox_msg_region region;            /* v2 */
		struct vox_msg_region_sums region_sums;  /* v2 */
	} u;
};

/* Kind (payload layout) of message @type, or -ENOMSG for an unknown type. */
int vox_msg_kind(uint16_t type);

/* Name of @type ("pe.render", "merge.image", ...), or NULL if unknown. */
const char *vox_msg_name(uint16_t type);

/* Message type for @name, or -ENOMSG. */
int vox_msg_lookup(const char *name);

/*
 * Every known message type, in protocol order, for tests and tools: fills
 * up to @cap entries of @types and returns the total number.
 */
size_t vox_msg_types(uint16_t *types, size_t cap);

/* Encoded payload size of @m, or 0 with errno EINVAL if @m cannot be encoded. */
size_t vox_msg_size(const struct vox_msg *m);

/*
 * Encode @m's payload into @out (room for @cap bytes).  Returns the length,
 * or -EINVAL (a field out of range, unknown type) or -EMSGSIZE (@cap too
 * small).  Values are checked as the parser would check them, so whatever
 * encodes also parses.
 */
long vox_msg_encode(const struct vox_msg *m, uint8_t *out, size_t cap);

/*
 * Parse the payload @p of @len bytes of message @type into @m.  Returns 0,
 * -ENOMSG (unknown type) or -EBADMSG (wrong length or a field out of range;
 * @err says which).  Pointers in @m point into @p.
 */
int vox_msg_parse(uint16_t type, const uint8_t *p, size_t len, struct vox_msg *m,
		  struct vox_err *err);

/* Typed shorthands for the two messages the cluster lives on. */
long vox_msg_render_encode(uint32_t request, const struct vox_render_params *p, uint8_t *out,
			   size_t cap);
int vox_msg_render_parse(const uint8_t *p, size_t len, uint32_t *request,
			 struct vox_render_params *out, struct vox_err *err);

/*
 * Describe rows [row0, row0 + nrows) of @img as a merge.image in @m (planes
 * point into @img: mask, then value or count).  Returns 0 or -EINVAL.
 */
int vox_msg_image_from(struct vox_msg *m, uint32_t request, const struct vox_image *img,
		       const struct vox_view *view, uint32_t row0, uint32_t nrows);

/*
 * Copy the band of a parsed merge.image into @img, which must have the
 * message's size and mode; sets img->z0/z1.  Planes @img has no use for
 * are ignored.  Returns 0, or -EBADMSG when the sizes or mode differ or a
 * plane @img needs is missing.
 */
int vox_msg_image_apply(const struct vox_msg_image *m, struct vox_image *img,
			struct vox_err *err);

/* Bytes of the run lists vox_msg_spans_from needs for a band of @nrows rows @w wide. */
size_t vox_msg_spans_room(uint32_t w, uint32_t nrows);

/*
 * Describe rows [row0, row0 + nrows) of @img as a merge.spans in @m: each
 * row's runs of covered pixels, the rows without any at either end of the
 * band left out, count and sum samples as narrow as the band's largest
 * value allows.  @lists (vox_msg_spans_room(img->w, nrows) bytes, the
 * caller's) receives the run lists and must live as long as @m; the
 * samples stay in @img until encoding.  Returns 0 or -EINVAL (band outside
 * the image, or wider than 65535).
 */
int vox_msg_spans_from(struct vox_msg *m, uint32_t request, const struct vox_image *img,
		       const struct vox_view *view, uint32_t row0, uint32_t nrows,
		       uint8_t *lists);

/* The patch a parsed merge.spans carries (pointers into its payload). */
void vox_msg_spans_patch(const struct vox_msg_spans *m, struct vox_image_patch *p);

/*
 * The request id a reply carries back (merge.image, merge.spans, merge.histogram,
 * merge.done, data.slice); false for messages that are not replies.
 */
bool vox_msg_reply_request(const struct vox_msg *m, uint32_t *request);

/* One line describing @m for people (voxlink dump); returns snprintf's count. */
int vox_msg_format(const struct vox_msg *m, char *buf, size_t len);

#endif
