/*
 * link.h - one link to a peer: framing, chunking, compression and the
 * single-writer rule over a transport behind struct vox_link_ops.
 *
 * Transports: TCP (tcp.h), UART (uart.h), in-board pair (pair.h).  Each
 * hands vox_link_new() a descriptor and its ops; the code here never knows
 * which one it drives.  Serial transports set .stuffed and their frames are
 * COBS-stuffed (frame.h).
 *
 * Sending: vox_link_send() turns one object (a message payload) into
 * frames: zlib-compressed when the link allows it and it pays (at least
 * 1/8 smaller), chunked when longer than the peer's frame limit.  It holds
 * the link's writer lock for the whole object, so frames of several threads
 * sharing an upstream link never interleave.
 *
 * Serial lines: every frame goes through an ARQ (arq.h): acknowledged,
 * sent again when lost, applied once; its threads alone read and write
 * the descriptor, and vox_link_free waits up to a second for the last
 * acks.
 *
 * Receiving: vox_link_recv() reads, decodes, drops damaged frames (counted
 * in the stats), reassembles chunks, inflates, and returns the next whole
 * object, whatever its dst: routing (forwarding objects addressed to other
 * nodes, decrementing the ttl) is the caller's job.  One reader per link
 * at a time.
 *
 * Every call takes a timeout in milliseconds (< 0: the link's default); a
 * dead or silent peer yields -ECONNRESET or -ETIMEDOUT, never a hang or a
 * SIGPIPE.  Liveness (heartbeat.h): after a hello in which both ends
 * announced VOX_FEATURE_IDLE, the link sends idle frames while it is
 * quiet, and a receive returns -EHOSTDOWN once the peer has been silent
 * past the silence bound, whatever the call's own timeout.  A send that fails part way leaves the stream unusable: the
 * link turns broken and later sends return -ECONNRESET at once.
 */
#ifndef VOX_LINK_H
#define VOX_LINK_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "arq.h"
#include "common/error.h"
#include "frame.h"
#include "message.h"

struct vox_link;
struct vox_auth_key;

/* A serial line's error counters since the driver started (uart.h). */
struct vox_line_counters {
	uint32_t frame, overrun, parity, brk, buf_overrun;
};

struct vox_link_ops {
	const char *name;      /* "tcp", "uart", "pair" */
	bool stuffed;          /* COBS framing (serial lines) */
	/* Read up to @len bytes within @timeout_ms: > 0 bytes, -ETIMEDOUT, -ECONNRESET or -errno. */
	long (*read)(struct vox_link *l, void *buf, size_t len, int timeout_ms);
	/* Write all @len bytes within @timeout_ms: 0, -ETIMEDOUT, -ECONNRESET or -errno. */
	int (*write)(struct vox_link *l, const void *buf, size_t len, int timeout_ms);
	/* Release the transport (closes the descriptor). */
	void (*close)(struct vox_link *l);
	/* Optional: the line's error counters (uart: TIOCGICOUNT); 0 or -errno. */
	int (*line_counters)(struct vox_link *l, struct vox_line_counters *c);
};

struct vox_link_opts {
	uint16_t node;          /* our node id: src of what we originate */
	uint32_t max_payload;   /* frame payload limit, both ways; 0: VOX_FRAME_PAYLOAD_MAX */
	size_t max_object;      /* largest object received; 0: VOX_LINK_OBJECT_DEFAULT */
	bool compress;          /* compress payloads where it pays */
	int timeout_ms;         /* default for calls given a negative timeout; 0: 5000 */
	uint32_t mem_mib;       /* announced in hello: our memory budget (0: none stated;
				   above 2^24-1 said as 2^24-1) */
	const struct vox_auth_key *key;  /* link/hop.h: authenticate with it (NULL: not);
					    borrowed, read only while a hop is made */
	int silence_ms;         /* liveness (heartbeat.h): once both ends announced
				   VOX_FEATURE_IDLE in hello, idle frames keep the link
				   alive and a peer silent this long is lost (recv:
				   -EHOSTDOWN); 0: vox_silence_default_ms(); < 0: off */
};

#define VOX_LINK_OBJECT_DEFAULT (64u << 20)
#define VOX_LINK_COMPRESS_MIN   512u   /* smaller payloads are never compressed */

/* An object sent or received. */
struct vox_link_msg {
	uint16_t type;          /* enum vox_msg_type: tag << 8 | type */
	uint16_t src, dst;      /* send: as given (a router keeps the originator's src) */
	uint8_t ttl;            /* send: 0 means VOX_TTL_DEFAULT */
	uint32_t seq;           /* received: seq of the (first) frame */
	const uint8_t *payload; /* received: owned by the link until its next recv or free */
	size_t len;
};

struct vox_link_stats {
	uint64_t frames_out, frames_in;
	uint64_t objects_out, objects_in;
	uint64_t bytes_out, bytes_in;       /* on the wire */
	uint64_t dropped;                   /* frames or objects rejected after decoding */
	uint64_t idle_out, idle_in;         /* link.idle frames (not in frames_*) */
	struct vox_frame_stats decoder;
	struct vox_arq_stats arq;           /* serial lines (arq.h); zero on streams */
	int line_rc;                        /* 0: line holds the driver's counters; -EOPNOTSUPP
					       (not a serial line), -ENOTTY (a pty) or -errno */
	struct vox_line_counters line;
};

/*
 * @st as one line for people (voxnode --stats, the root's debug pane):
 * frames, what the decoder caught, the ARQ's counters on serial lines and
 * the UART's error counters ("not available" with the reason when the
 * driver has none, as on a pty).  Returns snprintf's count.
 */
int vox_link_stats_text(const char *kind, const struct vox_link_stats *st, char *buf, size_t n);

/*
 * New link over @fd (made non-blocking; the link owns it from here on,
 * closing it with ops->close even when this fails).  @priv is the
 * transport's own state (may be NULL).  Returns NULL with errno EINVAL or
 * ENOMEM.  Free with vox_link_free().
 */
struct vox_link *vox_link_new(const struct vox_link_ops *ops, int fd, void *priv,
			      const struct vox_link_opts *opts);

/* Close the transport and free @l; NULL is a no-op. */
void vox_link_free(struct vox_link *l);

/* The transport's descriptor and private state (for struct vox_link_ops). */
int vox_link_fd(const struct vox_link *l);
void *vox_link_priv(const struct vox_link *l);
const char *vox_link_kind(const struct vox_link *l);

/*
 * The ops functions of every descriptor transport (fdio.h on vox_link_fd):
 * sockets (tcp, pair) written with MSG_NOSIGNAL, serial lines (uart) with
 * write(); close closes the descriptor.
 */
long vox_link_sock_read(struct vox_link *l, void *buf, size_t len, int timeout_ms);
int vox_link_sock_write(struct vox_link *l, const void *buf, size_t len, int timeout_ms);
long vox_link_tty_read(struct vox_link *l, void *buf, size_t len, int timeout_ms);
int vox_link_tty_write(struct vox_link *l, const void *buf, size_t len, int timeout_ms);
void vox_link_fd_close(struct vox_link *l);

/* Our node id, and the peer's frame limit (set by vox_link_hello or by hand). */
uint16_t vox_link_node(const struct vox_link *l);

/* The VOX_FEATURE_* bits both ends announced in hello (0 before it). */
uint32_t vox_link_features(const struct vox_link *l);
void vox_link_set_peer_max(struct vox_link *l, uint32_t max_payload);

/*
 * Send one object (@m->payload, @m->len <= VOX_MSG_MAX).  Thread-safe:
 * callers serialise on the writer lock.  Returns 0, -EMSGSIZE, -ENOMEM,
 * -ETIMEDOUT, -ECONNRESET or -errno.
 */
int vox_link_send(struct vox_link *l, const struct vox_link_msg *m, int timeout_ms);

/* Encode @msg and send it from us to @dst. */
int vox_link_send_msg(struct vox_link *l, uint16_t dst, const struct vox_msg *msg,
		      int timeout_ms);

/*
 * Forward @m (as received on another link) towards its dst over @l: src,
 * dst and type unchanged, ttl one less.  Returns as vox_link_send, or
 * -ELOOP (nothing sent) when the ttl is used up: a frame caught in a
 * routing loop dies after VOX_TTL_DEFAULT hops.
 */
int vox_link_forward(struct vox_link *l, const struct vox_link_msg *m, int timeout_ms);

/*
 * Receive the next whole object into *@out.  Returns 0, -ETIMEDOUT,
 * -ECONNRESET (the peer closed or the transport failed) or -errno.
 * Damaged frames are dropped and counted, never returned.
 */
int vox_link_recv(struct vox_link *l, struct vox_link_msg *out, int timeout_ms);

/*
 * Receive and parse the next message (an unknown or malformed one is
 * dropped and counted, and the next is awaited).  @out's pointers point
 * into the link's buffer until its next recv.
 */
int vox_link_recv_msg(struct vox_link *l, struct vox_link_msg *raw, struct vox_msg *out,
		      int timeout_ms);

/*
 * Say hello (protocol version VOX_HELLO_VERSION, our node id, @role,
 * frame limit, VOX_FEATURES) and wait for the peer's hello; take its frame
 * limit, keep the features both announce (vox_link_features) and stop
 * compressing if the peer cannot inflate.  Returns 0, -EPROTO (the peer
 * speaks another protocol version, named with ours in @err, or said
 * something else first), -ETIMEDOUT or -ECONNRESET.
 */
int vox_link_hello(struct vox_link *l, uint8_t role, int timeout_ms, struct vox_msg_hello *peer,
		   struct vox_err *err);

/*
 * Seal @l (auth.h does, after its handshake): from now on every frame sent
 * carries a MAC under @tx_key and every frame received must carry one
 * under @rx_key, checked before anything else of it is read, with seq
 * counting from 0 in each direction.  A received frame whose MAC fails, or
 * whose seq is not the next (a replay, or reordered), is dropped unparsed;
 * on a stream (tcp, pair) that ends the link: recv returns -ECONNRESET, the
 * peer hears nothing more (silence).  A serial line drops a frame whose
 * MAC fails and goes on; its ARQ (arq.h) applies only the next seq, once,
 * and has lost ones sent again, and its seq goes on from the handshake's
 * frames instead of restarting at 0.  Call it with no frame half read,
 * before anyone else uses the link.
 */
void vox_link_seal(struct vox_link *l, const uint8_t tx_key[32], const uint8_t rx_key[32]);

/* True once vox_link_seal was called. */
bool vox_link_sealed(const struct vox_link *l);

/*
 * The next single frame, as it came: plain (no chunk, no compression
 * flag) and at most @max_len bytes of payload, else -EACCES (the frame is
 * dropped unparsed).  For the handshake (auth.c), before a peer has proved
 * anything.  Returns 0, -EACCES, -ETIMEDOUT or -ECONNRESET.
 */
int vox_link_recv_plain(struct vox_link *l, struct vox_link_msg *out, size_t max_len,
			int timeout_ms);

/*
 * The other end of vox_link_hello: wait for the peer's hello first, then
 * answer with ours; the same checks and results.  The downstream end of a
 * hop answers (a node to its parent), so a hello is never sent into a line
 * nobody reads yet: a board's serial port that opens before its root's
 * would lose it (the root's bytes before the open are flushed as noise).
 */
int vox_link_hello_answer(struct vox_link *l, uint8_t role, int timeout_ms,
			  struct vox_msg_hello *peer, struct vox_err *err);

/*
 * For heartbeat.c: send one link.idle frame if @l has sent nothing for
 * @quiet_ms and no other thread holds its writer lock.  Returns 0 (sent or
 * not needed) or the send's error.
 */
int vox_link_idle(struct vox_link *l, int quiet_ms);

/* The silence bound in force on @l (ms), 0 while none is (no hello yet, or a peer without it). */
int vox_link_silence_ms(const struct vox_link *l);

/*
 * Copy the counters.  Call it from the reader's thread; the writer-side
 * counters may lag by a frame while another thread sends.
 */
void vox_link_stats(const struct vox_link *l, struct vox_link_stats *st);

#endif
