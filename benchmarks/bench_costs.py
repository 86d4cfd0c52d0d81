#!/usr/bin/env python3
"""How a run's cost grows: curiosity samples per second on the Bullet world against the image size,
the number of frozen modules and the number of options, each with one and two threads; and a
sweep's wall time against its number of runs on one and two workers.

    benchmarks/bench_costs.py [--build build] [--samples 3000] [--repeats 3] [--no-sweep]

Every curiosity run here stops after --samples samples (curiosity.max_samples, fewer than any
module needs to freeze on topple.yaml), without evaluation or figures, so its samples/s is the
curiosity loop alone. Frozen modules come from topple runs made first (seeds 0..3, loaded with
abstractions.load into grasp.yaml: every window of explore_cup is encoded by each of them before
one may train on it). The sweep part runs grid-world Experiment 1 runs with `skillab sweep -j 1`
and `-j 2`. Prints tables for the README; nothing is asserted.
"""
import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bench_e2e  # noqa: E402  (its run(): one `skillab run`, timed, and its summary totals)

ROOT = bench_e2e.ROOT
TOPPLE = os.path.join(ROOT, "configs/experiment/topple.yaml")
GRASP = os.path.join(ROOT, "configs/experiment/grasp.yaml")
QUIET = ["output.figures=false", "output.samples_csv=false"]


def run(skillab, config, out, overrides):
    return bench_e2e.run(skillab, config, out, QUIET + overrides)


REPEATS = 3


def curiosity_rate(skillab, tmp, tag, config, overrides, samples):
    """Median curiosity samples/s with 1 and 2 threads over REPEATS alternating pairs."""
    rates = {1: [], 2: []}
    for r in range(REPEATS):
        for threads in (1, 2):
            out = os.path.join(tmp, "%s-t%d-r%d" % (tag, threads, r))
            _, t = run(skillab, config, out, overrides + [
                "curiosity.max_samples=%d" % samples, "curiosity.min_samples=%d" % samples,
                "skills.build=false", "evaluation.enabled=false", "threads=%d" % threads])
            rates[threads].append(t["curiosity_samples_per_second"])
            shutil.rmtree(out, ignore_errors=True)
    return [statistics.median(rates[1]), statistics.median(rates[2])]


def table(title, head, rows):
    print("\n" + title)
    print("  | %s | samples/s, 1 thread | 2 threads | ratio |  (medians of %d)" % (head, REPEATS))
    print("  |---|---|---|---|")
    for name, (a, b) in rows:
        print("  | %s | %.0f | %.0f | %.2fx |" % (name, a, b, b / a), flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--samples", type=int, default=3000)
    ap.add_argument("--no-sweep", action="store_true")
    ap.add_argument("--repeats", type=int, default=3, help="alternating pairs per row (medians)")
    args = ap.parse_args()
    global REPEATS
    REPEATS = args.repeats
    skillab = os.path.join(os.path.abspath(args.build), "bin", "skillab")
    tmp = tempfile.mkdtemp(prefix="bench_costs.")
    print("%d CPUs; runs in %s" % (os.cpu_count(), tmp), flush=True)
    try:
        n = args.samples
        sizes = [("2 x 50 x 38 (I = 3,800)", ["renderer.width=50", "renderer.height=38"]),
                 ("2 x 100 x 75 (I = 15,000)", []),
                 ("2 x 200 x 150 (I = 60,000)", ["renderer.width=200", "renderer.height=150"])]
        table("Image size (topple.yaml, one random-walk option, no frozen module)", "eyes",
              [(name, curiosity_rate(skillab, tmp, "size%d" % i, TOPPLE, o, n))
               for i, (name, o) in enumerate(sizes)])

        # Frozen modules: topple runs of seeds 0..3 (threads=2, no evaluation), loaded 1, 2 or 4
        # at a time into grasp.yaml.
        runs = []
        for s in range(4):
            out = os.path.join(tmp, "topple-seed%d" % s)
            run(skillab, TOPPLE, out, ["seed=%d" % s, "evaluation.enabled=false"])
            runs.append(out)
        rows = [("0 (topple.yaml)", curiosity_rate(skillab, tmp, "mod0", TOPPLE, [], n))]
        for k in (1, 2, 4):
            load = "abstractions.load=[%s]" % ", ".join(runs[:k])
            rows.append(("%d (grasp.yaml)" % k,
                         curiosity_rate(skillab, tmp, "mod%d" % k, GRASP, [load], n)))
        table("Frozen modules (each window is encoded by every one of them: gating)", "modules",
              rows)

        walk = "{name: walk%d, kind: random_walk}"
        rows = []
        for k in (1, 3, 6):
            opts = "options=[%s]" % ", ".join(walk % i for i in range(k))
            rows.append(("%d random walks" % k,
                         curiosity_rate(skillab, tmp, "opt%d" % k, TOPPLE, [opts], n)))
        table("Options (topple.yaml with k random-walk options)", "options", rows)

        if not args.no_sweep:
            print("\nSweep (grid-world Experiment 1, seeds 0..N-1, plots off)")
            print("  | runs | -j 1, s | -j 2, s | speed-up |")
            print("  |---|---|---|---|")
            grid = ["simulator=grid", "renderer=sketch", "roadmap=grid_trm"]
            for runs_n in (2, 4, 8):
                walls = []
                for j in (1, 2):
                    t0 = time.monotonic()
                    p = subprocess.run(
                        [skillab, "sweep", TOPPLE] + grid + ["output.figures=false",
                                                             "seed=range(0,%d)" % runs_n,
                                                             "--out", tmp, "--name",
                                                             "sw%d-j%d" % (runs_n, j), "-j", str(j),
                                                             "--no-plots", "--no-progress"],
                        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
                    if p.returncode != 0:
                        sys.exit("sweep failed:\n" + p.stdout[-2000:])
                    walls.append(time.monotonic() - t0)
                print("  | %d | %.1f | %.1f | %.2fx |" % (runs_n, walls[0], walls[1],
                                                          walls[0] / walls[1]), flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
