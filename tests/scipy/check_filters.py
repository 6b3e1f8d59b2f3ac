#!/usr/bin/env python3
"""Independent check of voxproc's filters against SciPy's ndimage.

usage: check_filters.py DIR WxHxD [WxHxD ...]

For volume i (dimensions from argument i), DIR/v<i>.in holds the input as
raw bytes (x fastest) and DIR/v<i>.<op> our result for op in mean, median,
min, max, sobel (the files that are present are checked).  Each input is
converted to float64 first (on uint8 input SciPy wraps negative values),
then:
  median, min, max: median_filter / minimum_filter / maximum_filter,
                    size=3, mode='nearest'
  mean:  uniform_filter(size=3, mode='nearest'), rounded half up
  sobel: sqrt of the sum of the squares of ndimage.sobel along the three
         axes, divided by 16, rounded half up, clipped to 255
Exit status: 0 all equal, 1 a difference (printed), 2 bad usage,
77 SciPy or NumPy missing.
"""
import os
import sys

try:
    import numpy as np
    from scipy import ndimage
except ImportError as e:
    print("check_filters: SciPy/NumPy not available (%s)" % e)
    sys.exit(77)


def expected(op, f):
    if op == "median":
        return ndimage.median_filter(f, size=3, mode="nearest")
    if op == "min":
        return ndimage.minimum_filter(f, size=3, mode="nearest")
    if op == "max":
        return ndimage.maximum_filter(f, size=3, mode="nearest")
    if op == "mean":
        return np.floor(ndimage.uniform_filter(f, size=3, mode="nearest") + 0.5)
    if op == "sobel":
        g = [ndimage.sobel(f, axis=a, mode="nearest") for a in range(3)]
        mag = np.sqrt(g[0] ** 2 + g[1] ** 2 + g[2] ** 2)
        return np.minimum(np.floor(mag / 16.0 + 0.5), 255)
    raise ValueError(op)


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    d = argv[1]
    bad = 0
    checked = 0
    for i, spec in enumerate(argv[2:]):
        w, h, depth = (int(t) for t in spec.split("x"))
        raw = np.fromfile(os.path.join(d, "v%d.in" % i), dtype=np.uint8)
        f = raw.reshape(depth, h, w).astype(np.float64)
        for op in ("mean", "median", "min", "max", "sobel"):
            path = os.path.join(d, "v%d.%s" % (i, op))
            if not os.path.exists(path):
                continue
            ours = np.fromfile(path, dtype=np.uint8).reshape(depth, h, w)
            want = expected(op, f)
            diff = np.argwhere(ours.astype(np.float64) != want)
            checked += 1
            if len(diff):
                z, y, x = diff[0]
                print("check_filters: %s %s: %d voxels differ, first (x %d y %d z %d): "
                      "ours %d, SciPy %g" % (spec, op, len(diff), x, y, z,
                                             ours[z, y, x], want[z, y, x]))
                bad += 1
    print("check_filters: %d results compared with SciPy %s, %d differ"
          % (checked, __import__("scipy").__version__, bad))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
