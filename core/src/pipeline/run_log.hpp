// The run logs written while an experiment runs (internal to the pipeline): metrics.csv (one row
// per curiosity iteration), samples.csv (one row per sample of the curiosity and skill phases),
// and the progress line on stderr. Also the number formatting every CSV of a run shares.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <Eigen/Core>

#include "skillab/types.hpp"

namespace skillab {
struct RunRequest;
}

namespace skillab::pipeline {

struct ExperimentState;
struct PipelineSettings;

/// A CSV file written to a temporary name (`<path>.partial`) and renamed into place when complete,
/// so a crashed run never leaves a CSV that looks finished. Rows go through a buffer.
class CsvFile {
 public:
  CsvFile() = default;
  /// Creates `<path>.partial` and writes the header line. Throws std::runtime_error.
  void open(const std::filesystem::path& path, const std::string& header);
  bool is_open() const { return out_.is_open(); }
  /// The row being written; end_row() terminates it.
  std::string& buf() { return buf_; }
  void end_row() {
    buf_ += '\n';
    if (buf_.size() > (1 << 16)) flush();
  }
  /// Writes what is buffered. Throws std::runtime_error naming the file when the write fails (a
  /// full disk, a file size limit): the file keeps its temporary name.
  void flush();
  /// Writes what is buffered, closes the file and renames it to its final name (no-op if never
  /// opened). Throws std::runtime_error, without renaming, when any write or the close failed.
  void commit();
  /// Writes what is buffered and returns the file's length, for a checkpoint (also written to the
  /// OS, so a killed process keeps it).
  std::uint64_t sync();
  /// Reopens `<path>.partial` of a checkpointed run, cut back to the `length` sync() returned, to
  /// write on after it. Throws std::runtime_error when the file is missing or shorter.
  void resume(const std::filesystem::path& path, std::uint64_t length);

 private:
  void check(const char* what);

  std::filesystem::path path_, tmp_;
  std::ofstream out_;
  std::string buf_;
};

/// `v` as `%.6g`, or nothing (an empty cell) when not finite: the format of every number in a
/// run's CSVs.
void append_num(std::string& s, double v);
void append_int(std::string& s, std::int64_t v);

/// Opens metrics.csv and (with output.samples_csv) samples.csv in the run directory.
void open_run_logs(const RunRequest& req, const PipelineSettings& settings, ExperimentState& st);

/// One samples.csv row (when the file is open); its step is the curiosity and skill samples so far.
/// `module`: the module whose output `y` is; `gate`: the frozen module that took the window (-1:
/// none); `y` null: no output.
void log_sample(const PipelineSettings& settings, ExperimentState& st, const char* phase,
                std::int64_t iteration, int option, GridCell cell, int action, int module,
                bool trained, int gate, const Eigen::VectorXd* y, double xi, double xi_s,
                const GroundTruth& gt);

/// One metrics.csv row for curiosity iteration `iteration` (after its window was gated or trained
/// on): `gated` is the id of the frozen module that took it (0: none).
void log_iteration(const PipelineSettings& settings, ExperimentState& st, std::int64_t iteration,
                   int option, int internal_action, int gated, double gate_error, double reward);

/// The progress line on stderr (at most every 200 ms unless `final`, which also ends the line).
void show_progress(ExperimentState& st, bool final);

}  // namespace skillab::pipeline
