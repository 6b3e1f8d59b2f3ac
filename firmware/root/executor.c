/*
 * executor.c - the front ends' operations over two backends (executor.h):
 * this process, or a cluster session.  Each backend is one ops table; the
 * generic calls below only dispatch, so a chain written against them runs
 * unchanged on either.
 */
#include "executor.h"

#include <string.h>

#include "common/alloc.h"
#include "node/filter.h"
#include "node/histogram.h"
#include "session.h"

struct exec_ops {
	const char *name;
	int (*render)(void *priv, const struct vox_render_params *p,
		      const struct vox_render_method *how, struct vox_image *out, struct vox_err *err);
	int (*filter)(void *priv, const struct vox_filter_params *p, const struct vox_voi *voi,
		      struct vox_err *err);
	int (*grey)(void *priv, const struct vox_voi *voi, const uint8_t table[256],
		    struct vox_err *err);
	int (*histogram)(void *priv, const struct vox_voi *voi, uint8_t threshold,
			 uint64_t bins[256], struct vox_err *err);
	int (*result_as_orig)(void *priv, struct vox_err *err);
	int (*reload_orig)(void *priv, struct vox_err *err);
	int (*send_slice)(void *priv, uint32_t z, uint8_t *out, struct vox_err *err);
	int (*close)(void *priv, struct vox_err *err);   /* frees @priv, even on failure */
	int (*region)(void *priv, const struct vox_region_params *p, uint8_t *label,
		      struct vox_measure_sums *s, uint32_t *rounds, struct vox_err *err);
};

struct vox_exec {
	const struct exec_ops *ops;
	void *priv;
	uint32_t dx, dy, dz;
	enum vox_method method;  /* how renders are made (vox_exec_set_method) */
	uint32_t rate;           /* ray casters' samples per voxel of depth, 0 = default */
};

/* ---- this process ------------------------------------------------------ */

struct local {
	struct vox_volume *vol;
	uint32_t nslabs;
};

static int local_render(void *priv, const struct vox_render_params *p,
			const struct vox_render_method *how, struct vox_image *out,
			struct vox_err *err)
{
	struct local *l = priv;

	return vox_local_render_rate(p, how->method, how->rate, how->rot, l->vol, l->nslabs, out,
				     err);
}

static int local_filter(void *priv, const struct vox_filter_params *p, const struct vox_voi *voi,
			struct vox_err *err)
{
	return vox_filter_volume(p, ((struct local *)priv)->vol, voi, err);
}

static int local_grey(void *priv, const struct vox_voi *voi, const uint8_t table[256],
		      struct vox_err *err)
{
	return vox_histogram_transform(((struct local *)priv)->vol, voi, table, err);
}

static int local_histogram(void *priv, const struct vox_voi *voi, uint8_t threshold,
			   uint64_t bins[256], struct vox_err *err)
{
	const struct vox_volume *v = ((struct local *)priv)->vol;
	struct vox_histogram h = { { 0 } };
	int ret = vox_histogram_count(&h, v->dst, v->dx, v->dy, v->dz, 0, v->dz, voi, threshold,
				      err);

	if (ret == 0)
		memcpy(bins, h.bin, sizeof(h.bin));
	return ret;
}

static int local_result_as_orig(void *priv, struct vox_err *err)
{
	(void)err;
	vox_volume_result_as_orig(((struct local *)priv)->vol);
	return 0;
}

static int local_reload_orig(void *priv, struct vox_err *err)
{
	(void)err;
	vox_volume_reload_orig(((struct local *)priv)->vol);
	return 0;
}

static int local_send_slice(void *priv, uint32_t z, uint8_t *out, struct vox_err *err)
{
	const struct vox_volume *v = ((struct local *)priv)->vol;
	const uint8_t *slice = vox_volume_dst_at(v, 0, 0, z);

	(void)err;
	if (out != slice)
		memcpy(out, slice, (size_t)v->dx * v->dy);
	return 0;
}

static int local_close(void *priv, struct vox_err *err)
{
	(void)err;
	vox_free(priv);
	return 0;
}

/* Region growing in one process: the whole volume is one slab, one round. */
static int local_region(void *priv, const struct vox_region_params *p, uint8_t *label,
			struct vox_measure_sums *s, uint32_t *rounds, struct vox_err *err)
{
	const struct vox_volume *v = ((struct local *)priv)->vol;
	const size_t n = (size_t)v->dx * v->dy * v->dz;
	uint8_t *own = label ? label : vox_malloc(n);
	uint64_t count;
	int ret;

	if (!own)
		return vox_err_set(err, -ENOMEM, "out of memory for the region's labels");
	ret = vox_region_grow(v, p, own, &count, err);
	if (ret == 0) {
		vox_measure_sums_init(s);
		vox_measure_slab(own, v->dx, v->dy, v->dz, 0, v->dz, 0, s);
		*rounds = 1;
	}
	if (own != label)
		vox_free(own);
	return ret;
}

static const struct exec_ops local_ops = {
	"local", local_render, local_filter, local_grey, local_histogram,
	local_result_as_orig, local_reload_orig, local_send_slice, local_close,
	local_region,
};

/* ---- a cluster session -------------------------------------------------- */

static struct vox_ctl *ctl_of(void *priv)
{
	return vox_session_ctl(priv);
}

static int cluster_render(void *priv, const struct vox_render_params *p,
			  const struct vox_render_method *how, struct vox_image *out,
			  struct vox_err *err)
{
	return vox_session_render(priv, p, how, out, err);   /* recovers from a lost node */
}

static int cluster_filter(void *priv, const struct vox_filter_params *p,
			  const struct vox_voi *voi, struct vox_err *err)
{
	int rc = vox_session_ready(priv, err);   /* a cluster left after a loss */

	return rc ? rc : vox_ctl_filter(ctl_of(priv), p, voi, err);
}

static int cluster_grey(void *priv, const struct vox_voi *voi, const uint8_t table[256],
			struct vox_err *err)
{
	int rc = vox_session_ready(priv, err);   /* a cluster left after a loss */

	return rc ? rc : vox_ctl_grey(ctl_of(priv), voi, table, err);
}

static int cluster_histogram(void *priv, const struct vox_voi *voi, uint8_t threshold,
			     uint64_t bins[256], struct vox_err *err)
{
	int rc = vox_session_ready(priv, err);   /* a cluster left after a loss */

	return rc ? rc : vox_ctl_histogram(ctl_of(priv), voi, threshold, bins, err);
}

static int cluster_result_as_orig(void *priv, struct vox_err *err)
{
	int rc = vox_session_ready(priv, err);   /* a cluster left after a loss */

	return rc ? rc : vox_ctl_result_as_orig(ctl_of(priv), err);
}

static int cluster_reload_orig(void *priv, struct vox_err *err)
{
	int rc = vox_session_ready(priv, err);   /* a cluster left after a loss */

	return rc ? rc : vox_ctl_reload_orig(ctl_of(priv), err);
}

static int cluster_send_slice(void *priv, uint32_t z, uint8_t *out, struct vox_err *err)
{
	int rc = vox_session_ready(priv, err);   /* a cluster left after a loss */

	return rc ? rc : vox_ctl_send_slice(ctl_of(priv), z, out, err);
}

static int cluster_close(void *priv, struct vox_err *err)
{
	return vox_session_stop(priv, err);
}

static int cluster_region(void *priv, const struct vox_region_params *p, uint8_t *label,
			  struct vox_measure_sums *s, uint32_t *rounds, struct vox_err *err)
{
	int rc = vox_session_ready(priv, err);   /* a cluster left after a loss */

	return rc ? rc : vox_ctl_region(ctl_of(priv), p, label, s, rounds, err);
}

static const struct exec_ops cluster_ops = {
	"cluster", cluster_render, cluster_filter, cluster_grey, cluster_histogram,
	cluster_result_as_orig, cluster_reload_orig, cluster_send_slice, cluster_close,
	cluster_region,
};

/* ---- the generic calls ----------------------------------------------- */

static struct vox_exec *exec_new(const struct exec_ops *ops, void *priv,
				 const struct vox_volume *vol, struct vox_err *err)
{
	struct vox_exec *x = vox_calloc(1, sizeof(*x));

	if (!x) {
		ops->close(priv, NULL);
		vox_err_set(err, -ENOMEM, "out of memory");
		return NULL;
	}
	*x = (struct vox_exec){ ops, priv, vol->dx, vol->dy, vol->dz, VOX_METHOD_FORWARD, 0 };
	return x;
}

static int exec_method_check(enum vox_method method, uint32_t rate, struct vox_err *err)
{
	if ((unsigned)method >= VOX_METHOD_COUNT)
		return vox_err_set(err, -EINVAL, "render method %d unknown", method);
	if (rate > VOX_METHOD_RATE_MAX)
		return vox_err_set(err, -EINVAL, "rate %u: must be 1..%u (0: the default)", rate,
				   VOX_METHOD_RATE_MAX);
	return 0;
}

struct vox_exec *vox_exec_local(struct vox_volume *vol, enum vox_method method, uint32_t nslabs,
				struct vox_err *err)
{
	return vox_exec_local_rate(vol, method, 0, nslabs, err);
}

struct vox_exec *vox_exec_local_rate(struct vox_volume *vol, enum vox_method method,
				     uint32_t rate, uint32_t nslabs, struct vox_err *err)
{
	struct vox_exec *x;
	struct local *l;

	if (exec_method_check(method, rate, err))
		return NULL;
	if (nslabs == 0 || nslabs > vol->dz) {
		vox_err_set(err, -EINVAL, "slabs %u: must be 1..%u (the volume's depth)", nslabs,
			    vol->dz);
		return NULL;
	}
	l = vox_calloc(1, sizeof(*l));
	if (!l) {
		vox_err_set(err, -ENOMEM, "out of memory");
		return NULL;
	}
	*l = (struct local){ vol, nslabs };
	x = exec_new(&local_ops, l, vol, err);
	if (x) {
		x->method = method;
		x->rate = rate;
	}
	return x;
}

struct vox_exec *vox_exec_cluster(const char *spec, const struct vox_volume *vol,
				  int node_timeout_ms, const struct vox_progress *progress,
				  struct vox_err *err)
{
	struct vox_session *s = vox_session_start(spec, vol, node_timeout_ms, progress, err);

	return s ? exec_new(&cluster_ops, s, vol, err) : NULL;
}

int vox_exec_set_method(struct vox_exec *x, enum vox_method method, uint32_t rate,
			struct vox_err *err)
{
	int ret = exec_method_check(method, rate, err);

	if (ret)
		return ret;
	x->method = method;
	x->rate = rate;
	return 0;
}

int vox_exec_render(struct vox_exec *x, const struct vox_render_params *p, const double rot[3],
		    struct vox_image *out, struct vox_err *err)
{
	struct vox_render_method how = { x->method, x->rate, { rot[0], rot[1], rot[2] } };

	return x->ops->render(x->priv, p, &how, out, err);
}

int vox_exec_filter(struct vox_exec *x, const struct vox_filter_params *p,
		    const struct vox_voi *voi, struct vox_err *err)
{
	return x->ops->filter(x->priv, p, voi, err);
}

int vox_exec_grey(struct vox_exec *x, const struct vox_voi *voi, const uint8_t table[256],
		  struct vox_err *err)
{
	return x->ops->grey(x->priv, voi, table, err);
}

int vox_exec_histogram(struct vox_exec *x, const struct vox_voi *voi, uint8_t threshold,
		       uint64_t bins[256], struct vox_err *err)
{
	return x->ops->histogram(x->priv, voi, threshold, bins, err);
}

int vox_exec_result_as_orig(struct vox_exec *x, struct vox_err *err)
{
	return x->ops->result_as_orig(x->priv, err);
}

int vox_exec_reload_orig(struct vox_exec *x, struct vox_err *err)
{
	return x->ops->reload_orig(x->priv, err);
}

int vox_exec_send_slice(struct vox_exec *x, uint32_t z, uint8_t *out, struct vox_err *err)
{
	if (z >= x->dz)
		return vox_err_set(err, -EINVAL, "slice %u: the volume has %u", z, x->dz);
	return x->ops->send_slice(x->priv, z, out, err);
}

int vox_exec_fetch(struct vox_exec *x, struct vox_volume *vol, const struct vox_progress *progress,
		   struct vox_err *err)
{
	if (vol->dx != x->dx || vol->dy != x->dy || vol->dz != x->dz)
		return vox_err_set(err, -EINVAL, "fetch: volume %ux%ux%u, executor holds %ux%ux%u",
				   vol->dx, vol->dy, vol->dz, x->dx, x->dy, x->dz);
	for (uint32_t z = 0; z < vol->dz; z++) {
		int ret = vox_exec_send_slice(x, z, vox_volume_dst_at(vol, 0, 0, z), err);

		if (ret)
			return ret;
		vox_progress_say(progress, "fetch", z + 1, vol->dz);
	}
	vox_volume_dst_changed(vol);
	return 0;
}

const char *vox_exec_name(const struct vox_exec *x)
{
	return x->ops->name;
}

int vox_exec_close(struct vox_exec *x, struct vox_err *err)
{
	int ret;

	if (!x)
		return 0;
	ret = x->ops->close(x->priv, err);
	vox_free(x);
	return ret;
}

struct vox_ctl *vox_exec_ctl(struct vox_exec *x)
{
	return x->ops == &cluster_ops ? vox_session_ctl(x->priv) : NULL;
}

/* ---- chains ------------------------------------------------------------ */

static const char *const exec_extra_names[] = { "equalise", "gamma", "table" };

const char *vox_exec_op_name(int op)
{
	if (op >= 0 && op < VOX_FILTER_COUNT)
		return vox_filter_name((enum vox_filter_op)op);
	if (op >= VOX_EXEC_EQUALISE && op < VOX_EXEC_OP_END)
		return exec_extra_names[op - VOX_EXEC_EQUALISE];
	return NULL;
}

static int exec_op_parse(const char *name, size_t len)
{
	for (int op = 0; op < VOX_EXEC_OP_END; op++) {
		const char *n = vox_exec_op_name(op);

		if (strlen(n) == len && strncmp(n, name, len) == 0)
			return op;
	}
	if (len == 8 && strncmp(name, "equalize", 8) == 0)
		return VOX_EXEC_EQUALISE;
	return -EINVAL;
}

int vox_exec_parse_ops(const char *opt, const char *s, struct vox_exec_chain *c,
		       struct vox_err *err)
{
	const char *p = s;

	c->nops = 0;
	for (;;) {
		size_t len = strcspn(p, ",");
		int op = exec_op_parse(p, len);

		if (op < 0)
			return vox_err_set(err, -EINVAL,
					   "%s '%.*s': unknown operation (mean, median, min, max, laplace, sobel, roberts, conv, equalise, gamma, table)",
					   opt, (int)len, p);
		if (c->nops == VOX_EXEC_OPS_MAX)
			return vox_err_set(err, -EINVAL, "%s '%s': more than %d operations", opt, s,
					   VOX_EXEC_OPS_MAX);
		c->ops[c->nops++] = op;
		if (p[len] == '\0')
			return 0;
		p += len + 1;
	}
}

/* One operation of a chain on the current source set. */
static int exec_step(struct vox_exec *x, const struct vox_exec_chain *c, int op,
		     struct vox_err *err)
{
	struct vox_histogram h = { { 0 } };
	struct vox_filter_params p;
	uint8_t t[256];
	int ret;

	switch (op) {
	case VOX_EXEC_EQUALISE:
		/* the destination set equals the source set at the start of a step */
		ret = vox_exec_histogram(x, &c->voi, c->threshold, h.bin, err);
		if (ret)
			return ret;
		vox_histogram_equalise(&h, c->threshold, t);
		return vox_exec_grey(x, &c->voi, t, err);
	case VOX_EXEC_GAMMA:
		ret = vox_histogram_gamma(c->gamma, t, err);
		return ret ? ret : vox_exec_grey(x, &c->voi, t, err);
	case VOX_EXEC_TABLE:
		return vox_exec_grey(x, &c->voi, c->table, err);
	default:
		p = (struct vox_filter_params){ (enum vox_filter_op)op, false, c->kernel };
		p.add = c->add && vox_filter_is_edge(p.op);
		return vox_exec_filter(x, &p, &c->voi, err);
	}
}

int vox_exec_run_chain(struct vox_exec *x, const struct vox_exec_chain *c, struct vox_err *err)
{
	int ret = 0;

	for (unsigned i = 0; i < c->nops && ret == 0; i++) {
		if (i > 0)
			ret = vox_exec_result_as_orig(x, err);
		if (ret == 0)
			ret = exec_step(x, c, c->ops[i], err);
	}
	return ret;
}

int vox_exec_region(struct vox_exec *x, const struct vox_region_params *p, uint8_t *label,
		    struct vox_measure_sums *s, uint32_t *rounds, struct vox_err *err)
{
	return x->ops->region(x->priv, p, label, s, rounds, err);
}
