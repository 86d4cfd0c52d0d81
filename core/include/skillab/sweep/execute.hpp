// Running the jobs of a sweep: each job is its own process (`RUNNER run --out
// DIR --no-progress BASE overrides...`), in its own process group, with stdout
// and stderr in DIR/console.log and its outcome in DIR/status.json. A crash or
// a bad value in one job is recorded and never stops the others.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "skillab/json.hpp"
#include "skillab/process.hpp"
#include "skillab/sweep/spec.hpp"
#include "skillab/sweep/sweep_export.hpp"

namespace skillab::sweep {

/// File names inside a job directory written by the sweep (the run writes the
/// rest).
inline constexpr const char* kStatusFile = "status.json";
inline constexpr const char* kConsoleFile = "console.log";

/// A job's outcome as recorded in its status.json.
struct RunStatus {
  /// "missing" (never started), "running", "ok", "failed", "interrupted".
  std::string status = "missing";
  int exit_code = -1;  ///< the run's exit code; -1 when it did not exit normally
  int signal = 0;      ///< the signal that ended it, 0 if none
  double wall_seconds = 0;
  std::string started, finished;  ///< ISO 8601 UTC
  std::string host;
  std::string error;      ///< the last line the run printed, for failed runs
  std::string slurm_job;  ///< "<array job>_<task>" when run as a Slurm array task
  int pid = 0;            ///< the run's process while it runs (0: unknown)
  json to_json() const;
  static RunStatus from_json(const json& j);
};

/// The status of job `i` ("missing" when there is no readable status file). A "running" status
/// whose process was on this host and is gone (the sweep that ran it was killed) reads as
/// "interrupted", so --resume runs the job again.
SKILLAB_SWEEP_EXPORT RunStatus read_status(const Sweep& sweep, std::size_t i);

/// True when the process recorded in a "running" status still runs on this host as that job.
SKILLAB_SWEEP_EXPORT bool job_process_alive(const RunStatus& status,
                                            const std::filesystem::path& job_dir);
void write_status(const std::filesystem::path& job_dir, const RunStatus& status);

/// The jobs whose status is not "ok", in job order.
SKILLAB_SWEEP_EXPORT std::vector<std::size_t> pending_jobs(const Sweep& sweep);

/// The threads each of `workers` parallel jobs gets on this machine: its share of the cores the
/// process may use, at least 1.
int threads_per_job(int workers);

struct RunOptions {
  int workers = 1;                ///< parallel processes (at least 1)
  bool progress = false;          ///< draw a progress line on stderr (for terminals)
  bool log_each = true;           ///< log a line per finished job when not drawing progress
  double kill_grace_seconds = 5;  ///< after SIGINT/SIGTERM: SIGTERM to the runs, then SIGKILL
};

struct RunReport {
  std::size_t ok = 0, failed = 0, interrupted = 0;
  bool stopped = false;  ///< a SIGINT / SIGTERM / SIGHUP stopped the sweep
  int stop_signal = 0;
  int last_exit_code = 0;  ///< exit code of the last job that finished (for single-job tasks)
  double wall_seconds = 0;
};

/// Runs the given jobs (indices into sweep.jobs) with up to `workers` at once.
/// Each job's directory is emptied before it starts. A job's process gets SIGTERM when the
/// process running this dies (PR_SET_PDEATHSIG), so no job outlives a killed sweep. On SIGINT,
/// SIGTERM or SIGHUP no new job starts, running jobs get SIGTERM (SIGKILL after the grace period or
/// on a second signal) and are marked "interrupted"; finished jobs are left as they are. Signals
/// are blocked in the calling thread while this runs.
SKILLAB_SWEEP_EXPORT RunReport run_jobs(const Sweep& sweep, const std::vector<std::size_t>& jobs,
                                        const RunOptions& opt);

/// "2h05m", "3m20s", "12s".
SKILLAB_SWEEP_EXPORT std::string format_duration(double seconds);

/// Current UTC time as ISO 8601 ("2026-01-02T03:04:05Z").
std::string utc_now();

}  // namespace skillab::sweep
