// The lock a run holds on its directory, so that two runs never share one: an flock on
// <dir>/run.lock, taken before anything in the directory is changed and held for as long as the
// run's process lives (the kernel releases it when the process ends, also after SIGKILL). The file
// says who holds it: process id, program, host and start time. It stays in the directory after the
// run (removing it would let two runs lock two different files); a run's --overwrite keeps it.
#pragma once

#include <filesystem>
#include <string>

#include "skillab/export.hpp"
#include "skillab/run_dir.hpp"

namespace skillab {

/// The lock file inside a run directory.
inline constexpr const char* kRunLockFile = "run.lock";

/// An exclusive lock on one run directory, held until the object dies.
class SKILLAB_EXPORT RunDirLock {
 public:
  /// Creates `dir` when it does not exist and locks it for this process, writing this process as
  /// the holder (`program` names it: "skillab run", "skillab.run() (Python)"). Throws RunDirError
  /// when `dir` is not a directory or another process holds the lock (naming the directory and
  /// the holder's process id, program, host and start time; nothing is changed), and
  /// std::runtime_error when the lock file cannot be created or locked.
  RunDirLock(const std::filesystem::path& dir, const std::string& program,
             const RunDirNames& names = {});
  ~RunDirLock();
  RunDirLock(const RunDirLock&) = delete;
  RunDirLock& operator=(const RunDirLock&) = delete;

  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
  int fd_ = -1;
};

/// Removes everything in `dir` except its lock file (a sweep clearing a job's directory while it
/// holds the lock). Throws std::runtime_error naming what could not be removed.
SKILLAB_EXPORT void clear_run_dir(const std::filesystem::path& dir);

}  // namespace skillab
