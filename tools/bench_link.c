/*
 * bench_link - link layer speed (printed, never asserted).
 *
 *   frame codec  encode + decode of 64 KiB payloads, plain and COBS-stuffed,
 *                GB/s of payload, one core
 *   tcp          64 KiB data.image messages (a 256x256 final image) and
 *                256x256 view merge.image messages (mask + values, 128 KiB)
 *                over TCP loopback, MB/s of payload, sender and receiver threads
 *   zlib         the middle slice (z = 16) of the sparse 256x256x32 phantoms
 *                pollen and ic (CLSM-like): compression ratio and us per
 *                slice at levels 1 and 6, and the modelled transfer time of
 *                that data.slice over a 3 Mbaud UART (8N1: 10 bits a byte;
 *                COBS, frame and chunk overhead counted exactly), with and
 *                without compression
 *   MAC          the sealed frame's trailer (link/auth.h): HMAC-SHA512-256 of
 *                64 KiB frames, ms per MB to seal and to open, against
 *                zlib's CRC-32; the same data.image messages over TCP
 *                loopback on sealed links; and the model's Pi 4 figure
 *                (docs/bench.md: cores 2.5x slower; the Pi 4's A72 has no
 *                crypto extensions, and libsodium's SHA-512 is its portable
 *                C code here too, so the factor applies as it does to the
 *                renderer)
 * Every figure is the median of REPS runs.
 */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <zlib.h>

#include "benchkit.h"
#include "common/alloc.h"
#include "common/dataset.h"
#include "link/auth.h"
#include "link/chunk.h"
#include "link/compress.h"
#include "link/fdio.h"
#include "link/frame.h"
#include "link/tcp.h"

#define REPS 7

static double now_s(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + (double)ts.tv_nsec / 1e9;
}

static double codec_gbs(bool stuffed)
{
	static uint8_t payload[VOX_FRAME_PAYLOAD_MAX];
	size_t cap = vox_frame_encoded_size(VOX_FRAME_PAYLOAD_MAX, stuffed);
	uint8_t *out = malloc(cap), *scratch = malloc(VOX_FRAME_MAX);
	struct vox_frame_decoder *d = vox_frame_decoder_new(0, stuffed);
	double t[REPS];
	const int frames = stuffed ? 300 : 1000;

	for (size_t i = 0; i < sizeof(payload); i++)
		payload[i] = (uint8_t)(i * 37 % 251);   /* a few zeros, as in image data */
	for (int r = 0; r < REPS; r++) {
		double t0 = now_s();
		for (int f = 0; f < frames; f++) {
			struct vox_frame_hdr h = { .tag = 4, .type = 2, .seq = (uint32_t)f,
						   .len = sizeof(payload) };
			struct vox_frame fr;
			size_t used;
			long n = vox_frame_encode(&h, payload, sizeof(payload), stuffed, scratch, out, cap);
			if (n < 0 || vox_frame_decoder_feed(d, out, (size_t)n, &used, &fr) != 1) {
				fprintf(stderr, "bench_link: codec failed\n");
				exit(1);
			}
		}
		t[r] = (double)frames * sizeof(payload) / (now_s() - t0) / 1e9;
	}
	vox_frame_decoder_free(d);
	free(out);
	free(scratch);
	return bench_median(t, REPS);
}

struct rx {
	struct vox_link *l;
	int count;
	size_t bytes;
};

static void *rx_main(void *arg)
{
	struct rx *r = arg;
	struct vox_link_msg m;

	for (int i = 0; i < r->count; i++) {
		if (vox_link_recv(r->l, &m, 10000))
			break;
		r->bytes += m.len;
	}
	return NULL;
}

static double tcp_mbs_sealed(const struct vox_msg *msg, int count, bool sealed);

static double tcp_mbs(const struct vox_msg *msg, int count)
{
	return tcp_mbs_sealed(msg, count, false);
}

static double tcp_mbs_sealed(const struct vox_msg *msg, int count, bool sealed)
{
	uint16_t port;
	struct vox_link_opts o = { .timeout_ms = 10000 };
	int lfd = vox_tcp_listen("127.0.0.1", 0, &port, NULL);
	struct vox_link *cli = vox_tcp_connect("127.0.0.1", port, &o, NULL, 1000, NULL);
	struct vox_link *srv = vox_tcp_accept(lfd, &o, 1000, NULL);
	double t[REPS];

	close(lfd);
	if (!cli || !srv) {
		fprintf(stderr, "bench_link: no loopback connection\n");
		exit(1);
	}
	if (sealed) {
		uint8_t k1[32], k2[32];

		memset(k1, 1, sizeof(k1));
		memset(k2, 2, sizeof(k2));
		vox_link_seal(cli, k1, k2);
		vox_link_seal(srv, k2, k1);
	}
	for (int r = 0; r < REPS; r++) {
		struct rx rx = { srv, count, 0 };
		pthread_t th;
		double t0 = now_s();
		pthread_create(&th, NULL, rx_main, &rx);
		for (int i = 0; i < count; i++)
			if (vox_link_send_msg(cli, 0, msg, -1))
				break;
		pthread_join(th, NULL);
		t[r] = (double)rx.bytes / (now_s() - t0) / 1e6;
	}
	vox_link_free(cli);
	vox_link_free(srv);
	return bench_median(t, REPS);
}

/* Bytes on a serial line for an object of @len bytes (frames stuffed, chunked at 64 KiB). */
static size_t uart_bytes(const uint8_t *obj, size_t len)
{
	static uint8_t scratch[VOX_FRAME_MAX], out[VOX_FRAME_MAX + VOX_FRAME_MAX / 254 + 8];
	static uint8_t piece[VOX_FRAME_PAYLOAD_MAX];
	size_t total = 0;

	if (len <= VOX_FRAME_PAYLOAD_MAX) {
		struct vox_frame_hdr h = { .tag = 4, .type = 1, .len = (uint32_t)len };
		return (size_t)vox_frame_encode(&h, obj, len, true, scratch, out, sizeof(out));
	}
	struct vox_chunk c = { .total = vox_chunk_count(len, VOX_CHUNK_PIECE_MAX), .len = (uint32_t)len };
	for (size_t off = 0; c.index < c.total; c.index++, off += VOX_CHUNK_PIECE_MAX) {
		size_t k = len - off < VOX_CHUNK_PIECE_MAX ? len - off : VOX_CHUNK_PIECE_MAX;
		vox_chunk_pack(&c, piece);
		memcpy(piece + VOX_CHUNK_HDR, obj + off, k);
		struct vox_frame_hdr h = { .tag = 4, .type = 1, .flags = VOX_FLAG_CHUNK,
					   .len = (uint32_t)(VOX_CHUNK_HDR + k) };
		total += (size_t)vox_frame_encode(&h, piece, h.len, true, scratch, out, sizeof(out));
	}
	return total;
}

static void bench_slice(const char *name)
{
	struct vox_volume *v;
	struct vox_err err = { 0 };
	static uint8_t payload[16 + 256 * 256];
	char spec[64];

	snprintf(spec, sizeof(spec), "phantom:%s", name);
	if (vox_dataset_load(spec, &v, &err)) {
		fprintf(stderr, "bench_link: %s\n", err.msg);
		exit(1);
	}
	struct vox_msg m = { .type = VOX_MSG_DATA_SLICE };
	m.u.slice = (struct vox_msg_slice){ 0, 16, v->dx, v->dy, v->dst + (size_t)16 * v->dx * v->dy };
	long len = vox_msg_encode(&m, payload, sizeof(payload));
	size_t nz = 0;
	for (size_t i = 16; i < (size_t)len; i++)
		nz += payload[i] != 0;
	double plain_ms = uart_bytes(payload, (size_t)len) * 10.0 / 3e6 * 1e3;
	printf("slice %-6s %ux%u, %.1f %% non-zero; 3 Mbaud UART uncompressed: %zu bytes, %.1f ms\n",
	       name, v->dx, v->dy, 100.0 * (double)nz / (double)(len - 16),
	       uart_bytes(payload, (size_t)len), plain_ms);
	for (int level = 1; level <= 6; level += 5) {
		double t[REPS], ti[REPS];
		long zl = 0;
		for (int r = 0; r < REPS; r++) {
			uint8_t *z, *back;
			double t0 = now_s();
			zl = vox_compress(payload, (size_t)len, level, &z);
			double t1 = now_s();
			long bl = vox_decompress(z, (size_t)zl, sizeof(payload), &back);
			double t2 = now_s();
			if (zl < 0 || bl != len) {
				fprintf(stderr, "bench_link: zlib failed\n");
				exit(1);
			}
			t[r] = (t1 - t0) * 1e6;
			ti[r] = (t2 - t1) * 1e6;
			vox_free(back);
			if (r + 1 < REPS)
				vox_free(z);
			else {
				size_t wire = uart_bytes(z, (size_t)zl);
				double ms = wire * 10.0 / 3e6 * 1e3;
				double tz = bench_median(t, (size_t)(r + 1)), tu = bench_median(ti, (size_t)(r + 1));
				printf("  zlib level %d: %ld -> %ld bytes, ratio %.1f, deflate %.0f us, "
				       "inflate %.0f us; UART %zu bytes, %.1f ms (+%.1f ms codec): %.1fx faster\n",
				       level, len, zl, (double)len / (double)zl, tz, tu, wire, ms,
				       (tz + tu) / 1e3, plain_ms / (ms + (tz + tu) / 1e3));
				vox_free(z);
			}
		}
	}
	vox_volume_free(v);
}

/* ms per MB of 64 KiB frames: HMAC-SHA512-256 seal (*@seal), verify (*@open), CRC-32 (returned). */
static double mac_ms_per_mb(double *seal, double *open)
{
	static uint8_t frame[VOX_FRAME_HDR + VOX_FRAME_PAYLOAD_MAX];
	uint8_t key[32], mac[32];
	double ts[REPS], to[REPS], tc[REPS];
	const int frames = 200;
	const double mb = (double)frames * VOX_FRAME_PAYLOAD_MAX / 1e6;
	volatile uLong sink = 0;

	memset(key, 3, sizeof(key));
	for (size_t i = 0; i < sizeof(frame); i++)
		frame[i] = (uint8_t)(i * 37 % 251);
	for (int r = 0; r < REPS; r++) {
		double t0 = now_s();
		for (int f = 0; f < frames; f++)
			vox_auth_mac(key, frame, sizeof(frame), mac);
		double t1 = now_s();
		for (int f = 0; f < frames; f++)
			if (!vox_auth_mac_ok(key, frame, sizeof(frame), mac)) {
				fprintf(stderr, "bench_link: MAC check failed\n");
				exit(1);
			}
		double t2 = now_s();
		for (int f = 0; f < frames; f++)
			sink += crc32(0, frame, (uInt)sizeof(frame));
		double t3 = now_s();
		ts[r] = (t1 - t0) * 1e3 / mb;
		to[r] = (t2 - t1) * 1e3 / mb;
		tc[r] = (t3 - t2) * 1e3 / mb;
	}
	(void)sink;
	*seal = bench_median(ts, REPS);
	*open = bench_median(to, REPS);
	return bench_median(tc, REPS);
}

int main(void)
{
	static uint8_t image[256 * 256], mask[256 * 256];
	double seal, open, crc;

	printf("frame codec, 64 KiB payloads: plain %.2f GB/s, COBS-stuffed %.2f GB/s\n",
	       codec_gbs(false), codec_gbs(true));

	for (size_t i = 0; i < sizeof(image); i++) {
		image[i] = (uint8_t)(i * 13);
		mask[i] = i % 5 != 0;
	}
	struct vox_msg lines = { .type = VOX_MSG_DATA_IMAGE };
	lines.u.lines = (struct vox_msg_lines){ 1, 256, 256, 0, 256, image };
	struct vox_msg merge = { .type = VOX_MSG_MERGE_IMAGE };
	merge.u.image = (struct vox_msg_image){ .request = 1, .w = 256, .h = 256, .mode = VOX_MODE_VIEW,
						.z0 = 0, .z1 = 16, .row0 = 0, .nrows = 256,
						.nplanes = 2 };
	merge.u.image.planes[0] = (struct vox_msg_plane){ VOX_PLANE_MASK, 1, mask };
	merge.u.image.planes[1] = (struct vox_msg_plane){ VOX_PLANE_VALUE, 1, image };
	printf("tcp loopback: data.image 64 KiB %.0f MB/s; merge.image 256x256 view (128 KiB) %.0f MB/s\n",
	       tcp_mbs(&lines, 2000), tcp_mbs(&merge, 1000));

	crc = mac_ms_per_mb(&seal, &open);
	printf("frame MAC (HMAC-SHA512-256), 64 KiB frames: seal %.2f ms/MB, open %.2f ms/MB "
	       "(CRC-32 %.2f ms/MB); model Pi 4 (x2.5): seal %.1f + open %.1f ms/MB, %.0f MB/s "
	       "a core, against GbE's 110 MB/s\n", seal, open, crc, 2.5 * seal, 2.5 * open,
	       1e3 / (2.5 * (seal > open ? seal : open)));
	printf("tcp loopback, sealed links: data.image 64 KiB %.0f MB/s (plain %.0f MB/s)\n",
	       tcp_mbs_sealed(&lines, 2000, true), tcp_mbs(&lines, 2000));

	bench_slice("pollen");
	bench_slice("ic");
	return 0;
}
