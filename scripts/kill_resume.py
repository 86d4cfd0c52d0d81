#!/usr/bin/env python3
"""Kills a grid continual run with SIGKILL at random points, resumes it until it completes, and
compares its files with an uninterrupted run of the same seed.

    scripts/kill_resume.py --skillab build/bin/skillab --kills 20 --work /tmp/kr

Each kill point is drawn from random.Random(--draw-seed): a stage (0: before the first freeze, 1-3:
after the k-th freeze's log line, 4: the evaluation, after the curiosity stage's last line) and a
delay of 0-1 s after that line; a kill before the first checkpoint leaves no durable point, and the
run is started again with --overwrite, as `--resume` says. A resumed run is itself killed again,
with probability --rekill, 0.1-3 s after it starts. Prints one line per kill and a table of the files
that differ; exits 1 when a run did not complete or a file expected to match does not.
"""
import argparse
import filecmp
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
GRID = ["simulator=grid", "renderer=sketch", "roadmap=grid_trm", "output.figures=false"]
# What a resumed run writes differently by design: its log (the lines of both processes) and the
# wall times (summary.json, report.html show them).
EXPECTED_TO_DIFFER = {"run.log", "summary.json", "report.html"}


def files_of(d):
    out = []
    for base, _, names in os.walk(d):
        for n in names:
            rel = os.path.relpath(os.path.join(base, n), d)
            if rel != "run.lock":
                out.append(rel)
    return sorted(out)


def stage_of(out):
    """The stage a killed run was in, from its log: frozen modules so far, or evaluation."""
    try:
        with open(os.path.join(out, "run.log"), errors="replace") as f:
            log = f.read()
    except OSError:
        return "start"
    # The curiosity stage's last line follows its final checkpoint.
    if re.search(r"\] curiosity: \d+ iterations", log):
        return "evaluation"
    # A resumed run logs again the freezes after its checkpoint: count the modules, not the lines.
    return "after %d freezes" % len(set(re.findall(r"froze module (\d+)", log)))


def run_cmd(args):
    return subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


MARKERS = ["joins the internal state set", "froze module 1 ", "froze module 2 ", "froze module 3 ",
           "] curiosity: "]


def kill_at_marker(p, out, stage, delay):
    """SIGKILL `p` `delay` s after run.log shows stage `stage`'s line; returns its exit code."""
    log = os.path.join(out, "run.log")
    while p.poll() is None:
        try:
            with open(log, errors="replace") as f:
                if MARKERS[stage] in f.read():
                    break
        except OSError:
            pass
        time.sleep(0.005)
    return kill_after(p, delay)


def kill_after(p, seconds):
    """SIGKILL `p` after `seconds` unless it ends first; returns its exit code (-9: killed)."""
    try:
        p.wait(timeout=seconds)
    except subprocess.TimeoutExpired:
        p.send_signal(signal.SIGKILL)
        p.wait()
    p.stderr.read()
    return p.returncode


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--skillab", default=os.path.join(ROOT, "build", "bin", "skillab"))
    ap.add_argument("--config", default=os.path.join(ROOT, "configs", "experiment", "continual.yaml"))
    ap.add_argument("--kills", type=int, default=20)
    ap.add_argument("--draw-seed", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0, help="the run's seed")
    ap.add_argument("--rekill", type=float, default=0.3)
    ap.add_argument("--work", required=True)
    ap.add_argument("overrides", nargs="*", help="more overrides for both runs")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    env = dict(os.environ)
    env.setdefault("SKILLAB_CACHE_DIR", os.path.join(a.work, "cache"))
    base = [a.skillab, "run", a.config] + GRID + ["seed=%d" % a.seed] + a.overrides + ["--no-progress"]

    ref = os.path.join(a.work, "ref")
    t0 = time.monotonic()
    r = subprocess.run(base + ["--out", ref, "--overwrite"], env=env, capture_output=True, text=True)
    t_ref = time.monotonic() - t0
    if r.returncode != 0:
        print("uninterrupted run failed:", r.stderr[-2000:])
        return 1
    print("uninterrupted run: %.1f s, %d files" % (t_ref, len(files_of(ref))))

    rng = random.Random(a.draw_seed)
    differ = {}
    failures = 0
    stages = {}
    total_kills = 0
    for k in range(a.kills):
        out = os.path.join(a.work, "k%02d" % k)
        if os.path.exists(out):
            shutil.rmtree(out)
        stage = rng.randrange(len(MARKERS))
        delay = rng.uniform(0.0, 1.0)
        code = kill_at_marker(subprocess.Popen(base + ["--out", out], env=env,
                                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                               text=True), out, stage, delay)
        events = []
        while code != 0:
            if code != -signal.SIGKILL:
                events.append("exit %d" % code)
                break
            total_kills += 1
            st = stage_of(out)
            stages[st] = stages.get(st, 0) + 1
            events.append("killed (%s)" % st)
            if not os.path.exists(os.path.join(out, "checkpoint.bin")):
                # No durable point yet: what --resume says to do.
                res = subprocess.run([a.skillab, "run", "--resume", out], env=env, capture_output=True,
                                     text=True)
                if res.returncode != 2:
                    events.append("resume without a checkpoint: exit %d" % res.returncode)
                    break
                why = re.search(r"(holds no checkpoint|holds no run|no such directory|is complete)",
                                res.stderr)
                events.append("refused (%s)" % (why.group(1) if why else res.stderr.strip()[-80:]))
                args = base + ["--out", out, "--overwrite"]
                events.append("rerun")
            else:
                args = [a.skillab, "run", "--resume", out, "--no-progress"]
                events.append("resume")
            p = subprocess.Popen(args, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                 text=True)
            if rng.random() < a.rekill:
                code = kill_after(p, rng.uniform(0.1, 3.0))
            else:
                p.wait()
                err = p.stderr.read()
                code = p.returncode
                if code != 0:
                    events.append(err.strip().splitlines()[-1] if err.strip() else "")
        complete = code == 0 and not os.path.exists(os.path.join(out, "INCOMPLETE"))
        if not complete:
            failures += 1
        names = sorted(set(files_of(ref)) | set(files_of(out)))
        bad = [n for n in names
               if not (os.path.exists(os.path.join(ref, n)) and os.path.exists(os.path.join(out, n))
                       and filecmp.cmp(os.path.join(ref, n), os.path.join(out, n), shallow=False))]
        for n in bad:
            differ[n] = differ.get(n, 0) + 1
        unexpected = [n for n in bad if n not in EXPECTED_TO_DIFFER]
        if unexpected:
            failures += 1
        print("kill %2d (stage %d + %.2f s): %s -> %s; %d of %d files identical%s" %
              (k, stage, delay, ", ".join(events) if events else "completed before the kill",
               "complete" if complete else "NOT COMPLETE", len(names) - len(bad), len(names),
               ("; differ: " + ", ".join(unexpected)) if unexpected else ""))
    print("SIGKILLs: %d (%s)" % (total_kills, ", ".join("%s: %d" % kv for kv in sorted(stages.items()))))
    print("files that differed from the uninterrupted run (runs out of %d): %s" %
          (a.kills, ", ".join("%s %d" % kv for kv in sorted(differ.items())) or "none"))
    print("failures: %d" % failures)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
