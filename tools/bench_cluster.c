/*
 * bench_cluster - how the cluster scales: the 128^3 head and the
 * 512x512x128 CT phantom, N = 1, 2, 4, 8, 16 node instances in this
 * process, pipeline and tree, joined by in-board pairs or by TCP over
 * loopback, every image mode; then the seed's table of the histogram and
 * the filters (head, pipeline of pairs); then one summary line per scene
 * and image mode for scripts.
 *
 * This machine has 2 cores, so wall time says little about 16 nodes: the
 * bench reads each node thread's CPU clock and reports per frame the
 * slowest node's compute (subprocessor), the largest merge (merger and
 * child readers: receive, CRC, composite, send) and link (distributor)
 * CPU time of any node, and the bytes each node sent up.  First it
 * measures what zlib and a run-length code make of one frame's bands on
 * real renders (UART hops compress with zlib level 1, which wins).  From
 * those, a stated model of a Pi 4 cluster (docs/bench.md gives every
 * assumption; UART bytes scaled by the measured zlib ratio):
 * 4 nodes per board, consecutive ids on one board, hops between boards
 * GbE or UART, hops inside a board memory copies;
 *   frame = S * (compute + merge + link)
 *           + max over hops (bytes of the hop / its rate)
 *           + sum over the deepest path (one band of the hop / its rate)
 * (the bands stream, so the busiest hop sets the pace and each level adds
 * one band's latency, not one image's).
 *
 * Usage: bench_cluster [-s head|ct512] [-m mode,...] [-n N,...]
 *                      [-t pipeline|tree] [-l pair|tcp] [-f frames] [-q] [-W]
 * (-q: no seed table).  Without options: everything.  -W: only the
 * whole-cluster figure, the last N of -n (default 16) on the pipeline,
 * the tree and the mesh (the cluster's `mesh`), median wall times.
 *
 * Topology "mesh" is the direct-send composite of node/compose.c, measured
 * on its own: N member threads, each rendering its slab and then running
 * the exchange and the gather at member 0 over a full mesh of in-board
 * pairs or of TCP loopback links authenticated as board links are
 * (node/mesh.c; -W measures the node loops driving it); compute is
 * the slowest member's render CPU, merge the largest exchange + gather
 * CPU of any member; the model sends each member's off-board bytes
 * through its board's one GbE port.
 */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "benchkit.h"
#include "common/cluster.h"
#include "common/dataset.h"
#include "common/slab.h"
#include "common/alloc.h"
#include "link/compress.h"
#include "link/crc.h"
#include "link/message.h"
#include "link/auth.h"
#include "node/compose.h"
#include "node/mesh.h"
#include "node/render.h"
#include "node/histogram.h"
#include "root/controller.h"
#include "root/launch.h"

#define PI_SLOWDOWN 2.5          /* a Cortex-A72 core at 1.5 GHz vs this machine's core, assumed */
#define PI_CORES 4               /* nodes per board */
#define GBE_BYTES_S 110e6        /* Gigabit Ethernet payload rate */
#define UART_BYTES_S 300e3       /* 3 Mbaud, 8N1 */
#define MEM_BYTES_S 2e9          /* an in-board hop: a copy through a socket pair on a Pi 4 */
#define MAX_N 16
#define MAX_MODES 8

struct opts {
	const char *scenes[2];
	int nscene;
	enum vox_mode modes[MAX_MODES];
	int nmode;
	int counts[5];
	int ncount;
	const char *topos[3];
	int ntopo;
	const char *links[2];
	int nlink;
	int frames;
	bool table;
	bool whole;              /* -W: only the whole-cluster figure */
};

/* What one (scene, link, topology, N, mode) measured, per frame. */
struct row {
	double wall, comp, merge, link, overhead;
	double bytes0, bytes_max;      /* sent up by node 0 (to the root), most of any node */
	double gbe, uart;              /* the Pi model */
};

/* The slowest compute and the largest merge and link CPU of any node, per frame. */
static void row_cpu(const struct vox_node_stats *st0, const struct vox_node_stats *st, int nodes,
		    int frames, struct row *r)
{
	r->comp = r->merge = r->link = r->bytes_max = 0;
	for (int i = 0; i < nodes; i++) {
		double c = (st[i].cpu_ns_compute - st0[i].cpu_ns_compute) / 1e6 / frames;
		double m = (st[i].cpu_ns_merge - st0[i].cpu_ns_merge) / 1e6 / frames;
		double l = (st[i].cpu_ns_link - st0[i].cpu_ns_link) / 1e6 / frames;
		double b = (double)(st[i].band_bytes_sent - st0[i].band_bytes_sent) / frames;

		r->comp = c > r->comp ? c : r->comp;
		r->merge = m > r->merge ? m : r->merge;
		r->link = l > r->link ? l : r->link;
		r->bytes_max = b > r->bytes_max ? b : r->bytes_max;
		if (i == 0)
			r->bytes0 = b;
	}
	r->overhead = r->comp > 0 ? 100 * (r->merge + r->link) / r->comp : 0;
}

/*
 * The Pi model's transfer time (ms) at @rate between boards: node i's hop
 * up carries its bytes; a hop between boards (or to the root) runs at
 * @rate, one inside a board at MEM_BYTES_S.
 */
static double model_transfer(const struct vox_topo *t, const struct vox_node_stats *st0,
			     const struct vox_node_stats *st, int frames, uint32_t bands,
			     double rate)
{
	double busiest = 0, deepest = 0;

	for (int i = 0; i < t->count; i++) {
		double path = 0;

		for (int k = i; k >= 0; k = t->node[k].parent) {
			int p = t->node[k].parent;
			double r = p < 0 || p / PI_CORES != k / PI_CORES ? rate : MEM_BYTES_S;
			double b = (double)(st[k].band_bytes_sent - st0[k].band_bytes_sent) / frames;

			if (k == i)
				busiest = b / r > busiest ? b / r : busiest;
			path += b / bands / r;
		}
		deepest = path > deepest ? path : deepest;
	}
	return 1e3 * (busiest + deepest);
}

/* Bands of a @w x @h image of @mode, as the mergers cut it. */
static uint32_t band_count(uint32_t w, uint32_t h, enum vox_mode mode)
{
	size_t rows = VOX_NODE_BAND_BYTES / ((size_t)w * vox_image_pixel_bytes(mode));

	rows = rows ? rows : 1;
	rows = rows > h ? h : rows;
	return (uint32_t)((h + rows - 1) / rows);
}

/* zlib level 1's size over the raw size, and its ms a frame here, per scene and mode */
static double zratio[2][MAX_MODES], zms[2][MAX_MODES];

struct cluster {
	struct vox_launch *l;
	struct vox_ctl *ctl;
	struct vox_err err;
};

static int cluster_start(struct cluster *c, const struct vox_volume *vol, int nodes,
			 const char *link, const char *topo)
{
	struct vox_link *root;
	char spec[48];
	struct vox_cluster *cl;
	/* "cluster-mesh": the whole cluster's renders on the mesh, over the pipeline's wiring */
	const char *t = strcmp(topo, "cluster-mesh") == 0 ? "pipeline,mesh" : topo;

	/* tcp: one node per board, so every hop is a TCP connection over loopback */
	if (strcmp(link, "tcp") == 0)
		snprintf(spec, sizeof(spec), "%dx1,tcp,%s", nodes, t);
	else
		snprintf(spec, sizeof(spec), "1x%d,pair,%s", nodes, t);
	memset(c, 0, sizeof(*c));
	cl = vox_cluster_shorthand(spec, &c->err);
	c->l = cl ? vox_launch_start(cl, 20000, &root, &c->err) : NULL;
	c->ctl = c->l ? vox_ctl_new(root, 20000, &c->err) : NULL;
	vox_cluster_free(cl);
	if (!c->ctl || vox_ctl_setup(c->ctl, vol->dx, vol->dy, vol->dz, vox_launch_topo(c->l),
				     &c->err) ||
	    vox_ctl_load(c->ctl, vol, NULL, &c->err)) {
		fprintf(stderr, "bench: %s: %s\n", spec, c->err.msg);
		return 1;
	}
	return 0;
}

static void cluster_stop(struct cluster *c)
{
	vox_ctl_quit(c->ctl, &c->err);
	vox_ctl_free(c->ctl);
	vox_launch_join(c->l, NULL);
}

/* @frames renders of @mode at turning angles; fills @r. */
static int bench_mode(struct cluster *c, const struct vox_volume *vol, int nodes,
		      enum vox_mode mode, int frames, double zr, double zt, struct row *r)
{
	struct vox_node_stats st0[MAX_N], st[MAX_N];
	struct vox_render_params p = { .threshold = 40, .skip_empty = true, .mode = mode };
	uint32_t e = vox_image_id(vol->dx, vol->dy, vol->dz);
	struct vox_image *img = vox_image_new(e, e, mode);
	const struct vox_topo *t = vox_launch_topo(c->l);
	double wall, cpu;

	if (!img)
		return 1;
	p.voi = vox_voi_all(vol->dx, vol->dy, vol->dz);
	vox_launch_stats(c->l, st0);
	wall = bench_now_ms();
	for (int f = 0; f < frames; f++) {
		vox_view_init(&p.view, vol->dx, vol->dy, vol->dz, 30, 10.0 * f, 0, 0, NULL);
		if (vox_ctl_render(c->ctl, &p, img, &c->err)) {
			fprintf(stderr, "bench: %s\n", c->err.msg);
			vox_image_free(img);
			return 1;
		}
	}
	r->wall = (bench_now_ms() - wall) / frames;
	vox_launch_stats(c->l, st);
	row_cpu(st0, st, nodes, frames, r);
	cpu = (r->comp + r->merge + r->link) * PI_SLOWDOWN;
	r->gbe = cpu + model_transfer(t, st0, st, frames, band_count(e, e, mode), GBE_BYTES_S);
	/* UART hops compress (zlib level 1, measured on this render): fewer bytes, more CPU */
	r->uart = cpu + zt * PI_SLOWDOWN +
		  model_transfer(t, st0, st, frames, band_count(e, e, mode), UART_BYTES_S / zr);
	vox_image_free(img);
	return 0;
}

static void print_row(const char *scene, const char *link, const char *topo, enum vox_mode mode,
		      int nodes, const struct row *r)
{
	printf("%-5s %-4s %-8s %-9s %3d %8.2f %8.3f %7.3f %6.3f %7.1f%% %8.0f %8.0f %8.2f %9.0f\n",
	       scene, link, topo, vox_mode_name(mode), nodes, r->wall, r->comp, r->merge, r->link,
	       r->overhead, r->bytes0 / 1e3, r->bytes_max / 1e3, r->gbe, r->uart);
}

/* results[scene][link][topo][count][mode] */
static struct row results[2][2][3][5][MAX_MODES];

struct mesh_member {
	struct vox_compose *c;
	const struct vox_render_params *p;
	const struct vox_volume *vol;
	uint32_t z0, z1;
	struct vox_image *own, *out;
	int frames, rc;
	double comp, merge;      /* thread CPU ms, all frames */
	uint64_t bytes;          /* all frames */
};

static double thread_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
	return ts.tv_sec * 1e3 + ts.tv_nsec / 1e6;
}

static void *mesh_member_main(void *arg)
{
	struct mesh_member *m = arg;

	for (int f = 0; f < m->frames && !m->rc; f++) {
		double t0 = thread_ms(), t1;

		m->rc = vox_render_slab(m->p, m->vol, 0, m->z0, m->z1, m->own, NULL);
		t1 = thread_ms();
		m->comp += t1 - t0;
		if (!m->rc)
			m->rc = vox_compose_run(m->c, (uint32_t)f + 1, &m->p->view, m->own, m->out, NULL);
		if (!m->rc)
			m->rc = vox_compose_gather(m->c, (uint32_t)f + 1, &m->p->view, m->out, NULL);
		/* the exchange's sends run on a thread of their own: count its CPU too */
		m->merge += thread_ms() - t1 + vox_compose_sender_cpu_ns(m->c) / 1e6;
		m->bytes += vox_compose_bytes_sent(m->c);
	}
	return NULL;
}

/* The Pi model of a mesh frame: off-board bytes through each board's GbE port. */
static double mesh_model(int nodes, const struct row *r)
{
	double off = nodes > PI_CORES ? (double)(nodes - PI_CORES) / (nodes - 1) : 0;
	int per_board = nodes < PI_CORES ? nodes : PI_CORES;

	return (r->comp + r->merge) * PI_SLOWDOWN + per_board * r->bytes_max * off / GBE_BYTES_S * 1e3 +
	       r->bytes_max * (1 - off) / MEM_BYTES_S * 1e3;
}

static int mesh_run(struct mesh_member *m, int nodes, struct vox_link **link)
{
	pthread_t t[MAX_N];
	int rc = 0;

	for (int i = 0; i < nodes; i++) {
		m[i].c = vox_compose_new((unsigned)nodes, (unsigned)i, &link[i * nodes], NULL, 20000);
		if (!m[i].c || !m[i].own || !m[i].out)
			return 1;
	}
	for (int i = 0; i < nodes; i++)
		if (pthread_create(&t[i], NULL, mesh_member_main, &m[i]))
			return 1;
	for (int i = 0; i < nodes; i++) {
		pthread_join(t[i], NULL);
		rc |= m[i].rc;
	}
	return rc ? 1 : 0;
}

/* The direct-send frame on a full mesh of pairs or of authenticated TCP loopback links. */
static int bench_mesh(const struct vox_volume *vol, int nodes, bool tcp, enum vox_mode mode,
		      int frames, struct row *r)
{
	struct vox_render_params p = { .threshold = 40, .skip_empty = true, .mode = mode };
	struct vox_link *link[MAX_N * MAX_N];
	struct mesh_member m[MAX_N];
	struct vox_auth_key key;
	struct vox_err err = { 0 };
	double wall;
	int rc;

	memset(m, 0, sizeof(m));
	memset(r, 0, sizeof(*r));
	p.voi = vox_voi_all(vol->dx, vol->dy, vol->dz);
	vox_view_init(&p.view, vol->dx, vol->dy, vol->dz, 30, 10, 0, 0, NULL);
	if (vox_auth_key_random(&key) ||
	    vox_mesh_links_local((unsigned)nodes, NULL, tcp, &key, 20000, link, &err)) {
		fprintf(stderr, "bench: %s\n", err.msg);
		return 1;
	}
	for (int i = 0; i < nodes; i++) {
		m[i] = (struct mesh_member){ .p = &p, .vol = vol, .frames = frames,
					     .own = vox_image_new(p.view.w, p.view.h, mode),
					     .out = vox_image_new(p.view.w, p.view.h, mode) };
		vox_slab_bounds(vol->dz, (uint32_t)nodes, (uint32_t)i, &m[i].z0, &m[i].z1);
	}
	wall = bench_now_ms();
	rc = mesh_run(m, nodes, link);
	r->wall = (bench_now_ms() - wall) / frames;
	for (int i = 0; i < nodes; i++) {
		r->comp = m[i].comp / frames > r->comp ? m[i].comp / frames : r->comp;
		r->merge = m[i].merge / frames > r->merge ? m[i].merge / frames : r->merge;
		r->bytes_max = m[i].bytes / (double)frames > r->bytes_max ? m[i].bytes / (double)frames
									 : r->bytes_max;
		vox_compose_free(m[i].c);
		vox_image_free(m[i].own);
		vox_image_free(m[i].out);
	}
	vox_mesh_links_free((unsigned)nodes, link);
	r->bytes0 = m[0].bytes / (double)frames;
	r->overhead = r->comp > 0 ? 100 * r->merge / r->comp : 0;
	r->gbe = mesh_model(nodes, r);
	r->uart = 0;
	return rc;
}

static int bench_scene(const struct opts *o, int s)
{
	struct vox_volume *vol = NULL;
	struct vox_err err = { 0 };
	char name[32];

	snprintf(name, sizeof(name), "phantom:%s", o->scenes[s]);
	if (vox_dataset_load(name, &vol, &err)) {
		fprintf(stderr, "bench: %s\n", err.msg);
		return 1;
	}
	for (int li = 0; li < o->nlink; li++)
		for (int ti = 0; ti < o->ntopo; ti++)
			for (int ki = 0; ki < o->ncount; ki++) {
				struct cluster c;

				if (strcmp(o->topos[ti], "mesh") == 0) {
					bool tcp = strcmp(o->links[li], "tcp") == 0;

					for (int mi = 0; mi < o->nmode; mi++) {
						struct row *r = &results[s][li][ti][ki][mi];

						if (bench_mesh(vol, o->counts[ki], tcp, o->modes[mi],
							       o->frames, r))
							return 1;
						print_row(o->scenes[s], o->links[li], o->topos[ti],
							  o->modes[mi], o->counts[ki], r);
						fflush(stdout);
					}
					continue;
				}
				if (cluster_start(&c, vol, o->counts[ki], o->links[li], o->topos[ti]))
					return 1;
				for (int mi = 0; mi < o->nmode; mi++) {
					struct row *r = &results[s][li][ti][ki][mi];

					if (bench_mode(&c, vol, o->counts[ki], o->modes[mi], o->frames,
						       zratio[s][mi], zms[s][mi], r))
						return 1;
					print_row(o->scenes[s], o->links[li], o->topos[ti], o->modes[mi],
						  o->counts[ki], r);
					fflush(stdout);
				}
				cluster_stop(&c);
			}
	vox_volume_free(vol);
	return 0;
}

#define OP_HISTOGRAM (-1)

/* The seed's table: the histogram and the filters, head, pipeline of pairs. */
static int bench_table_row(const struct vox_volume *vol, int nodes, int op, int frames)
{
	struct vox_node_stats st0[MAX_N], st[MAX_N];
	struct vox_filter_params flt = { .op = (enum vox_filter_op)op };
	struct vox_voi all = vox_voi_all(vol->dx, vol->dy, vol->dz);
	struct cluster c;
	struct row r;
	uint64_t bins[256];
	double wall;

	if (cluster_start(&c, vol, nodes, "pair", "pipeline"))
		return 1;
	if (flt.op == VOX_FILTER_CONV) {
		flt.kernel.divisor = 27;
		for (int i = 0; i < 27; i++)
			flt.kernel.w[i] = 1;
	}
	vox_launch_stats(c.l, st0);
	wall = bench_now_ms();
	for (int f = 0; f < frames; f++) {
		int rc = op == OP_HISTOGRAM ? vox_ctl_histogram(c.ctl, &all, 40, bins, &c.err)
					    : vox_ctl_filter(c.ctl, &flt, &all, &c.err);
		if (rc) {
			fprintf(stderr, "bench: %s\n", c.err.msg);
			return 1;
		}
	}
	r.wall = (bench_now_ms() - wall) / frames;
	vox_launch_stats(c.l, st);
	cluster_stop(&c);
	row_cpu(st0, st, nodes, frames, &r);
	printf("%-10s %3d %9.2f %9.2f %9.2f %9.2f %7.1f%%\n",
	       op == OP_HISTOGRAM ? "histogram" : vox_filter_name(flt.op), nodes, r.wall, r.comp,
	       r.merge, r.link, r.overhead);
	return 0;
}

static int bench_table(const struct opts *o)
{
	static const int ops[] = { OP_HISTOGRAM, VOX_FILTER_MEAN, VOX_FILTER_MEDIAN,
				   VOX_FILTER_SOBEL, VOX_FILTER_CONV };
	struct vox_volume *vol = NULL;
	struct vox_err err = { 0 };

	if (vox_dataset_load("phantom:head", &vol, &err)) {
		fprintf(stderr, "bench: %s\n", err.msg);
		return 1;
	}
	printf("\nseed table: 128^3 head, pipeline of in-board pairs, %d requests per row\n",
	       o->frames);
	printf("%-10s %3s %9s %9s %9s %9s %8s\n", "op", "N", "wall ms", "compute", "merge", "link",
	       "m+l/c");
	for (size_t k = 0; k < sizeof(ops) / sizeof(ops[0]); k++)
		for (int ki = 0; ki < o->ncount; ki++)
			if (bench_table_row(vol, o->counts[ki], ops[k], o->frames))
				return 1;
	vox_volume_free(vol);
	return 0;
}

/*
 * A simple run-length code (PackBits-like): a control byte c < 128 is
 * followed by c + 1 literal bytes, c >= 128 by one byte repeated c - 125
 * times (3..130).  Returns the encoded size; @out has room for
 * len + len / 128 + 1 bytes.
 */
static size_t rle_encode(const uint8_t *in, size_t len, uint8_t *out)
{
	size_t i = 0, o = 0;

	while (i < len) {
		size_t run = 1;

		while (i + run < len && run < 130 && in[i + run] == in[i])
			run++;
		if (run >= 3) {
			out[o++] = (uint8_t)(run + 125);
			out[o++] = in[i];
			i += run;
			continue;
		}
		size_t lit = 0;
		while (i + lit < len && lit < 128 &&
		       !(i + lit + 2 < len && in[i + lit] == in[i + lit + 1] &&
			 in[i + lit] == in[i + lit + 2]))
			lit++;
		out[o++] = (uint8_t)(lit - 1);
		memcpy(out + o, in + i, lit);
		o += lit;
		i += lit;
	}
	return o;
}

/*
 * What crosses node 0's hop to the root for one frame (the whole image's
 * merge.spans bands), raw, run-length coded and zlib at levels 1, 6 and 9:
 * kB and the encoder's ms on this machine, per scene and mode.
 */
static int bench_compression(const struct opts *o)
{

	printf("\ncompression of one frame's merge.spans bands (node 0 to the root, whole image):\n"
	       "%-5s %-9s %8s %13s %13s %13s %13s %9s %9s\n", "scene", "mode", "raw kB",
	       "rle kB/ms", "zlib1 kB/ms", "zlib6 kB/ms", "zlib9 kB/ms", "UART raw", "UART best");
	for (int s = 0; s < o->nscene; s++) {
		struct vox_volume *vol = NULL;
		struct vox_err err = { 0 };
		char name[32];

		snprintf(name, sizeof(name), "phantom:%s", o->scenes[s]);
		if (vox_dataset_load(name, &vol, &err))
			return 1;
		for (int m = 0; m < o->nmode; m++) {
			struct vox_render_params p = { .threshold = 40, .skip_empty = true,
						       .mode = o->modes[m] };
			uint32_t e = vox_image_id(vol->dx, vol->dy, vol->dz), rows;
			struct vox_image *img = vox_image_new(e, e, p.mode);
			double raw = 0, size[4] = { 0 }, ms[4] = { 0 };
			uint8_t *lists, *buf, *rle;

			p.voi = vox_voi_all(vol->dx, vol->dy, vol->dz);
			vox_view_init(&p.view, vol->dx, vol->dy, vol->dz, 30, 20, 0, 0, NULL);
			rows = (uint32_t)(VOX_NODE_BAND_BYTES / ((size_t)e * vox_image_pixel_bytes(p.mode)));
			rows = rows ? (rows > e ? e : rows) : 1;
			lists = vox_malloc(vox_msg_spans_room(e, rows));
			buf = vox_malloc(4 * VOX_NODE_BAND_BYTES);
			rle = vox_malloc(5 * VOX_NODE_BAND_BYTES);
			if (!img || !lists || !buf || !rle ||
			    vox_render_slab(&p, vol, 0, 0, vol->dz, img, &err))
				return 1;
			for (uint32_t row0 = 0; row0 < e; row0 += rows) {
				struct vox_msg msg;
				uint8_t *z;
				long n;

				vox_msg_spans_from(&msg, 1, img, &p.view, row0,
						   row0 + rows <= e ? rows : e - row0, lists);
				n = vox_msg_encode(&msg, buf, 4 * VOX_NODE_BAND_BYTES);
				if (n < 0)
					return 1;
				raw += (double)n;
				/* the shortest of 3 runs: the machine is shared */
				double t, best_ms = 1e9;
				for (int rep = 0; rep < 3; rep++) {
					t = bench_now_ms();
					size_t rn = rle_encode(buf, (size_t)n, rle);
					t = bench_now_ms() - t;
					best_ms = t < best_ms ? t : best_ms;
					if (rep == 0)
						size[0] += (double)rn;
				}
				ms[0] += best_ms;
				for (int l = 1; l < 4; l++) {
					static const int levels[4] = { 0, 1, 6, 9 };

					best_ms = 1e9;
					for (int rep = 0; rep < 3; rep++) {
						long zn;

						t = bench_now_ms();
						zn = vox_compress(buf, (size_t)n, levels[l], &z);
						t = bench_now_ms() - t;
						if (zn < 0)
							return 1;
						best_ms = t < best_ms ? t : best_ms;
						if (rep == 0)
							size[l] += (double)zn;
						vox_free(z);
					}
					ms[l] += best_ms;
				}
			}
			zratio[s][m] = raw > 0 ? size[1] / raw : 1;
			zms[s][m] = ms[1];
			double best = size[0];
			for (int l = 1; l < 4; l++)
				best = size[l] < best ? size[l] : best;
			printf("%-5s %-9s %8.1f %7.1f/%5.2f %7.1f/%5.2f %7.1f/%5.2f %7.1f/%5.2f %6.0f ms "
			       "%6.0f ms\n", o->scenes[s], vox_mode_name(p.mode), raw / 1e3, size[0] / 1e3,
			       ms[0], size[1] / 1e3, ms[1], size[2] / 1e3, ms[2], size[3] / 1e3, ms[3],
			       1e3 * raw / UART_BYTES_S, 1e3 * best / UART_BYTES_S);
			vox_free(lists);
			vox_free(buf);
			vox_free(rle);
			vox_image_free(img);
		}
		vox_volume_free(vol);
	}
	return 0;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return x < y ? -1 : x > y;
}

/*
 * The whole-cluster figure (-W): N nodes of the launcher, the controller
 * and the node loops, rendering on the pipeline, the tree and the mesh
 * ("cluster-mesh": the same cluster with `mesh`), per scene and mode; the
 * median, lowest and highest wall time of @frames renders at turning
 * angles, and per frame the largest merge CPU and bytes sent of any node
 * (on the mesh: its pieces and part, node 1 also the image up).
 */
static int bench_whole(const struct opts *o)
{
	static const char *const topos[] = { "pipeline", "tree", "cluster-mesh" };
	int nodes = o->counts[o->ncount - 1];

	printf("\nwhole cluster, %d nodes, %d frames: median [lowest, highest] wall ms per frame\n"
	       "%-5s %-4s %-12s %-9s %8s %8s %8s %8s %9s\n", nodes, o->frames, "scene", "link",
	       "topo", "mode", "median", "lowest", "highest", "merge", "kB max");
	for (int s = 0; s < o->nscene; s++) {
		struct vox_volume *vol = NULL;
		struct vox_err err = { 0 };
		char name[32];

		snprintf(name, sizeof(name), "phantom:%s", o->scenes[s]);
		if (vox_dataset_load(name, &vol, &err)) {
			fprintf(stderr, "bench: %s\n", err.msg);
			return 1;
		}
		for (int li = 0; li < o->nlink; li++)
			for (int ti = 0; ti < 3; ti++) {
				struct cluster c;

				if (cluster_start(&c, vol, nodes, o->links[li], topos[ti]))
					return 1;
				for (int mi = 0; mi < o->nmode; mi++) {
					struct vox_node_stats st0[MAX_N], st[MAX_N];
					struct vox_render_params p = { .threshold = 40, .skip_empty = true,
								       .mode = o->modes[mi] };
					uint32_t e = vox_image_id(vol->dx, vol->dy, vol->dz);
					struct vox_image *img = vox_image_new(e, e, p.mode);
					double wall[64], merge = 0, bytes = 0;
					int frames = o->frames < 64 ? o->frames : 64;

					p.voi = vox_voi_all(vol->dx, vol->dy, vol->dz);
					vox_launch_stats(c.l, st0);
					for (int f = 0; f < frames; f++) {
						double t0 = bench_now_ms();

						vox_view_init(&p.view, vol->dx, vol->dy, vol->dz, 30, 10.0 * f,
							      0, 0, NULL);
						if (!img || vox_ctl_render(c.ctl, &p, img, &c.err)) {
							fprintf(stderr, "bench: %s\n", c.err.msg);
							return 1;
						}
						wall[f] = bench_now_ms() - t0;
					}
					vox_launch_stats(c.l, st);
					for (int i = 0; i < nodes; i++) {
						double m = (st[i].cpu_ns_merge - st0[i].cpu_ns_merge) / 1e6;
						double b = (double)(st[i].band_bytes_sent - st0[i].band_bytes_sent +
								    st[i].mesh_bytes_sent - st0[i].mesh_bytes_sent);

						merge = m / frames > merge ? m / frames : merge;
						bytes = b / frames > bytes ? b / frames : bytes;
					}
					qsort(wall, (size_t)frames, sizeof(wall[0]), cmp_double);
					printf("%-5s %-4s %-12s %-9s %8.2f %8.2f %8.2f %8.3f %9.0f\n",
					       o->scenes[s], o->links[li], topos[ti],
					       vox_mode_name(p.mode), wall[frames / 2], wall[0],
					       wall[frames - 1], merge, bytes / 1e3);
					fflush(stdout);
					vox_image_free(img);
				}
				cluster_stop(&c);
			}
		vox_volume_free(vol);
	}
	return 0;
}

/* Index of N in the counts, or -1. */
static int count_index(const struct opts *o, int n)
{
	for (int k = 0; k < o->ncount; k++)
		if (o->counts[k] == n)
			return k;
	return -1;
}

/*
 * One line per scene and mode: overhead at 16 nodes (in-board pairs,
 * pipeline; TCP loopback beside it), the Pi model at 1, 4 and 16 nodes,
 * pipeline and tree.
 */
static void summary(const struct opts *o)
{
	int k1 = count_index(o, 1), k4 = count_index(o, 4), k16 = count_index(o, 16);
	int tcp = o->nlink > 1 ? 1 : -1;

	int mesh = o->ntopo > 2 && strcmp(o->topos[2], "mesh") == 0 ? 2 : -1;

	if (k1 < 0 || k16 < 0 || k4 < 0 || strcmp(o->links[0], "pair") != 0 ||
	    strcmp(o->topos[0], "pipeline") != 0) {
		printf("\n(no summary: it needs N = 1, 4 and 16, in-board pairs and the pipeline first)\n");
		return;
	}
	printf("\n");
	for (int s = 0; s < o->nscene; s++)
		for (int m = 0; m < o->nmode; m++) {
			const struct row *p1 = &results[s][0][0][k1][m], *p4 = &results[s][0][0][k4][m];
			const struct row *p16 = &results[s][0][0][k16][m];
			const struct row *t16 = o->ntopo > 1 ? &results[s][0][1][k16][m] : p16;
			double gbe16 = p16->gbe < t16->gbe ? p16->gbe : t16->gbe;
			double uart16 = p16->uart < t16->uart ? p16->uart : t16->uart;

			printf("scaling %s %s: overhead16=%.0f%% tcp16=", o->scenes[s],
			       vox_mode_name(o->modes[m]), p16->overhead);
			if (tcp > 0)
				printf("%.0f%%", results[s][tcp][0][k16][m].overhead);
			else
				printf("-");
			printf(" piGbE1=%.2f ms piGbE4=%.2f ms piGbE16=%.2f ms piUART1=%.0f ms "
			       "piUART16=%.0f ms fpsGbE16=%.0f\n",
			       p1->gbe, p4->gbe, gbe16, p1->uart, uart16, 1e3 / gbe16);
			if (mesh > 0)
				printf("scaling %s %s mesh: overhead16=%.0f%% piGbE1=%.2f ms piGbE4=%.2f ms "
				       "piGbE16=%.2f ms\n", o->scenes[s], vox_mode_name(o->modes[m]),
				       results[s][0][mesh][k16][m].overhead, results[s][0][mesh][k1][m].gbe,
				       results[s][0][mesh][k4][m].gbe, results[s][0][mesh][k16][m].gbe);
		}
}

static int parse_list(char *arg, const char **out, int max)
{
	int n = 0;

	for (char *t = strtok(arg, ","); t && n < max; t = strtok(NULL, ","))
		out[n++] = t;
	return n;
}

static int parse_opts(int argc, char **argv, struct opts *o)
{
	static const enum vox_mode modes[] = { VOX_MODE_VIEW, VOX_MODE_MIP, VOX_MODE_INTEGRATE,
					       VOX_MODE_SHADE, VOX_MODE_LAYER };
	const char *list[8];

	*o = (struct opts){ .scenes = { "head", "ct512" }, .nscene = 2, .counts = { 1, 2, 4, 8, 16 },
			    .ncount = 5, .topos = { "pipeline", "tree", "mesh" }, .ntopo = 3,
			    .links = { "pair", "tcp" }, .nlink = 2, .frames = 8, .table = true };
	o->nmode = (int)(sizeof(modes) / sizeof(modes[0]));
	memcpy(o->modes, modes, sizeof(modes));
	for (int i = 1; i < argc; i++) {
		char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;

		if (strcmp(a, "-q") == 0) {
			o->table = false;
			continue;
		}
		if (strcmp(a, "-W") == 0) {
			o->whole = true;
			continue;
		}
		if (!v || a[0] != '-' || strlen(a) != 2)
			return -1;
		i++;
		switch (a[1]) {
		case 's': o->nscene = parse_list(v, o->scenes, 2); break;
		case 't': o->ntopo = parse_list(v, o->topos, 3); break;
		case 'l': o->nlink = parse_list(v, o->links, 2); break;
		case 'f': o->frames = atoi(v) > 0 ? atoi(v) : 1; break;
		case 'n':
			o->ncount = parse_list(v, list, 5);
			for (int k = 0; k < o->ncount; k++)
				o->counts[k] = atoi(list[k]) >= 1 && atoi(list[k]) <= MAX_N ? atoi(list[k]) : 1;
			break;
		case 'm':
			o->nmode = parse_list(v, list, MAX_MODES);
			for (int k = 0; k < o->nmode; k++) {
				int m = vox_mode_parse(list[k]);

				if (m < 0)
					return -1;
				o->modes[k] = (enum vox_mode)m;
			}
			break;
		default: return -1;
		}
	}
	return 0;
}

int main(int argc, char **argv)
{
	struct opts o;

	if (parse_opts(argc, argv, &o)) {
		fprintf(stderr, "usage: bench_cluster [-s head,ct512] [-m view,mip,...] [-n 1,2,4,8,16]\n"
				"                     [-t pipeline,tree,mesh] [-l pair,tcp] [-f frames] [-q] [-W]\n");
		return 2;
	}
	if (o.whole)
		return bench_whole(&o) ? 1 : 0;
	printf("cluster bench: threshold 40, %d frames per row at turning angles; CRC-32: %s\n"
	       "CPU ms per frame: slowest node's compute, largest merge and link of any node;\n"
	       "kB per frame sent up by node 0 and by the busiest node;\n"
	       "model: Pi 4, %d nodes a board, cores %.1fx slower, GbE %.0f MB/s, UART %.0f kB/s,\n"
	       "in-board hops %.0f GB/s (docs/bench.md)\n",
	       o.frames, vox_crc32_impl(), PI_CORES, PI_SLOWDOWN, GBE_BYTES_S / 1e6,
	       UART_BYTES_S / 1e3, MEM_BYTES_S / 1e9);
	if (bench_compression(&o))
		return 1;
	printf("\n%-5s %-4s %-8s %-9s %3s %8s %8s %7s %6s %8s %8s %8s %8s %9s\n", "scene",
	       "link", "topo", "mode", "N", "wall ms", "compute", "merge", "link", "m+l/c",
	       "kB up0", "kB max", "Pi GbE", "Pi UART");
	for (int s = 0; s < o.nscene; s++)
		if (bench_scene(&o, s))
			return 1;
	if (o.table && bench_table(&o))
		return 1;
	summary(&o);
	return 0;
}
