"""Shared fixtures: the skillab program (the independent reference each binding is compared with),
the source tree, and one Experiment 1 run on the grid world made both ways."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

import skillab

SOURCE = Path(os.environ.get("SKILLAB_SOURCE_DIR", Path(__file__).resolve().parents[2]))
GRID = ["simulator=grid", "renderer=sketch", "roadmap=grid_trm"]
TOPPLE = SOURCE / "configs" / "experiment" / "topple.yaml"


def skillab_bin():
    b = os.environ.get("SKILLAB_BIN")
    if b:
        return Path(b)
    for cand in (SOURCE / "build" / "bin" / "skillab", shutil.which("skillab")):
        if cand and Path(cand).exists():
            return Path(cand)
    pytest.skip("the skillab program was not found (set SKILLAB_BIN)")


def cli(*args, check=True, cwd=None):
    """Runs the skillab program; returns the CompletedProcess (text)."""
    p = subprocess.run([str(skillab_bin()), *map(str, args)], capture_output=True, text=True,
                       cwd=cwd)
    if check and p.returncode != 0:
        raise AssertionError(f"skillab {' '.join(map(str, args))} exited {p.returncode}:\n"
                             f"{p.stdout}\n{p.stderr}")
    return p


def has_plugin(kind, name):
    """Whether a plugin file is in the search path (found by name, not opened: skillab.plugins()
    would dlopen every plugin of every search path, the install prefix's too)."""
    return any((Path(d) / f"skillab_{kind}_{name}.so").is_file()
               for d in skillab.plugin_search_paths())


@pytest.fixture(scope="session")
def grid_runs(tmp_path_factory):
    """Experiment 1 on the grid world, seed 3: once with skillab.run(), once with `skillab run`."""
    base = tmp_path_factory.mktemp("runs")
    py_dir, cli_dir = base / "python", base / "cli"
    r = skillab.run(TOPPLE, GRID, out=py_dir, seed=3, quiet=True)
    cli("-q", "run", TOPPLE, *GRID, "--seed", 3, "--out", cli_dir, "--no-progress")
    return r, cli_dir
