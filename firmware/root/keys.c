/*
 * keys.c - the console key decoder (keys.h).
 *
 * States follow ECMA-48's shape: ground, after ESC, inside a control
 * sequence (ESC [ params final), after SS3 (ESC O, one final byte) and the
 * Linux console's ESC [ [ (one final byte).  A control byte inside a
 * sequence ends it as unknown and is then decoded itself, so garbage on a
 * serial line costs at most the sequence it interrupts, never the next key.
 */
#include "keys.h"

#include <stdio.h>
#include <string.h>

enum { S_GROUND, S_ESC, S_CSI, S_SS3, S_LINUX };

void vox_keys_init(struct vox_keys *k)
{
	memset(k, 0, sizeof(*k));
}

static unsigned emit(struct vox_key *out, enum vox_key_code code, uint8_t ch)
{
	out->code = code;
	out->ch = ch;
	return 1;
}

static unsigned ground(struct vox_keys *k, uint8_t b, struct vox_key *out)
{
	bool after_cr = k->after_cr;

	k->after_cr = false;
	switch (b) {
	case 0x1b:
		k->state = S_ESC;
		k->len = 0;
		k->overflow = false;
		return 0;
	case '\r':
		k->after_cr = true;
		return emit(out, VOX_KEY_RETURN, 0);
	case '\n':
		return after_cr ? 0 : emit(out, VOX_KEY_RETURN, 0);
	case 0x7f:
	case 0x08:
		return emit(out, VOX_KEY_BACKSPACE, 0);
	case '\t':
		return emit(out, VOX_KEY_TAB, 0);
	default:
		return emit(out, VOX_KEY_CHAR, b);
	}
}

/* The final byte of SS3 or of a parameterless CSI: arrows, Home, End, F1..F4. */
static enum vox_key_code final_key(uint8_t b, bool ss3)
{
	switch (b) {
	case 'A': return VOX_KEY_UP;
	case 'B': return VOX_KEY_DOWN;
	case 'C': return VOX_KEY_RIGHT;
	case 'D': return VOX_KEY_LEFT;
	case 'H': return VOX_KEY_HOME;
	case 'F': return VOX_KEY_END;
	case 'P': case 'Q': case 'R': case 'S':
		return ss3 ? (enum vox_key_code)(VOX_KEY_F1 + (b - 'P')) : VOX_KEY_UNKNOWN;
	default: return VOX_KEY_UNKNOWN;
	}
}

/* ESC [ n ~ (VT220): the first parameter names the key. */
static enum vox_key_code tilde_key(const char *params)
{
	static const enum vox_key_code map[25] = {
		[1] = VOX_KEY_HOME, [2] = VOX_KEY_INSERT, [3] = VOX_KEY_DELETE,
		[4] = VOX_KEY_END, [5] = VOX_KEY_PGUP, [6] = VOX_KEY_PGDN,
		[7] = VOX_KEY_HOME, [8] = VOX_KEY_END,
		[11] = VOX_KEY_F1, [12] = VOX_KEY_F1 + 1, [13] = VOX_KEY_F1 + 2,
		[14] = VOX_KEY_F1 + 3, [15] = VOX_KEY_F1 + 4, [17] = VOX_KEY_F1 + 5,
		[18] = VOX_KEY_F1 + 6, [19] = VOX_KEY_F1 + 7, [20] = VOX_KEY_F1 + 8,
		[21] = VOX_KEY_F1 + 9, [23] = VOX_KEY_F1 + 10, [24] = VOX_KEY_F1 + 11,
	};
	unsigned n = 0, digits = 0;

	for (const char *p = params; *p >= '0' && *p <= '9' && digits < 3; p++, digits++)
		n = n * 10 + (unsigned)(*p - '0');
	if (digits == 0 || n >= sizeof(map) / sizeof(map[0]) || !map[n])
		return VOX_KEY_UNKNOWN;
	return map[n];
}

/* A byte that cannot be part of the sequence: the sequence is unknown, the byte decoded. */
static unsigned abort_seq(struct vox_keys *k, uint8_t b, struct vox_key *out)
{
	k->state = S_GROUND;
	emit(&out[0], VOX_KEY_UNKNOWN, 0);
	return 1 + ground(k, b, &out[1]);
}

static unsigned csi(struct vox_keys *k, uint8_t b, struct vox_key *out)
{
	if (b < 0x20 || b == 0x7f)
		return abort_seq(k, b, out);
	if (b == '[' && k->len == 0) {
		k->state = S_LINUX;
		return 0;
	}
	if (b >= 0x20 && b <= 0x3f) {        /* parameter and intermediate bytes */
		if (k->len < sizeof(k->buf) - 1)
			k->buf[k->len++] = (char)b;
		else
			k->overflow = true;
		return 0;
	}
	k->buf[k->len] = '\0';
	k->state = S_GROUND;
	if (k->overflow)
		return emit(out, VOX_KEY_UNKNOWN, 0);
	if (b == '~')
		return emit(out, tilde_key(k->buf), 0);
	/* "1;5A" (a modifier) is still the arrow; any other parameter is not ours */
	if (k->len && !(k->buf[0] == '1' && (k->len == 1 || k->buf[1] == ';')))
		return emit(out, VOX_KEY_UNKNOWN, 0);
	if (k->len && (b == 'P' || b == 'Q' || b == 'R' || b == 'S'))
		return emit(out, (enum vox_key_code)(VOX_KEY_F1 + (b - 'P')), 0);
	return emit(out, final_key(b, false), 0);
}

unsigned vox_keys_feed(struct vox_keys *k, uint8_t b, struct vox_key out[2])
{
	switch (k->state) {
	case S_ESC:
		k->state = S_GROUND;
		if (b == '[') {
			k->state = S_CSI;
			return 0;
		}
		if (b == 'O') {
			k->state = S_SS3;
			return 0;
		}
		if (b >= '1' && b <= '9')
			return emit(out, (enum vox_key_code)(VOX_KEY_F1 + (b - '1')), 0);
		if (b == '0')
			return emit(out, (enum vox_key_code)(VOX_KEY_F1 + 9), 0);
		emit(&out[0], VOX_KEY_ESC, 0);
		return 1 + ground(k, b, &out[1]);
	case S_CSI:
		return csi(k, b, out);
	case S_SS3:
	case S_LINUX:
		if (b < 0x20 || b == 0x7f)
			return abort_seq(k, b, out);
		if (k->state == S_LINUX) {
			k->state = S_GROUND;
			return emit(out, b >= 'A' && b <= 'E'
					 ? (enum vox_key_code)(VOX_KEY_F1 + (b - 'A'))
					 : VOX_KEY_UNKNOWN, 0);
		}
		k->state = S_GROUND;
		return emit(out, final_key(b, true), 0);
	default:
		return ground(k, b, out);
	}
}

bool vox_keys_pending(const struct vox_keys *k)
{
	return k->state != S_GROUND;
}

bool vox_keys_expire(struct vox_keys *k, struct vox_key *out)
{
	uint8_t state = k->state;

	if (state == S_GROUND)
		return false;
	k->state = S_GROUND;
	emit(out, state == S_ESC ? VOX_KEY_ESC : VOX_KEY_UNKNOWN, 0);
	return true;
}

const char *vox_key_name(const struct vox_key *key, char *buf, unsigned len)
{
	static const char *const names[] = {
		[VOX_KEY_RETURN] = "Return", [VOX_KEY_BACKSPACE] = "Backspace",
		[VOX_KEY_TAB] = "Tab", [VOX_KEY_ESC] = "Esc", [VOX_KEY_UP] = "Up",
		[VOX_KEY_DOWN] = "Down", [VOX_KEY_LEFT] = "Left", [VOX_KEY_RIGHT] = "Right",
		[VOX_KEY_HOME] = "Home", [VOX_KEY_END] = "End", [VOX_KEY_INSERT] = "Insert",
		[VOX_KEY_DELETE] = "Delete", [VOX_KEY_PGUP] = "PgUp", [VOX_KEY_PGDN] = "PgDn",
		[VOX_KEY_UNKNOWN] = "unknown",
	};

	if (key->code == VOX_KEY_CHAR) {
		if (key->ch >= 0x20 && key->ch < 0x7f)
			snprintf(buf, len, "'%c'", key->ch);
		else
			snprintf(buf, len, "0x%02x", key->ch);
	} else if (key->code >= VOX_KEY_F1 && key->code <= VOX_KEY_F12) {
		snprintf(buf, len, "F%d", key->code - VOX_KEY_F1 + 1);
	} else if ((unsigned)key->code < sizeof(names) / sizeof(names[0]) && names[key->code]) {
		snprintf(buf, len, "%s", names[key->code]);
	} else {
		snprintf(buf, len, "?");
	}
	return buf;
}
