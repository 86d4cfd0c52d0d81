"""skillab.World against `skillab render` on the same config, seed, start cell and actions: the
same ground truth per step and the same images (render writes them as 8-bit PNG)."""

import csv

import numpy as np
import pytest

import skillab
from conftest import GRID, TOPPLE, cli, has_plugin

ACTIONS = ["east", "east", "north", "hand_close", "west", "south", "south", "hand_open", "west",
           "north", "east", "east", "east", "hand_close", "north", "north", "west", "south"]


def read_png_gray(path):
    import matplotlib.image as mpimg
    img = mpimg.imread(path)  # float in [0, 1] for an 8-bit PNG
    if img.ndim == 3:
        img = img[..., 0]
    return np.rint(img * 255).astype(np.int64)


def render_reference(tmp_path, overrides, seed, start, actions):
    policy = tmp_path / "policy.txt"
    policy.write_text("\n".join(actions) + "\n")
    out = tmp_path / "render"
    cli("-q", "render", TOPPLE, *overrides, "--seed", seed, "--policy", policy, "--steps",
        len(actions), "--start", f"{start[0]},{start[1]}", "--scale", 1, "--no-video", "--out", out)
    with open(out / "labels.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return out, rows


def as_pixels(obs):
    """The observation as render writes it: the cameras side by side, 8-bit, as
    lround(clamp(v, 0, 1) * 255.0f) (halves away from zero)."""
    side = np.concatenate(list(obs), axis=1)
    scaled = (np.clip(side, np.float32(0), np.float32(1)) * np.float32(255)).astype(np.float64)
    return np.floor(scaled + 0.5).astype(np.int64)


def test_grid_world_matches_skillab_render(tmp_path):
    start = (4, 1)
    out, rows = render_reference(tmp_path, GRID, 11, start, ACTIONS)
    w = skillab.World(TOPPLE, GRID, seed=11)
    obs = w.reset(cell=start)
    assert obs.shape == w.shape == (2, 75, 100) and obs.dtype == np.float32
    assert np.array_equal(as_pixels(obs), read_png_gray(out / "frames" / "frame_000000.png"))
    for t, a in enumerate(ACTIONS, start=1):
        obs, info = w.step(a)
        row = rows[t]
        assert row["action"] == a
        assert info["truth_cell"] == (int(row["hand_x"]), int(row["hand_y"]))
        assert info["cell"] == info["truth_cell"]
        for label in ("cup_toppled", "cup_grasped", "interactor_active"):
            assert info["labels"][label] == (row[label] == "1"), (t, label)
        assert np.isclose(info["cup_tilt_deg"], float(row["cup_tilt_deg"]), atol=1e-3)
        assert np.array_equal(as_pixels(obs), read_png_gray(out / "frames" / f"frame_{t:06d}.png"))
        assert info["t"] == t
    # The hand command is the robot's own: closed at (7, 3) by the 14th action.
    assert w.hand_closed and w.info["hand"]["closed_at"] is not None


def test_reset_seed_and_actions_are_reproducible():
    a = skillab.World(TOPPLE, GRID)
    b = skillab.World(TOPPLE, GRID, seed=5)
    oa = a.reset(seed=5)
    ob = b.reset()
    assert a.cell == b.cell and np.array_equal(oa, ob)
    for act in [0, 1, 4, "south", 3, 5, 2]:
        (xa, ia), (xb, ib) = a.step(act), b.step(act)
        assert np.array_equal(xa, xb) and ia == ib
    # step_many runs the same steps in C++.
    c = skillab.World(TOPPLE, GRID, seed=5)
    c.reset()
    xc, ic = c.step_many([0, 1, 4, 2, 3, 5, 2])
    assert np.array_equal(xc, xa) and ic == ia


def test_world_errors():
    w = skillab.World(TOPPLE, GRID)
    with pytest.raises(skillab.UsageError, match="reset"):
        w.step(0)
    w.reset(cell=(0, 0))
    with pytest.raises(skillab.UsageError, match="out of range"):
        w.step(6)
    with pytest.raises(skillab.UsageError, match="unknown action 'jump'"):
        w.step("jump")
    with pytest.raises(skillab.UsageError, match="off the 10 x 5 grid"):
        w.reset(cell=(10, 0))
    with pytest.raises(skillab.ConfigError):
        skillab.World(TOPPLE, GRID + ["simulator.no_such_key=1"])


@pytest.mark.skipif(not (has_plugin("simulator", "bullet") and has_plugin("renderer", "osmesa")),
                    reason="the bullet or osmesa plugin is not built")
def test_bullet_world_steps():
    w = skillab.World(TOPPLE, seed=0)
    obs = w.reset(cell=(2, 2))
    assert obs.shape == w.shape and obs.dtype == np.float32
    assert 0.0 <= obs.min() and obs.max() <= 1.0
    obs2, info = w.step("west")
    assert info["cell"] == (1, 2) and not np.array_equal(obs, obs2)
    assert set(info["labels"]) == set(skillab.LABELS)
