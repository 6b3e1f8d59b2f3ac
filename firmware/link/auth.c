/*
 * auth.c - the cluster key, the handshake and the frame MAC (auth.h).
 *
 * The handshake reads only single plain frames of the two fixed layouts
 * (vox_link_recv_plain: no chunk, no compression, a length cap), so a
 * stranger cannot make the board allocate or inflate anything before it
 * has proved itself.  The downstream end answers with its proof only after
 * checking the upstream end's, so a stranger learns nothing but a nonce.
 */
#include "auth.h"

#include <fcntl.h>
#include <sodium.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "fdio.h"

#define AUTH_NONCE     32u
#define AUTH_HELLO_LEN (4u + AUTH_NONCE)
#define AUTH_PROOF_LEN 32u
#define AUTH_CONTEXT   "voxlink_"   /* crypto_kdf_CONTEXTBYTES = 8 */

static int hexval(int c)
{
	if (c >= '0' && c <= '9')
		return c - '0';
	if (c >= 'a' && c <= 'f')
		return c - 'a' + 10;
	if (c >= 'A' && c <= 'F')
		return c - 'A' + 10;
	return -1;
}

/* The text of a key file (@n bytes) to @key: 0 or -EINVAL. */
static int key_parse(const char *t, size_t n, struct vox_auth_key *key)
{
	size_t i = 0, k = 0;

	while (i < n && (t[i] == ' ' || t[i] == '\t' || t[i] == '\n' || t[i] == '\r'))
		i++;
	for (; k < 2 * VOX_AUTH_KEY_BYTES; k++, i++) {
		int v = i < n ? hexval((unsigned char)t[i]) : -1;
		if (v < 0)
			return -EINVAL;
		if (k % 2 == 0)
			key->k[k / 2] = (uint8_t)(v << 4);
		else
			key->k[k / 2] |= (uint8_t)v;
	}
	while (i < n && (t[i] == ' ' || t[i] == '\t' || t[i] == '\n' || t[i] == '\r'))
		i++;
	return i == n ? 0 : -EINVAL;
}

int vox_auth_key_load(const char *path, struct vox_auth_key *key, struct vox_err *err)
{
	char text[VOX_AUTH_KEY_FILE_MAX + 1];
	struct stat st;
	ssize_t n;
	int fd, rc;

	fd = open(path, O_RDONLY | O_CLOEXEC | O_NOCTTY);
	if (fd < 0)
		return vox_err_set(err, -errno, "key file %s: %s", path, strerror(errno));
	if (fstat(fd, &st) < 0) {
		rc = vox_err_set(err, -errno, "key file %s: %s", path, strerror(errno));
		goto out;
	}
	if (!S_ISREG(st.st_mode) || st.st_size > (off_t)VOX_AUTH_KEY_FILE_MAX) {
		rc = vox_err_set(err, -EINVAL, "key file %s: not a regular file of at most %u bytes",
				 path, VOX_AUTH_KEY_FILE_MAX);
		goto out;
	}
	if (st.st_mode & 077) {
		rc = vox_err_set(err, -EACCES, "key file %s: group or others may read it (mode "
				 "%04o): make it 0600 (chmod 600 %s)", path,
				 (unsigned)(st.st_mode & 07777), path);
		goto out;
	}
	n = read(fd, text, sizeof(text));
	if (n < 0) {
		rc = vox_err_set(err, -errno, "key file %s: %s", path, strerror(errno));
		goto out;
	}
	rc = key_parse(text, (size_t)n, key);
	if (rc)
		vox_err_set(err, rc, "key file %s: not a key (64 hex digits: e.g. "
			    "'od -An -tx1 -N32 /dev/urandom | tr -d \" \\n\"')", path);
out:
	sodium_memzero(text, sizeof(text));
	close(fd);
	return rc;
}

int vox_auth_key_random(struct vox_auth_key *key)
{
	if (sodium_init() < 0)
		return -EIO;
	randombytes_buf(key->k, sizeof(key->k));
	return 0;
}

void vox_auth_key_format(const struct vox_auth_key *key, char text[66])
{
	static const char hex[] = "0123456789abcdef";

	for (unsigned i = 0; i < VOX_AUTH_KEY_BYTES; i++) {
		text[2 * i] = hex[key->k[i] >> 4];
		text[2 * i + 1] = hex[key->k[i] & 15];
	}
	text[64] = '\n';
	text[65] = '\0';
}

int vox_auth_key_memfd(const struct vox_auth_key *key, struct vox_err *err)
{
	char text[66];
	int fd = memfd_create("voxcluster.key", MFD_CLOEXEC), e;

	if (fd < 0)
		return vox_err_set(err, -errno, "cluster key: memfd: %s", strerror(errno));
	vox_auth_key_format(key, text);
	if (fchmod(fd, 0600) < 0 || vox_fd_write(fd, text, 65, 1000, false) ||
	    lseek(fd, 0, SEEK_SET) < 0) {
		e = errno ? errno : EIO;
		close(fd);
		sodium_memzero(text, sizeof(text));
		return vox_err_set(err, -e, "cluster key: cannot write it: %s", strerror(e));
	}
	sodium_memzero(text, sizeof(text));
	return fd;
}

void vox_auth_mac(const uint8_t key[VOX_AUTH_KEY_BYTES], const uint8_t *in, size_t n,
		  uint8_t mac[32])
{
	crypto_auth(mac, in, n, key);
}

bool vox_auth_mac_ok(const uint8_t key[VOX_AUTH_KEY_BYTES], const uint8_t *in, size_t n,
		     const uint8_t mac[32])
{
#ifdef VOX_FUZZING
	(void)key, (void)in, (void)n, (void)mac;
	return true;   /* the fuzzers reach the parsers, as with the CRC */
#else
	return crypto_auth_verify(mac, in, n, key) == 0;
#endif
}

int vox_auth_limit_note(struct vox_auth_limit *lim, bool failed)
{
	if (!failed) {
		lim->fails = 0;
		return 0;
	}
	if (lim->fails < 20)
		lim->fails++;
	return (int)lim->fails * 50;
}

/* The state of one handshake. */
struct hs {
	enum vox_auth_side side;
	uint8_t mine[AUTH_HELLO_LEN], theirs[AUTH_HELLO_LEN];
	uint8_t k_up[VOX_AUTH_KEY_BYTES], k_down[VOX_AUTH_KEY_BYTES];
};

static void hs_wipe(struct hs *h)
{
	sodium_memzero(h, sizeof(*h));
}

static int hs_send(struct vox_link *l, uint16_t type, const uint8_t *p, size_t len, int64_t dl)
{
	struct vox_link_msg m = { .type = type, .src = vox_link_node(l), .dst = VOX_NODE_BROADCAST,
				  .payload = p, .len = len };

	return vox_link_send(l, &m, vox_left_ms(dl));
}

/* The peer's next frame: of @type, exactly @len bytes, into @out. */
static int hs_recv(struct vox_link *l, uint16_t type, uint8_t *out, size_t len, int64_t dl)
{
	struct vox_link_msg m;
	int rc = vox_link_recv_plain(l, &m, len, vox_left_ms(dl));

	if (rc)
		return rc;
	if (m.type != type || m.len != len)
		return -EACCES;
	memcpy(out, m.payload, len);
	return 0;
}

/* Both hellos known: the two direction keys. */
static void hs_derive(struct hs *h, const struct vox_auth_key *key)
{
	const uint8_t *up = h->side == VOX_AUTH_UP ? h->mine : h->theirs;
	const uint8_t *down = h->side == VOX_AUTH_UP ? h->theirs : h->mine;
	uint8_t nonces[2 * AUTH_NONCE], session[crypto_kdf_KEYBYTES];

	memcpy(nonces, up + 4, AUTH_NONCE);
	memcpy(nonces + AUTH_NONCE, down + 4, AUTH_NONCE);
	crypto_generichash(session, sizeof(session), nonces, sizeof(nonces), key->k,
			   sizeof(key->k));
	crypto_kdf_derive_from_key(h->k_up, sizeof(h->k_up), 1, AUTH_CONTEXT, session);
	crypto_kdf_derive_from_key(h->k_down, sizeof(h->k_down), 2, AUTH_CONTEXT, session);
	sodium_memzero(session, sizeof(session));
}

/* The proof of side @side: its direction's MAC over hello_up || hello_down. */
static void hs_proof(const struct hs *h, enum vox_auth_side side, uint8_t mac[32])
{
	const uint8_t *up = h->side == VOX_AUTH_UP ? h->mine : h->theirs;
	const uint8_t *down = h->side == VOX_AUTH_UP ? h->theirs : h->mine;
	uint8_t t[1 + 2 * AUTH_HELLO_LEN];

	t[0] = (uint8_t)side;
	memcpy(t + 1, up, AUTH_HELLO_LEN);
	memcpy(t + 1 + AUTH_HELLO_LEN, down, AUTH_HELLO_LEN);
	crypto_auth(mac, t, sizeof(t), side == VOX_AUTH_UP ? h->k_up : h->k_down);
}

static bool hs_proof_ok(const struct hs *h, enum vox_auth_side side, const uint8_t mac[32])
{
	uint8_t want[32];
	bool ok;

	hs_proof(h, side, want);
	ok = sodium_memcmp(want, mac, sizeof(want)) == 0;
	sodium_memzero(want, sizeof(want));
	return ok;
}

/* The exchange itself; 0 or a negative errno (no message). */
static int hs_run(struct vox_link *l, struct hs *h, const struct vox_auth_key *key, int64_t dl)
{
	enum vox_auth_side peer = h->side == VOX_AUTH_UP ? VOX_AUTH_DOWN : VOX_AUTH_UP;
	uint8_t mac[AUTH_PROOF_LEN];
	int rc;

	h->mine[0] = VOX_AUTH_VERSION;
	h->mine[1] = (uint8_t)h->side;
	randombytes_buf(h->mine + 4, AUTH_NONCE);
	/* the downstream end speaks second: a port scan or a stranger hears nothing at all */
	if (h->side == VOX_AUTH_UP) {
		rc = hs_send(l, VOX_AUTH_MSG_HELLO, h->mine, sizeof(h->mine), dl);
		if (rc == 0)
			rc = hs_recv(l, VOX_AUTH_MSG_HELLO, h->theirs, sizeof(h->theirs), dl);
	} else {
		rc = hs_recv(l, VOX_AUTH_MSG_HELLO, h->theirs, sizeof(h->theirs), dl);
		if (rc == 0 && h->theirs[1] != (uint8_t)peer)
			rc = -EACCES;
		if (rc == 0)
			rc = hs_send(l, VOX_AUTH_MSG_HELLO, h->mine, sizeof(h->mine), dl);
	}
	if (rc)
		return rc;
	/* another version, the wrong side, or our own hello reflected back */
	if (h->theirs[0] != VOX_AUTH_VERSION || h->theirs[1] != (uint8_t)peer ||
	    h->theirs[2] || h->theirs[3] || sodium_memcmp(h->theirs + 4, h->mine + 4, AUTH_NONCE) == 0)
		return -EACCES;
	hs_derive(h, key);
	if (h->side == VOX_AUTH_UP) {
		hs_proof(h, VOX_AUTH_UP, mac);
		rc = hs_send(l, VOX_AUTH_MSG_PROOF, mac, sizeof(mac), dl);
		if (rc == 0)
			rc = hs_recv(l, VOX_AUTH_MSG_PROOF, mac, sizeof(mac), dl);
		if (rc == 0 && !hs_proof_ok(h, VOX_AUTH_DOWN, mac))
			rc = -EACCES;
		return rc;
	}
	rc = hs_recv(l, VOX_AUTH_MSG_PROOF, mac, sizeof(mac), dl);
	if (rc == 0 && !hs_proof_ok(h, VOX_AUTH_UP, mac))
		rc = -EACCES;   /* silence: no proof of ours to a peer without the key */
	if (rc == 0) {
		hs_proof(h, VOX_AUTH_DOWN, mac);
		rc = hs_send(l, VOX_AUTH_MSG_PROOF, mac, sizeof(mac), dl);
	}
	return rc;
}

int vox_auth_handshake(struct vox_link *l, const struct vox_auth_key *key, enum vox_auth_side side,
		       int timeout_ms, struct vox_err *err)
{
	int64_t dl = vox_now_ms() + (timeout_ms > 0 ? timeout_ms : 5000);
	struct hs h = { .side = side };
	int rc;

	if (!key || (side != VOX_AUTH_UP && side != VOX_AUTH_DOWN))
		return vox_err_set(err, -EINVAL, "auth: no key or no side");
	if (sodium_init() < 0)
		return vox_err_set(err, -EIO, "auth: libsodium could not start");
	rc = hs_run(l, &h, key, dl);
	if (rc == 0) {
		if (side == VOX_AUTH_UP)
			vox_link_seal(l, h.k_up, h.k_down);
		else
			vox_link_seal(l, h.k_down, h.k_up);
	}
	hs_wipe(&h);
	if (rc == -EACCES)
		return vox_err_set(err, rc, "%s: authentication failed: the peer does not hold "
				   "the cluster key (or is not a voxproc board)", vox_link_kind(l));
	if (rc)
		return vox_err_set(err, rc, "%s: authentication: %s", vox_link_kind(l),
				   rc == -ETIMEDOUT ? "no answer in time" : strerror(-rc));
	return 0;
}
