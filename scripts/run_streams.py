#!/usr/bin/python3
"""What a curiosity run did with each stream, read from its logs (ground truth is used to report,
never read by the robot):

  - per option: iterations before and after the first freeze, and how many of them were gated;
  - per stage (the samples between two freezes): how many samples each option trained, split by
    what the world showed (noise, shuffled frames, cup grasped, toppled, on the tray, upright);
  - per frozen module: its option, its iteration, and what the evaluation says it encodes.

    /usr/bin/python3 scripts/run_streams.py RUN_DIR [RUN_DIR ...] [--json]

RUN_DIR is a `skillab run` output directory (metrics.csv, samples.csv, summary.json). With --json
one JSON object per run is printed instead of the tables. Needs only the standard library.
"""
import argparse
import csv
import json
import os
import sys


def state_of(row, kind):
    if kind == "noise":
        return "noise"
    if kind == "shuffled_frames":
        return "shuffled"
    if row.get("cup_grasped") == "1":
        return "grasped"
    if row.get("cup_toppled") == "1":
        return "toppled"
    if row.get("cup_on_tray") == "1":
        return "on_tray"
    if row.get("cup_displaced") == "1":
        return "displaced"
    return "upright"


STATES = ["noise", "shuffled", "grasped", "toppled", "on_tray", "displaced", "upright"]


def analyse(run):
    with open(os.path.join(run, "summary.json")) as f:
        summary = json.load(f)
    kinds = {o["name"]: o.get("kind", "") for o in summary.get("options", [])}
    freezes = sorted(a["iteration_frozen"] for a in summary.get("abstractions", [])
                     if a.get("iteration_frozen", -1) >= 0)
    first = freezes[0] if freezes else None
    per_option = {}
    with open(os.path.join(run, "metrics.csv"), newline="") as f:
        for r in csv.DictReader(f):
            o = per_option.setdefault(r["option_name"], {"before": 0, "after": 0, "gated_after": 0})
            it = int(r["iteration"])
            if first is not None and it > first:
                o["after"] += 1
                o["gated_after"] += r["gated"] != "0"
            else:
                o["before"] += 1
    after_total = sum(o["after"] for o in per_option.values())
    for o in per_option.values():
        o["share_after"] = o["after"] / after_total if after_total else None
    stages = [{} for _ in range(len(freezes) + 1)]
    path = os.path.join(run, "samples.csv")
    if os.path.exists(path):
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                if r["phase"] != "curiosity" or r["trained"] != "1":
                    continue
                it = int(r["iteration"])
                k = sum(1 for z in freezes if it > z)
                opt = r["option"]
                d = stages[k].setdefault(opt, dict.fromkeys(STATES, 0))
                d[state_of(r, kinds.get(opt, ""))] += 1
    modules = []
    for a in summary.get("abstractions", []):
        modules.append({"id": a.get("id"), "option": a.get("option"),
                        "iteration": a.get("iteration_frozen"),
                        "encodes": a.get("matched_label"), "agreement": a.get("agreement")})
    return {"run": run, "first_freeze": first, "options": per_option, "stages": stages,
            "modules": modules}


def print_run(a):
    print(f"== {a['run']}")
    for m in a["modules"]:
        ag = m["agreement"]
        print(f"  module {m['id']}: option {m['option']}, frozen at iteration {m['iteration']}, "
              f"encodes {m['encodes']}" + (f" ({ag:.3f})" if isinstance(ag, float) else ""))
    print("  option            before   after  share-after  gated-after")
    for name, o in a["options"].items():
        share = "-" if o["share_after"] is None else f"{100 * o['share_after']:.1f} %"
        print(f"  {name:16s} {o['before']:7d} {o['after']:7d} {share:>12s} {o['gated_after']:12d}")
    for k, st in enumerate(a["stages"]):
        if not st:
            continue
        print(f"  trained samples, stage {k + 1} ({'before the first freeze' if k == 0 else f'after freeze {k}'}):")
        print("    option           " + "".join(f"{s:>10s}" for s in STATES))
        for opt, d in st.items():
            print(f"    {opt:16s} " + "".join(f"{d[s]:10d}" for s in STATES))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    for run in args.runs:
        try:
            a = analyse(run)
        except (OSError, KeyError, ValueError) as e:
            print(f"{run}: cannot read the run: {e}", file=sys.stderr)
            return 1
        if args.json:
            print(json.dumps(a))
        else:
            print_run(a)
    return 0


if __name__ == "__main__":
    sys.exit(main())
