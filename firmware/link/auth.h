/*
 * auth.h - who may talk to a board: the cluster key, the handshake that
 * proves both ends hold it, and the per-frame MAC that follows
 * (docs/protocol.md, "Authentication"; docs/reliability.md).
 *
 * The key is 32 random bytes, written as 64 hex digits in a file that only
 * its owner may read (mode 0600 or stricter; the cluster file names it:
 * `key PATH`, docs/cluster.md).
 *
 * The handshake runs on a fresh link, before hello, between the upstream
 * end (the parent board or the root, which connected) and the downstream
 * end (the node's board, which accepted):
 *   1. both send auth.hello: a version and 32 random bytes (a nonce); the
 *      downstream end sends its own only after a well-formed one came, so
 *      a port scan or a stranger speaking anything else hears nothing;
 *   2. both derive the session: S = BLAKE2b keyed with the cluster key over
 *      nonce_up || nonce_down, then one key per direction from S with
 *      crypto_kdf (ids 1 up->down, 2 down->up, context "voxlink");
 *   3. the upstream end sends auth.proof, HMAC-SHA512-256 (crypto_auth)
 *      under its direction's key over both hellos; the downstream end
 *      checks it and only then sends its own;
 *   4. both seal the link (vox_link_seal): every later frame carries a MAC
 *      under its direction's key over header and payload in place of the
 *      CRC, and its seq must be the next one.
 * Fresh nonces from both ends make every session's keys new: a capture
 * replayed from another session fails its proof or its frames' MACs; one
 * replayed within a session fails its seq.  A handshake that fails gets no
 * answer: the link is to be closed.
 *
 * libsodium does the cryptography (randombytes, crypto_generichash,
 * crypto_kdf, crypto_auth).  Functions are reentrant; a handshake owns
 * its link's reader and writer while it runs.
 */
#ifndef VOX_AUTH_H
#define VOX_AUTH_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "common/error.h"
#include "link.h"

#define VOX_AUTH_KEY_BYTES   32u
#define VOX_AUTH_KEY_FILE_MAX 256u       /* bytes a key file may hold */
#define VOX_AUTH_VERSION     1u
#define VOX_AUTH_ACCEPT_MS   3000        /* a board waits this long for a connection's handshake */

/* The handshake's two messages (tag link; docs/protocol.md "Authentication"). */
#define VOX_AUTH_MSG_HELLO   0x0110u     /* u8 version, u8 side, u16 0, u8 nonce[32] */
#define VOX_AUTH_MSG_PROOF   0x0111u     /* u8 mac[32] */

struct vox_auth_key {
	uint8_t k[VOX_AUTH_KEY_BYTES];
};

enum vox_auth_side {
	VOX_AUTH_UP = 1,     /* the end that connected: a parent board, the root */
	VOX_AUTH_DOWN = 2,   /* the end that accepted: the node's board */
};

/*
 * Read the key file @path: 64 hex digits, white space around them allowed.
 * Refused: a file group or others may read or write (-EACCES, naming it and
 * its mode), one that is not a regular file or is larger than
 * VOX_AUTH_KEY_FILE_MAX, or whose text is not a key (-EINVAL); else the
 * errno of open/read.  Nothing but @key is written.
 */
int vox_auth_key_load(const char *path, struct vox_auth_key *key, struct vox_err *err);

/* A new random key.  Returns 0 or -EIO (libsodium could not start). */
int vox_auth_key_random(struct vox_auth_key *key);

/* @key as the key file's text: 64 hex digits and a newline, NUL-terminated (66 bytes). */
void vox_auth_key_format(const struct vox_auth_key *key, char text[66]);

/*
 * An in-memory key file (memfd, mode 0600) holding @key, for a launcher
 * that hands it to the boards it starts (their cluster file says
 * `key /proc/self/fd/N`).  Returns the descriptor (close-on-exec; the
 * caller closes it) or a negative errno with a message.
 */
int vox_auth_key_memfd(const struct vox_auth_key *key, struct vox_err *err);

/*
 * Run the handshake on @l as @side within @timeout_ms, and seal the link.
 * Returns 0; -EACCES (the peer does not hold the key, or said something
 * else: nothing was parsed beyond the handshake's fixed layouts, and
 * nothing was answered after the failure), -ETIMEDOUT, -ECONNRESET; with a
 * message.  On failure free the link (close: silence).
 */
int vox_auth_handshake(struct vox_link *l, const struct vox_auth_key *key, enum vox_auth_side side,
		       int timeout_ms, struct vox_err *err);

/* The MAC of a sealed frame (frame.h): HMAC-SHA512-256 of @n bytes at @in under @key. */
void vox_auth_mac(const uint8_t key[VOX_AUTH_KEY_BYTES], const uint8_t *in, size_t n,
		  uint8_t mac[32]);
bool vox_auth_mac_ok(const uint8_t key[VOX_AUTH_KEY_BYTES], const uint8_t *in, size_t n,
		     const uint8_t mac[32]);

/*
 * Handshakes a listener may run: after each failure the next waits a
 * little longer (50 ms per failure in a row, at most 1 s), so that a
 * stranger hammering a port costs the board little; a success resets it.
 */
struct vox_auth_limit {
	unsigned fails;
};

/* Note a failed (true) or good handshake; returns the milliseconds to wait before the next. */
int vox_auth_limit_note(struct vox_auth_limit *lim, bool failed);

#endif
