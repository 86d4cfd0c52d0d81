#!/usr/bin/env python3
"""Python loop vs C++ loop over the same world steps (the issue's target: a Python loop over 1,000
steps of the bullet world is at most 1.2x slower than the same steps in C++).

Both loops step the same skillab.World through the same 1,000 seeded random actions from the same
start: the C++ loop is World.step_many (step + render per action, no Python in between); the Python
loop calls World.step per action and gets (obs, info) back each time: a new (2, 75, 100) float32
array and the info dict. The two alternate `--repeats` times; the medians are compared.

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/bench_python_world.py [--world bullet|grid]
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import skillab

ROOT = Path(__file__).resolve().parents[1]
WORLDS = {
    "bullet": [],
    "grid": ["simulator=grid", "renderer=sketch", "roadmap=grid_trm"],
}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--world", choices=sorted(WORLDS), default="bullet")
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()

    skillab.set_log_level("warn")
    config = ROOT / "configs" / "experiment" / "topple.yaml"
    w = skillab.World(config, WORLDS[args.world], seed=args.seed)
    actions = [int(a) for a in np.random.default_rng(args.seed).integers(0, 6, size=args.steps)]
    start = (w.cols // 2, w.rows // 2)

    def cpp():
        w.reset(seed=args.seed, cell=start)
        t0, c0 = time.perf_counter(), time.process_time()
        obs, info = w.step_many(actions)
        return time.perf_counter() - t0, time.process_time() - c0, obs, info

    def python():
        w.reset(seed=args.seed, cell=start)
        t0, c0 = time.perf_counter(), time.process_time()
        for a in actions:
            obs, info = w.step(a)
        return time.perf_counter() - t0, time.process_time() - c0, obs, info

    cpp()  # warm up (plugins loaded, roadmap cached, caches filled)
    python()
    wall = {"cpp": [], "python": []}
    cpu = {"cpp": [], "python": []}
    for _ in range(args.repeats):
        for name, f in (("cpp", cpp), ("python", python)):
            dt, dc, _, _ = f()
            wall[name].append(dt)
            cpu[name].append(dc)
    # Both loops end in the same state.
    o1, i1 = cpp()[2:]
    o2, i2 = python()[2:]
    if not (np.array_equal(o1, o2) and i1 == i2):
        print("the two loops ended in different states", file=sys.stderr)
        return 1

    def med(v):
        return statistics.median(v)

    print(f"world: {args.world}, {args.steps} steps, {args.repeats} repeats (median)")
    for name in ("cpp", "python"):
        per_step = med(wall[name]) / args.steps * 1e6
        print(f"  {name:6s}: wall {med(wall[name]) * 1e3:8.1f} ms ({per_step:7.1f} us/step), "
              f"cpu {med(cpu[name]) * 1e3:8.1f} ms")
    print(f"  python / cpp: wall {med(wall['python']) / med(wall['cpp']):.3f}x, "
          f"cpu {med(cpu['python']) / med(cpu['cpp']):.3f}x")
    return 0


if __name__ == "__main__":
    sys.exit(main())
