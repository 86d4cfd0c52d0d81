#!/usr/bin/env python3
"""Turn a sweep directory (what `skillab sweep` writes) into a markdown results table.

    python3 scripts/results_table.py SWEEP_DIR --layout topple [--title T] [--note N] [--out FILE.md]
        [--copy-to docs/results/data/NAME]

Reads SWEEP_DIR/sweep.json (the manifest: base config, overrides, axes, jobs) and SWEEP_DIR/results.csv
(one row per run), nothing else, so a copy of those two files (docs/results/data/NAME/) gives the same
table as the sweep's own directory. Above the table it writes the `skillab sweep` command that makes the
same runs (rebuilt from the manifest) and the command that wrote the table; below it, the counts and
means over the runs that ended ok. The same inputs always give the same bytes.

Layouts (which columns of results.csv make the table):
  topple   one module and its skill per run: what the module encodes, its agreement against the best
           baseline that knows the robot's cell and hand command, good or not, the skill's success
           against the random walk's from the same starts, wall time and peak memory.
  curious  the first two modules per run, their skills, and the share of the iterations after the first
           module that went to each unlearnable option (kind noise or shuffled_frames).
  continual  the same for the three stages of continual.yaml (no unlearnable options there).
  grasp    grasp.yaml from nothing: its second module (the first is the topple) and the skill on it,
           scored against cup_grasped, in the columns of topple.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import shlex
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GOOD_AGREEMENT = 0.9  # a module is good when it agrees with its label at least this much ...
GOOD_MARGIN = 0.1  # ... and at least this much better than the best function of cell and hand
UNLEARNABLE_KINDS = ("noise", "shuffled_frames")
UNLEARNABLE_LIMIT = 0.1  # an unlearnable option should get less than this share after the first module

# The topple feature the eyes can make reads a cup pushed off its spot as toppled: a module the
# evaluation names cup_toppled|cup_displaced ("cup lying or pushed off its spot") is a topple module
# too, judged on that expression's own agreement and baseline.
TOPPLE_ALSO = ("cup_toppled|cup_displaced",)
LAYOUTS = {
    "topple": {"label": "cup_toppled", "also": TOPPLE_ALSO, "module": 0},
    "grasp": {"label": "cup_grasped", "also": (), "module": 1},
    "curious": {"label": "cup_toppled", "also": TOPPLE_ALSO, "stages": 2},
    "continual": {"label": "cup_toppled", "also": TOPPLE_ALSO, "stages": 3},
}


class TableError(Exception):
    pass


def relpath(p: str, root: Path | None) -> str:
    """A path inside the sweep's source tree as a path relative to it; anything else as it is."""
    if root is not None:
        try:
            return str(Path(p).relative_to(root))
        except ValueError:
            pass
    return p


def source_root(manifest: dict) -> Path | None:
    """The source tree the sweep ran from: its runner is SOURCE/build*/bin/skillab. Taken from the
    manifest, not from where this script lies, so a copy of the files gives the same command."""
    runner = Path(manifest.get("runner") or "")
    return runner.parents[2] if runner.is_absolute() and len(runner.parents) >= 3 else None


def number(row: dict, key: str) -> float | None:
    v = row.get(key, "")
    if v == "" or v is None:
        return None
    try:
        return float(v)
    except ValueError:
        raise TableError(f"results.csv: column {key!r} holds {v!r}, not a number") from None


def axis_values(text_values: list[str]) -> str:
    """The values of one axis on the command line: range(a,b) for consecutive integers."""
    try:
        ints = [int(v) for v in text_values]
    except ValueError:
        ints = None
    if ints and len(ints) > 1 and ints == list(range(ints[0], ints[0] + len(ints))):
        return f"range({ints[0]},{ints[-1] + 1})"
    return ",".join(text_values)


def sweep_command(manifest: dict, extra_flags: str) -> str:
    """The `skillab sweep` command line that makes the manifest's jobs."""
    root = source_root(manifest)
    args = ["skillab", "sweep", relpath(manifest["base"], root)]
    args += manifest.get("common", [])
    jobs = manifest["jobs"]
    for axis in manifest.get("axes", []):
        keys = axis["keys"]
        if len(keys) != 1:
            raise TableError("sweep.json: a zip axis (" + ", ".join(keys) + ") has no command-line form")
        key = keys[0]
        seen: list[str] = []
        for job in jobs:
            v = job["values"].get(key)
            if v is not None and v not in seen:
                seen.append(v)
        args.append(f"{key}={axis_values(seen)}")
    base_stem = Path(manifest["base"]).stem
    if manifest.get("name") and manifest["name"] != base_stem:
        args += ["--name", manifest["name"]]
    line = shlex.join(args)
    if extra_flags:
        line += " " + extra_flags
    return line


def load(sweep_dir: Path) -> tuple[dict, list[dict]]:
    mpath = sweep_dir / "sweep.json"
    rpath = sweep_dir / "results.csv"
    for p in (mpath, rpath):
        if not p.is_file():
            raise TableError(f"{p}: missing (a sweep directory holds sweep.json and results.csv)")
    try:
        manifest = json.loads(mpath.read_text())
    except json.JSONDecodeError as e:
        raise TableError(f"{mpath}: line {e.lineno}: {e.msg}") from None
    if manifest.get("format") != "skillab-sweep/1":
        raise TableError(f"{mpath}: not a skillab sweep manifest (format {manifest.get('format')!r})")
    with rpath.open(newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise TableError(f"{rpath}: no runs")
    for col in ("job", "status", "wall_seconds"):
        if col not in rows[0]:
            raise TableError(f"{rpath}: no column {col!r}")
    return manifest, rows


def cell(text: str) -> str:
    """A markdown table cell: a label expression's `|` (OR) must not end the cell."""
    return text.replace("|", "\\|")


def pct(x: float | None) -> str:
    return "–" if x is None else f"{round(100 * x):d} %"


def fixed(x: float | None, digits: int) -> str:
    return "–" if x is None else f"{x:.{digits}f}"


def good(row: dict, m: int, label: str, also: tuple[str, ...] = ()) -> bool | None:
    """Whether module m encodes `label` (or one of the expressions `also`) at GOOD_AGREEMENT and
    GOOD_MARGIN above cell x hand: the label's own scores, or the matched expression's."""
    pre = f"abstractions.{m}."
    matched = row.get(pre + "matched_label", "")
    if matched == "":
        return None
    if matched == label:
        a = number(row, pre + f"labels.{label}.agreement")
        b = number(row, pre + f"labels.{label}.pose_hand")
    elif matched in also:
        a = number(row, pre + "agreement")
        b = number(row, pre + "pose_hand")
    else:
        return False
    if a is None or b is None:
        return False
    return a >= GOOD_AGREEMENT and a - b >= GOOD_MARGIN


def label_name(label: str, also: tuple[str, ...]) -> str:
    return " or ".join((label,) + tuple(also))


def unlearnable(row: dict) -> list[tuple[str, float | None]]:
    out = []
    i = 0
    while f"options.{i}.name" in row:
        if row.get(f"options.{i}.kind") in UNLEARNABLE_KINDS:
            out.append((row[f"options.{i}.name"], number(row, f"options.{i}.share_after_first_module")))
        i += 1
    return out


def mean(xs: list[float]) -> float:
    return sum(xs) / len(xs)


def spread(xs: list[float], fmt) -> str:
    if not xs:
        return "–"
    return f"{fmt(mean(xs))} (min {fmt(min(xs))}, max {fmt(max(xs))})"


def seed_of(row: dict, manifest: dict) -> str:
    sp = manifest.get("seed_param") or "seed"
    return row.get(sp) or row.get("seed") or row["job"]


def module_cells(row: dict, m: int) -> list[str]:
    pre = f"abstractions.{m}."
    enc = row.get(pre + "matched_label", "")
    if enc == "":
        return ["none", "–", "–"]
    return [cell(enc), fixed(number(row, pre + "agreement"), 3), row.get(pre + "option", "")]


def table(manifest: dict, rows: list[dict], layout: str) -> list[str]:
    spec = LAYOUTS[layout]
    label = spec["label"]
    also = spec["also"]
    ok = [r for r in rows if r["status"] == "ok"]
    lines: list[str] = []
    if layout in ("topple", "grasp"):
        m = spec["module"]
        lines.append(
            f"| seed | module encodes | {label} agreement | cell × hand | good | skill success "
            "| random walk | wall s | peak MB |"
        )
        lines.append("|---|---|---|---|---|---|---|---|---|")
        for r in rows:
            if r["status"] != "ok":
                lines.append(f"| {seed_of(r, manifest)} | {r['status']}: {r.get('error', '')} "
                             "| | | | | | | |")
                continue
            g = good(r, m, label, also)
            lines.append(
                "| "
                + " | ".join([
                    seed_of(r, manifest),
                    cell(r.get(f"abstractions.{m}.matched_label", "") or "none"),
                    fixed(number(r, f"abstractions.{m}.labels.{label}.agreement"), 3),
                    fixed(number(r, f"abstractions.{m}.labels.{label}.pose_hand"), 3),
                    "–" if g is None else ("yes" if g else "no"),
                    pct(number(r, f"skills.{m}.success_rate")),
                    pct(number(r, f"skills.{m}.random_walk_success_rate")),
                    fixed(number(r, "wall_seconds"), 0),
                    fixed(number(r, "totals.peak_rss_mb"), 0),
                ])
                + " |"
            )
        skill = [x for r in ok if (x := number(r, f"skills.{m}.success_rate")) is not None]
        walk = [x for r in ok if (x := number(r, f"skills.{m}.random_walk_success_rate")) is not None]
        wall = [x for r in ok if (x := number(r, "wall_seconds")) is not None]
        mem = [x for r in ok if (x := number(r, "totals.peak_rss_mb")) is not None]
        n_good = sum(1 for r in ok if good(r, m, label, also))
        lines.append("")
        lines.append(f"- runs ok: {len(ok)} of {len(rows)}")
        lines.append(f"- good {label_name(label, also)} module: {n_good} of {len(ok)}")
        lines.append(f"- skill success: {spread(skill, pct)}; ≥ 80 % on "
                     f"{sum(1 for x in skill if x >= 0.8)}, ≥ 90 % on {sum(1 for x in skill if x >= 0.9)}")
        lines.append(f"- random walk from the same starts: {spread(walk, pct)}")
        lines.append(f"- wall time: {spread(wall, lambda x: f'{x:.0f} s')}")
        lines.append(f"- peak memory: {spread(mem, lambda x: f'{x:.0f} MB')}")
        return lines

    # curious, continual: one group of columns per stage (module and its skill)
    stages = spec["stages"]
    ordinal = ["1st", "2nd", "3rd", "4th"]
    names = [n for n, _ in unlearnable(rows[0])]
    head = ["seed", "1st module", "agreement", "option", "good", "skill 1"]
    for k in range(1, stages):
        head += [f"{ordinal[k]} module", "agreement", "option", f"skill {k + 1}"]
    head += [f"{n} share after 1st" for n in names] + ["wall s"]
    lines.append("| " + " | ".join(head) + " |")
    lines.append("|" + "---|" * len(head))
    for r in rows:
        if r["status"] != "ok":
            lines.append(f"| {seed_of(r, manifest)} | {r['status']}: {r.get('error', '')} |"
                         + " |" * (len(head) - 2))
            continue
        g = good(r, 0, label, also)
        cells = [seed_of(r, manifest)] + module_cells(r, 0)
        cells += ["–" if g is None else ("yes" if g else "no"), pct(number(r, "skills.0.success_rate"))]
        for k in range(1, stages):
            cells += module_cells(r, k) + [pct(number(r, f"skills.{k}.success_rate"))]
        cells += [pct(s) for _, s in unlearnable(r)]
        cells.append(fixed(number(r, "wall_seconds"), 0))
        lines.append("| " + " | ".join(cells) + " |")
    first = [r for r in ok if r.get("abstractions.0.matched_label", "") != ""]
    under = 0
    for r in first:
        shares = [s for _, s in unlearnable(r)]
        if shares and all(s is not None and s < UNLEARNABLE_LIMIT for s in shares):
            under += 1
    wall = [x for r in ok if (x := number(r, "wall_seconds")) is not None]
    lines.append("")
    lines.append(f"- runs ok: {len(ok)} of {len(rows)}")
    lines.append(f"- 1st module {label}: {sum(1 for r in first if r['abstractions.0.matched_label'] == label)}"
                 f" of {len(ok)}"
                 + "".join(f", {a}: {sum(1 for r in first if r['abstractions.0.matched_label'] == a)}"
                           for a in also)
                 + f" (good: {sum(1 for r in ok if good(r, 0, label, also))})")
    for k in range(1, stages):
        frozen = [r for r in ok if r.get(f"abstractions.{k}.matched_label", "") != ""]
        counts: dict[str, int] = {}
        for r in frozen:
            counts[r[f"abstractions.{k}.matched_label"]] = counts.get(r[f"abstractions.{k}.matched_label"], 0) + 1
        lines.append(f"- {ordinal[k]} module frozen: {len(frozen)} of {len(ok)}"
                     + (": " + ", ".join(f"{cell(c)} on {v}" for c, v in sorted(counts.items())) if counts
                        else ""))
    if names:
        lines.append(f"- every unlearnable option under {round(100 * UNLEARNABLE_LIMIT)} % of the "
                     f"iterations after the 1st module: {under} of {len(first)}")
    lines.append(f"- wall time: {spread(wall, lambda x: f'{x:.0f} s')}")
    return lines


def copy_sweep(sweep_dir: Path, dest: Path) -> None:
    """Copies the sweep's sweep.json, results.csv and summary.csv into dest, with the path of the source
    tree the sweep ran from (its runner's) left out, so the copy names files as the repository does."""
    manifest, _ = load(sweep_dir)
    root = source_root(manifest)
    dest.mkdir(parents=True, exist_ok=True)
    for name in ("sweep.json", "results.csv", "summary.csv"):
        src = sweep_dir / name
        if not src.is_file():
            if name == "summary.csv":
                continue
            raise TableError(f"{src}: missing")
        text = src.read_text()
        if root is not None:
            text = text.replace(str(root) + "/", "")
        (dest / name).write_text(text)


def render(sweep_dir: str, layout: str, title: str, note: str, sweep_flags: str, out: str) -> str:
    manifest, rows = load(Path(sweep_dir))
    cmd = ["python3", "scripts/results_table.py", sweep_dir, "--layout", layout]
    if title:
        cmd += ["--title", title]
    if note:
        cmd += ["--note", note]
    if sweep_flags:
        cmd += ["--sweep-flags", sweep_flags]
    if out:
        cmd += ["--out", out]
    label = LAYOUTS[layout]["label"]
    also = LAYOUTS[layout]["also"]
    encodes = label + "".join(f" or {a}" for a in also)
    displaced = ("; cup_displaced: the cup stands more than 15 mm off its home spot, which the topple "
                 "feature reads as toppled") if also else ""
    text = [f"# {title or manifest.get('name', 'sweep')}", ""]
    text.append("Sweep: `" + sweep_command(manifest, sweep_flags) + "`")
    text.append("")
    text.append("Table: `" + shlex.join(cmd) + "` (written by it; do not edit)")
    text.append("")
    if note:
        text += [note, ""]
    if layout not in ("curious", "continual"):
        text.append(
            f"Good: the module encodes {encodes} (the evaluation's matched label{displaced}), "
            f"agrees with it ≥ "
            f"{GOOD_AGREEMENT} on a fresh random walk, and ≥ {GOOD_MARGIN} above the best any function "
            "of the robot's cell and hand command can do (cell × hand). Skill success: the share of the "
            "skill's evaluation episodes in which its label changed; random walk: the random-walk option "
            "from the same starts for as many steps. Wall: the run's process (`wall_seconds`); peak "
            "memory: its peak resident set (`totals.peak_rss_mb`).")
    else:
        text.append(
            f"Good: the first module encodes {encodes}{displaced.replace('; ', ' (', 1) + ')' if displaced else ''}, agrees with it ≥ {GOOD_AGREEMENT} and ≥ "
            f"{GOOD_MARGIN} above the best any function of the robot's cell and hand command can do. "
            "Skill N: the success of the skill built on module N."
            + (" A share: that unlearnable option's part of the internal agent's iterations after the "
               "first module froze (`options[].share_after_first_module`)." if layout == "curious" else ""))
    text.append("")
    text += table(manifest, rows, layout)
    return "\n".join(text) + "\n"


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir", help="a sweep directory, or a copy of its sweep.json and results.csv")
    ap.add_argument("--layout", choices=sorted(LAYOUTS), required=True)
    ap.add_argument("--title", default="")
    ap.add_argument("--note", default="", help="a sentence written under the commands (conditions)")
    ap.add_argument("--sweep-flags", default="", help="flags of the sweep command not in its manifest (-j 2)")
    ap.add_argument("--out", default="", help="write the table here instead of to stdout")
    ap.add_argument("--copy-to", default="",
                    help="first copy the sweep's files here (paths made relative to the source tree), "
                         "then make the table from the copy; the table's command names the copy")
    a = ap.parse_args(argv)
    try:
        if a.copy_to:
            copy_sweep(Path(a.sweep_dir), Path(a.copy_to))
            a.sweep_dir = a.copy_to
        text = render(a.sweep_dir, a.layout, a.title, a.note, a.sweep_flags, a.out)
    except TableError as e:
        print(f"results_table: {e}", file=sys.stderr)
        return 2
    if a.out:
        tmp = a.out + ".partial"
        with open(tmp, "w") as f:
            f.write(text)
        os.replace(tmp, a.out)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
