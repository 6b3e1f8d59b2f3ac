#!/usr/bin/python3
"""chart.py - draw speed against accuracy from tools/sweep.c's CSV (make chart).

    python3 tools/chart.py CSV OUTDIR

Writes OUTDIR/speed-vs-accuracy.png (time per frame against PSNR: a point per
method, size and mode at the median over the angles, bars from the worst to the
best angle) and OUTDIR/error-vs-angle.png (PSNR against the angle about each
axis, head 128^3: where each method breaks down).  Needs Debian's
python3-matplotlib (tools/deps.sh).
"""
import csv
import statistics
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MARKERS = {"mip": "o", "mean": "s", "view": "^"}


def rows(path):
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            r["ms"] = float(r["ms"])
            r["psnr"] = min(float(r["psnr"]), 70.0)  # 99 = identical: drawn at the top, 70
            r["angle"] = float(r["angle"])
            r["size"] = "%sx%sx%s" % (r["dx"], r["dy"], r["dz"])
            yield r


def speed_vs_accuracy(data, out):
    groups = defaultdict(list)
    for r in data:
        groups[(r["method"], r["scene"], r["size"], r["mode"])].append(r)
    methods = sorted({k[0] for k in groups})
    colours = {m: plt.cm.tab10(i % 10) for i, m in enumerate(methods)}
    fig, ax = plt.subplots(figsize=(11, 7))
    for (method, scene, size, mode), rs in sorted(groups.items()):
        ms = statistics.median(r["ms"] for r in rs)
        ps = [r["psnr"] for r in rs]
        med = statistics.median(ps)
        ax.errorbar(ms, med, yerr=[[med - min(ps)], [max(ps) - med]], fmt=MARKERS.get(mode, "x"),
                    color=colours[method], alpha=0.75, capsize=2, markersize=5)
    for m in methods:
        ax.plot([], [], "o", color=colours[m], label=m)
    for mode, mk in MARKERS.items():
        ax.plot([], [], mk, color="grey", label=mode)
    ax.set_xscale("log")
    ax.set_xlabel("time per frame, ms (one core, median over angles; log)")
    ax.set_ylabel("PSNR against the converged trilinear reference, dB (bars: worst..best angle; 70 = identical)")
    ax.set_title("Speed against accuracy: every method, scene, size and mode (tools/sweep.c)")
    ax.axhline(40, color="grey", lw=0.5, ls="--")
    ax.axhline(36, color="grey", lw=0.5, ls=":")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(fontsize=8, ncol=2, loc="lower right")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def error_vs_angle(data, out):
    sel = [r for r in data if r["scene"] == "head" and r["size"] == "128x128x128"
           and r["axis"] in "xyz"]
    methods = sorted({r["method"] for r in sel})
    colours = {m: plt.cm.tab10(i % 10) for i, m in enumerate(methods)}
    modes = ["mip", "mean", "view"]
    fig, axes = plt.subplots(len(modes), 3, figsize=(14, 10), sharex=True, sharey="row")
    for i, mode in enumerate(modes):
        for j, axis in enumerate("xyz"):
            ax = axes[i][j]
            for m in methods:
                pts = sorted((r["angle"], r["psnr"]) for r in sel
                             if r["method"] == m and r["mode"] == mode
                             and (r["axis"] == axis or r["angle"] == 0))
                if pts:
                    ax.plot([p[0] for p in pts], [p[1] for p in pts], "-", marker=".",
                            color=colours[m], label=m, lw=1)
            ax.set_title("%s, about %s" % (mode, axis), fontsize=9)
            ax.grid(True, lw=0.3)
            if i == len(modes) - 1:
                ax.set_xlabel("angle, degrees")
            if j == 0:
                ax.set_ylabel("PSNR, dB")
    axes[0][0].legend(fontsize=7)
    fig.suptitle("Where each method breaks down: head 128^3, T 40, every 5 degrees "
                 "(70 dB drawn = identical to the reference)")
    fig.tight_layout()
    fig.savefig(out, dpi=100)
    plt.close(fig)


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: chart.py CSV OUTDIR")
    data = list(rows(sys.argv[1]))
    if not data:
        sys.exit("chart.py: %s has no rows" % sys.argv[1])
    speed_vs_accuracy(data, sys.argv[2] + "/speed-vs-accuracy.png")
    error_vs_angle(data, sys.argv[2] + "/error-vs-angle.png")


if __name__ == "__main__":
    main()
