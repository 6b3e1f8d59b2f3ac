/*
 * pgm.c - binary PGM slices (pgm.h), read through the rawvol reader.
 */
#include "pgm.h"

#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "rawvol.h"

/* The next header number: blanks and "#" comments before it, one blank after. */
static int pgm_number(struct vox_rawvol_in *in, uint64_t *val, struct vox_err *err)
{
	bool comment = false, digits = false;
	uint64_t v = 0;

	for (;;) {
		ssize_t a = vox_rawvol_fill(in, 1, err);
		char c;

		if (a < 0)
			return (int)a;
		if (a == 0)
			break;
		c = (char)in->buf[in->pos];
		if (in->offset > 4096)
			return vox_err_set(err, -EPROTO, "%s: PGM header too long", in->path);
		vox_rawvol_consume(in, 1);
		if (comment) {
			comment = c != '\n' && c != '\r';
			continue;
		}
		if (c >= '0' && c <= '9') {
			digits = true;
			v = v > 100000000 ? v : v * 10 + (uint64_t)(c - '0');
			continue;
		}
		if (digits && (c == ' ' || c == '\t' || c == '\n' || c == '\r'))
			break;
		if (!digits && c == '#')
			comment = true;
		else if (digits || !(c == ' ' || c == '\t' || c == '\n' || c == '\r'))
			return vox_err_set(err, -EPROTO, "%s: bad PGM header", in->path);
	}
	if (!digits)
		return vox_err_set(err, -EPROTO, "%s: PGM header truncated", in->path);
	*val = v;
	return 0;
}

int vox_pgm_read(const char *path, struct vox_grid *g, struct vox_err *err)
{
	struct vox_rawvol_in in;
	uint64_t w = 0, h = 0, max = 0;
	enum vox_sample t;
	char shape[64];
	ssize_t a;
	int rc = vox_rawvol_open(&in, path, err);

	if (rc)
		return rc;
	a = vox_rawvol_fill(&in, 2, err);
	rc = a < 0 ? (int)a : 0;
	if (rc == 0 && (a < 2 || memcmp(in.buf, "P5", 2) != 0))
		rc = vox_err_set(err, -EPROTO, "%s: not a binary PGM (no P5 magic)", path);
	if (rc == 0) {
		vox_rawvol_consume(&in, 2);
		rc = pgm_number(&in, &w, err);
	}
	if (rc == 0)
		rc = pgm_number(&in, &h, err);
	if (rc == 0)
		rc = pgm_number(&in, &max, err);
	if (rc == 0 && (max == 0 || max > 65535))
		rc = vox_err_set(err, -EPROTO, "%s: PGM maxval %" PRIu64 " (1..65535)", path, max);
	t = max > 255 ? VOX_SAMPLE_U16 : VOX_SAMPLE_U8;
	snprintf(shape, sizeof(shape), "%" PRIu64 "x%" PRIu64 " %s", w, h, vox_sample_name(t));
	if (rc == 0)
		rc = vox_grid_check(w, h, 1, t, path, err);
	if (rc == 0)
		rc = vox_rawvol_check_size(&in, (size_t)(w * h) * vox_sample_size(t), false,
					   "raster is", shape, err);
	if (rc == 0)
		rc = vox_grid_alloc(g, w, h, 1, t, path, err);
	if (rc == 0) {
		rc = vox_rawvol_read_data(&in, g->data, vox_grid_count(g) * vox_sample_size(t), false,
					  "raster is", shape, err);
		if (rc)
			vox_grid_release(g);
		else if (t == VOX_SAMPLE_U16 && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__)
			vox_grid_swap(g);
	}
	vox_rawvol_close(&in);
	return rc;
}
