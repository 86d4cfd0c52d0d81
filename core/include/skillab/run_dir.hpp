// A run's output directory: what a run writes into it, and making it ready for a new run without
// losing anything that is not a run's own file. Shared by the `skillab run` command and the Python
// module's skillab.run(), which differ only in how the two settings are spelled.
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>
#include "skillab/export.hpp"

namespace skillab {

/// The marker a run keeps in its directory until it has finished.
inline constexpr const char* kIncompleteMarker = "INCOMPLETE";

/// The local time as strftime `format` gives it ("%Y-%m-%d %H:%M:%S" in run.log and INCOMPLETE).
SKILLAB_EXPORT std::string local_time_text(const char* format = "%Y-%m-%d %H:%M:%S");

/// A run's directory when none is given: runs/<config's stem>-<YYYYmmdd-HHMMSS>.
SKILLAB_EXPORT std::filesystem::path default_run_dir(const std::filesystem::path& config);

/// overrides.yaml: the overrides as given, a YAML list of strings ("[]" when there are none).
SKILLAB_EXPORT std::string overrides_yaml(const std::vector<std::string>& overrides);

/// Whether `name` (a file name inside a run directory) is one that a run writes (and so one that
/// overwriting may remove): config.yaml, overrides.yaml, run.log, metrics.csv, samples.csv,
/// summary.json, report.html, figures/, abstractions/, skills/, INCOMPLETE and any *.partial;
/// also run.lock (RunDirLock), which overwriting keeps.
SKILLAB_EXPORT bool is_run_output(const std::filesystem::path& name);

/// The user's spelling of the two settings, for the messages: `--out` / `--overwrite` on the
/// command line, `out` / `overwrite=True` from Python.
struct RunDirNames {
  std::string out = "--out";
  std::string overwrite = "--overwrite";
};

/// A run directory that cannot be used as asked (the user's choice of directory; nothing was
/// removed).
class SKILLAB_EXPORT RunDirError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Makes `out` ready for a run: creates it, or (with `overwrite`) removes a previous run's files
/// from it (all but run.lock: take the directory's RunDirLock first, run_dir_lock.hpp). Throws
/// RunDirError for a path that is not a directory, a directory that already holds a run without
/// `overwrite`, and one that holds anything but a run's files with it; std::runtime_error when
/// listing or removing fails.
SKILLAB_EXPORT void prepare_run_dir(const std::filesystem::path& out, bool overwrite,
                                    const RunDirNames& names = {});

}  // namespace skillab
