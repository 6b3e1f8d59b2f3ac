/* filter_params.c - filter operation names and parameter checks (filter_params.h). */
#include "filter_params.h"

#include <stdint.h>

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
	/*
	 * A wire frame may carry any i32 divisor and weight.  The filter
	 * negates both when the divisor is negative and divides by 2 |divisor|
	 * in 32 bits: INT32_MIN made that 2^32, truncated to 0 (SIGFPE), and
	 * a weight of INT32_MIN cannot be negated.  With |divisor| <= 2^30 and
	 * every weight > INT32_MIN, 2 |divisor| <= 2^31 fits the u32 division,
	 * 2 sum + divisor < 2^31 + 2^30 fits it where the filter takes the
	 * 32-bit path (|sum| <= 2^30), and |sum| <= 27 * 255 * 2^31 < 2^45
	 * fits the 64-bit one.
	 */
	if (p->op == VOX_FILTER_CONV) {
		if (p->kernel.divisor < -VOX_FILTER_DIVISOR_MAX ||
		    p->kernel.divisor > VOX_FILTER_DIVISOR_MAX)
			return vox_err_set(err, -EINVAL, "filter conv: divisor %ld outside -%ld..%ld",
					   (long)p->kernel.divisor, (long)VOX_FILTER_DIVISOR_MAX,
					   (long)VOX_FILTER_DIVISOR_MAX);
		for (int i = 0; i < 27; i++)
			if (p->kernel.w[i] == INT32_MIN)
				return vox_err_set(err, -EINVAL,
						   "filter conv: weight %d is %ld, below -%ld",
						   i + 1, (long)p->kernel.w[i], (long)INT32_MAX);
	}
	if (p->add && !vox_filter_is_edge(p->op))
		return vox_err_set(err, -EINVAL,
				   "filter %s: add (edge enhancement) applies to laplace, sobel and roberts only",
				   filter_names[p->op]);
	return 0;
}
