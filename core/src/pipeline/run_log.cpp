// The run logs: metrics.csv, samples.csv and the progress line (see run_log.hpp).
#include "run_log.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "experiment_state.hpp"
#include "skillab/io.hpp"
#include "skillab/pipeline/settings.hpp"

namespace fs = std::filesystem;

namespace skillab::pipeline {

void CsvFile::open(const fs::path& path, const std::string& header) {
  path_ = path;
  tmp_ = path.string() + ".partial";
  out_.open(tmp_, std::ios::binary | std::ios::trunc);
  if (!out_)
    throw std::runtime_error("cannot write " + tmp_.string() + ": " + std::strerror(errno));
  out_ << header << '\n';
  check("write");
}

std::uint64_t CsvFile::sync() {
  flush();
  out_.flush();
  check("write");
  return static_cast<std::uint64_t>(out_.tellp());
}

void CsvFile::resume(const fs::path& path, std::uint64_t length) {
  path_ = path;
  tmp_ = path.string() + ".partial";
  std::error_code ec;
  // Killed after the logs were committed (during the figures): they go back under their
  // temporary names until the run completes again.
  if (!fs::exists(tmp_, ec) && fs::exists(path_, ec)) fs::rename(path_, tmp_, ec);
  const std::uintmax_t have = fs::file_size(tmp_, ec);
  if (ec || have < length)
    throw std::runtime_error("cannot resume " + path.filename().string() + ": " + tmp_.string() +
                             (ec ? " is missing (" + ec.message() + ")"
                                 : " holds " + std::to_string(have) + " bytes, the checkpoint " +
                                       std::to_string(length)));
  // The rows written after the checkpoint are written again by the resumed run.
  fs::resize_file(tmp_, length, ec);
  if (ec) throw std::runtime_error("cannot cut " + tmp_.string() + " back: " + ec.message());
  out_.open(tmp_, std::ios::binary | std::ios::app);
  if (!out_)
    throw std::runtime_error("cannot write " + tmp_.string() + ": " + std::strerror(errno));
}

void CsvFile::check(const char* what) {
  if (out_) return;
  const int err = errno;
  // The file stays under its temporary name: a truncated table never gets the final one.
  throw std::runtime_error("cannot " + std::string(what) + " " + path_.filename().string() + " (" +
                           tmp_.string() +
                           "): " + (err ? std::strerror(err) : "the stream reported an error") +
                           "; the file is incomplete");
}

void CsvFile::flush() {
  out_ << buf_;
  buf_.clear();
  check("write");
}

void CsvFile::commit() {
  if (!out_.is_open()) return;
  flush();
  out_.flush();
  check("write");
  out_.close();
  check("close");
  std::error_code ec;
  fs::rename(tmp_, path_, ec);
  if (ec)
    throw std::runtime_error("cannot rename " + tmp_.string() + " to " + path_.string() + ": " +
                             ec.message());
}

void append_num(std::string& s, double v) {
  char b[32];
  if (!std::isfinite(v)) return;  // not measured (e.g. ξ of a gated step): an empty cell
  std::snprintf(b, sizeof b, "%.6g", v);
  s += b;
}

void append_int(std::string& s, std::int64_t v) { s += std::to_string(v); }

void open_run_logs(const RunRequest& req, const PipelineSettings& settings, ExperimentState& st) {
  const fs::path& out = req.out_dir;
  st.metrics.open(
      out / "metrics.csv",
      "iteration,option,option_name,action,gated,gate_error,xi,xi_smoothed,reward,epsilon,"
      "modules,samples");
  if (settings.output.samples_csv) {
    std::string h = "step,phase,iteration,option,cell_x,cell_y,action,module,trained,gate";
    for (int j = 0; j < 3; ++j) h += ",y" + std::to_string(j);
    h += ",xi,xi_smoothed";
    for (auto n : kLabelNames) {
      h += ',';
      h += n;
    }
    st.samples_csv.open(out / "samples.csv", h);
  }
}

void log_sample(const PipelineSettings& settings, ExperimentState& st, const char* phase,
                std::int64_t iteration, int option, GridCell cell, int action, int module,
                bool trained, int gate, const Eigen::VectorXd* y, double xi, double xi_s,
                const GroundTruth& gt) {
  if (!st.samples_csv.is_open()) return;
  std::string& s = st.samples_csv.buf();
  append_int(s, st.samples + st.skill_samples);
  s += ',';
  s += phase;
  s += ',';
  append_int(s, iteration);
  s += ',';
  s += csv_field(settings.options[static_cast<std::size_t>(option)].name);
  s += ',';
  append_int(s, cell.x);
  s += ',';
  append_int(s, cell.y);
  s += ',';
  s += action < 0 ? std::string("none") : std::string(action_name(static_cast<Action>(action)));
  s += ',';
  append_int(s, module);
  s += trained ? ",1," : ",0,";
  append_int(s, gate);
  for (int j = 0; j < 3; ++j) {
    s += ',';
    if (y && j < y->size()) append_num(s, (*y)(j));
  }
  s += ',';
  append_num(s, xi);
  s += ',';
  append_num(s, xi_s);
  for (std::size_t l = 0; l < kLabelNames.size(); ++l) s += label_value(gt, l) ? ",1" : ",0";
  st.samples_csv.end_row();
}

void log_iteration(const PipelineSettings& settings, ExperimentState& st, std::int64_t iteration,
                   int option, int internal_action, int gated, double gate_error, double reward) {
  std::string& s = st.metrics.buf();
  append_int(s, iteration);
  s += ',';
  append_int(s, option);
  s += ',' + csv_field(settings.options[static_cast<std::size_t>(option)].name) + ',';
  s += internal_action == kStay ? "stay" : "switch";
  s += ',';
  append_int(s, gated);
  s += ',';
  append_num(s, gate_error);
  s += ',';
  append_num(s, st.adaptive.clusterer->total_error());
  s += ',';
  append_num(s, st.adaptive.smoothed_started ? st.adaptive.smoothed_error : NAN);
  s += ',';
  append_num(s, reward);
  s += ',';
  append_num(s, st.epsilon);
  s += ',';
  append_int(s, static_cast<std::int64_t>(st.frozen.size()));
  s += ',';
  append_int(s, st.samples);
  st.metrics.end_row();
}

void show_progress(ExperimentState& st, bool final) {
  const auto now = Clock::now();
  if (!final && now - st.last_progress < std::chrono::milliseconds(200)) return;
  st.last_progress = now;
  const double secs = std::chrono::duration<double>(now - st.t0).count();
  std::fprintf(stderr,
               "\r\033[Kiteration %lld | samples %lld | modules frozen %d | error %.3f | eps %.3f "
               "| %.0f samples/s",
               static_cast<long long>(st.iterations), static_cast<long long>(st.samples),
               st.new_modules, st.adaptive.smoothed_started ? st.adaptive.smoothed_error : NAN,
               st.epsilon,
               secs > 0 ? static_cast<double>(st.samples + st.skill_samples) / secs : 0.0);
  if (final) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace skillab::pipeline
