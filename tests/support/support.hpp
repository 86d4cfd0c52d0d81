// What the tests share (the skillab_test_support library): temporary directories, the skillab
// program built beside the test, and running a shell command with its output captured.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace skillab::test {

/// A fresh directory under the system temp dir (named <prefix>-XXXXXX), removed with everything
/// in it when the object dies, unless SKILLAB_KEEP_TEST_DIRS is set.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "skillab-test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  /// Writes `content` to path / `rel` (creating directories) and returns that path.
  std::filesystem::path write(const std::string& rel, const std::string& content) const;

  std::filesystem::path path;
};

/// build/bin/skillab: the program next to the running test binary (both live in build/bin).
std::filesystem::path skillab_binary();

/// Whether the grid world's run plugins (grid, sketch, grid_trm, incsfa, roc, lspi) are built
/// beside skillab_binary(), in build/lib/skillab/plugins.
bool grid_plugins_built();

/// A whole file's text ("" if it cannot be read).
std::string read_text(const std::filesystem::path& file);

/// The rows of a CSV file whose cells hold no commas or quotes (the run's own tables), each split
/// at the commas; the header is the first row. Empty if the file cannot be read.
std::vector<std::vector<std::string>> read_csv(const std::filesystem::path& file);

struct ShellResult {
  int exit_code = -1;  ///< the command's exit status; -1 if it did not exit normally
  std::string output;  ///< stdout and stderr together
};

/// Runs `command` with /bin/sh, stderr joined to stdout.
ShellResult run_shell(const std::string& command);

}  // namespace skillab::test
