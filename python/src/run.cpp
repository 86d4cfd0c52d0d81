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

#include "common.hpp"
#include "skillab/io.hpp"
#include "skillab/run.hpp"

namespace fs = std::filesystem;

namespace skillab::python {

namespace {

constexpr const char* kIncomplete = "INCOMPLETE";

std::string time_text(const char* format) {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, format, &tm);
  return buf;
}

std::string overrides_yaml(const std::vector<std::string>& overrides) {
  ConfigNode list = ConfigNode::sequence();
  for (const auto& o : overrides) list.push_back(ConfigNode::scalar(o, {}, true));
  return overrides.empty() ? "[]\n" : list.to_yaml();
}

bool is_run_output(const fs::path& name) {
  static const std::vector<std::string> names = {
      "config.yaml", "overrides.yaml", "run.log",      "metrics.csv", "samples.csv", "summary.json",
      "report.html", "figures",        "abstractions", "skills",      kIncomplete};
  const std::string n = name.string();
  if (std::find(names.begin(), names.end(), n) != names.end()) return true;
  return name.extension() == ".partial";
}

std::string names_of(const std::vector<fs::path>& paths, std::size_t most = 5) {
  std::string s;
  for (std::size_t i = 0; i < paths.size() && i < most; ++i) {
    std::error_code ec;
    s += (i ? ", " : "") + paths[i].filename().string() +
         (fs::is_directory(paths[i], ec) ? "/" : "");
  }
  if (paths.size() > most) s += ", ... (" + std::to_string(paths.size()) + " in all)";
  return s;
}

// The command's rules for the output directory (see cmd_run.cpp), with `overwrite` for
// --overwrite.
void prepare_out_dir(const fs::path& out, bool overwrite) {
  std::error_code ec;
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw_usage("out " + out.string() + " exists and is not a directory");
  if (!fs::exists(out, ec)) {
    fs::create_directories(out);
    return;
  }
  std::vector<fs::path> run_files, other;
  for (const auto& e : fs::directory_iterator(out, ec))
    (is_run_output(e.path().filename()) ? run_files : other).push_back(e.path());
  if (ec) throw std::runtime_error("cannot list " + out.string() + ": " + ec.message());
  std::sort(run_files.begin(), run_files.end());
  std::sort(other.begin(), other.end());
  if (run_files.empty()) return;
  if (!overwrite)
    throw_usage("output directory " + out.string() + " already holds a run (" +
                names_of(run_files) + "); choose another out or pass overwrite=True");
  if (!other.empty())
    throw_usage("overwrite: " + out.string() + " holds files that a run does not write (" +
                names_of(other) +
                "); nothing was removed. Move them away or choose another out (overwrite removes "
                "only a run's own files)");
  for (const auto& p : run_files) {
    fs::remove_all(p, ec);
    if (ec)
      throw std::runtime_error("overwrite: cannot remove " + p.string() + ": " + ec.message());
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
  if (out.empty())
    out = fs::path("runs") / (fs::path(config).stem().string() + "-" + time_text("%Y%m%d-%H%M%S"));
  prepare_out_dir(out, overwrite);
  req.out_dir = out;
  write_file_atomic(out / kIncomplete,
                    "This run has not completed: skillab.run() (Python, process " +
                        std::to_string(::getpid()) + ") started it at " +
                        time_text("%Y-%m-%d %H:%M:%S") +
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
                                               time_text("%Y-%m-%d %H:%M:%S") + ": " + e.what() +
                                               "\n");
      throw;
    }
  }
  if (code == 0) {
    std::error_code ec;
    fs::remove(out / kIncomplete, ec);
  } else {
    write_file_atomic(out / kIncomplete, "This run did not complete: it ended at " +
                                             time_text("%Y-%m-%d %H:%M:%S") + " with exit code " +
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
