// The entry points of an experiment run, used by `skillab run` and `skillab validate`.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "skillab/compose.hpp"
#include "skillab/pipeline/pipeline_export.hpp"

namespace skillab {

/// What `skillab run` hands to the pipeline.
struct RunRequest {
  ResolvedConfig config;  ///< composed, with overrides and --seed applied
  /// Exists; config.yaml and overrides.yaml are already written in it.
  std::filesystem::path out_dir;
  /// Draw a progress line on stderr (only when it is a terminal).
  bool progress = false;
  /// Go on from the checkpoint in out_dir (`skillab run --resume`): its config.yaml is
  /// `config`'s, and its run logs are kept.
  bool resume = false;
};

/// Checks everything a run would use without running it: top-level keys, every plugin section (by
/// creating the plugin), and the pipeline's own sections. With `complete`, every plugin section
/// must be present (what `run` needs); without, absent sections are skipped (a config for `apply`,
/// `solve` or `render` names only some). Throws ConfigError (with file, line, column) or
/// PluginError.
SKILLAB_PIPELINE_EXPORT void validate_experiment(const ResolvedConfig& config,
                                                 bool complete = true);

/// The plugin sections (simulator, renderer, ...) that `config` lacks for a full run.
SKILLAB_PIPELINE_EXPORT std::vector<std::string> missing_sections(const ResolvedConfig& config);

/// Runs the experiment and writes its outputs into request.out_dir. Returns the process exit code.
/// Throws ConfigError before anything runs when the config is invalid; PluginError when a plugin
/// cannot be loaded.
SKILLAB_PIPELINE_EXPORT int run_experiment(const RunRequest& request);

/// Whether run directory `dir` holds a checkpoint that `skillab run --resume` can go on from,
/// written under `config_yaml` (the run's config.yaml): throws std::runtime_error saying what is
/// missing or corrupt. Reads only.
SKILLAB_PIPELINE_EXPORT void check_resumable(const std::filesystem::path& dir,
                                             const std::string& config_yaml);

}  // namespace skillab
