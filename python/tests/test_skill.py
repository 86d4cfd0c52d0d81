"""A loaded skill as a policy: skill.act is the saved policy (skill.json, written by the command's
run), and skill.run steps it in a World the way the run's evaluation does."""

import json

import numpy as np
import pytest

import skillab


@pytest.fixture(scope="module")
def skill(grid_runs):
    _, cli_dir = grid_runs
    run = skillab.load_run(cli_dir)
    if not run.skills:
        pytest.fail("the grid run built no skill")
    return run, run.skills[0]


def test_act_is_the_saved_policy(skill):
    run, s = skill
    saved = json.loads((run.dir / "skills" / f"skill_{s.id}" / "skill.json").read_text())
    assert np.array_equal(s.policy, np.array(saved["policy"], dtype=np.int64))
    sp = s.space
    assert sp["states"] == len(saved["policy"])
    for fs in (0, 1):
        for hand in {1: ("open",), 2: ("open", "closed"), 3: ("open", "closed", "moved")}[sp["hands"]]:
            for y in range(sp["rows"]):
                for x in range(sp["cols"]):
                    i = s.state_index((x, y), hand, fs)
                    assert s.act((x, y), hand, fs) == saved["policy"][i]
    # y may be the abstraction's output: quantized by the skill's quantizer.
    q = s.quantizer
    assert s.act((2, 2), "open", np.asarray(q["low"])) == s.act((2, 2), False, 0)
    assert s.act((2, 2), "closed", np.asarray(q["high"])) == s.act((2, 2), True, 1)
    with pytest.raises(skillab.UsageError, match="off the"):
        s.act((99, 0), False, 0)


def test_run_steps_the_policy_in_a_world(skill):
    run, s = skill
    w = skillab.World(run.config_path, seed=21)
    toppled = 0
    for episode in range(6):
        w.reset(cell=(episode % w.cols, episode % w.rows))
        ep = s.run(w)
        n = ep["steps"]
        assert 1 <= n <= s.timeout
        assert len(ep["action"]) == n + 1 and ep["action"][0] == -1
        for t in range(n):  # each action is the policy's in the state before it
            hand = ("moved" if ep["hand_moved"][t] else "closed") if ep["hand_closed"][t] else "open"
            a = s.act((int(ep["cell_x"][t]), int(ep["cell_y"][t])), hand, int(ep["feature_state"][t]))
            assert ep["action"][t + 1] == a
        assert ep["terminated"] == (ep["feature_state_end"] != ep["feature_state_start"])
        assert w.steps == n
        toppled += bool(ep["labels"]["cup_toppled"][-1])
    assert toppled >= 1, "the topple skill toppled the cup in none of 6 episodes"


def test_abstraction_encodes_world_observations(skill):
    run, s = skill
    a = s.abstraction
    w = skillab.World(run.config_path, seed=2)
    obs = w.reset(cell=(0, 0))
    y = a.encode(obs)
    assert y.shape == (a.output_dim,)
    stack = np.stack([obs, w.step("east")[0]])
    ys = a.encode(stack)
    assert ys.shape == (2, a.output_dim) and np.array_equal(ys[0], y)
    assert a.feature_state(ys).shape == (2,)
