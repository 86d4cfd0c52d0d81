"""skillab.run() against `skillab run` on the same config and seed (Experiment 1 on the grid world):
the same summary, tables, abstractions and skills; and skillab.load_run() on the command's run."""

import csv
import json
import re

import numpy as np
import pytest

import skillab
from conftest import GRID, TOPPLE

# Wall-clock and memory figures differ between two runs of the same inputs; nothing else may.
VOLATILE = re.compile(r"(_seconds|_per_second|_rss_mb)$")


def stable(v):
    if isinstance(v, dict):
        return {k: stable(x) for k, x in v.items() if not VOLATILE.search(k)}
    if isinstance(v, list):
        return [stable(x) for x in v]
    return v


def test_summary_is_the_commands(grid_runs):
    r, cli_dir = grid_runs
    assert r.complete and r.exit_code == 0
    expected = json.loads((cli_dir / "summary.json").read_text())
    assert stable(r.summary) == stable(expected)
    assert r.summary["abstractions"], "the grid run learned no abstraction"


@pytest.mark.parametrize("name", ["metrics.csv", "samples.csv", "config.yaml", "overrides.yaml"])
def test_run_files_are_the_commands(grid_runs, name):
    r, cli_dir = grid_runs
    assert (r.dir / name).read_bytes() == (cli_dir / name).read_bytes()


def csv_columns(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def field(table, name):
    return np.asarray(table[name])


def test_metrics_and_samples_are_the_csv_as_arrays(grid_runs):
    r, _ = grid_runs
    for table, name in ((r.metrics, "metrics.csv"), (r.samples, "samples.csv")):
        rows = csv_columns(r.dir / name)
        assert len(table) == len(rows) > 0
        for col in rows[0]:
            values = field(table, col)
            for i in (0, len(rows) // 2, len(rows) - 1):
                text = rows[i][col]
                v = values[i]
                if isinstance(v, (str, np.str_)):
                    assert v == text
                elif text in ("", "nan"):
                    assert np.isnan(v)
                else:
                    assert v == (int(text) if values.dtype.kind == "i" else float(text)), (col, i)
    if not isinstance(r.metrics, np.ndarray):
        return  # pandas
    assert r.metrics.dtype["iteration"].kind == "i"
    assert r.samples.dtype["y0"].kind == "f"
    assert r.samples.dtype["phase"].kind == "U"


def test_config_and_paths(grid_runs):
    r, cli_dir = grid_runs
    assert r.config == skillab.compose(TOPPLE, GRID, seed=3)
    assert r.overrides == GRID + ["seed=3"]
    assert r.report is not None and r.report.name == "report.html"
    assert all(p.suffix == ".png" and p.parent.name == "figures" for p in r.figures)
    cli_figures = sorted(p.name for p in (cli_dir / "figures").glob("*.png"))
    assert [p.name for p in r.figures] == cli_figures
    assert r.log.exists()


def test_abstractions_are_the_saved_ones(grid_runs):
    r, cli_dir = grid_runs
    assert [a.id for a in r.abstractions] == [a["id"] for a in r.summary["abstractions"]]
    for a in r.abstractions:
        d = cli_dir / "abstractions" / f"abstraction_{a.id}"
        meta = json.loads((d / "abstraction.json").read_text())
        assert (a.option, a.encoder_plugin, a.input_dim, a.output_dim) == (
            meta["option"], meta["encoder_plugin"], meta["input_dim"], meta["output_dim"])
        assert np.array_equal(a.quantizer["low"], meta["quantizer"]["low"])
        assert np.array_equal(a.centers, np.array(meta["centers"]))
        # The loaded encoder holds exactly the saved state.
        assert a.encoder.save() == (d / "encoder.bin").read_bytes()
        assert a.clusterer.save() == (d / "clusterer.bin").read_bytes()


def test_the_run_is_loaded_from_the_commands_directory(grid_runs):
    r, cli_dir = grid_runs
    c = skillab.load_run(cli_dir)
    assert stable(c.summary) == stable(r.summary)
    assert len(c.skills) == len(r.skills) and len(c.abstractions) == len(r.abstractions)


def test_load_run_refuses_an_incomplete_run(tmp_path):
    (tmp_path / "INCOMPLETE").write_text("This run did not complete: it failed.\n")
    with pytest.raises(skillab.Error, match="not a complete run: This run did not complete"):
        skillab.load_run(tmp_path)
    with pytest.raises(skillab.UsageError, match="no such run directory"):
        skillab.load_run(tmp_path / "missing")


def test_run_refuses_an_existing_run_and_a_bad_config(grid_runs, tmp_path):
    r, _ = grid_runs
    with pytest.raises(skillab.UsageError, match="already holds a run"):
        skillab.run(TOPPLE, GRID, out=r.dir)
    out = tmp_path / "never"
    with pytest.raises(skillab.ConfigError) as e:
        skillab.run(TOPPLE, GRID + ["curiosity.delta=-1"], out=out)
    assert e.value.override == "curiosity.delta=-1"
    assert not out.exists()  # checked before anything is written


def test_tables_without_and_with_pandas(grid_runs):
    r, _ = grid_runs
    t = skillab.read_table(r.dir / "metrics.csv", pandas=False)
    assert isinstance(t, np.ndarray) and t.dtype.names[0] == "iteration"
    try:
        import pandas  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match="pandas is not installed"):
            skillab.read_table(r.dir / "metrics.csv", pandas=True)
    else:
        df = skillab.read_table(r.dir / "metrics.csv", pandas=True)
        assert list(df.columns) == list(t.dtype.names) and len(df) == len(t)
