// Gathering a sweep's results: results.csv (one row per job), summary.csv
// (grouped over seeds), plots (scripts/plot_sweep.py) and index.html, all in
// the sweep's root directory.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "skillab/json.hpp"
#include "skillab/sweep/spec.hpp"
#include "skillab/sweep/sweep_export.hpp"

namespace skillab::sweep {

/// Leaves of a JSON document with dotted keys ("skills.0.success_rate"). Arrays
/// longer than `max_array` (per-step data, not headline numbers) and anything
/// deeper than 8 levels are skipped.
std::vector<std::pair<std::string, json>> flatten_json(const json& j, std::size_t max_array = 32);

struct ResultsTable {
  /// job, the swept keys, status, exit_code, wall_seconds, error, then
  /// summary.json's keys in order of first appearance (renamed "summary.<key>"
  /// if they clash with a column before them; a key equal to a swept key is
  /// left out, the swept value being the one that was set).
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  ///< cells as written; "" for absent
  /// Numeric columns that are results (wall_seconds and summary.json numbers
  /// and booleans).
  std::vector<std::string> metrics;
  std::size_t column(const std::string& name) const;  ///< index, or npos
};

/// Reads every job's status.json and summary.json (robustly: a missing or
/// malformed file gives empty cells and a warning in `warnings`).
ResultsTable build_results(const Sweep& sweep, std::vector<std::string>* warnings = nullptr);

/// One group of runs that differ only in their seed, for one metric.
struct GroupStat {
  std::vector<std::string> group;  ///< values of the swept keys other than the seed
  std::string metric;
  std::size_t runs = 0;  ///< jobs in the group
  std::size_t n = 0;     ///< ok jobs with a value for this metric
  double mean = 0, std = 0, min = 0,
         max = 0;  ///< std: sample standard deviation (n − 1); 0 if n < 2
};

/// Groups the ok rows over seeds (groups in order of first appearance), for
/// every metric.
std::vector<GroupStat> summarize(const Sweep& sweep, const ResultsTable& table);

/// RFC 4180 CSV.
std::string to_csv(const std::vector<std::string>& columns,
                   const std::vector<std::vector<std::string>>& rows);

/// summary.csv's columns and rows: the non-seed swept keys, metric, runs, n,
/// mean, std, min, max.
std::pair<std::vector<std::string>, std::vector<std::vector<std::string>>> summary_table(
    const Sweep& sweep, const std::vector<GroupStat>& stats);

struct CollectOptions {
  bool plots = true;
  std::string python = "/usr/bin/python3";  ///< SKILLAB_PYTHON overrides
};

struct CollectReport {
  std::size_t jobs = 0, ok = 0, failed = 0, interrupted = 0, running = 0, missing = 0;
  std::vector<std::string> plots;  ///< PNG files written (relative to the sweep root)
  std::vector<std::string> warnings;
};

/// Writes results.csv, summary.csv, plots/*.png and index.html into the sweep
/// root.
SKILLAB_SWEEP_EXPORT CollectReport collect(const Sweep& sweep, const CollectOptions& opt = {});

/// Metrics plotted when a spec names none (globs; those that exist): the pipeline's headline
/// numbers. When none of them exists every numeric metric is plotted (at most 40).
extern const std::vector<std::string> kHeadlineMetrics;

/// Glob match on dotted keys: `*` and `?` stay within one key ("skills.*.success_rate" matches
/// "skills.0.success_rate", not "skills.0.labels.x.success_rate").
bool glob_match(const std::string& pattern, const std::string& name);

}  // namespace skillab::sweep
