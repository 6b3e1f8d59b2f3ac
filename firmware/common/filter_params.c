/* filter_params.c - filter operation names and parameter checks (filter_params.h). */
#include "filter_params.h"

#include "names.h"

static const char *const filter_names[VOX_FILTER_COUNT] = {
	[VOX_FILTER_MEAN] = "mean",       [VOX_FILTER_MEDIAN] = "median",
	[VOX_FILTER_MIN] = "min",         [VOX_FILTER_MAX] = "max",
	[VOX_FILTER_LAPLACE] = "laplace", [VOX_FILTER_SOBEL] = "sobel",
	[VOX_FILTER_ROBERTS] = "roberts", [VOX_FILTER_CONV] = "conv",
};

const char *vox_filter_name(enum vox_filter_op op)
{
	return vox_name_of(filter_names, VOX_FILTER_COUNT, (unsigned)op);
}

int vox_filter_parse(const char *name)
{
	return vox_name_find(filter_names, VOX_FILTER_COUNT, name);
}

bool vox_filter_is_edge(enum vox_filter_op op)
{
	return op == VOX_FILTER_LAPLACE || op == VOX_FILTER_SOBEL || op == VOX_FILTER_ROBERTS;
}

int vox_filter_check(const struct vox_filter_params *p, struct vox_err *err)
{
	if ((unsigned)p->op >= VOX_FILTER_COUNT)
		return vox_err_set(err, -EINVAL, "filter: unknown op %d", (int)p->op);
	if (p->op == VOX_FILTER_CONV && p->kernel.divisor == 0)
		return vox_err_set(err, -EINVAL, "filter conv: no kernel given (its divisor is 0)");
	if (p->add && !vox_filter_is_edge(p->op))
		return vox_err_set(err, -EINVAL,
				   "filter %s: add (edge enhancement) applies to laplace, sobel and roberts only",
				   filter_names[p->op]);
	return 0;
}
