"""Runs as Python objects: skillab.run(), skillab.load_run() and the Run they return."""

import csv
import json
from pathlib import Path

import numpy as np

from . import _skillab

__all__ = ["Run", "run", "load_run", "load_skill", "load_abstraction", "read_table"]


def _pandas():
    try:
        import pandas  # noqa: F401
    except ImportError:
        return None
    return pandas


def _column(values):
    """A CSV column as the narrowest of int64, float64 (empty cells are NaN) or str."""
    try:
        return np.array(values, dtype=np.int64)
    except (ValueError, OverflowError):
        pass
    try:
        return np.array([v if v != "" else "nan" for v in values], dtype=np.float64)
    except ValueError:
        return np.array(values, dtype=str)


def read_table(path, pandas=None):
    """A CSV file of a run (metrics.csv, samples.csv, evaluation.csv, ...) as a numpy structured
    array with one field per column (int64, float64 or str, whichever holds every value), or as a
    pandas DataFrame when pandas is installed (pandas=None) or asked for (pandas=True)."""
    path = Path(path)
    pd = _pandas() if pandas in (None, True) else None
    if pandas is True and pd is None:
        raise ImportError("pandas is not installed (pandas=True was given)")
    if pd is not None:
        return pd.read_csv(path)
    with open(path, newline="") as f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            raise _skillab.Error(f"{path}: the file is empty (no header line)") from None
        rows = list(reader)
    for i, r in enumerate(rows):
        if len(r) != len(header):
            raise _skillab.Error(
                f"{path}:{i + 2}: {len(r)} values, the header has {len(header)} columns")
    cols = list(zip(*rows)) if rows else [() for _ in header]
    arrays = [_column(list(c)) for c in cols]
    dtype = [(name, a.dtype) for name, a in zip(header, arrays)]
    out = np.empty(len(rows), dtype=dtype)
    for name, a in zip(header, arrays):
        out[name] = a
    return out


def _find_config(path):
    """The config.yaml of the run a saved abstraction or skill belongs to."""
    p = Path(path).resolve()
    for d in [p, *p.parents][:5]:
        if (d / "config.yaml").is_file() and (d / "abstractions").is_dir():
            return d / "config.yaml"
    raise _skillab.UsageError(
        f"{path}: no run directory (with config.yaml) above it; pass config= (the config its "
        "encoder and clusterer were made with)")


def load_abstraction(path, config=None, overrides=()):
    """A saved abstraction directory (abstraction.json, encoder.bin, clusterer.bin) with its encoder
    and clusterer loaded, made from `config` (default: the config.yaml of the run it is in)."""
    config = str(config) if config is not None else str(_find_config(path))
    abstractions, _ = _skillab._load_set(str(path), config, list(overrides))
    if len(abstractions) != 1:
        raise _skillab.UsageError(f"{path}: holds {len(abstractions)} abstractions, not one")
    return abstractions[0]


def load_skill(path, config=None, overrides=()):
    """A saved skill directory (skill.json and its abstraction/), ready to act."""
    config = str(config) if config is not None else str(_find_config(path))
    _, skills = _skillab._load_set(str(path), config, list(overrides))
    if len(skills) != 1:
        raise _skillab.UsageError(f"{path}: holds {len(skills)} skills, not one")
    return skills[0]


class Run:
    """A run directory as `skillab run` (or skillab.run()) leaves it.

    summary, config and overrides are dicts and lists; metrics and samples tables (numpy structured
    arrays, or pandas DataFrames when pandas is installed); abstractions and skills objects (their
    encoders loaded); figures, report and log paths."""

    def __init__(self, directory, exit_code=None):
        self.dir = Path(directory)
        self.exit_code = exit_code
        self._cache = {}

    def __repr__(self):
        state = "complete" if self.complete else "INCOMPLETE"
        return f"<skillab.Run {str(self.dir)!r} ({state})>"

    def _cached(self, key, make):
        if key not in self._cache:
            self._cache[key] = make()
        return self._cache[key]

    @property
    def complete(self):
        """False while INCOMPLETE is in the directory (a run that is going, failed or was
        stopped)."""
        return not (self.dir / "INCOMPLETE").exists()

    @property
    def incomplete_reason(self):
        f = self.dir / "INCOMPLETE"
        return f.read_text().strip() if f.exists() else None

    @property
    def config_path(self):
        return self.dir / "config.yaml"

    @property
    def summary(self):
        """summary.json as a dict."""
        return self._cached("summary", lambda: json.loads((self.dir / "summary.json").read_text()))

    @property
    def config(self):
        """The resolved config (config.yaml) as a dict."""
        return self._cached("config", lambda: _skillab.load_yaml(str(self.config_path)))

    @property
    def overrides(self):
        """The overrides the run was given (overrides.yaml), as a list."""
        f = self.dir / "overrides.yaml"

        def load():
            return (_skillab.load_yaml(str(f)) or []) if f.exists() else []
        return self._cached("overrides", load)

    @property
    def metrics(self):
        """metrics.csv: one row per curiosity iteration."""
        return self._cached("metrics", lambda: read_table(self.dir / "metrics.csv"))

    @property
    def samples(self):
        """samples.csv: one row per step (cell, action, feature outputs, ground truth)."""
        return self._cached("samples", lambda: read_table(self.dir / "samples.csv"))

    def table(self, name, pandas=None):
        """Any CSV of the run by its path inside the run directory ("metrics", "samples",
        "abstractions/abstraction_1/evaluation", ...)."""
        p = self.dir / name
        if p.suffix != ".csv":
            p = p.with_name(p.name + ".csv")
        return read_table(p, pandas=pandas)

    def evaluation(self, abstraction_id=1, random_walk=False):
        """The evaluation steps of an abstraction (evaluation.csv, or the random walk's)."""
        name = "evaluation_random_walk.csv" if random_walk else "evaluation.csv"
        return read_table(self.dir / "abstractions" / f"abstraction_{abstraction_id}" / name)

    def _loaded(self):
        def load():
            if not (self.dir / "abstractions").is_dir():
                return [], []
            if not any((self.dir / "abstractions").glob("abstraction_*")):
                return [], []
            return _skillab._load_set(str(self.dir), str(self.config_path), [])
        return self._cached("loaded", load)

    @property
    def abstractions(self):
        """The run's abstractions (abstractions/abstraction_<id>), encoders loaded."""
        return list(self._loaded()[0])

    @property
    def skills(self):
        """The run's skills (skills/skill_<id>), ready to act (skill.act, skill.run)."""
        return list(self._loaded()[1])

    def abstraction(self, id):
        for a in self.abstractions:
            if a.id == id:
                return a
        raise KeyError(f"{self.dir}: no abstraction {id}")

    def skill(self, id):
        for s in self.skills:
            if s.id == id:
                return s
        raise KeyError(f"{self.dir}: no skill {id}")

    @property
    def figures(self):
        """The figures (figures/*.png), sorted."""
        return sorted((self.dir / "figures").glob("*.png"))

    @property
    def report(self):
        """report.html, or None when it was not written."""
        p = self.dir / "report.html"
        return p if p.exists() else None

    @property
    def log(self):
        return self.dir / "run.log"


def run(config, overrides=(), out=None, seed=None, overwrite=False, quiet=False):
    """Runs an experiment in this process, as `skillab run CONFIG overrides --out OUT --seed SEED`
    does (the same checks, files and results), and returns its Run. out defaults to
    runs/<config>-<date>-<time>; overwrite=True is --overwrite; quiet=True shows only warnings on
    the terminal (run.log gets everything). A bad config raises ConfigError before anything is
    written; a run that ends with a non-zero exit code raises Error."""
    if isinstance(overrides, str):
        overrides = [overrides]
    directory, code = _skillab._run(str(config), [str(o) for o in overrides],
                                    None if out is None else str(out), seed, overwrite, quiet)
    r = Run(directory, exit_code=code)
    if code != 0:
        raise _skillab.Error(f"the run in {directory} ended with exit code {code} (see "
                             f"{r.log}): {r.incomplete_reason}")
    return r


def load_run(directory, allow_incomplete=False):
    """Opens a finished run directory. An incomplete one (INCOMPLETE present) raises Error with the
    reason it gives, unless allow_incomplete."""
    d = Path(directory)
    if not d.is_dir():
        raise _skillab.UsageError(f"{d}: no such run directory")
    r = Run(d)
    if not r.complete and not allow_incomplete:
        raise _skillab.Error(f"{d} is not a complete run: {r.incomplete_reason}")
    if not (d / "summary.json").exists() and not allow_incomplete:
        raise _skillab.Error(f"{d} holds no summary.json: not a run directory")
    return r
