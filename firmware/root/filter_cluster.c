/* filter_cluster.c - voxfilter's chain steps on a cluster (filter_cluster.h). */
#include "filter_cluster.h"

#include "node/filter_wire.h"
#include "session.h"

struct vox_session *vox_filter_cluster_start(const char *spec, const struct vox_volume *v,
					     struct vox_err *err)
{
	return vox_session_start(spec, v, 0, err);
}

int vox_filter_cluster_filter(struct vox_session *s, unsigned op, bool add,
			      const struct vox_kernel *kernel, const struct vox_voi *voi,
			      struct vox_err *err)
{
	struct vox_msg_filter f = { 0 };
	struct vox_filter_wire w;
	int16_t weights[27];
	int ret = vox_filter_wire_from(op, add, kernel, weights, &w, err);

	if (ret)
		return ret;
	f.op = w.op;
	f.flags = w.add ? VOX_FILTER_ADD : 0;
	f.kx = w.kx;
	f.ky = w.ky;
	f.kz = w.kz;
	f.voi = *voi;
	f.divisor = w.divisor;
	f.bias = w.bias;
	f.nweights = w.nweights;
	for (unsigned i = 0; i < w.nweights; i++)
		f.weights[i] = w.weights[i];
	return vox_ctl_filter(vox_session_ctl(s), &f, err);
}

int vox_filter_cluster_histogram(struct vox_session *s, const struct vox_voi *voi,
				 uint8_t threshold, struct vox_histogram *h, struct vox_err *err)
{
	return vox_ctl_histogram(vox_session_ctl(s), voi, threshold, h->bin, err);
}

int vox_filter_cluster_grey(struct vox_session *s, const struct vox_voi *voi,
			    const uint8_t table[256], struct vox_err *err)
{
	return vox_ctl_grey(vox_session_ctl(s), voi, table, err);
}

int vox_filter_cluster_result_as_orig(struct vox_session *s, struct vox_err *err)
{
	return vox_ctl_result_as_orig(vox_session_ctl(s), err);
}

int vox_filter_cluster_fetch(struct vox_session *s, struct vox_volume *v, struct vox_err *err)
{
	for (uint32_t z = 0; z < v->dz; z++) {
		int ret = vox_ctl_send_slice(vox_session_ctl(s), z, v->dst + (size_t)z * v->dx * v->dy,
					     err);
		if (ret)
			return ret;
	}
	vox_volume_dst_changed(v);
	return 0;
}

int vox_filter_cluster_stop(struct vox_session *s, struct vox_err *err)
{
	return vox_session_stop(s, err);
}
