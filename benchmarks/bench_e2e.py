#!/usr/bin/env python3
"""End-to-end speed of the paper's experiments on the Bullet world, one thread against two.

    benchmarks/bench_e2e.py [--build build] [--repeats 1] [--seed 0] [--no-grasp] [--no-micro]

Runs, in one invocation and alternating the thread counts so that both see the same machine:
  - Experiment 1 (configs/experiment/topple.yaml) with threads=1 and threads=2;
  - Experiment 2 (configs/experiment/grasp.yaml, loading the threads=1 topple run's abstraction)
    with threads=1 and threads=2;
  - build/bin/bench_encoders: IncSFA's update at I = 15000, K = 10 against a plain Eigen version of
    the same arithmetic and against the least any update must do (two passes over the
    eigenvectors), printed as ratios.
For every run it prints the command's wall time (roadmap from the cache, figures included), the
summary's stage times and samples per second, and whether samples.csv came out byte-identical
with one and two threads (it must). Nothing here is a pass/fail test; the numbers are for the README.
"""
import argparse
import filecmp
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(skillab, config, out, overrides):
    cmd = [skillab, "run", "--no-progress", "--out", out, config] + overrides
    t0 = time.monotonic()
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wall = time.monotonic() - t0
    if proc.returncode != 0:
        sys.exit("failed (exit %d): %s\n%s" % (proc.returncode, " ".join(cmd), proc.stdout[-2000:]))
    with open(os.path.join(out, "summary.json")) as f:
        totals = json.load(f)["totals"]
    return wall, totals


def experiment(name, skillab, config, overrides, repeats, tmp):
    """Runs `config` with one and two threads `repeats` times each, alternating; returns the runs."""
    rows = {1: [], 2: []}
    identical = True
    dirs = {}
    for r in range(repeats):
        for threads in (1, 2):
            out = os.path.join(tmp, "%s-t%d-r%d" % (name, threads, r))
            wall, totals = run(skillab, config, out, overrides + ["threads=%d" % threads])
            rows[threads].append((wall, totals))
            dirs.setdefault(threads, out)
            print("  %s threads=%d repeat %d: %.1f s" % (name, threads, r + 1, wall), flush=True)
        identical &= filecmp.cmp(os.path.join(tmp, "%s-t1-r%d" % (name, r), "samples.csv"),
                                 os.path.join(tmp, "%s-t2-r%d" % (name, r), "samples.csv"),
                                 shallow=False)
    return rows, identical, dirs


def med(values):
    return statistics.median(values)


def report(name, rows, identical):
    print("\n%s (medians of %d)" % (name, len(rows[1])))
    print("  %-34s %10s %10s %8s" % ("", "threads=1", "threads=2", "speed-up"))
    # (label, value, is a time): the speed-up is time(1) / time(2) or rate(2) / rate(1).
    fields = [
        ("wall time of the command, s", lambda w, t: w, True),
        ("summary wall_seconds", lambda w, t: t["wall_seconds"], True),
        ("  curiosity_seconds", lambda w, t: t["curiosity_seconds"], True),
        ("  skill_seconds", lambda w, t: t["skill_seconds"], True),
        ("  evaluation_seconds", lambda w, t: t["evaluation_seconds"], True),
        ("samples/s overall", lambda w, t: t["samples_per_second"], False),
        ("samples/s during curiosity", lambda w, t: t["curiosity_samples_per_second"], False),
    ]
    for label, get, is_time in fields:
        a = med([get(w, t) for w, t in rows[1]])
        b = med([get(w, t) for w, t in rows[2]])
        ratio = a / b if is_time else b / a
        print("  %-34s %10.1f %10.1f %7.2fx" % (label, a, b, ratio))
    print("  samples.csv identical with 1 and 2 threads: %s" % ("yes" if identical else "NO"))


def micro(build):
    exe = os.path.join(build, "bin", "bench_encoders")
    if not os.path.exists(exe):
        print("\n(no %s: IncSFA ratios skipped)" % exe)
        return
    proc = subprocess.run(
        [exe, "--benchmark_filter=IncSfa(Update/float|Reference|TwoPassLimit)/15000",
         "--benchmark_repetitions=5", "--benchmark_report_aggregates_only=true",
         "--benchmark_format=json"], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    times = {}
    for b in json.loads(proc.stdout)["benchmarks"]:
        if b.get("aggregate_name") == "median":
            times[b["run_name"]] = b["real_time"]
    upd = times["BM_IncSfaUpdate/float/15000"]
    ref = times["BM_IncSfaReference/15000"]
    lim = times["BM_IncSfaTwoPassLimit/15000"]
    print("\nIncSFA update, I = 15000, K = 10, float (medians of 5)")
    print("  the plugin's update                %8.1f us" % upd)
    print("  plain Eigen, same arithmetic       %8.1f us   plugin / this: %.2fx" % (ref, upd / ref))
    print("  two passes over V (the least)      %8.1f us   plugin / this: %.2fx" % (lim, upd / lim))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-grasp", action="store_true", help="skip Experiment 2")
    ap.add_argument("--no-micro", action="store_true", help="skip the IncSFA ratios")
    ap.add_argument("--keep", help="keep the run directories here instead of a temporary one")
    args = ap.parse_args()
    skillab = os.path.join(os.path.abspath(args.build), "bin", "skillab")
    if not os.path.exists(skillab):
        sys.exit("no %s: build first (scripts/setup.sh)" % skillab)
    tmp = args.keep or tempfile.mkdtemp(prefix="bench_e2e.")
    os.makedirs(tmp, exist_ok=True)
    print("%d CPUs; runs in %s" % (os.cpu_count(), tmp), flush=True)
    try:
        seed = ["seed=%d" % args.seed]
        # The roadmap is grown once and cached; the timed runs load it.
        run(skillab, os.path.join(ROOT, "configs/experiment/topple.yaml"),
            os.path.join(tmp, "warm-up"), seed + ["output.figures=false", "evaluation.enabled=false"])
        rows, same, dirs = experiment("topple", skillab,
                                      os.path.join(ROOT, "configs/experiment/topple.yaml"), seed,
                                      args.repeats, tmp)
        report("Experiment 1 (topple.yaml)", rows, same)
        if not args.no_grasp:
            load = ["abstractions.load=%s" % dirs[1]]
            rows, same, _ = experiment("grasp", skillab,
                                       os.path.join(ROOT, "configs/experiment/grasp.yaml"),
                                       seed + load, args.repeats, tmp)
            report("Experiment 2 (grasp.yaml after the topple run)", rows, same)
        if not args.no_micro:
            micro(os.path.abspath(args.build))
    finally:
        if not args.keep:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
