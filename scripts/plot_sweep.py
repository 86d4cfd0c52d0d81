#!/usr/bin/python3
"""Plots of a sweep's results: one PNG per metric, one panel per swept parameter. Against the
parameter's values it shows every seed's value as a small dot, the median over the seeds as a line
through large markers, and the spread as a bar from the lowest to the highest seed, so the bars never
run past what a seed reached (a mean +- one standard deviation ran past 1.0 on an agreement). When
other parameters are swept too, each combination of them is one colour, shifted a little sideways
(up to 8; beyond that the runs are pooled over them).

    plot_sweep.py RESULTS_CSV OUT_DIR --seed seed --params curiosity.delta encoder --metrics m1 m2

Reads results.csv as `skillab sweep` writes it (rows with status "ok" only). Exit code 3 when
matplotlib cannot be imported (skillab turns that into a warning), 0 otherwise.
"""
import argparse
import csv
import math
import os
import re
import sys


def number(s):
    try:
        v = float(s)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


def median(values):
    v = sorted(values)
    n = len(v)
    return v[n // 2] if n % 2 else (v[n // 2 - 1] + v[n // 2]) / 2


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("results")
    ap.add_argument("out_dir")
    ap.add_argument("--seed", default="")
    ap.add_argument("--params", nargs="*", default=[])
    ap.add_argument("--metrics", nargs="*", default=[])
    args = ap.parse_args()

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print(f"matplotlib is not available: {e}", file=sys.stderr)
        return 3

    with open(args.results, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r.get("status") == "ok"]
    if not rows:
        return 0
    params = [p for p in args.params if p in rows[0]]
    if not params and args.seed and args.seed in rows[0]:
        params = [args.seed]  # only seeds swept: the metric against the seed
    os.makedirs(args.out_dir, exist_ok=True)

    for metric in args.metrics:
        if metric not in rows[0]:
            continue
        fig, axes = plt.subplots(1, len(params), figsize=(5 * len(params), 3.8), squeeze=False)
        drawn = False
        for ax, p in zip(axes[0], params):
            others = [q for q in params if q != p]
            xs = list(dict.fromkeys(r[p] for r in rows))
            numeric_x = all(number(x) is not None for x in xs)
            if numeric_x:
                xs.sort(key=number)
            combos = list(dict.fromkeys(tuple(r[q] for q in others) for r in rows))
            if len(combos) > 8:
                combos, others = [()], []
            # Sideways shift of each combination (a fraction of the smallest gap between x values).
            pos = [number(x) if numeric_x else i for i, x in enumerate(xs)]
            gaps = [b - a for a, b in zip(pos, pos[1:]) if b > a]
            width = 0.5 * min(gaps) if gaps else 0.5
            for k, combo in enumerate(combos):
                shift = width * ((k + 0.5) / len(combos) - 0.5) if len(combos) > 1 else 0.0
                px, pm, lo, hi, sx, sy = [], [], [], [], [], []
                for x, at in zip(xs, pos):
                    vals = [number(r[metric]) for r in rows
                            if r[p] == x and tuple(r[q] for q in others) == combo]
                    vals = [v for v in vals if v is not None]
                    if not vals:
                        continue
                    px.append(at + shift)
                    pm.append(median(vals))
                    lo.append(min(vals))
                    hi.append(max(vals))
                    # The seeds side by side around the bar, so equal values stay visible.
                    fan = 0.3 * width / len(combos)
                    sx += [at + shift + fan * ((j + 0.5) / len(vals) - 0.5) for j in range(len(vals))]
                    sy += vals
                if not px:
                    continue
                label = ", ".join(f"{q}={v}" for q, v in zip(others, combo)) or None
                line, = ax.plot(px, pm, marker="D", markersize=6, label=label, zorder=3)
                c = line.get_color()
                ax.vlines(px, lo, hi, colors=c, linewidth=4, alpha=0.25, zorder=1)
                ax.scatter(sx, sy, s=14, color=c, alpha=0.75, edgecolors="none", zorder=2)
                drawn = True
            if not numeric_x:
                ax.set_xticks(range(len(xs)))
                ax.set_xticklabels(xs, rotation=30, ha="right")
            ax.set_xlabel(p)
            ax.set_ylabel(metric)
            ax.grid(alpha=0.3)
            if len(combos) > 1:
                ax.legend(fontsize=7)
        if drawn:
            fig.suptitle(metric + ("\ndots: each seed; line: median; bar: lowest to highest seed"
                                   if args.seed else ""), fontsize=9)
            fig.tight_layout()
            name = re.sub(r"[^A-Za-z0-9_.-]", "_", metric) + ".png"
            path = os.path.join(args.out_dir, name)
            fig.savefig(path, dpi=90)
            print(path)
        plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
