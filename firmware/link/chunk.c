#include "chunk.h"

#include <errno.h>
#include <string.h>

#include "common/alloc.h"
#include "crc.h"

struct slot {
	bool used;
	uint16_t src;
	uint8_t tag, type, flags;
	uint32_t transfer, total, len, crc, piece, next;
	uint64_t age;           /* order of arrival of chunk 0, for eviction */
	size_t filled;
	uint8_t *buf;
};

struct vox_reasm {
	size_t max_object;
	size_t held;            /* bytes allocated by all slots */
	uint64_t clock;
	struct slot slot[VOX_CHUNK_SLOTS];
};

int vox_chunk_parse(const uint8_t *p, size_t len, struct vox_chunk *c)
{
	if (len < VOX_CHUNK_HDR)
		return -EBADMSG;
	c->transfer = vox_get32(p);
	c->index = vox_get32(p + 4);
	c->total = vox_get32(p + 8);
	c->len = vox_get32(p + 12);
	c->crc = vox_get32(p + 16);
	c->piece = p + VOX_CHUNK_HDR;
	c->piece_len = (uint32_t)(len - VOX_CHUNK_HDR);
	if (c->total == 0 || c->index >= c->total)
		return -EBADMSG;
	return 0;
}

void vox_chunk_pack(const struct vox_chunk *c, uint8_t *hdr)
{
	vox_put32(hdr, c->transfer);
	vox_put32(hdr + 4, c->index);
	vox_put32(hdr + 8, c->total);
	vox_put32(hdr + 12, c->len);
	vox_put32(hdr + 16, c->crc);
}

struct vox_reasm *vox_reasm_new(size_t max_object)
{
	struct vox_reasm *r;

	if (max_object == 0) {
		errno = EINVAL;
		return NULL;
	}
	r = vox_calloc(1, sizeof(*r));
	if (r)
		r->max_object = max_object;
	return r;
}

static void slot_drop(struct vox_reasm *r, struct slot *s)
{
	if (!s->used)
		return;
	vox_free(s->buf);
	r->held -= s->len;
	memset(s, 0, sizeof(*s));
}

void vox_reasm_free(struct vox_reasm *r)
{
	if (!r)
		return;
	for (unsigned i = 0; i < VOX_CHUNK_SLOTS; i++)
		slot_drop(r, &r->slot[i]);
	vox_free(r);
}

size_t vox_reasm_pending(const struct vox_reasm *r, size_t *bytes)
{
	size_t n = 0;

	for (unsigned i = 0; i < VOX_CHUNK_SLOTS; i++)
		n += r->slot[i].used;
	if (bytes)
		*bytes = r->held;
	return n;
}

static struct slot *slot_find(struct vox_reasm *r, uint16_t src, uint32_t transfer)
{
	for (unsigned i = 0; i < VOX_CHUNK_SLOTS; i++)
		if (r->slot[i].used && r->slot[i].src == src && r->slot[i].transfer == transfer)
			return &r->slot[i];
	return NULL;
}

/* Piece length chunk @index must have. */
static uint32_t slot_piece_len(const struct slot *s, uint32_t index)
{
	if (index + 1 < s->total)
		return s->piece;
	return s->len - (s->total - 1) * s->piece;
}

/* Chunk 0: check it describes a possible object before allocating it. */
static int slot_start(struct vox_reasm *r, const struct vox_frame_hdr *hdr,
		      const struct vox_chunk *c)
{
	struct slot *s = NULL, *old = NULL;
	uint64_t p = c->piece_len;

	if (c->len > r->max_object)
		return -EMSGSIZE;
	if (c->total == 1 ? c->piece_len != c->len
			  : p == 0 || (c->total - 1) * p >= c->len || c->total * p < c->len)
		return -EBADMSG;
	for (unsigned i = 0; i < VOX_CHUNK_SLOTS; i++) {
		struct slot *t = &r->slot[i];
		if (!t->used) {
			s = t;
			break;
		}
		if (!old || t->age < old->age)
			old = t;
	}
	if (!s) {
		slot_drop(r, old);
		s = old;
	}
	/* older transfers give way until this one fits the budget */
	while (r->held + c->len > r->max_object) {
		old = NULL;
		for (unsigned i = 0; i < VOX_CHUNK_SLOTS; i++)
			if (r->slot[i].used && (!old || r->slot[i].age < old->age))
				old = &r->slot[i];
		slot_drop(r, old);
	}
	s->buf = vox_malloc(c->len);
	if (!s->buf)
		return -ENOMEM;
	s->used = true;
	s->src = hdr->src;
	s->tag = hdr->tag;
	s->type = hdr->type;
	s->flags = hdr->flags & (uint8_t)~VOX_FLAG_CHUNK;
	s->transfer = c->transfer;
	s->total = c->total;
	s->len = c->len;
	s->crc = c->crc;
	s->piece = c->piece_len;
	s->next = 0;
	s->filled = 0;
	s->age = ++r->clock;
	r->held += c->len;
	return 0;
}

int vox_reasm_add(struct vox_reasm *r, const struct vox_frame_hdr *hdr, const struct vox_chunk *c,
		  struct vox_object *out)
{
	struct slot *s = slot_find(r, hdr->src, c->transfer);
	int rc;

	if (c->index == 0) {
		if (s)
			slot_drop(r, s);   /* the sender restarted this transfer */
		rc = slot_start(r, hdr, c);
		if (rc)
			return rc;
		s = slot_find(r, hdr->src, c->transfer);
	}
	if (!s)
		return -EBADMSG;   /* a chunk of a transfer we never saw begin */
	if (c->index != s->next || c->total != s->total || c->len != s->len || c->crc != s->crc ||
	    hdr->tag != s->tag || hdr->type != s->type ||
	    c->piece_len != slot_piece_len(s, c->index)) {
		slot_drop(r, s);
		return -EBADMSG;
	}
	if (c->piece_len)
		memcpy(s->buf + s->filled, c->piece, c->piece_len);
	s->filled += c->piece_len;
	s->next++;
	if (s->next < s->total)
		return 0;
#ifndef VOX_FUZZING
	if (vox_crc32(0, s->buf, s->len) != s->crc) {
		slot_drop(r, s);
		return -EBADMSG;
	}
#endif
	out->src = s->src;
	out->tag = s->tag;
	out->type = s->type;
	out->flags = s->flags;
	out->data = s->buf;
	out->len = s->len;
	s->buf = NULL;
	slot_drop(r, s);
	return 1;
}
