/*
 * gencorpus - writes the fuzzers' seed corpora (tests/fuzz/corpus/), a few
 * valid inputs per target, from the protocol's own encoders:
 *
 *   gencorpus DIR
 *
 * DIR/frame/     streams for fuzz_frame: mode byte, step byte, then frames
 *                (plain and stuffed; a chunked and a compressed object)
 * DIR/msg_KIND/  for each payload layout: type index byte + a valid payload
 * DIR/chunk/     chunk payloads for fuzz_chunk, separated by 0xff 0xff
 * DIR/cobs/      byte strings with zeros at block edges
 *
 * The output is deterministic; `make fuzz-corpus` regenerates it.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "common/alloc.h"
#include "common/nrrd.h"
#include "common/volume.h"
#include "link/chunk.h"
#include "link/compress.h"
#include "link/message.h"

static const char *const kind_names[VOX_KIND_COUNT] = {
	[VOX_KIND_HELLO] = "hello", [VOX_KIND_SETUP] = "setup", [VOX_KIND_REQUEST] = "request",
	[VOX_KIND_SLICE] = "slice", [VOX_KIND_RENDER] = "render", [VOX_KIND_HISTREQ] = "histreq",
	[VOX_KIND_FILTER] = "filter", [VOX_KIND_GREY] = "grey", [VOX_KIND_IMAGE] = "image",
	[VOX_KIND_HISTOGRAM] = "histogram", [VOX_KIND_DONE] = "done", [VOX_KIND_LINES] = "lines",
	[VOX_KIND_BYTE] = "byte", [VOX_KIND_BOX] = "box", [VOX_KIND_STRING] = "string",
	[VOX_KIND_LINE] = "line", [VOX_KIND_LUT] = "lut", [VOX_KIND_TEXT] = "text",
	[VOX_KIND_LOST] = "lost", [VOX_KIND_PARAMS] = "params",
	[VOX_KIND_SPANS] = "spans", [VOX_KIND_RENDER_METHOD] = "render_method",
	/* region growing (v2) */
	[VOX_KIND_REGION] = "region", [VOX_KIND_REGION_SUMS] = "region_sums",
	[VOX_KIND_RENDER_EYE] = "render_eye", [VOX_KIND_LINES_RGB] = "lines_rgb",
};

static uint8_t bulk[1024];

static void sample(uint16_t type, struct vox_msg *m)
{
	memset(m, 0, sizeof(*m));
	m->type = type;
	switch (vox_msg_kind(type)) {
	case VOX_KIND_HELLO:
		m->u.hello = (struct vox_msg_hello){ 1, 2, VOX_ROLE_NODE, 65536, VOX_FEATURE_ZLIB, 0 };
		break;
	case VOX_KIND_SETUP:
		m->u.setup = (struct vox_msg_setup){ .request = 1, .dx = 16, .dy = 12, .dz = 8,
						     .topology = VOX_TOPO_TREE, .count = 2 };
		m->u.setup.nodes[0] = (struct vox_msg_node){ 1, 0, 0, 4 };
		m->u.setup.nodes[1] = (struct vox_msg_node){ 2, 1, 4, 8 };
		break;
	case VOX_KIND_REQUEST:
		m->u.request = (struct vox_msg_request){ 3, 1 };
		break;
	case VOX_KIND_SLICE:
		m->u.slice = (struct vox_msg_slice){ 1, 2, 16, 12, bulk };
		break;
	case VOX_KIND_RENDER:
		vox_view_init(&m->u.render.p.view, 16, 12, 8, 30, 45, 60, 0, NULL);
		m->u.render.request = 4;
		m->u.render.p.mode = VOX_MODE_VIEW;
		m->u.render.p.voi = vox_voi_all(16, 12, 8);
		m->u.render.p.threshold = 10;
		m->u.render.p.skip_empty = true;
		break;
	case VOX_KIND_RENDER_EYE:
		m->u.render_method.r.p.eye = 60;
		m->u.render_method.r.p.eye_x = 8;
		/* fall through */
	case VOX_KIND_RENDER_METHOD:
		vox_view_init(&m->u.render_method.r.p.view, 16, 12, 8, 30, 45.5, -60.25, 0, NULL);
		m->u.render_method.r.request = 4;
		m->u.render_method.r.p.mode = VOX_MODE_MIP;
		m->u.render_method.r.p.voi = vox_voi_all(16, 12, 8);
		m->u.render_method.r.p.threshold = 10;
		m->u.render_method.how = (struct vox_render_method){ VOX_METHOD_RAYCAST_LINEAR, 3,
								      { 30, 45.5, -60.25 } };
		break;
	case VOX_KIND_HISTREQ:
		m->u.histreq = (struct vox_msg_histreq){ 5, { 0, 16, 0, 12, 0, 8 }, 3 };
		break;
	case VOX_KIND_FILTER:
		m->u.filter = (struct vox_msg_filter){ .request = 6, .p = { .op = VOX_FILTER_CONV,
										 .kernel = { { 1, 1, 1 }, 3 } },
						       .voi = { 0, 16, 0, 12, 0, 8 } };
		break;
	case VOX_KIND_GREY:
		for (int i = 0; i < 256; i++)
			m->u.grey.table[i] = (uint8_t)(255 - i);
		m->u.grey.voi = (struct vox_voi){ 0, 16, 0, 12, 0, 8 };
		break;
	case VOX_KIND_IMAGE:
		m->u.image = (struct vox_msg_image){ .request = 7, .w = 8, .h = 8, .mode = VOX_MODE_VIEW,
						     .z0 = 0, .z1 = 4, .row0 = 2, .nrows = 4,
						     .nplanes = 2 };
		m->u.image.planes[0] = (struct vox_msg_plane){ VOX_PLANE_MASK, 1, bulk };
		m->u.image.planes[1] = (struct vox_msg_plane){ VOX_PLANE_VALUE, 1, bulk };
		break;
	case VOX_KIND_HISTOGRAM:
		for (int i = 0; i < 256; i++)
			m->u.histogram.bins[i] = (uint64_t)i * 3;
		break;
	case VOX_KIND_DONE:
		m->u.done = (struct vox_msg_done){ 8, 0, 2 };
		break;
	case VOX_KIND_LINES:
	case VOX_KIND_LINES_RGB:
		m->u.lines = (struct vox_msg_lines){ 9, 8, 8, 0, 2, bulk };
		break;
	case VOX_KIND_BYTE:
		m->u.byte.value = 1;
		break;
	case VOX_KIND_BOX:
		m->u.box = (struct vox_msg_box){ 1, 2, 3, 4, 5 };
		break;
	case VOX_KIND_STRING:
		m->u.string = (struct vox_msg_string){ 1, 2, 0, 255, 5, "hello" };
		break;
	case VOX_KIND_LINE:
		m->u.line = (struct vox_msg_line){ 0, 0, 10, 20, 255 };
		break;
	case VOX_KIND_LUT:
		for (int i = 0; i < 256; i++)
			m->u.lut.r[i] = m->u.lut.g[i] = m->u.lut.b[i] = (uint8_t)i;
		break;
	case VOX_KIND_TEXT:
		m->u.text = (struct vox_msg_text){ "node-01", 4, "done" };
		break;
	case VOX_KIND_LOST:
		m->u.lost = (struct vox_msg_lost){ 2, 4, 8, -ETIMEDOUT };
		break;
	/* region growing (v2) */
	case VOX_KIND_REGION:
		m->u.region = (struct vox_msg_region){ 11, 3, { { 5, 6, 7 }, 20, 200, 26,
							      { 0, 16, 0, 12, 0, 8 } },
						       VOX_REGION_MEASURE };
		break;
	case VOX_KIND_REGION_SUMS:
		m->u.region_sums = (struct vox_msg_region_sums){ 12, 3, 40, { 100, { 60, 50, 40 }, 60,
										  { 700, 800, 900 },
										  { 1, 2, 3 },
										  { 9, 10, 11 } } };
		break;
	case VOX_KIND_PARAMS:
		m->u.params = (struct vox_msg_params){ { 3000, 4500, 0 }, VOX_MODE_VIEW, 10, 2, 0,
						       { { 11585, 0, -11585 }, { 0, 16384, 0 },
							 { 11585, 0, 11585 } }, "phantom:head" };
		break;
	case VOX_KIND_SPANS: {
		/* a 4x4 mean image, band [1,4): row 2 runs [0,1) [2,3), row 3 [0,4) */
		static const uint8_t rowruns[4] = { 2, 0, 1, 0 };
		static const uint8_t runs[12] = { 0, 0, 1, 0, 2, 0, 3, 0, 0, 0, 4, 0 };
		m->u.spans = (struct vox_msg_spans){ .request = 3, .w = 4, .h = 4,
						     .mode = VOX_MODE_MEAN, .count_bytes = 1,
						     .sum_bytes = 2, .z0 = 0, .z1 = 4, .row0 = 1,
						     .nrows = 3, .y0 = 2, .ny = 2, .nruns = 3, .npix = 6,
						     .rowruns = rowruns, .runs = runs, .count = bulk,
						     .sum = bulk + 16 };
		break;
	}
	}
}

static int write_file(const char *dir, const char *sub, int n, const uint8_t *p, size_t len)
{
	char path[512];
	FILE *f;

	snprintf(path, sizeof(path), "%s/%s", dir, sub);
	mkdir(path, 0755);
	snprintf(path, sizeof(path), "%s/%s/seed-%03d", dir, sub, n);
	f = fopen(path, "wb");
	if (!f || fwrite(p, 1, len, f) != len || fclose(f)) {
		fprintf(stderr, "gencorpus: %s: %s\n", path, strerror(errno));
		return 1;
	}
	return 0;
}

static size_t put_frame(uint8_t *out, uint16_t type, uint8_t flags, const uint8_t *p, size_t len,
			bool stuffed)
{
	static uint8_t scratch[VOX_FRAME_MAX];
	static uint32_t seq;
	struct vox_frame_hdr h = { .tag = (uint8_t)(type >> 8), .type = (uint8_t)type,
				   .flags = flags, .src = 1, .seq = seq++, .len = (uint32_t)len };
	long n = vox_frame_encode(&h, p, len, stuffed, scratch, out, 1 << 16);

	return n > 0 ? (size_t)n : 0;
}

/* Append one fuzz_node record (u16 type, u16 length, payload) for @m to @out at *@n. */
static void node_record(uint8_t *out, size_t cap, size_t *n, const struct vox_msg *m)
{
	long len = vox_msg_encode(m, out + *n + 4, cap - *n - 4);

	if (len < 0 || len > 0xffff)
		return;
	vox_put16(out + *n, m->type);
	vox_put16(out + *n + 2, (uint16_t)len);
	*n += 4 + (size_t)len;
}

/* Seeds for fuzz_node: a setup of one node, its slices, then each kind of work (and bad values). */
static int node_seeds(const char *dir)
{
	static uint8_t out[1 << 16], slice[8 * 8];
	static struct vox_msg m;
	size_t n = 0;
	int rc = 0, seed = 0;

	for (size_t i = 0; i < sizeof(slice); i++)
		slice[i] = (uint8_t)(i * 11);
	m.type = VOX_MSG_SETUP;
	m.u.setup = (struct vox_msg_setup){ .request = 1, .dx = 8, .dy = 8, .dz = 8, .count = 1 };
	m.u.setup.nodes[0] = (struct vox_msg_node){ 1, 0, 0, 8 };
	node_record(out, sizeof(out), &n, &m);
	for (uint32_t z = 0; z < 8; z++) {
		m.type = VOX_MSG_PE_LOAD_SLICE;
		m.u.slice = (struct vox_msg_slice){ 0, z, 8, 8, slice };
		node_record(out, sizeof(out), &n, &m);
	}
	size_t base = n;
	for (int v = 0; v < 2; v++) {   /* a good render, then one with INT32_MIN steps */
		n = base;
		m.type = VOX_MSG_PE_RENDER;
		m.u.render = (struct vox_msg_render){ .request = 2 };
		m.u.render.p.mode = VOX_MODE_MIP;
		m.u.render.p.voi = vox_voi_all(8, 8, 8);
		vox_view_init(&m.u.render.p.view, 8, 8, 8, 10, 20, 30, 0, NULL);
		if (v)
			m.u.render.p.view.step[0][0] = INT32_MIN;
		node_record(out, sizeof(out), &n, &m);
		rc |= write_file(dir, "node", seed++, out, n);
	}
	for (int v = 0; v < 2; v++) {   /* a conv filter, then one with divisor INT32_MIN */
		n = base;
		m.type = VOX_MSG_PE_FILTER;
		m.u.filter = (struct vox_msg_filter){ .request = 3, .voi = vox_voi_all(8, 8, 8) };
		m.u.filter.p.op = VOX_FILTER_CONV;
		m.u.filter.p.kernel.w[13] = 2;
		m.u.filter.p.kernel.divisor = v ? INT32_MIN : 2;
		node_record(out, sizeof(out), &n, &m);
		m.type = VOX_MSG_PE_HISTOGRAM;
		m.u.histreq = (struct vox_msg_histreq){ 4, vox_voi_all(8, 8, 8), 10 };
		node_record(out, sizeof(out), &n, &m);
		rc |= write_file(dir, "node", seed++, out, n);
	}
	/* region growing (v2): two rounds, the second measuring and sending the labels */
	n = base;
	for (uint32_t round = 0; round < 2; round++) {
		m.type = VOX_MSG_PE_REGION;
		m.u.region = (struct vox_msg_region){ 5 + round, round, { { 3, 3, 3 }, 20, 200, 26,
									 vox_voi_all(8, 8, 8) },
						      round ? VOX_REGION_MEASURE | VOX_REGION_LABELS : 0 };
		node_record(out, sizeof(out), &n, &m);
	}
	rc |= write_file(dir, "node", seed++, out, n);
	return rc;
}

/* Seeds for the file parsers: small NRRD files (raw and gzip) and cluster files. */
static int file_seeds(const char *dir)
{
	static const char *const clusters[] = {
		"board 0 cores 2 link tcp 127.0.0.1:7000\n",
		"topology tree\nkey /etc/voxproc/cluster.key\nmemory 512\n"
		"board 0 cores 4 link tcp 10.0.0.2:7000\nboard 1 cores 4 link tcp [fe80::2]:7000\n"
		"bind 1 0.0.0.0\n",
		"insecure\nboard 0 cores 1 link uart /dev/ttyAMA0 3000000 from /dev/ttyUSB0 rtscts\n"
		"board 1 cores 1 link uart - 115200 from -\n",
		"# a comment\nboard 0 cores 2 link pair\nboard 1 cores 2 link pair\n",
	};
	char path[512], tmpl[] = "/tmp/gencorpus.XXXXXX";
	struct vox_volume *v = vox_volume_new(5, 4, 3);
	uint8_t buf[4096];
	int rc = 0, n = 0;

	for (size_t i = 0; i < sizeof(clusters) / sizeof(clusters[0]); i++)
		rc |= write_file(dir, "cluster", (int)i, (const uint8_t *)clusters[i],
				 strlen(clusters[i]));
	if (!v || !mkdtemp(tmpl))
		return 1;
	for (size_t i = 0; i < 5 * 4 * 3; i++)
		v->src[i] = v->dst[i] = (uint8_t)(i * 7);
	for (int gz = 0; gz < 2; gz++) {
		FILE *f;
		size_t len;

		snprintf(path, sizeof(path), "%s/seed.nrrd", tmpl);
		if (vox_nrrd_save(v, path, gz, NULL) || !(f = fopen(path, "rb")))
			return 1;
		len = fread(buf, 1, sizeof(buf), f);
		fclose(f);
		unlink(path);
		rc |= write_file(dir, "nrrd", n++, buf, len);
	}
	rmdir(tmpl);
	vox_volume_free(v);
	return rc;
}

int main(int argc, char **argv)
{
	static uint8_t buf[1 << 16], pl[8192];
	uint16_t types[64];
	size_t nt = vox_msg_types(types, 64);
	int rc = 0;

	if (argc != 2) {
		fprintf(stderr, "usage: gencorpus DIR\n");
		return 1;
	}
	mkdir(argv[1], 0755);
	for (size_t i = 0; i < sizeof(bulk); i++)
		bulk[i] = (uint8_t)(i % 7 == 0 ? 0 : i);

	/* one payload per message type, under its layout's directory */
	for (int k = 0; k < VOX_KIND_COUNT; k++) {
		char sub[64];
		int idx = 0, n = 0;
		snprintf(sub, sizeof(sub), "msg_%s", kind_names[k]);
		for (size_t t = 0; t < nt; t++) {
			struct vox_msg m;
			if (vox_msg_kind(types[t]) != k)
				continue;
			sample(types[t], &m);
			buf[0] = (uint8_t)idx++;
			long len = vox_msg_encode(&m, buf + 1, sizeof(buf) - 1);
			if (len < 0) {
				fprintf(stderr, "gencorpus: %s does not encode\n", vox_msg_name(types[t]));
				return 1;
			}
			rc |= write_file(argv[1], sub, n++, buf, (size_t)len + 1);
		}
	}

	/* frame streams, plain and stuffed */
	for (int stuffed = 0; stuffed < 2; stuffed++) {
		size_t n = 0;
		buf[n++] = (uint8_t)stuffed;
		buf[n++] = 13;
		for (size_t t = 0; t < nt; t += 5) {
			struct vox_msg m;
			sample(types[t], &m);
			long len = vox_msg_encode(&m, pl, sizeof(pl));
			n += put_frame(buf + n, types[t], 0, pl, (size_t)len, stuffed);
		}
		rc |= write_file(argv[1], "frame", stuffed, buf, n);

		/* a 2016-byte slice in two chunks, and a compressed one */
		struct vox_msg m;
		static uint8_t big[2000];
		memset(big, 0, sizeof(big));
		sample(VOX_MSG_DATA_SLICE, &m);
		m.u.slice.dx = 50;
		m.u.slice.dy = 40;
		m.u.slice.data = big;
		long len = vox_msg_encode(&m, pl, sizeof(pl));
		uint32_t crc = (uint32_t)crc32(0, pl, (uInt)len);
		n = 0;
		buf[n++] = (uint8_t)stuffed;
		buf[n++] = 40;
		for (uint32_t i = 0; i < 2; i++) {
			struct vox_chunk c = { .transfer = 1, .index = i, .total = 2,
					       .len = (uint32_t)len, .crc = crc };
			uint8_t chunk[4096];
			size_t piece = i ? (size_t)len - 1200 : 1200;
			vox_chunk_pack(&c, chunk);
			memcpy(chunk + VOX_CHUNK_HDR, pl + i * 1200, piece);
			n += put_frame(buf + n, VOX_MSG_DATA_SLICE, VOX_FLAG_CHUNK, chunk,
				       VOX_CHUNK_HDR + piece, stuffed);
		}
		uint8_t *z;
		long zl = vox_compress(pl, (size_t)len, 1, &z);
		if (zl > 0) {
			n += put_frame(buf + n, VOX_MSG_DATA_SLICE, VOX_FLAG_COMPRESSED, z, (size_t)zl,
				       stuffed);
			vox_free(z);
		}
		rc |= write_file(argv[1], "frame", 2 + stuffed, buf, n);
	}

	/* chunk sequences */
	{
		uint8_t obj[300];
		size_t n = 0;
		memset(obj, 1, sizeof(obj));
		uint32_t crc = (uint32_t)crc32(0, obj, sizeof(obj));
		for (uint32_t i = 0; i < 3; i++) {
			struct vox_chunk c = { .transfer = 2, .index = i, .total = 3, .len = 300,
					       .crc = crc };
			buf[n++] = 4;   /* src */
			vox_chunk_pack(&c, buf + n);
			n += VOX_CHUNK_HDR;
			memcpy(buf + n, obj, 100);
			n += 100;
			buf[n++] = 0xff;
			buf[n++] = 0xff;
		}
		rc |= write_file(argv[1], "chunk", 0, buf, n);
	}

	/* stuffing */
	{
		memset(buf, 0x42, 600);
		buf[253] = 0;
		buf[254] = 0;
		buf[508] = 0;
		rc |= write_file(argv[1], "cobs", 0, buf, 600);
		rc |= write_file(argv[1], "cobs", 1, (const uint8_t *)"\0", 1);
	}
	rc |= file_seeds(argv[1]);
	rc |= node_seeds(argv[1]);
	return rc;
}
