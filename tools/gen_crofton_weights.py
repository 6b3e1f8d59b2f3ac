#!/usr/bin/env python3
"""The Voronoi shares of the sphere held by the 26 lattice directions, the
weights of firmware/common/measure.c's Crofton surface estimate.  A
Fibonacci sphere of N points, each given to its nearest direction; prints
the share of one axis, one face diagonal and one body diagonal direction."""
import math

N = 400000
dirs = [(x, y, z) for x in (-1, 0, 1) for y in (-1, 0, 1) for z in (-1, 0, 1)
        if (x, y, z) != (0, 0, 0)]
unit = [tuple(c / math.sqrt(x * x + y * y + z * z) for c in (x, y, z)) for x, y, z in dirs]
count = {1: 0, 2: 0, 3: 0}
golden = math.pi * (3 - math.sqrt(5))
for i in range(N):
    z = 1 - 2 * (i + 0.5) / N
    r = math.sqrt(1 - z * z)
    p = (r * math.cos(golden * i), r * math.sin(golden * i), z)
    k = max(range(26), key=lambda j: sum(p[a] * unit[j][a] for a in range(3)))
    count[sum(abs(c) for c in dirs[k])] += 1
print("axis %.6f face-diagonal %.6f body-diagonal %.6f" %
      (count[1] / N / 6, count[2] / N / 12, count[3] / N / 8))
