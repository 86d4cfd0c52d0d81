#!/usr/bin/python3
"""Turns the frames of `skillab render ... --scale 1 --out DIR` into the rows `skillab apply` reads.

    /usr/bin/python3 scripts/frames_to_npy.py DIR OUT.npy [--cameras 2]

Each frame PNG holds the cameras side by side; a row is camera after camera, each row-major (top row
first), gray in [0, 1]: the renderer's own layout. Frames are read in name order. Needs numpy and
matplotlib.
"""
import argparse
import glob
import os

import matplotlib.image as mpimg
import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("out")
    ap.add_argument("--cameras", type=int, default=2)
    a = ap.parse_args()
    files = sorted(glob.glob(os.path.join(a.dir, "frames", "*.png"))) or sorted(
        glob.glob(os.path.join(a.dir, "*.png")))
    files = [f for f in files if "contact_sheet" not in os.path.basename(f)]
    if not files:
        raise SystemExit(f"{a.dir}: no frame PNGs")
    rows = []
    for f in files:
        img = mpimg.imread(f).astype(np.float64)
        if img.ndim == 3:
            img = img[..., :3].mean(axis=2)
        w = img.shape[1] // a.cameras
        rows.append(np.concatenate([img[:, c * w:(c + 1) * w].ravel() for c in range(a.cameras)]))
    np.save(a.out, np.asarray(rows))
    print(f"{len(rows)} frames of {rows[0].size} values -> {a.out}")


if __name__ == "__main__":
    main()
