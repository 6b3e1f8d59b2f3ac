#!/usr/bin/env python3
"""bench_compare - the render and cluster benches of an older commit and of
this tree, run interleaved in one session (old, new, old, new, ...), so the
machine's noise falls on both alike; prints the median of each row's
figures per side and the new/old ratio.

    tools/bench_compare.py [--base COMMIT] [--runs N] [--only render|cluster]

The base is built in a temporary git worktree (build/compare-<commit>),
this tree in build/host-release.  Rows are matched by their leading words
(scene, mode, threshold; op, nodes).  Nothing is asserted: the figures are
for people (docs/bench.md).
"""
import argparse
import os
import statistics
import subprocess
import sys

BENCHES = {
    # bench: (columns that name a row, columns compared)
    "render": ("bench_render", 3, {"ms": 0}),
    "cluster": ("bench_cluster", 2, {"wall ms": 0, "compute": 1, "merge": 2, "link": 3}),
}


def sh(cmd, **kw):
    return subprocess.run(cmd, check=True, text=True, **kw)


def build(tree, targets):
    sh(["make", "-C", tree, "--no-print-directory", "-s", "VARIANT=release"] +
       ["build/host-release/bin/" + t for t in targets], stdout=subprocess.DEVNULL)


def parse(text, nkey):
    """The first table of a bench's output: {row key: [numbers]}."""
    rows = {}
    for line in text.splitlines():
        words = line.split()
        if len(words) <= nkey:
            if rows:
                break           # the first table ended
            continue
        try:
            nums = [float(w.rstrip("%x")) for w in words[nkey:]]
        except ValueError:
            if rows:
                break
            continue
        rows[" ".join(words[:nkey])] = nums
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--base", default="983f718")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--only", choices=sorted(BENCHES))
    a = ap.parse_args()
    top = sh(["git", "rev-parse", "--show-toplevel"], capture_output=True).stdout.strip()
    base = sh(["git", "-C", top, "rev-parse", "--short", a.base], capture_output=True).stdout.strip()
    wt = os.path.join(top, "build", "compare-" + base)
    if not os.path.isdir(wt):
        sh(["git", "-C", top, "worktree", "add", "--detach", "-q", wt, base])
    names = [a.only] if a.only else sorted(BENCHES)
    progs = [BENCHES[n][0] for n in names]
    build(wt, progs)
    build(top, progs)
    for name in names:
        prog, nkey, cols = BENCHES[name]
        runs = {"old": [], "new": []}
        for r in range(a.runs):
            for side, tree in (("old", wt), ("new", top)):
                if sys.stderr.isatty():
                    print(f"\r{prog}: run {r + 1}/{a.runs} {side}", end="", file=sys.stderr)
                out = sh([os.path.join(tree, "build/host-release/bin", prog)],
                         capture_output=True).stdout
                runs[side].append(parse(out, nkey))
        if sys.stderr.isatty():
            print(file=sys.stderr)
        print(f"\n{prog}: base {base} vs this tree, median of {a.runs} interleaved runs")
        head = f"{'row':24}" + "".join(f"{c + ' old':>12}{c + ' new':>12}{'new/old':>9}"
                                       for c in cols)
        print(head)
        ratios = {c: [] for c in cols}
        for key in runs["old"][0]:
            line = f"{key:24}"
            for c, i in cols.items():
                old = statistics.median(run[key][i] for run in runs["old"] if key in run)
                new = statistics.median(run[key][i] for run in runs["new"] if key in run)
                ratio = new / old if old else float("nan")
                if old >= 0.05:
                    ratios[c].append(ratio)
                line += f"{old:12.3f}{new:12.3f}{ratio:9.3f}"
            print(line)
        print("median new/old over the rows: " +
              ", ".join(f"{c} {statistics.median(v):.3f}" for c, v in ratios.items() if v))


if __name__ == "__main__":
    main()
