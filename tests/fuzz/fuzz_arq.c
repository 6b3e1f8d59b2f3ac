/*
 * fuzz_arq - the serial ARQ's receiving side (link/arq.h) fed arbitrary
 * line bytes: stuffed frames, acks of any length and number, duplicates,
 * gaps, syncs.  The first input byte queues that many frames (mod the
 * window) in the sending window first, so acks have something to release
 * (the ARQ's epoch is FUZZ_EPOCH, so a sync can echo it: the seeds begin
 * with one).  Nothing is delivered before a sync; the frames the ARQ
 * delivers must carry consecutive seqs, in order, each once, unless a
 * second epoch came (a restarted peer names its own first seq); no thread
 * runs (vox_arq_cfg.start false), nothing may crash, leak or hang.
 */
#include <errno.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "link/arq.h"
#include "link/frame.h"

#define FUZZ_EPOCH 0x0f0f0f0fu

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static long no_read(void *ctx, void *buf, size_t len, int timeout_ms)
{
	(void)ctx;
	(void)buf;
	(void)len;
	(void)timeout_ms;
	return -ETIMEDOUT;
}

static int no_write(void *ctx, const void *buf, size_t len, int timeout_ms)
{
	(void)ctx;
	(void)buf;
	(void)len;
	(void)timeout_ms;
	return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	struct vox_frame_decoder *dec = vox_frame_decoder_new(4096, true);
	struct vox_arq_cfg cfg = { .read = no_read, .write = no_write, .dec = dec, .node = 1,
				   .max_payload = 4096, .write_timeout_ms = 10, .start = false,
				   .epoch = FUZZ_EPOCH };
	struct vox_arq *a;
	struct vox_frame f;
	uint8_t frame[64] = { 0 };
	uint32_t want = 0;
	unsigned got = 0;

	if (!dec)
		return 0;
	a = vox_arq_new(&cfg);
	if (!a) {
		vox_frame_decoder_free(dec);
		return 0;
	}
	unsigned queue = size ? data[0] % (VOX_ARQ_WINDOW + 1) : 0;
	for (unsigned s = 0; s < queue; s++)
		if (vox_arq_send(a, s, frame, sizeof(frame), 0))
			abort();
	if (size)
		vox_arq_input(a, data + 1, size - 1);
	struct vox_arq_stats st;
	vox_arq_stats(a, &st, NULL);
	while (vox_arq_recv(a, &f, 0) == 1) {
		if (got++ && f.hdr.seq != want && !st.resyncs)
			abort();   /* out of order, or twice */
		want = f.hdr.seq + 1;
	}
	if (got && !st.syncs_in)
		abort();   /* data before any sync */
	if (st.payload < VOX_ARQ_PAYLOAD_MIN || st.payload > 4096)
		abort();
	vox_arq_free(a, 0);
	vox_frame_decoder_free(dec);
	return 0;
}
