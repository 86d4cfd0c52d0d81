// skillab.run(): an experiment run in-process, into its own directory, as `skillab run` makes it
// (runner/cmd_run.cpp): the checks before anything is written, INCOMPLETE while it runs,
// config.yaml, overrides.yaml, run.log, then the pipeline. No signal handling: the Python process
// keeps its own.
#include <unistd.h>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <memory>

#include "common.hpp"
#include "skillab/io.hpp"
#include "skillab/pipeline/experiment.hpp"
#include "skillab/run_dir.hpp"
#include "skillab/run_dir_lock.hpp"

namespace fs = std::filesystem;

namespace skillab::python {

namespace {

constexpr const char* kIncomplete = kIncompleteMarker;

// The command's rules for the output directory (skillab/run_dir.hpp), spelled as Python's
// arguments.
void prepare_out_dir(const fs::path& out, bool overwrite, const std::vector<RunInput>& inputs) {
  try {
    prepare_run_dir(out, overwrite, RunDirNames{"out", "overwrite=True"}, inputs);
  } catch (const RunDirError& e) {
    throw_usage(e.what());
  }
}

// Takes the lock on `out` (skillab/run_dir_lock.hpp), creating it if needed.
std::unique_ptr<RunDirLock> lock_out_dir(const fs::path& out) {
  try {
    return std::make_unique<RunDirLock>(out, "skillab.run() (Python)",
                                        RunDirNames{"out", "overwrite=True"});
  } catch (const RunDirError& e) {
    throw_usage(e.what());
  }
}

// Adds run.log to the default logger for the run's lifetime; with `quiet` the terminal sinks show
// only warnings while run.log gets every line the logger's level lets through (info by default).
class RunLog {
 public:
  RunLog(const fs::path& file, bool quiet) {
    logger_ = spdlog::default_logger();
    for (auto& s : logger_->sinks()) {
      levels_.push_back(s->level());
      if (quiet) s->set_level(std::max(s->level(), spdlog::level::warn));
    }
    sink_ = std::make_shared<spdlog::sinks::basic_file_sink_mt>(file.string(), true);
    sink_->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] %v");
    logger_->sinks().push_back(sink_);
    flush_ = logger_->flush_level();
    // Every line at info and above reaches run.log at once: a killed run keeps its log.
    logger_->flush_on(spdlog::level::info);
  }
  ~RunLog() {
    logger_->flush();
    auto& sinks = logger_->sinks();
    sinks.erase(std::remove(sinks.begin(), sinks.end(), sink_), sinks.end());
    for (std::size_t i = 0; i < sinks.size() && i < levels_.size(); ++i)
      sinks[i]->set_level(levels_[i]);
    logger_->flush_on(flush_);
  }
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;

 private:
  std::shared_ptr<spdlog::logger> logger_;
  std::shared_ptr<spdlog::sinks::sink> sink_;
  std::vector<spdlog::level::level_enum> levels_;
  spdlog::level::level_enum flush_ = spdlog::level::off;
};

py::tuple run(const std::filesystem::path& config, const std::vector<std::string>& overrides,
              std::optional<std::filesystem::path> out_arg, std::optional<std::int64_t> seed,
              bool overwrite, bool quiet) {
  RunRequest req;
  req.config = resolve(config, overrides, seed);
  validate_experiment(req.config);

  fs::path out = out_arg ? fs::path(*out_arg) : fs::path();
  if (out_arg && out_arg->empty()) throw_usage("out is empty; give a directory or None");
  if (out.empty()) out = default_run_dir(config);
  // Held until run() returns: another run into `out` is refused before it changes anything.
  const std::unique_ptr<RunDirLock> lock = lock_out_dir(out);
  prepare_out_dir(out, overwrite, run_inputs(req.config.root));
  req.out_dir = out;
  write_file_atomic(out / kIncomplete,
                    "This run has not completed: skillab.run() (Python, process " +
                        std::to_string(::getpid()) + ") started it at " + local_time_text() +
                        "; the file is removed when the run finishes.\n");
  write_file_atomic(out / "config.yaml", req.config.root.to_yaml());
  std::vector<std::string> ovs = overrides;
  if (seed) ovs.push_back("seed=" + std::to_string(*seed));
  write_file_atomic(out / "overrides.yaml", overrides_yaml(ovs));

  int code = 1;
  {
    RunLog log(out / "run.log", quiet);
    spdlog::info("run directory: {}", out.string());
    req.progress = false;
    try {
      py::gil_scoped_release nogil;
      code = run_experiment(req);
    } catch (const std::exception& e) {
      write_file_atomic(out / kIncomplete, "This run did not complete: it failed at " +
                                               local_time_text() + ": " + e.what() + "\n");
      throw;
    }
  }
  if (code == 0) {
    std::error_code ec;
    fs::remove(out / kIncomplete, ec);
  } else {
    write_file_atomic(out / kIncomplete, "This run did not complete: it ended at " +
                                             local_time_text() + " with exit code " +
                                             std::to_string(code) + ".\n");
  }
  return py::make_tuple(out.string(), code);
}

}  // namespace

void bind_run(py::module_& m) {
  m.def("_run", &run, py::arg("config"), py::arg("overrides") = std::vector<std::string>{},
        py::arg("out") = py::none(), py::arg("seed") = py::none(), py::arg("overwrite") = false,
        py::arg("quiet") = false,
        "Runs an experiment in this process as `skillab run` does; returns (run directory, exit "
        "code). Use skillab.run(), which returns a Run.");
}

}  // namespace skillab::python
