/*
 * keys.h - the root console's key decoder: bytes from a VT100/ANSI
 * terminal (or a serial line) in, keys out.
 *
 * A resumable state machine: feed it bytes as they come, in any chunks;
 * one read() is never one key.  Escape sequences accepted (docs/root.md):
 *   ESC [ A..D, ESC O A..D        arrows (normal and application mode)
 *   ESC [ H, ESC [ F, ESC O H/F   Home, End
 *   ESC [ n ~                     VT220/xterm: 1 Home, 2 Insert, 3 Delete, 4 End,
 *                                 5 PgUp, 6 PgDn, 11..15 F1..F5, 17..21 F6..F10,
 *                                 23 F11, 24 F12 (a ";mod" parameter is ignored)
 *   ESC O P..S                    F1..F4 (xterm, VT100 PF keys)
 *   ESC [ [ A..E                  F1..F5 (Linux console)
 *   ESC 1..9, ESC 0               F1..F9, F10: the fallback for terminals without
 *                                 F-keys (as Midnight Commander's)
 * A lone ESC is the Escape key once no byte has followed it for the ESC
 * timeout (the caller's clock: vox_keys_expire); a sequence the decoder
 * does not know ends as VOX_KEY_UNKNOWN (the menu beeps) and never eats
 * the bytes after it.  CR, LF and CR LF are one Return; DEL and BS are
 * Backspace.  Any other byte is itself (VOX_KEY_CHAR with .ch).
 *
 * Threading: one thread at a time per decoder.  No allocation.
 */
#ifndef VOX_KEYS_H
#define VOX_KEYS_H

#include <stdbool.h>
#include <stdint.h>

enum vox_key_code {
	VOX_KEY_CHAR = 1,     /* a plain byte: .ch */
	VOX_KEY_RETURN,
	VOX_KEY_BACKSPACE,
	VOX_KEY_TAB,
	VOX_KEY_ESC,
	VOX_KEY_UP,
	VOX_KEY_DOWN,
	VOX_KEY_LEFT,
	VOX_KEY_RIGHT,
	VOX_KEY_HOME,
	VOX_KEY_END,
	VOX_KEY_INSERT,
	VOX_KEY_DELETE,
	VOX_KEY_PGUP,
	VOX_KEY_PGDN,
	VOX_KEY_F1,           /* VOX_KEY_F1 + n - 1 is Fn, n = 1..12 */
	VOX_KEY_F12 = VOX_KEY_F1 + 11,
	VOX_KEY_UNKNOWN,      /* an escape sequence we do not know */
};

struct vox_key {
	enum vox_key_code code;
	uint8_t ch;           /* VOX_KEY_CHAR: the byte */
};

/* The ESC timeout the console uses (ms): long enough for a 1200-baud line. */
#define VOX_KEYS_ESC_MS 100

/* The decoder's state; zero it (or call vox_keys_init) before use. */
struct vox_keys {
	uint8_t state;
	uint8_t len;
	char buf[12];         /* the sequence so far, after ESC */
	bool overflow;        /* the sequence is longer than any key's */
	bool after_cr;        /* swallow the LF of CR LF */
};

void vox_keys_init(struct vox_keys *k);

/*
 * Feed one byte.  Returns how many keys it completed, 0..2, in @out[0..]:
 * 0 inside a sequence (or for the LF of a CR LF), 2 when the byte ended a
 * sequence as unknown (or an ESC as Escape) and was a key itself.
 */
unsigned vox_keys_feed(struct vox_keys *k, uint8_t byte, struct vox_key out[2]);

/* True while bytes of an unfinished sequence are held (call vox_keys_expire after the timeout). */
bool vox_keys_pending(const struct vox_keys *k);

/*
 * The ESC timeout has passed with no new byte: a lone ESC becomes
 * VOX_KEY_ESC, an unfinished sequence VOX_KEY_UNKNOWN.  Returns false if
 * nothing was pending.
 */
bool vox_keys_expire(struct vox_keys *k, struct vox_key *out);

/* A short name of a key for logs and tests: "F2", "Up", "'a'", "Return". */
const char *vox_key_name(const struct vox_key *key, char *buf, unsigned len);

#endif
