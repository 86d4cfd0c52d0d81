"""skillab.run() takes its run directory's lock as `skillab run` does: into the directory of a run
that is still going it is refused, naming the holder, and changes nothing."""

import os
import signal
import subprocess
import time

import pytest

import skillab
from conftest import GRID, TOPPLE, skillab_bin


def files_of(d):
    return {p.relative_to(d): p.read_bytes() for p in d.rglob("*") if p.is_file()}


def test_run_into_a_running_runs_directory_is_refused(tmp_path):
    out = tmp_path / "held"
    env = dict(os.environ, SKILLAB_CACHE_DIR=str(tmp_path / "cache"))
    first = subprocess.Popen(
        [str(skillab_bin()), "run", str(TOPPLE), *GRID, "output.figures=false",
         "curiosity.delta=1e-12", "curiosity.max_samples=1000000000", "--no-progress",
         "--out", str(out)],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    try:
        deadline = time.time() + 60
        while time.time() < deadline and "joins the internal state set" not in (
                (out / "run.log").read_text() if (out / "run.log").exists() else ""):
            time.sleep(0.05)
        first.send_signal(signal.SIGSTOP)  # its files stand still
        assert (out / "run.lock").read_text().startswith(f"pid {first.pid}\n")
        before = files_of(out)
        for overwrite in (False, True):
            with pytest.raises(skillab.UsageError,
                               match=rf"is in use by another run: process {first.pid} "
                                     r"\(skillab run on host .*, started 20.*choose another out"):
                skillab.run(TOPPLE, GRID, out=out, overwrite=overwrite, quiet=True)
        assert files_of(out) == before
    finally:
        first.kill()
        first.wait()
