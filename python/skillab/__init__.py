"""skillab from Python: run experiments, read their runs as arrays, use plugins and worlds.

    import skillab
    run = skillab.run("configs/experiment/topple.yaml",
                      ["simulator=grid", "renderer=sketch", "roadmap=grid_trm"], out="runs/t1")
    run.summary["abstractions"][0]["match"]      # the summary.json as a dict
    run.metrics, run.samples                      # numpy structured arrays (pandas if installed)
    skill = run.skills[0]
    w = skillab.World(run.config_path)
    obs = w.reset(seed=1)                         # (cameras, height, width) float32
    episode = skill.run(w)

The heavy lifting is the C++ core (the extension `skillab._skillab`); errors are skillab.ConfigError
(with file, line, column), skillab.PluginError and skillab.UsageError, all skillab.Error.
"""

import os as _os
from pathlib import Path as _Path


def _add_plugin_dirs():
    # The build tree: the package in build/python/skillab, the plugins in build/lib/skillab/plugins.
    # An install: the package in <prefix>/lib/python3.X/dist-packages/skillab, the plugins in
    # <prefix>/lib/skillab/plugins (the core also searches the prefix it was configured for).
    # Appended to SKILLAB_PLUGIN_PATH, so directories already there keep their precedence.
    here = _Path(__file__).resolve().parent
    candidates = [here.parent.parent / "lib" / "skillab" / "plugins",
                  here.parents[2] / "skillab" / "plugins"]
    paths = [p for p in _os.environ.get("SKILLAB_PLUGIN_PATH", "").split(":") if p]
    for d in candidates:
        if d.is_dir() and str(d) not in paths:
            paths.append(str(d))
            break
    if paths:
        _os.environ["SKILLAB_PLUGIN_PATH"] = ":".join(paths)


_add_plugin_dirs()

from ._skillab import (  # noqa: E402
    ACTIONS,
    LABELS,
    Abstraction,
    Clusterer,
    ConfigError,
    Encoder,
    Error,
    Learner,
    PluginError,
    Skill,
    Solution,
    UsageError,
    World,
    __version__,
    clusterer,
    clusterer_from_config,
    compose,
    config_yaml,
    encoder,
    encoder_from_config,
    learner,
    learner_from_config,
    load_yaml,
    parse_yaml,
    plugin_search_paths,
    plugins,
    set_log_level,
    validate,
)
from ._run import Run, load_abstraction, load_run, load_skill, read_table, run  # noqa: E402

__all__ = [
    "ACTIONS", "LABELS", "Abstraction", "Clusterer", "ConfigError", "Encoder", "Error", "Learner",
    "PluginError", "Run", "Skill", "Solution", "UsageError", "World", "__version__", "clusterer",
    "clusterer_from_config", "compose", "config_yaml", "encoder", "encoder_from_config", "learner",
    "learner_from_config", "load_abstraction", "load_run", "load_skill", "load_yaml", "parse_yaml",
    "plugin_search_paths", "plugins", "read_table", "run", "set_log_level", "validate",
]
