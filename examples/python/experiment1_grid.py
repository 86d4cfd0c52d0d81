#!/usr/bin/env python3
# %% [markdown]
# # Experiment 1 on the grid world, from Python
#
# The robot learns to topple a cup by curiosity; here on the fast kinematic grid world (seconds).
# Cells marked `# %%` run one by one in Jupyter or VS Code; as a script it runs them all:
#
#     PYTHONPATH=build/python /usr/bin/python3 examples/python/experiment1_grid.py --out runs/ex1
#
# The run goes into <out>/run; the two figures drawn here into <out>/feature_vs_truth.png and
# <out>/skill_episodes.png.

# %%
import argparse
import sys
from pathlib import Path

import numpy as np

import skillab

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "configs" / "experiment" / "topple.yaml"
GRID = ["simulator=grid", "renderer=sketch", "roadmap=grid_trm"]

ap = argparse.ArgumentParser(description="Experiment 1 on the grid world from Python")
ap.add_argument("--out", default="runs/experiment1_grid_python")
ap.add_argument("--seed", type=int, default=0)
args, _ = ap.parse_known_args()  # parse_known_args: Jupyter passes its own arguments
out = Path(args.out)

# %% [markdown]
# ## Run the experiment in this process
# The same run as `skillab run configs/experiment/topple.yaml simulator=grid renderer=sketch
# roadmap=grid_trm --seed 0 --out ...`; a bad override would raise skillab.ConfigError here.

# %%
run = skillab.run(CONFIG, GRID, out=out / "run", seed=args.seed, overwrite=True, quiet=True)
summary = run.summary
print(run)
print(summary["outcome"])
for a in summary["abstractions"]:
    print(f"abstraction {a['id']}: encodes {a['matched_label']} with agreement "
          f"{a['agreement']:.3f} (chance {a['chance']:.3f}, best function of the cell "
          f"{a['pose_only']:.3f})")
for k in summary["skills"]:
    print(f"skill {k['id']} ({k['event']}): {k['success_rate']:.0%} of {k['episodes']} episodes "
          f"against the random walk's {k['random_walk_success_rate']:.0%}")

# %% [markdown]
# ## The feature against the ground truth
# samples.csv as an array (a pandas DataFrame when pandas is installed): per step the module's
# output y0 and the labels the learner never saw.

# %%
import matplotlib  # noqa: E402

if "ipykernel" not in sys.modules:
    matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def col(table, name):
    return np.asarray(table[name])


ev = run.evaluation(run.abstractions[0].id)  # the abstraction scored on a fresh exploration
steps, y0, toppled = col(ev, "step"), col(ev, "y0"), col(ev, "cup_toppled")
fs = col(ev, "feature_state")
agreement = max(np.mean(fs == toppled), np.mean(fs != toppled))
print(f"feature state vs cup_toppled on {len(steps)} evaluation steps: agreement {agreement:.3f}")

fig, ax = plt.subplots(figsize=(10, 3.5))
n = min(800, len(steps))
ax.plot(steps[:n], y0[:n], lw=0.8, label="slow feature y0")
ax.fill_between(steps[:n], y0[:n].min(), y0[:n].max(), where=toppled[:n] == 1, color="tab:red",
                alpha=0.15, step="mid", label="cup toppled (ground truth)")
ax.set_xlabel("evaluation step")
ax.set_ylabel("y0")
ax.set_title(f"abstraction {run.abstractions[0].id}: agreement with cup_toppled {agreement:.3f}")
ax.legend(loc="upper right")
fig.tight_layout()
fig.savefig(out / "feature_vs_truth.png", dpi=100)

# %% [markdown]
# ## Step the loaded skill in a world
# skillab.World is the run's world (simulator, renderer, roadmap from the config): reset() and
# step() return the eye images; skill.run(world) executes the option until its feature state
# changes.

# %%
skill = run.skills[0]
world = skillab.World(run.config_path, seed=123)
episodes, successes = 20, 0
lengths = []
for e in range(episodes):
    world.reset(hand_closed=bool(e % 2))
    before = world.info["labels"]["cup_toppled"]
    ep = skill.run(world)
    lengths.append(ep["steps"])
    successes += bool(ep["labels"]["cup_toppled"][-1]) != before
print(f"skill {skill.id}: the cup's state changed in {successes} of {episodes} episodes "
      f"(mean {np.mean(lengths):.1f} steps)")

obs = world.observation  # (cameras, height, width) float32
fig, axes = plt.subplots(1, obs.shape[0], figsize=(8, 3))
for k, ax in enumerate(np.atleast_1d(axes)):
    ax.imshow(obs[k], cmap="gray", vmin=0, vmax=1)
    ax.set_title(f"eye {k} after the last episode")
    ax.axis("off")
fig.tight_layout()
fig.savefig(out / "skill_episodes.png", dpi=100)

# %%
if successes == 0:
    sys.exit("the topple skill never changed the cup's state")
print("the run's figures:", [str(p) for p in run.figures])
print("this example's:", [str(out / "feature_vs_truth.png"), str(out / "skill_episodes.png")])
