/*
 * arq.h - reliable delivery on a serial link: every frame is kept until
 * the peer acknowledges it, lost ones are sent again (go-back-N over a
 * window of VOX_ARQ_WINDOW frames), duplicates are recognised by their
 * seq and applied once (docs/protocol.md, "Serial delivery";
 * docs/reliability.md).
 *
 * The seq of the frame header (frame.h) is the ARQ's sequence number: on
 * a sealed link the MAC covers it, so the one number serves replay
 * protection (a frame whose seq is not the next is never applied) and
 * retransmission.  The receiver delivers only the next seq, in order; an
 * earlier one (a retransmission whose ack was lost, or a replay) is a
 * duplicate and a later one a gap (go-back-N: the sender sends it again
 * after the missing one); both are dropped and answered with an ack.
 *
 * An ack is a frame of its own (tag link, type VOX_ARQ_MSG_ACK), outside
 * the seq space (its header seq is 0, never checked; a stale or replayed
 * ack acknowledges nothing new), with an 8-byte payload:
 *     u32 next   every seq below it has been received (cumulative)
 *     u16 room   frames the receiver can still hold (0: it is full)
 *     u16 0      reserved
 * A receiver acks every data frame it decodes, new, duplicate or gap, and
 * says when it has room again after it was full.  The sender goes back to
 * the oldest unacknowledged frame after a retransmission timeout (RTO,
 * from measured round trips, doubled on each timeout) or two duplicate
 * acks (the timeout doubled for each timeout in a row, three times at
 * most), and fits its frame payload to the line: a 32nd of the mean bytes
 * acknowledged between losses (a power of two, VOX_ARQ_PAYLOAD_MIN up to
 * the peer's limit), so that about one frame in 32 is hit; on a noisy line
 * long frames, which are hit often, give way to short ones, and a clean
 * run longer than the mean lets them grow again.  It starts at
 * VOX_ARQ_PAYLOAD_START because a frame, once sealed with its seq, is
 * sent again as it is: a long one on a bad line would never get through.
 *
 * A sync (tag link, type VOX_ARQ_MSG_SYNC; outside the seq space like an
 * ack) says which instance of an end this is, so that an end that restarts
 * (a board rebooted on an insecure line: its seq begins again at 0) and a
 * peer that kept the old link find each other again instead of taking the
 * new frames as duplicates.  Its 16-byte payload:
 *     u32 epoch  the sender's, random and never 0, one per vox_arq_new
 *     u32 seq    the first seq the sender sends (or sends again) from now
 *     u32 echo   the receiver's epoch as the sender knows it (0: none yet)
 *     u16 flags  bit 0 synced: the sender has had a sync echoing its epoch
 *     u16 0      reserved
 * Each end sends its sync first and again on the retransmission timeout
 * until it hears one echoing its epoch; only then does it send data, from
 * its oldest unacknowledged frame.  A sync with an epoch other than the
 * one known is a new peer: the receiver expects the named seq next, and if
 * it knew an earlier epoch (the peer restarted) it syncs its own direction
 * again too.  A sync is answered when it is new, does not echo our epoch
 * or is not yet synced.  Data frames before any sync are dropped (they are
 * a peer's that kept a link to our previous instance) and answered with
 * our sync; acks before our direction is synced are ignored.  Frames the
 * previous instance of the peer had not acknowledged go to the new one.
 *
 * Threads: an ARQ runs two of its own while it lives: a receiver that
 * alone reads the descriptor (so acks are heard whatever the link's users
 * do, and a peer's writes never stall for want of a reader) and a
 * transmitter that alone writes it (data frames, retransmissions, acks),
 * so neither ever waits on the other's blocking call.  vox_arq_send and
 * vox_arq_recv may be called from any threads (the link serialises
 * senders, and has one reader).
 */
#ifndef VOX_ARQ_H
#define VOX_ARQ_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "frame.h"

#define VOX_ARQ_MSG_ACK     0x0120u   /* tag link (1), type 0x20 */
#define VOX_ARQ_ACK_LEN     8u
#define VOX_ARQ_MSG_SYNC    0x0121u   /* tag link (1), type 0x21 */
#define VOX_ARQ_SYNC_LEN    16u
#define VOX_ARQ_SYNC_SYNCED 0x0001u   /* flags: the sender's direction is synced */
#define VOX_ARQ_WINDOW      8u        /* frames sent and not yet acknowledged */
#define VOX_ARQ_QUEUE       16u       /* frames received and not yet read */
#define VOX_ARQ_PAYLOAD_MIN 256u
#define VOX_ARQ_PAYLOAD_START 4096u   /* the first frames' payload, doubled while clean */
#define VOX_ARQ_RTO_MS      200       /* before the first round trip is measured */
#define VOX_ARQ_RTO_MIN_MS  20
#define VOX_ARQ_RTO_MAX_MS  4000

struct vox_arq;

/* A sync's payload (above). */
struct vox_arq_sync {
	uint32_t epoch, seq, echo;
	bool synced;
};

/* What the link lends its ARQ: the descriptor's I/O, the link's decoder. */
struct vox_arq_cfg {
	/* Read up to @len bytes within @timeout_ms: > 0, -ETIMEDOUT, or the link's end. */
	long (*read)(void *ctx, void *buf, size_t len, int timeout_ms);
	/* Write all @len bytes within @timeout_ms: 0 or a negative errno. */
	int (*write)(void *ctx, const void *buf, size_t len, int timeout_ms);
	void *ctx;
	struct vox_frame_decoder *dec;   /* stuffed; borrowed, used only by the ARQ from now on */
	uint16_t node;                   /* src of our acks */
	uint32_t max_payload;            /* the largest frame payload we send */
	int write_timeout_ms;            /* one frame's write */
	bool start;                      /* run the threads (false: vox_arq_input only, fuzzing) */
	uint32_t epoch;                  /* our sync's epoch; 0: a random one (fuzzers name one) */
};

struct vox_arq_stats {
	uint64_t data_out;        /* data frames written the first time */
	uint64_t retransmits;     /* data frames written again */
	uint64_t timeouts;        /* go-backs after an RTO */
	uint64_t fast_retransmits;/* go-backs after duplicate acks */
	uint64_t acks_out, acks_in;
	uint64_t duplicates;      /* frames received again (applied once) */
	uint64_t gaps;            /* frames after a missing one, dropped */
	uint64_t full;            /* frames dropped because the reader was behind */
	uint64_t bad_acks;        /* ack frames of the wrong length, or acking unsent frames */
	uint64_t syncs_in, syncs_out;
	uint64_t bad_syncs;       /* sync frames of the wrong length, or epoch 0 */
	uint64_t resyncs;         /* a new epoch from a peer we had synced with: it restarted */
	uint64_t unsynced;        /* data frames before the peer's sync, dropped */
	uint64_t bytes_in, bytes_out;
	uint32_t payload;         /* the frame payload the sender uses now */
	uint32_t rto_ms;          /* the retransmission timeout now */
};

/*
 * New ARQ (and its threads, if @cfg->start), with a new epoch: its first
 * frame is its sync; its first data frame carries seq 0, the first
 * expected is the one the peer's sync names.  Returns NULL with errno
 * ENOMEM (or a pthread error).  Free with vox_arq_free().
 */
struct vox_arq *vox_arq_new(const struct vox_arq_cfg *cfg);

/*
 * Wait up to @drain_ms for every frame sent to be acknowledged (not if
 * the link has failed), stop the threads, free @a.  The descriptor stays
 * open (the link closes it after).  NULL is a no-op.
 */
void vox_arq_free(struct vox_arq *a, int drain_ms);

/*
 * Queue the encoded frame @bytes (@n <= the slot size, its header's seq
 * = @seq, which must be one more than the last one queued) for sending;
 * waits for room in the window until @deadline_ms (fdio.h's clock).
 * Returns 0 (copied: @bytes may be reused), -ETIMEDOUT (no room: the
 * peer acknowledges nothing), -EMSGSIZE, -EINVAL (seq out of order), or
 * the error that ended the link.
 */
int vox_arq_send(struct vox_arq *a, uint32_t seq, const uint8_t *bytes, size_t n,
		 int64_t deadline_ms);

/*
 * The next frame in seq order into *@f (its payload valid until the next
 * call or vox_arq_free).  Returns 1, -ETIMEDOUT at @deadline_ms, or the
 * error that ended the link (-ECONNRESET: the peer hung up) once every
 * frame received before it was taken.
 */
int vox_arq_recv(struct vox_arq *a, struct vox_frame *f, int64_t deadline_ms);

/*
 * When the receiver last read a byte from the line (fdio.h's clock; the
 * time of vox_arq_new before any): acks and frames alike, whether or not
 * anyone reads the link, so a liveness check (a silent peer is lost) can
 * ask it instead of timing its own reads.
 */
int64_t vox_arq_heard_ms(struct vox_arq *a);

/* The frame payload to send now: @peer_max, or less after losses. */
uint32_t vox_arq_payload(struct vox_arq *a, uint32_t peer_max);

/*
 * From now on acks are sealed with @seal (@ctx) and frames opened with
 * @open: the decoder is sealed between two frames (vox_frame_decoder_seal).
 */
void vox_arq_seal(struct vox_arq *a, vox_frame_open_fn *open, vox_frame_seal_fn *seal, void *ctx);

/* Bytes read from the line, as the receiver thread feeds them (fuzzers call it directly). */
void vox_arq_input(struct vox_arq *a, const uint8_t *in, size_t len);

/* Copy the counters and the decoder's. */
void vox_arq_stats(struct vox_arq *a, struct vox_arq_stats *st, struct vox_frame_stats *dec);

/* An ack's payload, and back: 0, or -EBADMSG (another length). */
void vox_arq_ack_pack(uint32_t next, uint16_t room, uint8_t out[VOX_ARQ_ACK_LEN]);
int vox_arq_ack_parse(const uint8_t *p, size_t len, uint32_t *next, uint16_t *room);

/* A sync's payload, and back: 0, or -EBADMSG (another length, or epoch 0). */
void vox_arq_sync_pack(const struct vox_arq_sync *y, uint8_t out[VOX_ARQ_SYNC_LEN]);
int vox_arq_sync_parse(const uint8_t *p, size_t len, struct vox_arq_sync *y);

#endif
