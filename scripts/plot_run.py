#!/usr/bin/python3
"""Draws the figures of a skillab run directory (the paper's Fig. 7 / Fig. 8 panels).

    /usr/bin/python3 scripts/plot_run.py RUN_DIR

Writes RUN_DIR/figures/:
  abstraction_<id>.png  feature output over a stream with the event marked, feature output over execution
                        time, estimation error with delta, cluster centres
  skill_<id>.png        state-reward map and policy arrows on the pose grid, one map per feature state
  options.png           how often each exploratory option was chosen over time
Needs numpy and matplotlib (Debian: python3-numpy, python3-matplotlib). Reads summary.json, metrics.csv,
samples.csv, abstractions/*/evaluation.csv and skills/*/skill.json.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ACTIONS = ["north", "east", "south", "west", "hand_close", "hand_open"]
ARROW = {0: (0, 0.35), 1: (0.35, 0), 2: (0, -0.35), 3: (-0.35, 0)}


def read_csv(path):
    if not os.path.exists(path):
        return None
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def col(rows, name, cast=float):
    out = []
    for r in rows:
        v = r.get(name, "")
        try:
            out.append(cast(v))
        except ValueError:
            out.append(np.nan)
    return np.array(out)


def state_words(a, s):
    """What feature state s means by the evaluation: the label's words, or 'not' them."""
    words = a.get("encodes") or a.get("matched_label")
    if not words or words == "none":
        return "no label matched"
    true_state = 0 if a.get("inverted") else 1
    return words if s == true_state else f"not {words}"


def label_values(rows, expr, n):
    """The matched label's value per row: a label column, or an expression of them with `|` (OR)
    and `&` (AND), `&` binding first (cup_toppled|cup_grasped, cup_toppled&cup_occluded); zeros
    when a name is no column (no label matched)."""
    if not rows or not expr or expr == "none":
        return np.zeros(n)
    out = np.zeros(n, dtype=bool)
    for term in expr.split("|"):
        names = term.split("&")
        if any(name not in rows[0] for name in names):
            return np.zeros(n)
        part = np.ones(n, dtype=bool)
        for name in names:
            part &= col(rows, name) > 0.5
        out |= part
    return out.astype(float)


def plot_abstraction(run, a, samples, delta, figdir):
    aid = a["id"]
    label = a.get("encodes") or a.get("matched_label", "none")
    fig, ax = plt.subplots(2, 2, figsize=(13, 8))
    fig.suptitle(f"Abstraction {aid} (option '{a['option']}'): encodes {label}, agreement "
                 f"{a.get('agreement') or float('nan'):.3f} (chance {a.get('chance') or float('nan'):.3f}, "
                 f"pose only {a.get('pose_only') or float('nan'):.3f})")
    q = a.get("quantizer", {})
    mid = None
    if q.get("low") and q.get("high"):
        mid = 0.5 * (q["low"][0] + q["high"][0])

    # (a) feature output over a stream with the event marked (fresh evaluation run).
    ev = read_csv(os.path.join(run, "abstractions", f"abstraction_{aid}", "evaluation.csv"))
    p = ax[0, 0]
    if ev:
        y = col(ev, "y0")
        lab = label_values(ev, a.get("matched_label", ""), len(y))
        changes = np.nonzero(np.diff(lab) != 0)[0]
        lo = max(0, (changes[0] - 150) if len(changes) else 0)
        hi = min(len(y), lo + 600)
        t = np.arange(lo, hi)
        p.plot(t, y[lo:hi], lw=1, color="tab:blue", label="feature output y")
        ymin, ymax = np.nanmin(y[lo:hi]), np.nanmax(y[lo:hi])
        p.fill_between(t, ymin, ymax, where=lab[lo:hi] > 0.5, color="tab:orange", alpha=0.25,
                       step="mid", label=f"{label} (ground truth)")
        if mid is not None:
            p.axhline(mid, color="gray", ls=":", lw=1, label="quantizer threshold")
        p.legend(loc="upper right", fontsize=8)
    p.set_title("(a) feature output over a stream, the event shaded")
    p.set_xlabel("step of a fresh exploration run")

    # (b) feature output over execution time; (c) estimation error with delta.
    mine = [r for r in samples if r["module"] == str(aid) and r["trained"] == "1"] if samples else []
    p = ax[0, 1]
    if mine:
        st = col(mine, "step")
        p.plot(st, col(mine, "y0"), ",", color="tab:blue")
        # The x axis is the world's step (approaches and checks included), so the freeze is marked
        # at the last curiosity step of the iteration it froze in, not at its sample count.
        it = a.get("iteration_frozen")
        if it is not None:
            steps = [int(r["step"]) for r in samples
                     if r["phase"] == "curiosity" and r["iteration"].isdigit() and int(r["iteration"]) <= it]
            if steps:
                p.axvline(max(steps), color="k", ls="--", lw=1, label="frozen")
                p.legend(loc="upper right", fontsize=8)
    elif a.get("loaded"):
        p.text(0.5, 0.5, "loaded from\n" + a.get("source", ""), ha="center", va="center", transform=p.transAxes)
    p.set_title("(b) feature output over execution time (training samples)")
    p.set_xlabel("step of the run")
    p = ax[1, 0]
    if mine:
        st = col(mine, "step")
        p.plot(st, col(mine, "xi"), lw=0.6, color="tab:blue", label="ROC estimation error")
        p.plot(st, col(mine, "xi_smoothed"), lw=1.5, ls="--", color="tab:green", label="moving average")
        p.axhline(delta, color="tab:red", lw=1, label=f"threshold delta = {delta:g}")
        p.set_ylim(0, max(3 * delta, float(np.nanpercentile(col(mine, "xi"), 99)) if len(mine) else 1))
        p.legend(loc="upper right", fontsize=8)
    p.set_title("(c) estimation error")
    p.set_xlabel("step of the run")

    # (d) cluster centres over the outputs.
    p = ax[1, 1]
    centers = a.get("centers", [])
    if ev:
        y = col(ev, "y0")
        p.hist(y[np.isfinite(y)], bins=60, color="lightsteelblue", label="outputs (evaluation run)")
    for i, c in enumerate(centers):
        p.axvline(c[0], color="tab:red", lw=2, label="cluster centres" if i == 0 else None)
    if mid is not None:
        p.axvline(mid, color="gray", ls=":", label="quantizer threshold")
    p.set_title("(d) ROC cluster centres")
    p.set_xlabel("feature output y")
    p.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(figdir, f"abstraction_{aid}.png"), dpi=90)
    plt.close(fig)


def plot_skill(run, k, figdir):
    path = os.path.join(run, "skills", f"skill_{k['id']}", "skill.json")
    if not os.path.exists(path):
        return
    with open(path) as f:
        s = json.load(f)
    cols, rows = s["cols"], s["rows"]
    hands = s.get("hand_states", 1)
    cells = cols * rows
    poses = hands * cells
    rew = np.array(s["rewards"], dtype=float).reshape(2 * poses, 6)
    vis = np.array(s["visits"], dtype=float).reshape(2 * poses, 6)
    pol = np.array(s["policy"], dtype=int)
    panels = [(fs, h) for fs in (0, 1) for h in range(hands)]
    ncol = 2
    nrow = (len(panels) + ncol - 1) // ncol
    fig, axes = plt.subplots(nrow, ncol, figsize=(13, 4.2 * nrow), squeeze=False)
    sr = k.get("success_rate")
    rw = k.get("random_walk_success_rate")
    fig.suptitle(f"Skill {k['id']} on abstraction {k['abstraction']} ({k.get('event', '')}): success "
                 f"{(sr or 0) * 100:.0f} % vs random walk {(rw or 0) * 100:.0f} % in {k.get('horizon')} steps")
    vmax = max(1e-9, rew.mean(axis=1).max())
    for i, (fs, h) in enumerate(panels):
        p = axes[i // ncol][i % ncol]
        base = fs * poses + h * cells
        block = rew[base:base + cells].mean(axis=1).reshape(rows, cols)
        seen = vis[base:base + cells].sum(axis=1).reshape(rows, cols)
        im = p.imshow(block, origin="lower", cmap="viridis", vmin=0, vmax=vmax, extent=(-0.5, cols - 0.5, -0.5, rows - 0.5))
        for y in range(rows):
            for x in range(cols):
                if seen[y, x] == 0:
                    p.text(x, y, "·", ha="center", va="center", color="w")
                    continue
                a = pol[base + y * cols + x]
                if a in ARROW:
                    dx, dy = ARROW[a]
                    p.arrow(x - dx / 2, y - dy / 2, dx, dy, head_width=0.18, head_length=0.15, color="w",
                            length_includes_head=True)
                elif a == 4:
                    p.add_patch(plt.Circle((x, y), 0.22, fill=False, color="w", lw=2))
                else:
                    p.add_patch(plt.Circle((x, y), 0.22, fill=False, color="w", lw=1, ls=":"))
        p.set_xticks(range(cols))
        p.set_yticks(range(rows))
        hand = "" if hands == 1 else [", hand open", ", hand closed", ", hand closed, arm moved since"][h]
        p.set_title(f"feature state {fs}{hand}")
        p.set_xlabel("grid x (west → east)")
        p.set_ylabel("grid y (south → north)")
        fig.colorbar(im, ax=p, fraction=0.025)
    fig.text(0.5, 0.01, "colour: reward (mean over actions); the policy: arrows move, solid circle: hand-close, "
             "dotted circle: hand-open; dot: no data",
             ha="center", fontsize=8)
    fig.tight_layout(rect=(0, 0.03, 1, 0.95))
    fig.savefig(os.path.join(figdir, f"skill_{k['id']}.png"), dpi=90)
    plt.close(fig)


def plot_options(metrics, summary, figdir):
    if not metrics:
        return
    names = [o["name"] for o in summary.get("options", [])]
    opt = col(metrics, "option", int)
    n = len(opt)
    win = max(5, n // 50)
    fig, ax = plt.subplots(2, 1, figsize=(12, 6), sharex=True)
    # Centred moving share; at the ends it is over the iterations the window holds (not padded
    # with zeros, which would halve the share at the first and last iterations).
    held = np.convolve(np.ones(n), np.ones(win), mode="same")
    for i, name in enumerate(names):
        chosen = (opt == i).astype(float)
        sm = np.convolve(chosen, np.ones(win), mode="same") / held
        ax[0].plot(np.arange(n), sm, label=name)
    # A line at each module frozen in this run (a freeze in the last iteration too, which the
    # module count in metrics.csv does not show because the run stops there).
    for a in summary.get("abstractions", []):
        if a.get("loaded") or a.get("iteration_frozen") is None:
            continue
        it = a["iteration_frozen"]
        for axis in ax:
            axis.axvline(it, color="k", ls="--", lw=1)
        ax[0].annotate(f"module {a['id']}", (it, 0.5), xycoords=("data", "axes fraction"),
                       ha="right", va="center", rotation=90, fontsize=8, xytext=(-2, 0),
                       textcoords="offset points")
    ax[0].set_ylabel(f"share chosen ({win}-iteration window)")
    ax[0].set_ylim(-0.05, 1.05)
    ax[0].legend(loc="upper right", fontsize=8)
    ax[0].set_title("Which exploratory option curiosity chose (dashed: a module froze)")
    ax[1].plot(np.arange(n), col(metrics, "reward"), lw=0.6, label="curiosity reward")
    ax[1].plot(np.arange(n), col(metrics, "epsilon"), lw=1, label="epsilon")
    ax[1].plot(np.arange(n), col(metrics, "xi_smoothed"), lw=1, label="the chosen stream's module: error (smoothed)")
    ax[1].axhline(summary.get("delta", 0.3), color="tab:red", lw=0.8, ls=":")
    ax[1].set_xlabel("iteration")
    ax[1].legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(figdir, "options.png"), dpi=90)
    plt.close(fig)


def frames_of(path, image):
    """The frames of an NPY file written by the run as (frames, cameras, height, width), or None."""
    if not os.path.exists(path):
        return None
    x = np.load(path)
    return x.reshape(x.shape[0], image["cameras"], image["height"], image["width"])


def eyes(frame):
    """The cameras of one frame side by side, with a thin gap."""
    gap = np.full((frame.shape[1], 2), np.nan)
    parts = []
    for c in range(frame.shape[0]):
        parts += [frame[c], gap]
    return np.hstack(parts[:-1])


def plot_examples(run, a, summary, figdir):
    """What the robot saw in each feature state of abstraction `a` (the paper's Fig. 7a / 8a)."""
    image = summary.get("image")
    d = os.path.join(run, "abstractions", f"abstraction_{a['id']}")
    states = [frames_of(os.path.join(d, f"examples_state{s}.npy"), image) for s in (0, 1)]
    if image is None or all(f is None for f in states):
        return
    ncol = max(len(f) for f in states if f is not None)
    fig, axes = plt.subplots(2, ncol, figsize=(3.2 * ncol, 3.4), squeeze=False)
    for s, frames in enumerate(states):
        for j in range(ncol):
            ax = axes[s][j]
            ax.axis("off")
            if frames is not None and j < len(frames):
                ax.imshow(eyes(frames[j]), cmap="gray", vmin=0, vmax=1, origin="upper")
        axes[s][0].set_title(f"feature state {s}: {state_words(a, s)}", loc="left", fontsize=9)
    label = a.get("encodes") or a.get("matched_label") or "no label"
    fig.suptitle(f"Abstraction {a['id']} ({label}): what the robot's eyes saw in each feature state "
                 f"(its option's evaluation run)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(figdir, f"abstraction_{a['id']}_views.png"), dpi=90)
    plt.close(fig)


def plot_filmstrip(run, k, summary, figdir):
    """One successful episode of skill `k`, as frames of the left eye."""
    image = summary.get("image")
    frames = frames_of(os.path.join(run, "skills", f"skill_{k['id']}", "episode.npy"), image or {})
    if frames is None:
        return
    n = len(frames)
    picks = sorted(set(np.linspace(0, n - 1, min(n, 8)).round().astype(int)))
    fig, axes = plt.subplots(1, len(picks), figsize=(2.3 * len(picks), 2.4), squeeze=False)
    for ax, t in zip(axes[0], picks):
        ax.imshow(frames[t][0], cmap="gray", vmin=0, vmax=1, origin="upper")
        ax.set_title(f"step {t}", fontsize=8)
        ax.axis("off")
    fig.suptitle(f"Skill {k['id']} ({k.get('event', '')}): one successful episode, {n - 1} steps "
                 "(left eye)", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(figdir, f"skill_{k['id']}_episode.png"), dpi=90)
    plt.close(fig)


def plot_skill_graph(summary, figdir):
    """Which option each skill was learned on, in the order the skills came, and the options made
    from skills (skill reuse): a small graph, drawn when the run has a skill."""
    skills = summary.get("skills", [])
    options = summary.get("options", [])
    if not skills:
        return
    abstractions = {a["id"]: a for a in summary.get("abstractions", [])}

    def order(k):
        a = abstractions.get(k["abstraction"], {})
        return (0 if k.get("loaded") else 1, a.get("samples_until_frozen") or 0, k["id"])

    skills = sorted(skills, key=order)
    width = max(len(skills), len(options), 2)
    fig, ax = plt.subplots(figsize=(2.6 * width + 1, 3.6))
    ax.set_xlim(-0.6, width - 0.4)
    ax.set_ylim(-0.6, 1.6)
    ax.axis("off")
    opt_x = {o["name"]: i * (width - 1) / max(len(options) - 1, 1) for i, o in enumerate(options)}
    skill_x = {k["id"]: i * (width - 1) / max(len(skills) - 1, 1) for i, k in enumerate(skills)}
    box = dict(boxstyle="round,pad=0.4", lw=1)
    for o in options:
        text = f"option '{o['name']}'\n{o.get('kind', '')}"
        if o.get("center") is not None:
            text += f"\ncentre {tuple(o['center'])}"
        ax.text(opt_x[o["name"]], 1.2, text, ha="center", va="center", fontsize=8,
                bbox=dict(box, fc="#e8f0fb", ec="tab:blue"))
    for n, k in enumerate(skills, 1):
        rate = k.get("success_rate")
        text = f"{n}. skill {k['id']} ({'loaded' if k.get('loaded') else 'learned'})\n" \
               f"event: {k.get('event', '?')}"
        if rate is not None:
            text += f"\nsuccess {100 * rate:.0f} %"
        ax.text(skill_x[k["id"]], -0.1, text, ha="center", va="center", fontsize=8,
                bbox=dict(box, fc="#eef7ea", ec="tab:green"))
        if k.get("option") in opt_x:
            ax.annotate("", xy=(skill_x[k["id"]], 0.15), xytext=(opt_x[k["option"]], 0.95),
                        arrowprops=dict(arrowstyle="->", color="tab:blue", lw=1.2))
    # Skill ordinals (options[].skill) count the skills in id order.
    by_ordinal = {i + 1: k for i, k in enumerate(sorted(summary.get("skills", []),
                                                        key=lambda k: k["id"]))}
    for o in options:
        k = by_ordinal.get(o.get("skill") or 0)
        if k is None:
            continue
        ax.annotate("", xy=(opt_x[o["name"]] + 0.08, 0.95), xytext=(skill_x[k["id"]] + 0.08, 0.15),
                    arrowprops=dict(arrowstyle="->", color="tab:orange", lw=1.2, ls="--"))
    ax.plot([], [], color="tab:blue", label="skill learned on the option's stream")
    ax.plot([], [], color="tab:orange", ls="--", label="option made from the skill")
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, -0.18), ncol=2, fontsize=8, frameon=False)
    ax.set_title("Skills in the order they were learned, and the options they came from")
    fig.tight_layout()
    fig.savefig(os.path.join(figdir, "skill_graph.png"), dpi=90)
    plt.close(fig)


def main():
    if len(sys.argv) == 2 and sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    run = sys.argv[1]
    with open(os.path.join(run, "summary.json")) as f:
        summary = json.load(f)
    figdir = os.path.join(run, "figures")
    os.makedirs(figdir, exist_ok=True)
    samples = read_csv(os.path.join(run, "samples.csv")) or []
    metrics = read_csv(os.path.join(run, "metrics.csv"))
    delta = summary.get("delta", 0.3)
    for a in summary.get("abstractions", []):
        plot_abstraction(run, a, samples, delta, figdir)
        plot_examples(run, a, summary, figdir)
    for k in summary.get("skills", []):
        plot_skill(run, k, figdir)
        plot_filmstrip(run, k, summary, figdir)
    plot_options(metrics, summary, figdir)
    plot_skill_graph(summary, figdir)
    return 0


if __name__ == "__main__":
    sys.exit(main())
