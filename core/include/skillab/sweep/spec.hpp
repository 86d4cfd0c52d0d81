// Sweep specifications: what to run. A spec is a base experiment config,
// overrides common to every run, and axes (a grid axis is one key with a list
// of values; a zip axis is several keys whose lists go together). Expanding a
// spec gives the jobs: the Cartesian product of the axes, first axis slowest,
// last axis fastest, numbered from 0 in that order. The numbering is the job's
// directory name and its Slurm array index, so it must never depend on anything
// but the spec.
//
// Two forms give the same spec:
//   command line (Hydra style):   skillab sweep CONFIG curiosity.delta=0.2,0.3
//   'seed=range(0,3)' YAML file:                    skillab sweep SPEC.yaml
//       name: topple_delta          # optional; default: the file's stem
//       base: ../experiment/topple.yaml
//       overrides: [simulator=grid] # or a map {simulator: grid}
//       grid: {curiosity.delta: [0.2, 0.3]}
//       zip: {encoder: [incsfa, batch_sfa], encoder.output_dim: [1, 2]}   # or
//       a list of such maps seeds: range(0, 3)          # or [0, 1, 2], or a
//       count (3 means 0, 1, 2) resources: {partition: short, time: "00:30:00",
//       cpus_per_task: 1, mem: 2G} plot_metrics: [abstractions_frozen,
//       "skills.*.success_rate"]
// Axis order in a file: grid keys in file order, then zip groups, then seeds.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "skillab/json.hpp"
#include "skillab/sweep/sweep_export.hpp"

namespace skillab::sweep {

/// Slurm resources of each array task (empty / 0 = not set, the cluster's
/// default applies).
struct SKILLAB_SWEEP_EXPORT Resources {
  std::string partition, time, mem, account, qos, gres, constraint;
  int cpus_per_task = 0;
  int max_parallel = 0;            ///< array throttle (`--array=0-9%4`); 0 = none
  std::vector<std::string> extra;  ///< further sbatch options, verbatim ("--exclusive")
  /// Fields set in `over` replace ours.
  void merge(const Resources& over);
  json to_json() const;
  static Resources from_json(const json& j);
};

struct Axis {
  std::vector<std::string> keys;                 ///< override key paths (one for a grid axis)
  std::vector<std::string> prefixes;             ///< per key: "", "+" or "++"
  std::vector<std::vector<std::string>> values;  ///< values[position][key], override value texts
  std::size_t size() const { return values.size(); }
};

struct SweepSpec {
  std::string name;                 ///< empty: derived (see default_name)
  std::filesystem::path base;       ///< the experiment config
  std::filesystem::path spec_file;  ///< empty for the command-line form
  std::vector<std::string> common;  ///< overrides for every run
  std::vector<Axis> axes;           ///< expansion order: first slowest
  Resources resources;
  std::vector<std::string> plot_metrics;  ///< metric names or globs to plot; empty: all
};

struct Job {
  std::size_t index = 0;
  std::string dir;                     ///< directory name under the sweep root ("0003")
  std::vector<std::string> overrides;  ///< common ones, then the swept ones in axis order
  std::vector<std::pair<std::string, std::string>> values;  ///< swept key → value text
};

/// An expanded sweep as stored in its manifest (OUT/<name>/sweep.json).
struct SKILLAB_SWEEP_EXPORT Sweep {
  std::string name;
  std::filesystem::path root;       ///< OUT/<name>, absolute
  std::filesystem::path base;       ///< absolute
  std::filesystem::path spec_file;  ///< absolute, or empty
  std::filesystem::path runner;  ///< program started as `runner run --out DIR ... BASE overrides`
  std::vector<std::string> common;
  std::vector<std::string> params;  ///< swept keys, axis order
  struct AxisInfo {
    std::vector<std::string> keys;
    std::size_t size = 0;
  };
  std::vector<AxisInfo> axes;  ///< the axes' keys and sizes (for listings)
  std::string seed_param;      ///< "seed" when seeds are swept, else empty
  std::vector<Job> jobs;
  Resources resources;
  std::vector<std::string> plot_metrics;

  std::filesystem::path job_dir(std::size_t i) const { return root / jobs.at(i).dir; }
  json to_json() const;
  /// Reads a manifest; `root` is where it was found (the sweep may have been
  /// moved).
  static Sweep from_json(const json& j, const std::filesystem::path& root);
  static Sweep load(const std::filesystem::path& root);
};

/// The values of one override's value text: `a,b,c` (top-level commas;
/// brackets, braces and quotes protect theirs), `range(stop)`, `range(start,
/// stop[, step])` (stop excluded, as in Python and Hydra), `choice(a, b)`.
/// `is_sweep` tells whether the text was a sweep (a single value is not).
/// Throws ConfigError located at `where` (the override text) on a malformed
/// sweep.
std::vector<std::string> sweep_values(const std::string& value, const std::string& where,
                                      bool* is_sweep);

/// True when `file` is a sweep spec (a YAML map with `base:`, `grid:` or
/// `zip:`), false for an experiment config. Throws ConfigError when it cannot
/// be read.
bool is_spec_file(const std::filesystem::path& file);

/// Reads a YAML sweep spec. Throws ConfigError with file, line and column.
SweepSpec load_spec(const std::filesystem::path& file);

/// Adds command-line arguments to a spec: `k=v` is common to every run, `k=a,b`
/// or `k=range(..)` a grid axis appended last. A key the spec already has is
/// replaced in place (an axis by an axis, or fixed by a plain value); a key
/// inside a zip group cannot be replaced. Throws ConfigError.
void apply_cli(SweepSpec& spec, const std::vector<std::string>& args);

/// `target` is a spec file or an experiment config; `args` are command-line
/// overrides.
SKILLAB_SWEEP_EXPORT SweepSpec spec_from_args(const std::filesystem::path& target,
                                              const std::vector<std::string>& args);

/// The spec's name, or one derived from it: the spec file's stem, or the base
/// config's stem plus a hash of the overrides and axes (the same command gives
/// the same name, so --resume finds it).
std::string default_name(const SweepSpec& spec);

/// The most jobs a sweep may have.
inline constexpr std::size_t kMaxJobs = 1'000'000;

/// Number of jobs (product of the axis sizes; 1 without axes). Throws ConfigError when it is more
/// than kMaxJobs.
std::size_t job_count(const SweepSpec& spec);

/// The jobs in their stable order.
std::vector<Job> expand(const SweepSpec& spec);

/// "0003": zero-padded to at least 4 digits, more when `count` needs them.
std::string job_dir_name(std::size_t index, std::size_t count);

/// Expands `spec` into a sweep rooted at `out_dir`/<name>.
SKILLAB_SWEEP_EXPORT Sweep make_sweep(const SweepSpec& spec, const std::filesystem::path& out_dir,
                                      const std::filesystem::path& runner);

/// The job list as `--dry-run` prints it.
SKILLAB_SWEEP_EXPORT std::string describe(const Sweep& sweep);

}  // namespace skillab::sweep
