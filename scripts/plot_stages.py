#!/usr/bin/python3
"""What each stage of an encoder chain outputs over a stream: one panel per stage, its first few
output dimensions against time, and a ground-truth label shaded behind them.

    skillab apply CONFIG --input X.npy --output Y.npy --online --stages STAGES_DIR
    /usr/bin/python3 scripts/plot_stages.py STAGES_DIR [--labels labels.csv --label cup_toppled]
                                            [--dims 4] [--out STAGES_DIR/stages.png]

STAGES_DIR holds stage<i>_<name>.npy (rows = time). A stage with many outputs (a histogram) shows the
`--dims` of largest variance, so the panel shows what moves. labels.csv is `skillab render`'s (one row
per frame; the column named by --label, 0/1 or true/false). Needs numpy and matplotlib.
"""
import argparse
import csv
import glob
import os
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_label(path, column):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or column not in rows[0]:
        raise SystemExit(f"{path}: no column '{column}'")
    return np.array([1.0 if r[column].strip().lower() in ("1", "true", "yes") else 0.0 for r in rows])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("stages")
    ap.add_argument("--labels")
    ap.add_argument("--label", default="cup_toppled")
    ap.add_argument("--dims", type=int, default=4)
    ap.add_argument("--out")
    a = ap.parse_args()
    files = glob.glob(os.path.join(a.stages, "stage*_*.npy"))
    files.sort(key=lambda f: int(re.match(r"stage(\d+)_", os.path.basename(f)).group(1)))
    if not files:
        raise SystemExit(f"{a.stages}: no stage<i>_<name>.npy files (run skillab apply --stages)")
    label = read_label(a.labels, a.label) if a.labels else None
    fig, axes = plt.subplots(len(files), 1, figsize=(10, 2.2 * len(files)), sharex=True, squeeze=False)
    for ax, f in zip(axes[:, 0], files):
        y = np.load(f)
        if y.ndim == 1:
            y = y[:, None]
        t = np.arange(len(y))
        if label is not None:
            n = min(len(label), len(y))
            ax.fill_between(t[:n], 0, 1, where=label[:n] > 0.5, color="0.85", step="mid",
                            transform=ax.get_xaxis_transform(), label=a.label)
        order = np.argsort(-y.var(axis=0))[: a.dims] if y.shape[1] > a.dims else range(y.shape[1])
        for d in order:
            ax.plot(t, y[:, d], lw=0.6, label=f"dim {d}")
        name = os.path.basename(f)[:-4]
        ax.set_title(f"{name}: {y.shape[1]} outputs" + (f", {a.dims} of largest variance" if y.shape[1] > a.dims else ""),
                     fontsize=9, loc="left")
        ax.legend(fontsize=7, loc="upper right", ncol=5)
    axes[-1, 0].set_xlabel("sample")
    fig.tight_layout()
    out = a.out or os.path.join(a.stages, "stages.png")
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main()
