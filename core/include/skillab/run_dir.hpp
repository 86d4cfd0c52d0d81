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

class ConfigNode;

/// The marker a run keeps in its directory until it has finished.
inline constexpr const char* kIncompleteMarker = "INCOMPLETE";

/// The local time as strftime `format` gives it ("%Y-%m-%d %H:%M:%S" in run.log and INCOMPLETE).
SKILLAB_EXPORT std::string local_time_text(const char* format = "%Y-%m-%d %H:%M:%S");

/// A run's directory when none is given: runs/<config's stem>-<YYYYmmdd-HHMMSS>.
SKILLAB_EXPORT std::filesystem::path default_run_dir(const std::filesystem::path& config);

/// overrides.yaml: the overrides as given, a YAML list of strings ("[]" when there are none).
SKILLAB_EXPORT std::string overrides_yaml(const std::vector<std::string>& overrides);

/// Whether `name` is write_file_atomic's temporary `<base>.tmp.<pid>` (one a killed process can
/// leave behind); `base`, when given, receives the name it was written for.
SKILLAB_EXPORT bool is_atomic_temporary(const std::string& name, std::string* base = nullptr);

/// Whether `name` (a file name inside a run directory) is one that a run writes (and so one that
/// overwriting may remove): config.yaml, overrides.yaml, run.log, metrics.csv, samples.csv,
/// summary.json, report.html, figures/, abstractions/, skills/, INCOMPLETE, checkpoint.bin, any
/// *.partial and the temporary `<one of these>.tmp.<pid>` a kill left;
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

/// A path the run will read (`abstractions.load`), and where the config names it ("F:L:C" or the
/// override).
struct RunInput {
  std::filesystem::path path;
  std::string where;
};

/// The paths a resolved config's run reads: every entry of `abstractions.load`.
SKILLAB_EXPORT std::vector<RunInput> run_inputs(const ConfigNode& root);

/// Why `path` (a file, or a directory with everything in it) cannot be removed by this process:
/// the first entry whose directory this process may not change (or list), as "P: permission
/// denied"-like text; empty when all of it can be removed. Symbolic links are not followed.
SKILLAB_EXPORT std::string removal_blocker(const std::filesystem::path& path);
/// The file names of `paths` for a message: the first `most`, then how many more.
SKILLAB_EXPORT std::string names_of(const std::vector<std::filesystem::path>& paths,
                                    std::size_t most = 5);

/// Makes `out` ready for a run: creates it, or (with `overwrite`) removes a previous run's files
/// from it (all but run.lock: take the directory's RunDirLock first, run_dir_lock.hpp). Throws
/// RunDirError for a path that is not a directory, a directory that already holds a run without
/// `overwrite`, one that holds anything but a run's files with it, one holding one of `inputs`
/// (the run would delete what it is about to read), and one holding a file that cannot be removed
/// (checked for every file before the first is removed: nothing is removed then);
/// std::runtime_error when listing or removing fails.
SKILLAB_EXPORT void prepare_run_dir(const std::filesystem::path& out, bool overwrite,
                                    const RunDirNames& names = {},
                                    const std::vector<RunInput>& inputs = {});

}  // namespace skillab
