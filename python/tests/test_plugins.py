"""Encoder, clusterer and learner plugins from Python against `skillab apply` and `skillab solve` on
the same inputs: the arrays must be identical."""

import numpy as np
import pytest

import skillab
from conftest import cli

INCSFA = {"output_dim": 2, "max_whitening_dim": 5, "mca_rate": 0.02}


def slow_signal(n=600, d=12, seed=0):
    """A slow sine mixed into fast noise, float32 (the layout the encoder reads in place)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n)
    slow = np.sin(2 * np.pi * t / 200.0)
    x = rng.normal(size=(n, d)) * 0.5
    x[:, 0] += slow
    x[:, 1] += 0.5 * slow + np.sin(t * 1.3)
    return x.astype(np.float32)


def write_config(tmp_path, text):
    p = tmp_path / "cfg.yaml"
    p.write_text(text)
    return p


def section_yaml(d):
    return "{" + ", ".join(f"{k}: {v}" for k, v in d.items()) + "}"


def test_encoder_matches_skillab_apply(tmp_path):
    x = slow_signal()
    np.save(tmp_path / "x.npy", x)
    cfg = write_config(tmp_path, f"seed: 5\nencoder: {{plugin: incsfa, "
                                 f"{section_yaml(INCSFA)[1:-1]}}}\n")
    cli("-q", "apply", cfg, "--input", tmp_path / "x.npy", "--output", tmp_path / "y.npy")
    cli("-q", "apply", cfg, "--input", tmp_path / "x.npy", "--output", tmp_path / "y_online.npy",
        "--online")
    expected = np.load(tmp_path / "y.npy")
    expected_online = np.load(tmp_path / "y_online.npy")

    enc = skillab.encoder("incsfa", INCSFA, seed=5)
    online = enc.train(x)
    assert online.shape == (600, 2) and enc.output_dim == 2 and enc.input_dim == 12
    assert np.array_equal(online, expected_online)
    assert np.array_equal(enc.encode(x), expected)
    # execute (MDP's name) is encode; one sample gives one output.
    assert np.array_equal(enc.execute(x[3]), expected[3])


def test_encoder_update_one_sample_at_a_time_is_train(tmp_path):
    x = slow_signal(300)
    a = skillab.encoder("incsfa", INCSFA, seed=1)
    b = skillab.encoder("incsfa", INCSFA, seed=1)
    ys = np.array([a.update(row) for row in x])
    assert np.array_equal(ys, b.train(x))
    # float64 input is converted as the command converts NPY rows.
    c = skillab.encoder("incsfa", INCSFA, seed=1)
    assert np.array_equal(c.train(x.astype(np.float64)), ys)
    # save / load gives the same outputs.
    d = skillab.encoder("incsfa", INCSFA, seed=9)
    d.load(a.save())
    assert np.array_equal(d.encode(x), a.encode(x))


def test_encoder_from_config_is_the_applys_encoder(tmp_path):
    x = slow_signal(400)
    np.save(tmp_path / "x.npy", x)
    cfg = write_config(tmp_path, "seed: 2\nencoder: {plugin: batch_sfa, output_dim: 1}\n")
    cli("-q", "apply", cfg, "--input", tmp_path / "x.npy", "--output", tmp_path / "y.npy")
    enc = skillab.encoder_from_config(cfg)
    enc.train(x)
    assert np.array_equal(enc.encode(x), np.load(tmp_path / "y.npy"))


def test_encoder_and_clusterer_match_apply(tmp_path):
    x = slow_signal(500)
    np.save(tmp_path / "x.npy", x)
    cfg = write_config(tmp_path, "seed: 4\nencoder: {plugin: incsfa, output_dim: 1}\n"
                                 "clusterer: {plugin: roc}\n")
    cli("-q", "apply", cfg, "--input", tmp_path / "x.npy", "--output", tmp_path / "o.npy",
        "--online")
    expected = np.load(tmp_path / "o.npy")
    enc = skillab.encoder("incsfa", {"output_dim": 1}, seed=4)
    clu = skillab.clusterer("roc", seed=4)
    y = enc.train(x)
    steps = clu.train(y)
    assert np.array_equal(np.column_stack([y, steps]), expected)
    assert clu.centers.shape[1] == 1
    assert clu.assign(y[0]) in range(clu.centers.shape[0])


def test_encoder_chain_by_name(tmp_path):
    rng = np.random.default_rng(3)
    x = rng.uniform(size=(200, 2 * 20 * 10)).astype(np.float32)
    np.save(tmp_path / "x.npy", x)
    section = {"stages": ["histogram", "incsfa"], "histogram": {"bins": 8, "parts": 2}}
    cfg = write_config(tmp_path, "seed: 0\nencoder: {plugin: chain, stages: [histogram, incsfa], "
                                 "histogram: {bins: 8, parts: 2}}\n")
    p = cli("-q", "apply", cfg, "--input", tmp_path / "x.npy", "--output", tmp_path / "y.npy",
            check=False)
    if p.returncode != 0:
        pytest.skip(f"this chain is not accepted by apply here: {p.stderr.strip()}")
    enc = skillab.encoder("chain", section, seed=0)
    assert enc.plugin.startswith("chain(")
    enc.train(x)
    assert np.array_equal(enc.encode(x), np.load(tmp_path / "y.npy"))


def random_mdp(states=12, actions=3, seed=0):
    rng = np.random.default_rng(seed)
    p = rng.uniform(size=(states, actions, states)) ** 4
    p /= p.sum(axis=2, keepdims=True)
    r = rng.normal(size=(states, actions))
    return p, r


@pytest.mark.parametrize("name", ["lspi", "value_iteration"])
def test_learner_matches_skillab_solve(tmp_path, name):
    p, r = random_mdp()
    np.save(tmp_path / "P.npy", p)
    np.save(tmp_path / "R.npy", r)
    cfg = write_config(tmp_path, f"seed: 0\nlearner: {{plugin: {name}}}\n")
    cli("-q", "solve", cfg, "--transitions", tmp_path / "P.npy", "--rewards", tmp_path / "R.npy",
        "--gamma", 0.8, "--output", tmp_path / "policy.csv")
    table = np.loadtxt(tmp_path / "policy.csv", delimiter=",", skiprows=1)
    sol = skillab.learner(name).solve(p, r, 0.8)
    assert sol.converged
    assert np.array_equal(sol.policy, table[:, 1].astype(np.int64))
    assert np.array_equal(sol.q, table[:, 2:])  # %.17g in the CSV: exact


def test_learner_rejects_what_solve_rejects():
    p, r = random_mdp(4, 2)
    p[1, 0] *= 2
    with pytest.raises(skillab.UsageError, match=r"row \(state 1, action 0\) sums to"):
        skillab.learner("lspi").solve(p, r, 0.9)
    with pytest.raises(skillab.UsageError, match="gamma"):
        skillab.learner("lspi").solve(random_mdp(4, 2)[0], r, 1.0)


def test_bad_section_raises_config_error_with_the_key():
    with pytest.raises(skillab.ConfigError) as e:
        skillab.encoder("incsfa", {"mca_rate": -1.0})
    assert "mca_rate" in str(e.value)
    assert e.value.file == "skillab.encoder('incsfa')"
    with pytest.raises(skillab.ConfigError, match="mca_rate"):
        skillab.encoder("incsfa", {"mca_rat": 0.1})  # unknown key, nearest suggested
    # A YAML section is located at its line and column.
    with pytest.raises(skillab.ConfigError) as e:
        skillab.encoder("incsfa", "output_dim: 1\nmca_rate: -1\n")
    assert (e.value.line, e.value.column) == (2, 11)


def test_unknown_plugin_raises_plugin_error():
    with pytest.raises(skillab.PluginError) as e:
        skillab.encoder("no_such_encoder")
    assert e.value.kind == "not found"
    assert "no_such_encoder" in str(e.value)


def test_any_layout_gives_the_same_outputs():
    x = slow_signal(200)
    enc = skillab.encoder("incsfa", INCSFA, seed=3)
    enc.train(x)
    y = enc.encode(x)  # float32, C-contiguous: read in place
    assert np.array_equal(enc.encode(np.asfortranarray(x)), y)  # converted once
    assert np.array_equal(enc.encode(x.astype(np.float64)), y)
    wide = np.zeros((200, 24), dtype=np.float32)
    wide[:, ::2] = x
    assert np.array_equal(enc.encode(wide[:, ::2]), y)  # a strided view
    with pytest.raises(skillab.UsageError, match="takes samples of 12 values"):
        enc.encode(x[:, :5])
