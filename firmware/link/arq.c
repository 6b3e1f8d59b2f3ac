/*
 * Go-back-N over a window of VOX_ARQ_WINDOW slots.  Invariants (all under
 * mu): base <= send_next <= next_seq (modulo 2^32, never more than a
 * window apart); the frames [base, next_seq) sit in slot seq % WINDOW;
 * [base, send_next) have been written at least once; the transmitter
 * writes one slot at a time (writing) without holding mu, and a sender
 * never refills that slot until the write is done.  The receiver holds at
 * most VOX_ARQ_QUEUE frames for the reader; a frame that finds the queue
 * full is dropped unacknowledged (the sender's window, smaller than the
 * queue, makes that rare) and the reader's next take says there is room.
 *
 * Why two threads and not the link's callers: acks must be read while
 * every user of the link is busy elsewhere (a node's merger blocked on a
 * full mailbox), else two ends that both wait for room deadlock; and the
 * reading thread must never block in write(), else two ends that both
 * write deadlock on full tty buffers.
 */
#include "arq.h"

#include <errno.h>
#include <pthread.h>
#include <string.h>
#include <sys/random.h>
#include <time.h>

#include "common/alloc.h"
#include "fdio.h"
#include "message.h"

#define RX_CHUNK 4096
#define READ_POLL_MS 50
#define ACK_FRAME_MAX (2 + 2 * (VOX_FRAME_HDR + VOX_ARQ_ACK_LEN + VOX_FRAME_MAC))
#define SYNC_FRAME_MAX (2 + 2 * (VOX_FRAME_HDR + VOX_ARQ_SYNC_LEN + VOX_FRAME_MAC))

struct slot {
	size_t n;
	unsigned sends;       /* writes so far */
	int64_t t_sent;       /* when the first write ended (0: not yet) */
	uint8_t *buf;
};

struct rxf {
	struct vox_frame_hdr hdr;
	uint8_t payload[];
};

struct vox_arq {
	struct vox_arq_cfg cfg;
	size_t slot_cap;
	pthread_mutex_t mu, rx_mu;            /* rx_mu: the decoder, against vox_arq_seal */
	pthread_cond_t room, work, ready;
	pthread_t rx_thread, tx_thread;
	bool rx_started, tx_started, stop;
	int err;                              /* what ended the link, 0 while it lives */

	struct slot win[VOX_ARQ_WINDOW];
	uint32_t base, send_next, next_seq;
	int writing;                          /* slot being written, -1 none */
	int64_t retx_at;                      /* go back at this time if base is still unacked */
	int rto, srtt, rttvar;                /* ms; srtt 0: no sample yet */
	unsigned backoff;                     /* timeouts in a row: rto << backoff, at most 3 */
	unsigned dupacks;
	uint64_t clean;                       /* bytes acked since the last loss */
	uint64_t between;                     /* mean bytes between losses (0: none seen) */
	bool recovering;                      /* went back; no fast retransmit until base moves */
	bool peer_full;
	uint32_t payload;

	/* the sync (arq.h): which instance of each end this is */
	uint32_t epoch;                       /* ours, random, never 0 */
	uint32_t peer_epoch;                  /* the peer's, 0 until its sync came */
	bool tx_synced;                       /* the peer has our sync: data may flow */
	bool sync_due;                        /* a sync to write */
	int64_t sync_at;                      /* write it again then, while not synced */

	uint32_t rx_next;                     /* the seq to deliver next */
	struct rxf *q[VOX_ARQ_QUEUE];
	unsigned q_head, q_count;
	struct rxf *cur;                      /* the frame last returned by vox_arq_recv */
	bool ack_due, was_full;
	int64_t heard_ms;                     /* the last byte read (vox_arq_heard_ms) */

	vox_frame_seal_fn *seal;
	void *seal_ctx;
	uint8_t ack_raw[VOX_FRAME_HDR + VOX_ARQ_ACK_LEN + VOX_FRAME_MAC];
	uint8_t ack_out[ACK_FRAME_MAX];
	uint8_t sync_raw[VOX_FRAME_HDR + VOX_ARQ_SYNC_LEN + VOX_FRAME_MAC];
	uint8_t sync_out[SYNC_FRAME_MAX];
	struct vox_arq_stats st;
};

void vox_arq_ack_pack(uint32_t next, uint16_t room, uint8_t out[VOX_ARQ_ACK_LEN])
{
	vox_put32(out, next);
	vox_put16(out + 4, room);
	vox_put16(out + 6, 0);
}

int vox_arq_ack_parse(const uint8_t *p, size_t len, uint32_t *next, uint16_t *room)
{
	if (len != VOX_ARQ_ACK_LEN)
		return -EBADMSG;
	*next = vox_get32(p);
	*room = vox_get16(p + 4);
	return 0;
}

void vox_arq_sync_pack(const struct vox_arq_sync *y, uint8_t out[VOX_ARQ_SYNC_LEN])
{
	vox_put32(out, y->epoch);
	vox_put32(out + 4, y->seq);
	vox_put32(out + 8, y->echo);
	vox_put16(out + 12, y->synced ? VOX_ARQ_SYNC_SYNCED : 0);
	vox_put16(out + 14, 0);
}

int vox_arq_sync_parse(const uint8_t *p, size_t len, struct vox_arq_sync *y)
{
	if (len != VOX_ARQ_SYNC_LEN)
		return -EBADMSG;
	y->epoch = vox_get32(p);
	y->seq = vox_get32(p + 4);
	y->echo = vox_get32(p + 8);
	y->synced = vox_get16(p + 12) & VOX_ARQ_SYNC_SYNCED;
	return y->epoch ? 0 : -EBADMSG;
}

static void arq_deadline(struct timespec *ts, int64_t deadline_ms)
{
	/* the condition variables run on CLOCK_MONOTONIC, as vox_now_ms */
	ts->tv_sec = (time_t)(deadline_ms / 1000);
	ts->tv_nsec = (long)(deadline_ms % 1000) * 1000000L;
}

static int arq_cond_init(pthread_cond_t *c)
{
	pthread_condattr_t at;
	int rc = pthread_condattr_init(&at);

	if (rc)
		return rc;
	rc = pthread_condattr_setclock(&at, CLOCK_MONOTONIC);
	if (!rc)
		rc = pthread_cond_init(c, &at);
	pthread_condattr_destroy(&at);
	return rc;
}

/* Wait on @c until @deadline_ms (< 0: for ever); false once it passed. */
static bool arq_wait(struct vox_arq *a, pthread_cond_t *c, int64_t deadline_ms)
{
	struct timespec ts;

	if (deadline_ms < 0)
		return pthread_cond_wait(c, &a->mu) == 0;
	if (vox_now_ms() >= deadline_ms)
		return false;
	arq_deadline(&ts, deadline_ms);
	return pthread_cond_timedwait(c, &a->mu, &ts) != ETIMEDOUT || vox_now_ms() < deadline_ms;
}

static void arq_fail(struct vox_arq *a, int err)
{
	if (!a->err)
		a->err = err;
	pthread_cond_broadcast(&a->room);
	pthread_cond_broadcast(&a->ready);
	pthread_cond_broadcast(&a->work);
}

/* The payload for @bytes between losses: a 32nd of them, a power of two in [MIN, max]. */
static void arq_fit(struct vox_arq *a, uint64_t bytes)
{
	uint32_t p = VOX_ARQ_PAYLOAD_MIN;

	while ((uint64_t)p * 2 * 32 <= bytes && p * 2 <= a->cfg.max_payload)
		p *= 2;
	a->payload = p;
}

/*
 * A loss (timeout or duplicate acks): go back to base.  @shrink (a loss
 * on the line, not a full peer): fit the payload to the mean bytes
 * between losses, so that about one frame in 32 is hit.
 */
static void arq_go_back(struct vox_arq *a, bool shrink)
{
	a->send_next = a->base;
	a->recovering = true;
	a->dupacks = 0;
	if (shrink) {
		a->between = a->between ? (3 * a->between + a->clean) / 4 : a->clean;
		a->clean = 0;
		arq_fit(a, a->between);
	}
	pthread_cond_signal(&a->work);
}

/* Jacobson's estimator over one round trip of @ms (RFC 6298's constants). */
static void arq_rtt(struct vox_arq *a, int ms)
{
	if (!a->srtt) {
		a->srtt = ms ? ms : 1;
		a->rttvar = ms / 2;
	} else {
		int d = a->srtt > ms ? a->srtt - ms : ms - a->srtt;
		a->rttvar = (3 * a->rttvar + d) / 4;
		a->srtt = (7 * a->srtt + ms) / 8;
		if (!a->srtt)
			a->srtt = 1;
	}
	a->rto = a->srtt + 4 * a->rttvar;
	if (a->rto < VOX_ARQ_RTO_MIN_MS)
		a->rto = VOX_ARQ_RTO_MIN_MS;
	if (a->rto > VOX_ARQ_RTO_MAX_MS)
		a->rto = VOX_ARQ_RTO_MAX_MS;
}

static int arq_rto(const struct vox_arq *a)
{
	int rto = a->rto << a->backoff;

	return rto < VOX_ARQ_RTO_MAX_MS ? rto : VOX_ARQ_RTO_MAX_MS;
}

static void arq_on_ack(struct vox_arq *a, uint32_t next, uint16_t room)
{
	uint32_t acked = next - a->base, out = a->next_seq - a->base;
	int64_t now = vox_now_ms();

	a->st.acks_in++;
	if (acked > out) {
		a->st.bad_acks++;   /* stale (below base), or acking what was never sent */
		return;
	}
	for (uint32_t s = a->base; s != next; s++) {
		struct slot *sl = &a->win[s % VOX_ARQ_WINDOW];
		/* Karn: only a frame written once times a round trip */
		if (sl->sends == 1 && sl->t_sent && now >= sl->t_sent)
			arq_rtt(a, (int)(now - sl->t_sent));
		a->clean += sl->n;
		sl->sends = 0;
		sl->t_sent = 0;
	}
	if (acked) {
		a->base = next;
		if ((int32_t)(a->send_next - a->base) < 0)
			a->send_next = a->base;
		a->recovering = false;
		a->dupacks = 0;
		a->backoff = 0;
		if (a->clean > a->between && (uint64_t)a->payload * 64 <= a->clean)
			arq_fit(a, a->clean);   /* a better line than the mean: longer frames */
		a->retx_at = now + arq_rto(a);
		pthread_cond_broadcast(&a->room);
	} else if (out && room && a->peer_full) {
		arq_go_back(a, false);   /* it had no room; now it has: resend, no loss */
	} else if (out && !a->recovering && ++a->dupacks >= 2) {
		a->st.fast_retransmits++;
		arq_go_back(a, true);
	}
	a->peer_full = room == 0;
}

/* A data frame in seq order for the reader, or counted and dropped; always acked. */
static void arq_on_data(struct vox_arq *a, const struct vox_frame *f)
{
	int32_t d = (int32_t)(f->hdr.seq - a->rx_next);

	if (!a->peer_epoch) {
		/* a peer that kept an old link to our previous instance: tell it we are new */
		a->st.unsynced++;
		a->sync_due = true;
		pthread_cond_signal(&a->work);
		return;
	}
	a->ack_due = true;
	pthread_cond_signal(&a->work);
	if (d < 0) {
		a->st.duplicates++;
		return;
	}
	if (d > 0) {
		a->st.gaps++;
		return;
	}
	if (a->q_count == VOX_ARQ_QUEUE) {
		a->st.full++;
		a->was_full = true;
		return;
	}
	struct rxf *r = vox_malloc(sizeof(*r) + f->hdr.len);
	if (!r)
		return;   /* unacknowledged beyond rx_next: it comes again */
	r->hdr = f->hdr;
	if (f->hdr.len)
		memcpy(r->payload, f->payload, f->hdr.len);
	a->q[(a->q_head + a->q_count++) % VOX_ARQ_QUEUE] = r;
	a->rx_next++;
	pthread_cond_signal(&a->ready);
}

/*
 * The peer's sync (arq.h): a new epoch is a new instance of the peer, whose
 * first seq it names, and which knows nothing of ours (we sync again); an
 * echo of our epoch says our sync arrived, and data may flow from base.
 */
static void arq_on_sync(struct vox_arq *a, const struct vox_frame *f)
{
	struct vox_arq_sync y;
	bool fresh;

	if (vox_arq_sync_parse(f->payload, f->hdr.len, &y)) {
		a->st.bad_syncs++;
		return;
	}
	a->st.syncs_in++;
	fresh = y.epoch != a->peer_epoch;
	if (fresh) {
		if (a->peer_epoch) {
			a->st.resyncs++;        /* the peer restarted */
			a->tx_synced = false;
		}
		a->peer_epoch = y.epoch;
		a->rx_next = y.seq;
	}
	if (y.echo == a->epoch && !a->tx_synced) {
		/* everything unacknowledged goes to this instance of the peer, from base */
		a->tx_synced = true;
		a->send_next = a->base;
		a->backoff = 0;
		a->dupacks = 0;
		a->recovering = false;
		a->peer_full = false;
		a->retx_at = vox_now_ms() + arq_rto(a);
	}
	if (fresh || y.echo != a->epoch || !y.synced)
		a->sync_due = true;   /* the peer lacks ours, or waits for an answer */
	pthread_cond_signal(&a->work);
}

static void arq_on_frame(struct vox_arq *a, const struct vox_frame *f)
{
	uint16_t type = (uint16_t)(f->hdr.tag << 8 | f->hdr.type);
	uint32_t next;
	uint16_t room;

	if (type == VOX_ARQ_MSG_SYNC) {
		arq_on_sync(a, f);
		return;
	}
	if (type != VOX_ARQ_MSG_ACK) {
		arq_on_data(a, f);
		return;
	}
	if (!a->tx_synced)
		return;   /* about an earlier instance of ours, or before the peer knew us */
	if (vox_arq_ack_parse(f->payload, f->hdr.len, &next, &room))
		a->st.bad_acks++;
	else
		arq_on_ack(a, next, room);
}

void vox_arq_input(struct vox_arq *a, const uint8_t *in, size_t len)
{
	pthread_mutex_lock(&a->rx_mu);
	while (len) {
		struct vox_frame f;
		size_t used = 0;
		int rc = vox_frame_decoder_feed(a->cfg.dec, in, len, &used, &f);
		in += used;
		len -= used;
		if (rc == 1) {
			pthread_mutex_lock(&a->mu);
			arq_on_frame(a, &f);
			pthread_mutex_unlock(&a->mu);
		}
		if (rc == 0)
			break;   /* counted by the decoder when negative */
	}
	pthread_mutex_unlock(&a->rx_mu);
}

static void *arq_rx_main(void *arg)
{
	struct vox_arq *a = arg;
	uint8_t buf[RX_CHUNK];

	for (;;) {
		pthread_mutex_lock(&a->mu);
		bool stop = a->stop;
		pthread_mutex_unlock(&a->mu);
		if (stop)
			break;
		long n = a->cfg.read(a->cfg.ctx, buf, sizeof(buf), READ_POLL_MS);
		if (n == -ETIMEDOUT)
			continue;
		if (n < 0) {
			pthread_mutex_lock(&a->mu);
			arq_fail(a, (int)n);
			pthread_mutex_unlock(&a->mu);
			break;
		}
		pthread_mutex_lock(&a->mu);
		a->st.bytes_in += (uint64_t)n;
		a->heard_ms = vox_now_ms();
		pthread_mutex_unlock(&a->mu);
		vox_arq_input(a, buf, (size_t)n);
	}
	return NULL;
}

/* The ack frame into ack_out (mu held): its encoded length, or 0. */
static size_t arq_encode_ack(struct vox_arq *a)
{
	struct vox_frame_hdr h = { .tag = VOX_ARQ_MSG_ACK >> 8, .type = (uint8_t)VOX_ARQ_MSG_ACK,
				   .ttl = 1, .src = a->cfg.node, .dst = VOX_NODE_BROADCAST,
				   .len = VOX_ARQ_ACK_LEN };
	unsigned room = VOX_ARQ_QUEUE - a->q_count;
	uint8_t p[VOX_ARQ_ACK_LEN];
	long n;

	vox_arq_ack_pack(a->rx_next, (uint16_t)room, p);
	if (a->seal)
		n = vox_frame_encode_sealed(&h, p, sizeof(p), true, a->ack_raw, a->ack_out,
					    sizeof(a->ack_out), a->seal, a->seal_ctx);
	else
		n = vox_frame_encode(&h, p, sizeof(p), true, a->ack_raw, a->ack_out,
				     sizeof(a->ack_out));
	return n > 0 ? (size_t)n : 0;
}

/* Our sync into sync_out (mu held): its encoded length, or 0. */
static size_t arq_encode_sync(struct vox_arq *a)
{
	struct vox_frame_hdr h = { .tag = VOX_ARQ_MSG_SYNC >> 8, .type = (uint8_t)VOX_ARQ_MSG_SYNC,
				   .ttl = 1, .src = a->cfg.node, .dst = VOX_NODE_BROADCAST,
				   .len = VOX_ARQ_SYNC_LEN };
	struct vox_arq_sync y = { .epoch = a->epoch, .seq = a->base, .echo = a->peer_epoch,
				  .synced = a->tx_synced };
	uint8_t p[VOX_ARQ_SYNC_LEN];
	long n;

	vox_arq_sync_pack(&y, p);
	if (a->seal)
		n = vox_frame_encode_sealed(&h, p, sizeof(p), true, a->sync_raw, a->sync_out,
					    sizeof(a->sync_out), a->seal, a->seal_ctx);
	else
		n = vox_frame_encode(&h, p, sizeof(p), true, a->sync_raw, a->sync_out,
				     sizeof(a->sync_out));
	return n > 0 ? (size_t)n : 0;
}

/* Write @n bytes at @p with mu released; false (the link failed) on error. */
static bool arq_write(struct vox_arq *a, const uint8_t *p, size_t n)
{
	pthread_mutex_unlock(&a->mu);
	int rc = a->cfg.write(a->cfg.ctx, p, n, a->cfg.write_timeout_ms);
	pthread_mutex_lock(&a->mu);
	if (rc) {
		arq_fail(a, rc);
		return false;
	}
	a->st.bytes_out += n;
	return true;
}

/* Write the slot of send_next (mu held). */
static bool arq_write_next(struct vox_arq *a)
{
	uint32_t seq = a->send_next;
	int idx = (int)(seq % VOX_ARQ_WINDOW);
	struct slot *sl = &a->win[idx];

	a->writing = idx;
	if (sl->sends)
		a->st.retransmits++;
	else
		a->st.data_out++;
	bool ok = arq_write(a, sl->buf, sl->n);
	a->writing = -1;
	pthread_cond_broadcast(&a->room);
	if (!ok)
		return false;
	int64_t now = vox_now_ms();
	/* an ack may have moved base past seq while mu was released */
	if ((int32_t)(seq - a->base) >= 0) {
		if (!sl->sends++)
			sl->t_sent = now;
		if (a->send_next == seq)
			a->send_next = seq + 1;
	}
	a->retx_at = now + arq_rto(a);
	return true;
}

static void *arq_tx_main(void *arg)
{
	struct vox_arq *a = arg;

	pthread_mutex_lock(&a->mu);
	while (!a->stop && !a->err) {
		if (a->sync_due) {
			size_t n = arq_encode_sync(a);
			a->sync_due = false;
			a->st.syncs_out++;
			a->sync_at = vox_now_ms() + arq_rto(a);
			if (!a->tx_synced && a->backoff < 3)
				a->backoff++;
			if (n && !arq_write(a, a->sync_out, n))
				break;
			continue;
		}
		if (a->ack_due || a->was_full) {
			size_t n = arq_encode_ack(a);
			a->ack_due = false;
			a->was_full = false;
			a->st.acks_out++;
			if (n && !arq_write(a, a->ack_out, n))
				break;
			continue;
		}
		if (!a->tx_synced) {
			/* no data until the peer has our sync; it goes again on the timeout */
			if (vox_now_ms() >= a->sync_at)
				a->sync_due = true;
			else
				arq_wait(a, &a->work, a->sync_at);
			continue;
		}
		if (a->send_next != a->next_seq) {
			if (!arq_write_next(a))
				break;
			continue;
		}
		if (a->base != a->next_seq && vox_now_ms() >= a->retx_at) {
			a->st.timeouts++;
			if (a->backoff < 3)
				a->backoff++;
			arq_go_back(a, !a->peer_full);
			continue;
		}
		arq_wait(a, &a->work, a->base != a->next_seq ? a->retx_at : -1);
	}
	pthread_mutex_unlock(&a->mu);
	return NULL;
}

static int arq_alloc(struct vox_arq *a)
{
	for (unsigned i = 0; i < VOX_ARQ_WINDOW; i++) {
		a->win[i].buf = vox_malloc(a->slot_cap);
		if (!a->win[i].buf)
			return -ENOMEM;
	}
	return 0;
}

static void arq_release(struct vox_arq *a)
{
	for (unsigned i = 0; i < VOX_ARQ_WINDOW; i++)
		vox_free(a->win[i].buf);
	for (unsigned i = 0; i < a->q_count; i++)
		vox_free(a->q[(a->q_head + i) % VOX_ARQ_QUEUE]);
	vox_free(a->cur);
	pthread_cond_destroy(&a->ready);
	pthread_cond_destroy(&a->work);
	pthread_cond_destroy(&a->room);
	pthread_mutex_destroy(&a->rx_mu);
	pthread_mutex_destroy(&a->mu);
	vox_free(a);
}

struct vox_arq *vox_arq_new(const struct vox_arq_cfg *cfg)
{
	struct vox_arq *a = vox_calloc(1, sizeof(*a));
	int rc;

	if (!a)
		return NULL;
	a->cfg = *cfg;
	a->slot_cap = vox_frame_sealed_size(cfg->max_payload, true);
	a->payload = cfg->max_payload < VOX_ARQ_PAYLOAD_START ? cfg->max_payload
							       : VOX_ARQ_PAYLOAD_START;
	a->rto = VOX_ARQ_RTO_MS;
	a->writing = -1;
	a->epoch = cfg->epoch;
	if (!a->epoch && getrandom(&a->epoch, sizeof(a->epoch), 0) != sizeof(a->epoch))
		a->epoch = (uint32_t)vox_now_ms() ^ (uint32_t)(uintptr_t)a;   /* distinct is enough */
	if (!a->epoch)
		a->epoch = 1;
	a->sync_due = true;
	a->heard_ms = vox_now_ms();
	if (pthread_mutex_init(&a->mu, NULL) || pthread_mutex_init(&a->rx_mu, NULL) ||
	    arq_cond_init(&a->room) || arq_cond_init(&a->work) || arq_cond_init(&a->ready)) {
		vox_free(a);
		errno = ENOMEM;
		return NULL;
	}
	rc = arq_alloc(a);
	if (!rc && cfg->start) {
		rc = -pthread_create(&a->rx_thread, NULL, arq_rx_main, a);
		a->rx_started = !rc;
		if (!rc)
			rc = -pthread_create(&a->tx_thread, NULL, arq_tx_main, a);
		a->tx_started = a->rx_started && !rc;
	}
	if (rc) {
		vox_arq_free(a, 0);
		errno = -rc;
		return NULL;
	}
	return a;
}

void vox_arq_free(struct vox_arq *a, int drain_ms)
{
	if (!a)
		return;
	int64_t deadline = vox_now_ms() + (drain_ms > 0 ? drain_ms : 0);

	pthread_mutex_lock(&a->mu);
	while (a->tx_started && !a->err && a->base != a->next_seq && arq_wait(a, &a->room, deadline))
		;
	a->stop = true;
	pthread_cond_broadcast(&a->work);
	pthread_mutex_unlock(&a->mu);
	if (a->tx_started)
		pthread_join(a->tx_thread, NULL);
	if (a->rx_started)
		pthread_join(a->rx_thread, NULL);
	arq_release(a);
}

int vox_arq_send(struct vox_arq *a, uint32_t seq, const uint8_t *bytes, size_t n,
		 int64_t deadline_ms)
{
	int rc = 0;

	if (n > a->slot_cap)
		return -EMSGSIZE;
	pthread_mutex_lock(&a->mu);
	if (seq != a->next_seq) {
		rc = -EINVAL;
		goto out;
	}
	while (!a->err && (a->next_seq - a->base >= VOX_ARQ_WINDOW ||
			   a->writing == (int)(seq % VOX_ARQ_WINDOW)))
		if (!arq_wait(a, &a->room, deadline_ms)) {
			rc = -ETIMEDOUT;
			goto out;
		}
	if (a->err) {
		rc = a->err;
		goto out;
	}
	struct slot *sl = &a->win[seq % VOX_ARQ_WINDOW];
	memcpy(sl->buf, bytes, n);
	sl->n = n;
	sl->sends = 0;
	sl->t_sent = 0;
	if (a->base == a->next_seq)
		a->retx_at = vox_now_ms() + arq_rto(a);
	a->next_seq++;
	pthread_cond_signal(&a->work);
out:
	pthread_mutex_unlock(&a->mu);
	return rc;
}

int vox_arq_recv(struct vox_arq *a, struct vox_frame *f, int64_t deadline_ms)
{
	int rc = 1;

	pthread_mutex_lock(&a->mu);
	vox_free(a->cur);
	a->cur = NULL;
	while (!a->q_count && !a->err)
		if (!arq_wait(a, &a->ready, deadline_ms))
			break;
	if (a->q_count) {
		if (a->q_count == VOX_ARQ_QUEUE || a->was_full) {
			a->was_full = true;   /* say there is room again */
			pthread_cond_signal(&a->work);
		}
		a->cur = a->q[a->q_head];
		a->q_head = (a->q_head + 1) % VOX_ARQ_QUEUE;
		a->q_count--;
		f->hdr = a->cur->hdr;
		f->payload = a->cur->payload;
	} else {
		rc = a->err ? a->err : -ETIMEDOUT;
	}
	pthread_mutex_unlock(&a->mu);
	return rc;
}

int64_t vox_arq_heard_ms(struct vox_arq *a)
{
	pthread_mutex_lock(&a->mu);
	int64_t t = a->heard_ms;
	pthread_mutex_unlock(&a->mu);
	return t;
}

uint32_t vox_arq_payload(struct vox_arq *a, uint32_t peer_max)
{
	pthread_mutex_lock(&a->mu);
	uint32_t p = a->payload < peer_max ? a->payload : peer_max;
	pthread_mutex_unlock(&a->mu);
	return p;
}

void vox_arq_seal(struct vox_arq *a, vox_frame_open_fn *open, vox_frame_seal_fn *seal, void *ctx)
{
	pthread_mutex_lock(&a->rx_mu);
	vox_frame_decoder_seal(a->cfg.dec, open, ctx);
	pthread_mutex_lock(&a->mu);
	a->seal = seal;
	a->seal_ctx = ctx;
	pthread_mutex_unlock(&a->mu);
	pthread_mutex_unlock(&a->rx_mu);
}

void vox_arq_stats(struct vox_arq *a, struct vox_arq_stats *st, struct vox_frame_stats *dec)
{
	pthread_mutex_lock(&a->rx_mu);
	if (dec)
		*dec = *vox_frame_decoder_stats(a->cfg.dec);
	pthread_mutex_lock(&a->mu);
	*st = a->st;
	st->payload = a->payload;
	st->rto_ms = (uint32_t)arq_rto(a);
	pthread_mutex_unlock(&a->mu);
	pthread_mutex_unlock(&a->rx_mu);
}
