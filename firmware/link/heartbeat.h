/*
 * heartbeat.h - liveness of a link: an idle frame whenever this end has
 * sent nothing for a third of the silence bound, and the bound past which
 * a silent peer is lost (docs/protocol.md, "link.idle (v2)").
 *
 * Both ends announce VOX_FEATURE_IDLE in hello; when both did, the link
 * (link.c) starts a heartbeat for itself as hello ends and from then on a
 * receive that has heard no byte from the peer for the bound returns
 * -EHOSTDOWN.  The idle frame (tag 1, type 2, an empty payload) is
 * consumed by the link and never returned to a caller; it is sealed like
 * every frame of an authenticated link.  A peer that did not announce the
 * feature (an older build, a script) gets no idle frames and its silence
 * is never taken as a loss.
 *
 * The heartbeat is one thread per link that sleeps between looks; it
 * sends only when the writer lock is free (a sender holding it is putting
 * frames on the wire anyway) and stops before the link is freed.
 */
#ifndef VOX_HEARTBEAT_H
#define VOX_HEARTBEAT_H

#include <stdint.h>

struct vox_link;
struct vox_beat;

#define VOX_FEATURE_IDLE       0x2u    /* hello feature bit: we send link.idle, expect it */
#define VOX_LINK_IDLE_TAG      1u      /* link.idle: tag link ... */
#define VOX_LINK_IDLE_TYPE     2u      /* ... type 2, 0x0102, empty payload */
#define VOX_SILENCE_DEFAULT_MS 3000

/*
 * The default silence bound: VOX_SILENCE_DEFAULT_MS times VOX_TIME_SCALE
 * from the environment (the test runner's slowdown factor under
 * qemu-user; 1..100, else 1).
 */
int vox_silence_default_ms(void);

/*
 * Start the heartbeat of @l: an idle frame whenever @l has sent nothing
 * for @silence_ms / 3.  Returns NULL with errno (ENOMEM, EAGAIN).  The
 * link must outlive it: vox_link_free stops it first.
 */
struct vox_beat *vox_beat_start(struct vox_link *l, int silence_ms);

/* Stop and join the heartbeat's thread; NULL is a no-op. */
void vox_beat_stop(struct vox_beat *b);

#endif
