/* Tests for firmware/link/message.c: every payload layout, both ways. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "common/alloc.h"
#include "common/image.h"
#include "common/slab.h"
#include "link/message.h"

static uint8_t bulk[4096 * 4];
static char text[VOX_TEXT_MAX + 2];

/* A message of @type with every field set to something recognisable. */
static void sample(uint16_t type, struct vox_msg *m)
{
	memset(m, 0, sizeof(*m));
	m->type = type;
	for (size_t i = 0; i < sizeof(bulk); i++)
		bulk[i] = (uint8_t)(i * 7 + 1);
	for (size_t i = 0; i < sizeof(text); i++)
		text[i] = (char)('a' + i % 26);
	switch (vox_msg_kind(type)) {
	case VOX_KIND_HELLO:
		m->u.hello = (struct vox_msg_hello){ 1, 42, VOX_ROLE_NODE, 65536, VOX_FEATURE_ZLIB,
						     512 };
		break;
	case VOX_KIND_SETUP:
		m->u.setup.request = 9;
		m->u.setup.dx = 256;
		m->u.setup.dy = 256;
		m->u.setup.dz = 32;
		m->u.setup.topology = VOX_TOPO_TREE;
		m->u.setup.count = 5;
		for (uint16_t i = 0; i < 5; i++) {
			struct vox_msg_node *n = &m->u.setup.nodes[i];
			n->node = (uint16_t)(i + 1);
			n->parent = (uint16_t)(i / 2);
			assert_int_equal(vox_slab_bounds(32, 5, i, &n->z0, &n->z1), 0);
		}
		break;
	case VOX_KIND_REQUEST:
		m->u.request = (struct vox_msg_request){ 77, 5 };
		break;
	case VOX_KIND_SLICE:
		m->u.slice = (struct vox_msg_slice){ 3, 17, 31, 7, bulk };
		break;
	case VOX_KIND_RENDER: {
		struct vox_render_params *p = &m->u.render.p;
		m->u.render.request = 1234567;
		assert_int_equal(vox_view_init(&p->view, 128, 96, 40, 30, 45, 60, 0, NULL), 0);
		p->mode = VOX_MODE_INTEGRATE;
		p->voi = (struct vox_voi){ 1, 100, 2, 90, 3, 39 };
		p->zcut = 11;
		p->threshold = 200;
		p->cue = 70;
		p->skip_empty = true;
		break;
	}
	case VOX_KIND_RENDER_EYE:
		m->u.render_method.r.p.eye = 120;
		m->u.render_method.r.p.eye_x = -40;
		/* fall through */
	case VOX_KIND_RENDER_METHOD: {
		struct vox_msg_render_method *rm = &m->u.render_method;
		rm->r.request = 7654321;
		assert_int_equal(vox_view_init(&rm->r.p.view, 64, 48, 20, 30.1, -45.7, 1e-300, 0,
					       NULL), 0);
		rm->r.p.mode = VOX_MODE_MEAN;
		rm->r.p.voi = (struct vox_voi){ 1, 60, 2, 40, 3, 19 };
		rm->r.p.threshold = 20;
		rm->r.p.cue = 100;
		rm->how = (struct vox_render_method){ VOX_METHOD_RAYCAST_LINEAR, 64,
						      { 30.1, -45.7, 1e-300 } };
		break;
	}
	case VOX_KIND_HISTREQ:
		m->u.histreq = (struct vox_msg_histreq){ 5, { 0, 10, 0, 20, 0, 30 }, 9 };
		break;
	case VOX_KIND_FILTER:
		m->u.filter.request = 8;
		m->u.filter.p.op = VOX_FILTER_CONV;
		m->u.filter.p.add = true;
		m->u.filter.voi = (struct vox_voi){ 0, 4, 0, 4, 0, 4 };
		m->u.filter.p.kernel.divisor = 27;
		for (int i = 0; i < 27; i++)
			m->u.filter.p.kernel.w[i] = (int16_t)(i - 13);
		break;
	case VOX_KIND_GREY:
		m->u.grey.request = 4;
		m->u.grey.voi = (struct vox_voi){ 0, 1, 0, 1, 0, 1 };
		for (int i = 0; i < 256; i++)
			m->u.grey.table[i] = (uint8_t)(255 - i);
		break;
	case VOX_KIND_IMAGE:
		m->u.image = (struct vox_msg_image){ .request = 6, .w = 16, .h = 8, .mode = VOX_MODE_VIEW,
						     .z0 = 4, .z1 = 8, .row0 = 2, .nrows = 3,
						     .nplanes = 2 };
		m->u.image.planes[0] = (struct vox_msg_plane){ VOX_PLANE_MASK, 1, bulk };
		m->u.image.planes[1] = (struct vox_msg_plane){ VOX_PLANE_VALUE, 1, bulk + 100 };
		break;
	case VOX_KIND_HISTOGRAM:
		m->u.histogram.request = 3;
		for (int i = 0; i < 256; i++)
			m->u.histogram.bins[i] = (uint64_t)i << 40 | (uint64_t)i;
		break;
	case VOX_KIND_DONE:
		m->u.done = (struct vox_msg_done){ 3, -EIO, 4 };
		break;
	case VOX_KIND_LINES:
	case VOX_KIND_LINES_RGB:
		m->u.lines = (struct vox_msg_lines){ 2, 20, 10, 4, 6, bulk };
		break;
	case VOX_KIND_BYTE:
		m->u.byte.value = 3;
		break;
	case VOX_KIND_BOX:
		m->u.box = (struct vox_msg_box){ -5, 7, 100, 50, 255 };
		break;
	case VOX_KIND_STRING:
		m->u.string = (struct vox_msg_string){ 10, -20, 1, 254, 12, text };
		break;
	case VOX_KIND_LINE:
		m->u.line = (struct vox_msg_line){ -1, -2, 300, 400, 128 };
		break;
	case VOX_KIND_LUT:
		m->u.lut.lut = 2;
		for (int i = 0; i < 256; i++) {
			m->u.lut.r[i] = (uint8_t)i;
			m->u.lut.g[i] = (uint8_t)(i / 2);
			m->u.lut.b[i] = (uint8_t)(i / 4);
		}
		break;
	case VOX_KIND_TEXT:
		memcpy(m->u.text.sender, "node-03", 7);
		m->u.text.len = 5;
		m->u.text.text = text;
		break;
	case VOX_KIND_LOST:
		m->u.lost = (struct vox_msg_lost){ 3, 12, 19, -ECONNRESET };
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
		m->u.params = (struct vox_msg_params){ { -36000, 4500, 36000 }, VOX_MODE_CUE, 200, 3,
						       8192, { { 16384, 0, 0 }, { 0, -16384, 5 },
							       { 1, 2, 3 } }, "" };
		memset(m->u.params.desc, 'd', VOX_PARAMS_DESC_MAX);
		break;
	case VOX_KIND_SPANS: {
		/* rows 3 and 4 of the band [2,6): runs [1,5) [7,9), and [0,16) */
		static const uint8_t rowruns[4] = { 2, 0, 1, 0 };
		static const uint8_t runs[12] = { 1, 0, 5, 0, 7, 0, 9, 0, 0, 0, 16, 0 };
		m->u.spans = (struct vox_msg_spans){ .request = 6, .w = 16, .h = 8,
						     .mode = VOX_MODE_INTEGRATE, .count_bytes = 2,
						     .z0 = 4, .z1 = 8, .row0 = 2, .nrows = 4, .y0 = 3,
						     .ny = 2, .nruns = 3, .npix = 22,
						     .rowruns = rowruns, .runs = runs,
						     .count = bulk + 100 };
		break;
	}
	default:
		fail_msg("no sample for type 0x%04x", type);
	}
}

/* Encode, parse, re-encode: the bytes must match; returns the parsed message. */
static size_t roundtrip(const struct vox_msg *m, struct vox_msg *back, uint8_t *buf, size_t cap)
{
	struct vox_err err = { 0 };
	size_t n = vox_msg_size(m);
	uint8_t *again = malloc(n + 1);

	assert_true(n > 0 || vox_msg_kind(m->type) < 0);
	assert_true(n <= cap);
	assert_int_equal(vox_msg_encode(m, buf, cap), (long)n);
	if (vox_msg_parse(m->type, buf, n, back, &err))
		fail_msg("%s: %s", vox_msg_name(m->type), err.msg);
	assert_int_equal(back->type, m->type);
	assert_int_equal(vox_msg_encode(back, again, n), (long)n);
	assert_memory_equal(again, buf, n);
	free(again);
	return n;
}

static void test_message_every_type_round_trips(void **state)
{
	uint16_t types[64];
	size_t nt = vox_msg_types(types, 64);
	static uint8_t buf[8192];
	(void)state;

	assert_true(nt >= 33);
	for (size_t t = 0; t < nt; t++) {
		struct vox_msg m, back;
		sample(types[t], &m);
		roundtrip(&m, &back, buf, sizeof(buf));
		assert_non_null(vox_msg_name(types[t]));
		assert_int_equal(vox_msg_lookup(vox_msg_name(types[t])), types[t]);
		char line[256];
		assert_true(vox_msg_format(&back, line, sizeof(line)) > 0);
		assert_non_null(strstr(line, vox_msg_name(types[t])));
		for (size_t u = 0; u < t; u++)
			assert_int_not_equal(types[u], types[t]);
	}
	assert_int_equal(vox_msg_lookup("pe.nonsense"), -ENOMSG);
	assert_int_equal(vox_msg_kind(0x7777), -ENOMSG);
}

static void test_message_every_wrong_length_is_rejected(void **state)
{
	uint16_t types[64];
	size_t nt = vox_msg_types(types, 64);
	static uint8_t buf[8192];
	(void)state;

	for (size_t t = 0; t < nt; t++) {
		struct vox_msg m, back;
		sample(types[t], &m);
		size_t n = roundtrip(&m, &back, buf, sizeof(buf) - 1);
		for (size_t k = 0; k < n; k++)
			assert_int_equal(vox_msg_parse(types[t], buf, k, &back, NULL), -EBADMSG);
		buf[n] = 0;
		assert_int_equal(vox_msg_parse(types[t], buf, n + 1, &back, NULL), -EBADMSG);
		/* the encoder refuses a buffer one byte short */
		assert_int_equal(vox_msg_encode(&m, buf, n - 1), -EMSGSIZE);
	}
	assert_int_equal(vox_msg_parse(0x7777, buf, 0, NULL, NULL), -ENOMSG);
}

static void test_message_text_tails_at_edge_lengths(void **state)
{
	static const uint16_t lens[] = { 0, 1, 254, 255, VOX_TEXT_MAX };
	static uint8_t buf[VOX_TEXT_MAX + 64];
	struct vox_msg m, back;
	(void)state;

	for (int which = 0; which < 2; which++) {
		uint16_t type = which ? VOX_MSG_TFG_LOAD_STRING : VOX_MSG_MESSAGE;
		for (size_t k = 0; k < sizeof(lens) / sizeof(lens[0]); k++) {
			sample(type, &m);
			if (which)
				m.u.string.len = lens[k];
			else
				m.u.text.len = lens[k];
			roundtrip(&m, &back, buf, sizeof(buf));
			const char *t = which ? back.u.string.text : back.u.text.text;
			assert_memory_equal(t, text, lens[k]);
		}
		/* maximum + 1 */
		sample(type, &m);
		if (which)
			m.u.string.len = VOX_TEXT_MAX + 1;
		else
			m.u.text.len = VOX_TEXT_MAX + 1;
		assert_int_equal(vox_msg_encode(&m, buf, sizeof(buf)), -EINVAL);
		assert_int_equal(vox_msg_size(&m), 0);
		/* a parser fed a header claiming max + 1 with the bytes there */
		size_t off = which ? 10 : 8;
		sample(type, &m);
		long n = vox_msg_encode(&m, buf, sizeof(buf));
		assert_true(n > 0);
		buf[off] = (uint8_t)((VOX_TEXT_MAX + 1) & 0xff);
		buf[off + 1] = (uint8_t)((VOX_TEXT_MAX + 1) >> 8);
		assert_int_equal(vox_msg_parse(type, buf, off + 2 + VOX_TEXT_MAX + 1, &back, NULL),
				 -EBADMSG);
	}
}

static void test_message_render_carries_the_exact_integer_view(void **state)
{
	struct vox_msg m;
	struct vox_render_params back;
	uint32_t request = 0;
	uint8_t buf[256];
	(void)state;

	sample(VOX_MSG_PE_RENDER, &m);
	long n = vox_msg_render_encode(1234567, &m.u.render.p, buf, sizeof(buf));
	assert_int_equal(n, 108);
	assert_int_equal(vox_msg_render_parse(buf, (size_t)n, &request, &back, NULL), 0);
	assert_int_equal(request, 1234567);
	const struct vox_render_params *p = &m.u.render.p;
	assert_int_equal(back.mode, p->mode);
	assert_int_equal(back.threshold, p->threshold);
	assert_int_equal(back.zcut, p->zcut);
	assert_true(back.skip_empty);
	assert_int_equal(back.cue, p->cue);
	assert_memory_equal(&back.voi, &p->voi, sizeof(p->voi));
	assert_memory_equal(&back.view, &p->view, sizeof(p->view));
	/* a mode the node does not know is refused, not guessed */
	buf[4] = VOX_MODE_COUNT;
	assert_int_equal(vox_msg_render_parse(buf, (size_t)n, &request, &back, NULL), -EBADMSG);
	/* lit (v2): the light follows the z-cut, 8 bytes more */
	m.u.render.p.mode = VOX_MODE_LIT;
	m.u.render.p.light[0] = 100;
	m.u.render.p.light[1] = -200;
	m.u.render.p.light[2] = VOX_LIGHT_ONE;
	n = vox_msg_render_encode(7, &m.u.render.p, buf, sizeof(buf));
	assert_int_equal(n, 116);
	assert_int_equal(vox_msg_render_parse(buf, (size_t)n, &request, &back, NULL), 0);
	assert_memory_equal(back.light, m.u.render.p.light, sizeof(back.light));
	assert_int_equal(vox_msg_render_parse(buf, 108, &request, &back, NULL), -EBADMSG);
}

/* pe.render.method: pe.render's 108 bytes, then the method, rate and the angles, exactly. */
static void test_message_render_method_carries_exact_angles(void **state)
{
	struct vox_msg m, back;
	uint8_t buf[256];
	(void)state;

	sample(VOX_MSG_PE_RENDER_METHOD, &m);
	long n = vox_msg_encode(&m, buf, sizeof(buf));
	assert_int_equal(n, 148);
	assert_int_equal(vox_msg_parse(VOX_MSG_PE_RENDER_METHOD, buf, (size_t)n, &back, NULL), 0);
	assert_memory_equal(&back.u.render_method.r.p.view, &m.u.render_method.r.p.view,
			    sizeof(struct vox_view));
	assert_int_equal(back.u.render_method.how.method, VOX_METHOD_RAYCAST_LINEAR);
	assert_int_equal(back.u.render_method.how.rate, 64);
	for (int a = 0; a < 3; a++)   /* bit for bit, the smallest included */
		assert_memory_equal(&back.u.render_method.how.rot[a], &m.u.render_method.how.rot[a],
				    sizeof(double));
	/* an unknown method, a rate past the most or a huge angle are refused */
	buf[108] = VOX_METHOD_COUNT;
	assert_int_equal(vox_msg_parse(VOX_MSG_PE_RENDER_METHOD, buf, (size_t)n, &back, NULL),
			 -EBADMSG);
	buf[108] = VOX_METHOD_RAYCAST;
	buf[110] = VOX_METHOD_RATE_MAX + 1;
	assert_int_equal(vox_msg_parse(VOX_MSG_PE_RENDER_METHOD, buf, (size_t)n, &back, NULL),
			 -EBADMSG);
	m.u.render_method.how.rot[1] = 2 * VOX_METHOD_ANGLE_MAX;
	assert_int_equal(vox_msg_encode(&m, buf, sizeof(buf)), -EINVAL);
	m.u.render_method.how.rot[1] = 0.0 / 0.0;
	assert_int_equal(vox_msg_encode(&m, buf, sizeof(buf)), -EINVAL);
}

static void put_le32(uint8_t *b, uint32_t v)
{
	for (int i = 0; i < 4; i++)
		b[i] = (uint8_t)(v >> (8 * i));
}

/* pe.render.eye: pe.render.method's 148 bytes, then the eye's distance and offset. */
static void test_message_render_eye_carries_the_eye(void **state)
{
	struct vox_msg m, back;
	uint8_t buf[256];
	(void)state;

	sample(VOX_MSG_PE_RENDER_EYE, &m);
	long n = vox_msg_encode(&m, buf, sizeof(buf));
	assert_int_equal(n, 156);
	assert_int_equal(vox_msg_parse(VOX_MSG_PE_RENDER_EYE, buf, (size_t)n, &back, NULL), 0);
	assert_int_equal(back.u.render_method.r.p.eye, 120);
	assert_int_equal(back.u.render_method.r.p.eye_x, -40);
	assert_int_equal(back.u.render_method.how.method, VOX_METHOD_RAYCAST_LINEAR);
	/* pe.render.method's own payload has no eye */
	assert_int_equal(vox_msg_parse(VOX_MSG_PE_RENDER_EYE, buf, 148, &back, NULL), -EBADMSG);
	/* no eye, one past the farthest, an offset past the widest: refused both ways */
	for (int k = 0; k < 3; k++) {
		sample(VOX_MSG_PE_RENDER_EYE, &m);
		if (k == 0)
			m.u.render_method.r.p.eye = 0;
		else if (k == 1)
			m.u.render_method.r.p.eye = VOX_EYE_MAX + 1;
		else
			m.u.render_method.r.p.eye_x = -VOX_EYE_X_MAX - 1;
		assert_int_equal(vox_msg_encode(&m, buf, sizeof(buf)), -EINVAL);
		m.type = VOX_MSG_PE_RENDER_METHOD;        /* the same fields, without the eye */
		n = vox_msg_encode(&m, buf, sizeof(buf));
		assert_int_equal(n, 148);
		put_le32(buf + 148, k == 1 ? VOX_EYE_MAX + 1 : k == 0 ? 0 : 60);
		put_le32(buf + 152, k == 2 ? (uint32_t)-(VOX_EYE_X_MAX + 1) : 0);
		assert_int_equal(vox_msg_parse(VOX_MSG_PE_RENDER_EYE, buf, 156, &back, NULL),
				 -EBADMSG);
	}
}

static struct vox_image *random_image(enum vox_mode mode, uint32_t w, uint32_t h, unsigned seed)
{
	struct vox_image *img = vox_image_new(w, h, mode);

	assert_non_null(img);
	vox_image_clear(img, 3, 9);
	for (size_t i = 0; i < (size_t)w * h; i++) {
		img->mask[i] = rand_r(&seed) % 3 == 0;
		if (img->count)
			img->count[i] = img->mask[i] ? (uint32_t)rand_r(&seed) : 0;
		if (img->sum)
			img->sum[i] = img->mask[i] ? (uint32_t)rand_r(&seed) : 0;
		if (img->val)
			img->val[i] = img->mask[i] ? (uint8_t)rand_r(&seed) : 0;
	}
	return img;
}

static void test_message_image_bands_rebuild_the_partial_image(void **state)
{
	static uint8_t buf[40 * 33 * 9 + 128];
	(void)state;

	for (int mode = 0; mode < VOX_MODE_COUNT; mode++) {
		if (mode == VOX_MODE_ALPHA)
			continue;       /* alpha images do not travel (alpha renders locally) */
		struct vox_image *a = random_image((enum vox_mode)mode, 40, 33, 5u + (unsigned)mode);
		struct vox_image *b = vox_image_new(40, 33, (enum vox_mode)mode);
		struct vox_view v;
		assert_int_equal(vox_view_init(&v, 8, 8, 8, 0, 180, 0, 0, NULL), 0);
		/* three bands: rows [0,10), [10,30), [30,33) */
		static const uint32_t band[4] = { 0, 10, 30, 33 };
		for (int k = 0; k < 3; k++) {
			struct vox_msg m, back;
			assert_int_equal(vox_msg_image_from(&m, 99, a, &v, band[k],
							    band[k + 1] - band[k]), 0);
			roundtrip(&m, &back, buf, sizeof(buf));
			assert_int_equal(back.u.image.request, 99);
			assert_int_equal(back.u.image.flags, VOX_IMAGE_NEAR_HIGH);
			assert_int_equal(vox_msg_image_apply(&back.u.image, b, NULL), 0);
		}
		assert_int_equal(b->z0, 3);
		assert_int_equal(b->z1, 9);
		assert_memory_equal(b->mask, a->mask, 40 * 33);
		if (a->count)
			assert_memory_equal(b->count, a->count, 40 * 33 * 4);
		if (a->sum)
			assert_memory_equal(b->sum, a->sum, 40 * 33 * 4);
		if (a->val)
			assert_memory_equal(b->val, a->val, 40 * 33);
		vox_image_free(a);
		vox_image_free(b);
	}
}

static uint8_t spans_buf[40 * 33 * 9 + 4 * 40 * 33 + 128], spans_lists[2 * 33 + 4 * 33 * 20];

/* @a's band [row0, row0 + n) sent as merge.spans and applied to @b; returns the payload size. */
static size_t spans_band(const struct vox_image *a, struct vox_image *b, uint32_t row0, uint32_t n,
			 struct vox_msg *back)
{
	struct vox_image_patch patch;
	struct vox_msg m;
	size_t size;

	assert_true(vox_msg_spans_room(40, n) <= sizeof(spans_lists));
	assert_int_equal(vox_msg_spans_from(&m, 98, a, NULL, row0, n, spans_lists), 0);
	size = roundtrip(&m, back, spans_buf, sizeof(spans_buf));
	assert_int_equal(back->u.spans.request, 98);
	vox_msg_spans_patch(&back->u.spans, &patch);
	assert_int_equal(vox_image_patch_apply(b, &patch, NULL), 0);
	return size;
}

/* Pixel @i of @a uncovered, as a renderer leaves it. */
static void uncover(struct vox_image *a, size_t i)
{
	a->mask[i] = 0;
	if (a->count)
		a->count[i] = 0;
	if (a->sum)
		a->sum[i] = 0;
	if (a->val)
		a->val[i] = 0;
}

static void test_message_spans_rebuild_bands_sparse_empty_and_full(void **state)
{
	/* three bands: rows [0,10), [10,30) and the partial [30,33) at the edge */
	static const uint32_t band[4] = { 0, 10, 30, 33 };
	(void)state;

	for (int mode = 0; mode < VOX_MODE_COUNT; mode++)
		for (int fill = 0; fill < 4 && mode != VOX_MODE_ALPHA; fill++) { /* never sent */
			struct vox_image *a = random_image((enum vox_mode)mode, 40, 33, 7u + (unsigned)mode);
			struct vox_image *b = vox_image_new(40, 33, (enum vox_mode)mode);
			struct vox_msg back;
			size_t bytes = 0;

			if (fill == 0) {            /* an empty slab */
				vox_image_clear(a, 3, 9);
			} else if (fill == 2) {     /* every pixel covered */
				memset(a->mask, 1, 40 * 33);
			} else if (fill == 3) {     /* rows 12-27 only, columns 5-34 covered */
				for (uint32_t y = 0; y < 33; y++)
					for (uint32_t x = 0; x < 40; x++) {
						if (y < 12 || y > 27 || x < 5 || x > 34)
							uncover(a, (size_t)y * 40 + x);
						else
							a->mask[y * 40 + x] = 1;
					}
			}                           /* fill 1: a third of the pixels, at random */
			for (int k = 0; k < 3; k++) {
				uint32_t n = band[k + 1] - band[k];

				bytes += spans_band(a, b, band[k], n, &back);
				if (fill == 0 || (fill == 3 && k != 1))
					assert_int_equal(back.u.spans.ny, 0);
				if (fill == 2) {
					assert_int_equal(back.u.spans.npix, 40 * n);
					assert_int_equal(back.u.spans.nruns, n);
				}
				if (fill == 3 && k == 1) {
					assert_int_equal(back.u.spans.y0, 12);
					assert_int_equal(back.u.spans.ny, 16);
					assert_int_equal(back.u.spans.nruns, 16);
					assert_int_equal(back.u.spans.npix, 30 * 16);
				}
			}
			assert_int_equal(b->z0, 3);
			assert_int_equal(b->z1, 9);
			assert_memory_equal(b->mask, a->mask, 40 * 33);
			if (a->count)
				assert_memory_equal(b->count, a->count, 40 * 33 * 4);
			if (a->sum)
				assert_memory_equal(b->sum, a->sum, 40 * 33 * 4);
			if (a->val)
				assert_memory_equal(b->val, a->val, 40 * 33);
			/* solid regions and empty slabs take less than whole planes */
			if (fill == 0 || fill == 3)
				assert_true(bytes < 40 * 33 * vox_image_pixel_bytes((enum vox_mode)mode) / 2);
			vox_image_free(a);
			vox_image_free(b);
		}
}

static void test_message_spans_counts_take_one_two_or_four_bytes(void **state)
{
	static const uint32_t max[3] = { 255, 65535, 70000 };
	static const uint8_t width[3] = { 1, 2, 4 };
	(void)state;

	for (int k = 0; k < 3; k++) {
		struct vox_image *a = random_image(VOX_MODE_MEAN, 40, 33, 3);
		struct vox_image *b = vox_image_new(40, 33, VOX_MODE_MEAN);
		struct vox_msg back;

		for (size_t i = 0; i < 40 * 33; i++) {
			a->count[i] = a->mask[i] ? (uint32_t)(i * 7919) % 200 : 0;
			a->sum[i] = a->mask[i] ? (uint32_t)(i * 13) % 250 : 0;
		}
		a->count[40 * 33 - 1] = max[k];   /* the largest, in the last pixel */
		a->mask[40 * 33 - 1] = 1;
		spans_band(a, b, 0, 30, &back);
		assert_int_equal(back.u.spans.count_bytes, 1);  /* that pixel is not in rows 0-29 */
		assert_int_equal(back.u.spans.sum_bytes, 1);
		spans_band(a, b, 30, 3, &back);
		assert_int_equal(back.u.spans.count_bytes, width[k]);
		assert_memory_equal(b->count, a->count, 40 * 33 * 4);
		assert_memory_equal(b->sum, a->sum, 40 * 33 * 4);
		vox_image_free(a);
		vox_image_free(b);
	}
}

static void test_message_spans_that_do_not_add_up_are_refused(void **state)
{
	struct vox_image *a = random_image(VOX_MODE_VIEW, 40, 33, 11);
	uint8_t *buf = spans_buf;
	struct vox_msg m, back;
	struct vox_err err = { 0 };
	long n;
	(void)state;

	assert_int_equal(vox_msg_spans_from(&m, 5, a, NULL, 4, 10, spans_lists), 0);
	assert_true(m.u.spans.ny == 10 && m.u.spans.nruns > 10);
	n = vox_msg_encode(&m, buf, sizeof(spans_buf));
	assert_true(n > 0);
	assert_int_equal(vox_msg_parse(VOX_MSG_MERGE_SPANS, buf, (size_t)n, &back, NULL), 0);
	/* the first run's x1 past the row (after the 48-byte header and 10 row counts) */
	buf[48 + 20 + 2] = 41;
	assert_int_equal(vox_msg_parse(VOX_MSG_MERGE_SPANS, buf, (size_t)n, &back, &err), -EBADMSG);
	assert_non_null(strstr(err.msg, "spans"));
	/* one run fewer in the first row than the runs listed */
	n = vox_msg_encode(&m, buf, sizeof(spans_buf));
	buf[48]--;
	assert_int_equal(vox_msg_parse(VOX_MSG_MERGE_SPANS, buf, (size_t)n, &back, NULL), -EBADMSG);
	/* rows beyond the band: y0 (offset 32) before row0 */
	n = vox_msg_encode(&m, buf, sizeof(spans_buf));
	buf[32] = 3;
	assert_int_equal(vox_msg_parse(VOX_MSG_MERGE_SPANS, buf, (size_t)n, &back, NULL), -EBADMSG);
	/* y0 far past the band, so that y0 + ny would wrap */
	buf[32] = 0, buf[33] = 2;
	assert_int_equal(vox_msg_parse(VOX_MSG_MERGE_SPANS, buf, (size_t)n, &back, NULL), -EBADMSG);
	/* count bytes in a view image */
	n = vox_msg_encode(&m, buf, sizeof(spans_buf));
	buf[14] = 1;
	assert_int_equal(vox_msg_parse(VOX_MSG_MERGE_SPANS, buf, (size_t)n, &back, NULL), -EBADMSG);
	/* a band outside the image is refused at the source */
	assert_int_equal(vox_msg_spans_from(&m, 5, a, NULL, 30, 4, spans_lists), -EINVAL);
	vox_image_free(a);
}

static void test_message_image_planes_leave_room_for_mean_mode(void **state)
{
	static uint8_t buf[4096];
	struct vox_msg m, back;
	struct vox_err err = { 0 };
	uint32_t sums[16], counts[16];
	uint8_t mask[16];
	(void)state;

	/* mean mode's planes: mask, 32-bit sums, 32-bit counts */
	for (int i = 0; i < 16; i++) {
		sums[i] = (uint32_t)i * 1000;
		counts[i] = (uint32_t)i;
		mask[i] = (uint8_t)(i & 1);
	}
	memset(&m, 0, sizeof(m));
	m.type = VOX_MSG_MERGE_IMAGE;
	m.u.image = (struct vox_msg_image){ .request = 1, .w = 4, .h = 4, .mode = VOX_MODE_INTEGRATE,
					    .z0 = 0, .z1 = 2, .row0 = 0, .nrows = 4, .nplanes = 3 };
	m.u.image.planes[0] = (struct vox_msg_plane){ VOX_PLANE_MASK, 1, mask };
	m.u.image.planes[1] = (struct vox_msg_plane){ VOX_PLANE_SUM, 4, (const uint8_t *)sums };
	m.u.image.planes[2] = (struct vox_msg_plane){ VOX_PLANE_COUNT, 4, (const uint8_t *)counts };
	roundtrip(&m, &back, buf, sizeof(buf));
	assert_int_equal(back.u.image.nplanes, 3);
	assert_memory_equal(back.u.image.planes[1].data, sums, sizeof(sums));
	/* an integrate image takes the count plane and ignores the sums */
	struct vox_image *img = vox_image_new(4, 4, VOX_MODE_INTEGRATE);
	assert_int_equal(vox_msg_image_apply(&back.u.image, img, &err), 0);
	assert_memory_equal(img->count, counts, sizeof(counts));
	/* a view image needs a value plane this message lacks */
	struct vox_image *view = vox_image_new(4, 4, VOX_MODE_VIEW);
	back.u.image.mode = VOX_MODE_VIEW;
	assert_int_equal(vox_msg_image_apply(&back.u.image, view, &err), -EBADMSG);
	assert_non_null(strstr(err.msg, "value"));
	/* a size that does not fit */
	struct vox_image *big = vox_image_new(5, 4, VOX_MODE_INTEGRATE);
	back.u.image.mode = VOX_MODE_INTEGRATE;
	assert_int_equal(vox_msg_image_apply(&back.u.image, big, &err), -EBADMSG);
	vox_image_free(img);
	vox_image_free(view);
	vox_image_free(big);
}

static void test_message_lying_sizes_are_refused_without_allocating(void **state)
{
	uint8_t buf[64] = { 0 };
	struct vox_msg back;
	unsigned long before = vox_alloc_count();
	(void)state;

	for (int i = 0; i < 100000; i++) {
		/* merge.image claiming 16384 x 16384 with 4 planes of 4 bytes in 64 bytes */
		uint32_t edge = 1 + (uint32_t)i % VOX_IMAGE_MAX;
		memset(buf, 0, sizeof(buf));
		buf[4] = (uint8_t)edge, buf[5] = (uint8_t)(edge >> 8);     /* w */
		buf[8] = (uint8_t)edge, buf[9] = (uint8_t)(edge >> 8);     /* h */
		buf[14] = 4;                                                 /* nplanes */
		buf[28] = (uint8_t)edge, buf[29] = (uint8_t)(edge >> 8);   /* nrows */
		for (int p = 0; p < 4; p++) {
			buf[32 + 4 * p] = 3;
			buf[33 + 4 * p] = 4;
		}
		assert_int_equal(vox_msg_parse(VOX_MSG_MERGE_IMAGE, buf, 48 + 16, &back, NULL),
				 edge * (uint64_t)edge * 16 == 16 ? 0 : -EBADMSG);
		/* a slice claiming 4096 x 4096 */
		memset(buf, 0, sizeof(buf));
		buf[9] = 0x10, buf[13] = 0x10;
		assert_int_equal(vox_msg_parse(VOX_MSG_PE_LOAD_SLICE, buf, 40, &back, NULL), -EBADMSG);
	}
	assert_int_equal(vox_alloc_count(), before);
}

static void test_message_setup_carries_the_slab_table(void **state)
{
	static uint8_t buf[8192];
	struct vox_msg m, back;
	(void)state;

	sample(VOX_MSG_SETUP, &m);
	roundtrip(&m, &back, buf, sizeof(buf));
	assert_int_equal(back.u.setup.count, 5);
	for (int i = 0; i < 5; i++)
		assert_memory_equal(&back.u.setup.nodes[i], &m.u.setup.nodes[i],
				    sizeof(struct vox_msg_node));
	/* a slab past the volume, and too many nodes */
	m.u.setup.nodes[4].z1 = 33;
	assert_int_equal(vox_msg_encode(&m, buf, sizeof(buf)), -EINVAL);
	sample(VOX_MSG_SETUP, &m);
	m.u.setup.count = VOX_NODES_MAX + 1;
	assert_int_equal(vox_msg_size(&m), 0);
	m.u.setup.count = VOX_NODES_MAX;
	assert_int_equal(vox_msg_size(&m), 20 + 12 * VOX_NODES_MAX);
}

/* pe.filter: wire code = op + 1; conv travels as 3x3x3 16-bit weights; nothing else maps. */
static void test_message_filter_maps_its_parameters_to_the_v1_layout(void **state)
{
	static uint8_t buf[512];
	struct vox_msg m = { .type = VOX_MSG_PE_FILTER }, back;
	(void)state;

	for (int op = 0; op < VOX_FILTER_COUNT; op++) {
		m.u.filter = (struct vox_msg_filter){ 9, { .op = (enum vox_filter_op)op,
							   .add = vox_filter_is_edge(op) },
						      { 0, 2, 0, 2, 0, 2 } };
		if (op == VOX_FILTER_CONV)
			m.u.filter.p.kernel = (struct vox_kernel){ { 1, -2, 3 }, -7 };
		long n = vox_msg_encode(&m, buf, sizeof(buf));
		assert_int_equal(n, op == VOX_FILTER_CONV ? 48 + 54 : 48);
		assert_int_equal(buf[4], op + 1);                    /* the wire's op code */
		assert_int_equal(buf[5], vox_filter_is_edge(op) ? 1 : 0);
		assert_int_equal(buf[6], op == VOX_FILTER_CONV ? 3 : 1);
		assert_int_equal(vox_msg_parse(VOX_MSG_PE_FILTER, buf, (size_t)n, &back, NULL), 0);
		assert_int_equal(back.u.filter.p.op, op);
		assert_int_equal(back.u.filter.p.add, vox_filter_is_edge(op));
		assert_memory_equal(&back.u.filter.voi, &m.u.filter.voi, sizeof(struct vox_voi));
		if (op == VOX_FILTER_CONV)
			assert_memory_equal(&back.u.filter.p.kernel, &m.u.filter.p.kernel,
					    sizeof(struct vox_kernel));
	}
	/* a conv divisor of 0 on the wire means 1 */
	memset(buf + 36, 0, 4);
	assert_int_equal(vox_msg_parse(VOX_MSG_PE_FILTER, buf, 48 + 54, &back, NULL), 0);
	assert_int_equal(back.u.filter.p.kernel.divisor, 1);
	/* a bias, or a kernel other than 3x3x3, does not map to a filter */
	buf[40] = 1;
	assert_int_equal(vox_msg_parse(VOX_MSG_PE_FILTER, buf, 48 + 54, &back, NULL), -EBADMSG);
	buf[40] = 0;
	buf[6] = 1, buf[7] = 1, buf[8] = 3, buf[44] = 3;
	assert_int_equal(vox_msg_parse(VOX_MSG_PE_FILTER, buf, 48 + 6, &back, NULL), -EBADMSG);
	/* op codes 0 and 9 are not filters; a weight beyond 16 bits does not encode */
	m.u.filter.p.op = VOX_FILTER_COUNT;
	assert_int_equal(vox_msg_encode(&m, buf, sizeof(buf)), -EINVAL);
	m.u.filter.p.op = VOX_FILTER_CONV;
	m.u.filter.p.kernel.w[26] = 40000;
	assert_int_equal(vox_msg_encode(&m, buf, sizeof(buf)), -EINVAL);
	m.u.filter.p.op = VOX_FILTER_MEAN;
	assert_int_equal(vox_msg_encode(&m, buf, sizeof(buf)), 48);
	buf[4] = 0;
	assert_int_equal(vox_msg_parse(VOX_MSG_PE_FILTER, buf, 48, &back, NULL), -EBADMSG);
	buf[4] = 9;
	assert_int_equal(vox_msg_parse(VOX_MSG_PE_FILTER, buf, 48, &back, NULL), -EBADMSG);
}

/* merge.lost (v2): u16 node, 2 reserved, u32 z0, z1, i32 error < 0. */
static void test_message_merge_lost_carries_node_slices_and_errno(void **state)
{
	static const uint8_t want[16] = { 2, 0, 0, 0, 4, 0, 0, 0, 12, 0, 0, 0,
					  (uint8_t)-ETIMEDOUT, 0xff, 0xff, 0xff };
	struct vox_msg m = { .type = VOX_MSG_MERGE_LOST }, back;
	uint8_t buf[32];
	char line[128];
	(void)state;

	assert_int_equal(vox_msg_lookup("merge.lost"), VOX_MSG_MERGE_LOST);
	m.u.lost = (struct vox_msg_lost){ 2, 4, 12, -ETIMEDOUT };
	assert_int_equal(vox_msg_encode(&m, buf, sizeof(buf)), 16);
	assert_memory_equal(buf, want, 16);
	assert_int_equal(vox_msg_parse(VOX_MSG_MERGE_LOST, buf, 16, &back, NULL), 0);
	assert_int_equal(back.u.lost.node, 2);
	assert_int_equal(back.u.lost.z0, 4);
	assert_int_equal(back.u.lost.z1, 12);
	assert_int_equal(back.u.lost.error, -ETIMEDOUT);
	vox_msg_format(&back, line, sizeof(line));
	assert_non_null(strstr(line, "merge.lost node=2 z=[4,12)"));
	/* not a reply, and no error or a backwards range is refused */
	uint32_t req;
	assert_false(vox_msg_reply_request(&back, &req));
	m.u.lost.error = 0;
	assert_int_equal(vox_msg_encode(&m, buf, sizeof(buf)), -EINVAL);
	m.u.lost = (struct vox_msg_lost){ 2, 5, 4, -EIO };
	assert_int_equal(vox_msg_encode(&m, buf, sizeof(buf)), -EINVAL);
	memcpy(buf, want, 16);
	buf[12] = 0, buf[13] = 0, buf[14] = 0, buf[15] = 0;
	assert_int_equal(vox_msg_parse(VOX_MSG_MERGE_LOST, buf, 16, &back, NULL), -EBADMSG);
}

/*
 * tfg.load.params (v2, 104 bytes): i32 angle[3] (cdeg), u8 mode, threshold,
 * lut, 1 reserved, u32 zcut, i16 axis[3][3], 2 reserved, u8 desc[64].
 */
static void test_message_params_carry_angles_axes_and_descriptor(void **state)
{
	struct vox_msg m = { .type = VOX_MSG_TFG_LOAD_PARAMS }, back;
	uint8_t buf[128], good[104];
	char line[256];
	(void)state;

	assert_int_equal(vox_msg_lookup("tfg.load.params"), 0x0260);
	m.u.params = (struct vox_msg_params){ { 3000, -4500, 100 }, VOX_MODE_MIP, 20, 2, 7,
					      { { 16384, 0, -1 }, { 0, 16384, 0 }, { 2, -3, 4 } },
					      "phantom:head" };
	assert_int_equal(vox_msg_encode(&m, buf, sizeof(buf)), 104);
	memcpy(good, buf, sizeof(good));
	/* byte for byte as docs/protocol.md draws it */
	assert_int_equal(buf[0] | buf[1] << 8, 3000);
	assert_int_equal((int32_t)(buf[4] | buf[5] << 8 | buf[6] << 16 | (uint32_t)buf[7] << 24), -4500);
	assert_int_equal(buf[12], VOX_MODE_MIP);
	assert_int_equal(buf[13], 20);
	assert_int_equal(buf[14], 2);
	assert_int_equal(buf[15], 0);
	assert_int_equal(buf[16], 7);
	assert_int_equal(buf[20] | buf[21] << 8, 16384);
	assert_int_equal((int16_t)(buf[24] | buf[25] << 8), -1);
	assert_int_equal((int16_t)(buf[34] | buf[35] << 8), -3);
	assert_memory_equal(buf + 40, "phantom:head", 12);
	for (int i = 52; i < 104; i++)
		assert_int_equal(buf[i], 0);
	assert_int_equal(vox_msg_parse(VOX_MSG_TFG_LOAD_PARAMS, buf, 104, &back, NULL), 0);
	assert_memory_equal(back.u.params.angle_cdeg, m.u.params.angle_cdeg, sizeof(m.u.params.angle_cdeg));
	assert_memory_equal(back.u.params.axis, m.u.params.axis, sizeof(m.u.params.axis));
	assert_string_equal(back.u.params.desc, "phantom:head");
	assert_int_equal(back.u.params.zcut, 7);
	vox_msg_format(&back, line, sizeof(line));
	assert_non_null(strstr(line, "tfg.load.params rot=3000,-4500,100 cdeg mode=mip"));
	assert_non_null(strstr(line, "desc=\"phantom:head\""));
	/* a full 64-byte descriptor travels without its NUL and comes back with one */
	memset(m.u.params.desc, 'x', VOX_PARAMS_DESC_MAX);
	m.u.params.desc[VOX_PARAMS_DESC_MAX] = '\0';
	assert_int_equal(vox_msg_encode(&m, buf, sizeof(buf)), 104);
	assert_int_equal(vox_msg_parse(VOX_MSG_TFG_LOAD_PARAMS, buf, 104, &back, NULL), 0);
	assert_int_equal(strlen(back.u.params.desc), VOX_PARAMS_DESC_MAX);

	/* out of range both ways: encode -EINVAL, parse -EBADMSG naming the field */
	struct { int off; uint8_t v; const char *what; } bad[] = {
		{ 12, VOX_MODE_COUNT, "params mode" }, { 14, 4, "params lut" },
		{ 3, 0x7f, "params angle" }, { 21, 0x41, "params axis" }, { 19, 1, "params zcut" },
		{ 60, 'x', "params descriptor" },
	};
	for (size_t i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
		struct vox_err err = { 0 };

		memcpy(buf, good, sizeof(good));
		buf[bad[i].off] = bad[i].v;
		assert_int_equal(vox_msg_parse(VOX_MSG_TFG_LOAD_PARAMS, buf, 104, &back, &err),
				 -EBADMSG);
		assert_non_null(strstr(err.msg, bad[i].what));
	}
	m.u.params.angle_cdeg[1] = 36001;
	assert_int_equal(vox_msg_encode(&m, buf, sizeof(buf)), -EINVAL);
	m.u.params.angle_cdeg[1] = 0;
	m.u.params.axis[2][2] = -16385;
	assert_int_equal(vox_msg_encode(&m, buf, sizeof(buf)), -EINVAL);
	m.u.params.axis[2][2] = 0;
	m.u.params.lut = 4;
	assert_int_equal(vox_msg_encode(&m, buf, sizeof(buf)), -EINVAL);
}

int main(void)
{
	const struct CMUnitTest tests[] = {
		cmocka_unit_test(test_message_every_type_round_trips),
		cmocka_unit_test(test_message_every_wrong_length_is_rejected),
		cmocka_unit_test(test_message_text_tails_at_edge_lengths),
		cmocka_unit_test(test_message_render_carries_the_exact_integer_view),
		cmocka_unit_test(test_message_render_method_carries_exact_angles),
		cmocka_unit_test(test_message_render_eye_carries_the_eye),
		cmocka_unit_test(test_message_image_bands_rebuild_the_partial_image),
		cmocka_unit_test(test_message_image_planes_leave_room_for_mean_mode),
		cmocka_unit_test(test_message_spans_rebuild_bands_sparse_empty_and_full),
		cmocka_unit_test(test_message_spans_counts_take_one_two_or_four_bytes),
		cmocka_unit_test(test_message_spans_that_do_not_add_up_are_refused),
		cmocka_unit_test(test_message_lying_sizes_are_refused_without_allocating),
		cmocka_unit_test(test_message_setup_carries_the_slab_table),
		cmocka_unit_test(test_message_filter_maps_its_parameters_to_the_v1_layout),
		cmocka_unit_test(test_message_merge_lost_carries_node_slices_and_errno),
		cmocka_unit_test(test_message_params_carry_angles_axes_and_descriptor),
	};
	return cmocka_run_group_tests(tests, NULL, NULL);
}
