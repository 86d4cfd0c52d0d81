// `skillab run CONFIG [overrides] [--out DIR] [--seed N]`: one experiment run into its own
// directory.
//
// The directory says whether the run is complete: INCOMPLETE is written before anything else and
// removed only when the run finished with exit code 0. run.log is flushed line by line, so a run
// that is killed keeps its log. SIGINT and SIGTERM end the run with a last log line and exit codes
// 130 and 143.
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <thread>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include "command.hpp"
#include "config_args.hpp"
#include "skillab/io.hpp"
#include "skillab/pipeline/experiment.hpp"
#include "skillab/process.hpp"
#include "skillab/run_dir.hpp"
#include "skillab/run_dir_lock.hpp"

namespace fs = std::filesystem;

namespace {

constexpr const char* kIncomplete = skillab::kIncompleteMarker;

using skillab::overrides_yaml;
std::string now_text() { return skillab::local_time_text(); }

// Makes `out` ready for a run (skillab/run_dir.hpp), with the command's spelling of the settings.
void prepare_out_dir(const fs::path& out, bool overwrite,
                     const std::vector<skillab::RunInput>& inputs) {
  try {
    skillab::prepare_run_dir(out, overwrite, {}, inputs);
  } catch (const skillab::RunDirError& e) {
    throw skillab::cli::UsageError(e.what());
  }
}

// Takes the lock on `out` (skillab/run_dir_lock.hpp), creating it if needed.
std::unique_ptr<skillab::RunDirLock> lock_out_dir(const fs::path& out) {
  try {
    return std::make_unique<skillab::RunDirLock>(out, "skillab run");
  } catch (const skillab::RunDirError& e) {
    throw skillab::cli::UsageError(e.what());
  }
}

// SIGINT / SIGTERM while a run is going: the handler only writes the signal number into a pipe
// (async-signal-safe); a watcher thread reads it, logs the interruption, marks the directory,
// flushes run.log and exits with 128 + the signal. A second signal exits at once from the handler.
int g_signal_pipe[2] = {-1, -1};
volatile std::sig_atomic_t g_signal = 0;

extern "C" void on_stop_signal(int sig) {
  if (g_signal != 0) ::_exit(128 + sig);
  g_signal = sig;
  const unsigned char b = static_cast<unsigned char>(sig);
  [[maybe_unused]] const ssize_t w = ::write(g_signal_pipe[1], &b, 1);
}

class StopSignals {
 public:
  explicit StopSignals(fs::path out_dir) : out_dir_(std::move(out_dir)) {
    if (::pipe2(g_signal_pipe, O_CLOEXEC) != 0)
      throw std::runtime_error(std::string("cannot create a pipe: ") + std::strerror(errno));
    watcher_ = std::thread([this] { watch(); });
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    ::sigaction(SIGINT, &sa, &old_int_);
    ::sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    ::sigaction(SIGINT, &old_int_, nullptr);
    ::sigaction(SIGTERM, &old_term_, nullptr);
    const unsigned char zero = 0;  // tells the watcher to end
    [[maybe_unused]] const ssize_t w = ::write(g_signal_pipe[1], &zero, 1);
    watcher_.join();
    ::close(g_signal_pipe[0]);
    ::close(g_signal_pipe[1]);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  void watch() {
    unsigned char b = 0;
    for (;;) {
      const ssize_t n = ::read(g_signal_pipe[0], &b, 1);
      if (n == 1) break;
      if (n < 0 && errno == EINTR) continue;
      return;
    }
    if (b == 0) return;
    const int sig = b;
    const char* name = sig == SIGINT ? "SIGINT" : (sig == SIGTERM ? "SIGTERM" : "a signal");
    try {
      skillab::write_file_atomic(
          out_dir_ / kIncomplete,
          "This run did not complete: it was interrupted by " + std::string(name) + " at " +
              now_text() + ". Its files are partial; continue it with `skillab run --resume " +
              out_dir_.string() + "` or run it again (with --overwrite).\n");
    } catch (...) {
    }
    spdlog::error(
        "run interrupted by {}: the run in {} is incomplete (marked by {}); continue it from its "
        "last frozen abstraction with `skillab run --resume {}`, or run it again with --overwrite",
        name, out_dir_.string(), kIncomplete, out_dir_.string());
    spdlog::default_logger()->flush();
    // A plotter drawing the figures ends with the run, not after it (outside its lock).
    skillab::terminate_children(SIGTERM);
    std::_Exit(128 + sig);
  }

  fs::path out_dir_;
  std::thread watcher_;
  struct sigaction old_int_ {
  }, old_term_{};
};

struct RunArgs {
  skillab::cli::ConfigArgs config;
  std::string out;
  std::string resume;  ///< --resume DIR
  bool overwrite = false;
  bool no_progress = false;
  std::string threads;  ///< --threads: appended as the override threads=<value>
};

// `--resume DIR`: the run's own config (config.yaml); a CONFIG and overrides given as well must
// resolve to the same. Everything is checked before anything in DIR changes.
skillab::ResolvedConfig resume_config(const RunArgs& a, const fs::path& dir) {
  using skillab::cli::UsageError;
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw UsageError("--resume " + dir.string() + ": no such directory");
  const fs::path saved = dir / "config.yaml";
  if (!fs::exists(saved, ec))
    throw UsageError("--resume " + dir.string() + ": holds no run (no config.yaml)");
  if (!fs::exists(dir / kIncomplete, ec))
    throw UsageError("--resume " + dir.string() +
                     ": the run is complete (no INCOMPLETE marker): there is nothing to resume");
  if (!a.out.empty() &&
      fs::absolute(a.out).lexically_normal() != fs::absolute(dir).lexically_normal())
    throw UsageError("--resume writes into the run's own directory: --out " + a.out +
                     " differs from " + dir.string());
  if (a.overwrite) throw UsageError("--resume and --overwrite exclude each other");
  skillab::ResolvedConfig own = skillab::resolve_config(saved, {});
  const std::string own_yaml = skillab::read_file(saved);
  if (!a.config.config.empty()) {
    const skillab::ResolvedConfig given = a.config.resolve();
    if (given.root.to_yaml() != own_yaml)
      throw UsageError("--resume " + dir.string() + ": " + a.config.config +
                       " with the overrides given resolves to another config than the run's "
                       "config.yaml; a run resumes with its own config (give --resume DIR alone)");
  } else if (!a.config.overrides.empty() || a.config.seed) {
    throw UsageError("--resume " + dir.string() +
                     ": overrides or --seed without CONFIG; a run resumes with its own config "
                     "(give --resume DIR alone)");
  }
  if (own.root.to_yaml() != own_yaml)
    throw UsageError("--resume " + dir.string() +
                     ": config.yaml does not read back as written (edited?); cannot resume");
  return own;
}

int run(const RunArgs& args) {
  RunArgs a = args;
  if (!a.threads.empty()) a.config.overrides.push_back("threads=" + a.threads);
  if (a.config.config.empty() && a.resume.empty())
    throw skillab::cli::UsageError("run: CONFIG is required (or --resume DIR)");
  skillab::RunRequest req;
  const bool resume = !a.resume.empty();
  std::unique_ptr<skillab::RunDirLock> resume_lock;
  if (resume) {
    // The lock first: a run still going in DIR is refused before its files are read.
    resume_lock = lock_out_dir(a.resume);
    req.config = resume_config(a, a.resume);
    a.out = a.resume;
  } else {
    req.config = a.config.resolve();
  }
  // Everything is checked before the output directory is touched.
  skillab::validate_experiment(req.config);

  fs::path out = a.out;
  if (out.empty()) out = skillab::default_run_dir(a.config.config);
  // Held until the process ends: a second run into `out` is refused before it changes anything.
  const std::unique_ptr<skillab::RunDirLock> lock =
      resume ? std::move(resume_lock) : lock_out_dir(out);
  req.out_dir = out;
  req.resume = resume;
  if (resume) {
    try {
      skillab::check_resumable(out, skillab::read_file(out / "config.yaml"));
    } catch (const std::exception& e) {
      throw skillab::cli::UsageError(std::string("--resume: ") + e.what());
    }
    skillab::write_file_atomic(out / kIncomplete,
                               "This run has not completed: `skillab run --resume` resumed it at " +
                                   now_text() + " (process " + std::to_string(::getpid()) +
                                   "); the file is removed when the run finishes. If that "
                                   "process is gone, continue it with `skillab run --resume " +
                                   out.string() + "`.\n");
  } else {
    prepare_out_dir(out, a.overwrite, skillab::run_inputs(req.config.root));
    skillab::write_file_atomic(
        out / kIncomplete, "This run has not completed: `skillab run` started it at " + now_text() +
                               " (process " + std::to_string(::getpid()) +
                               "); the file is removed when the run finishes. If that process "
                               "is gone, continue it with `skillab run --resume " +
                               out.string() + "` (from its last frozen abstraction).\n");
    skillab::write_file_atomic(out / "config.yaml", req.config.root.to_yaml());
    std::vector<std::string> ovs = a.config.overrides;
    if (a.config.seed) ovs.push_back("seed=" + std::to_string(*a.config.seed));
    skillab::write_file_atomic(out / "overrides.yaml", overrides_yaml(ovs));
  }

  // A resumed run's log goes on after the killed one's.
  auto file_sink =
      std::make_shared<spdlog::sinks::basic_file_sink_mt>((out / "run.log").string(), !resume);
  file_sink->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] %v");
  auto logger = spdlog::default_logger();
  logger->sinks().push_back(file_sink);
  // Every line at info and above reaches run.log at once: a killed run keeps its log.
  logger->flush_on(spdlog::level::info);
  const StopSignals signals(out);
  spdlog::info("run directory: {}", out.string());
  req.progress = !a.no_progress && skillab::cli::stderr_is_tty();
  int code = 1;
  try {
    code = skillab::run_experiment(req);
  } catch (const std::exception& e) {
    // The marker says why; when even it cannot be written (a full disk) the one written at the
    // start stays, and the run's own error is what is reported.
    try {
      skillab::write_file_atomic(out / kIncomplete, "This run did not complete: it failed at " +
                                                        now_text() + ": " + e.what() + "\n");
    } catch (const std::exception& marker) {
      spdlog::warn("{}", marker.what());
    }
    logger->flush();
    throw;
  }
  if (code == 0) {
    std::error_code ec;
    fs::remove(out / kIncomplete, ec);
  } else {
    skillab::write_file_atomic(out / kIncomplete, "This run did not complete: it ended at " +
                                                      now_text() + " with exit code " +
                                                      std::to_string(code) + ".\n");
  }
  logger->flush();
  return code;
}

skillab::cli::Command reg("run", 10, [](CLI::App& app) -> skillab::cli::Handler {
  auto* sub = app.add_subcommand(
      "run",
      "Run an experiment: curiosity-driven abstraction learning, skills, evaluation, figures. "
      "Writes config.yaml, overrides.yaml, run.log, metrics.csv, samples.csv, abstractions/, "
      "skills/, summary.json, figures and report.html into the output directory; INCOMPLETE "
      "stays there until the run has finished. SIGINT / SIGTERM stop the run (exit 130 / 143)");
  auto a = std::make_shared<RunArgs>();
  a->config.add_to(sub);
  // Not required with --resume, which takes the run's own config.
  sub->get_option("config")->required(false);
  sub->add_option("--out", a->out, "Output directory (default: runs/<config>-<date>-<time>)")
      ->check(skillab::cli::non_empty_path());
  sub->add_flag("--overwrite", a->overwrite,
                "Allow an output directory that already holds a run: its files are removed first "
                "(refused if the directory holds anything else)");
  sub->add_option(
         "--resume", a->resume,
         "Continue the interrupted run in DIR (INCOMPLETE still there, e.g. after a kill) from its "
         "last durable point: the last frozen abstraction, or the end of curiosity. Takes DIR's "
         "own config.yaml (a CONFIG and overrides given too must resolve to it). Grid world: "
         "metrics.csv, samples.csv, abstractions/ and skills/ end byte-identical to an "
         "uninterrupted run's; run.log, summary.json and report.html differ (times, peak memory, "
         "the config's path); a world whose simulator cannot save its state (bullet) restarts at "
         "the "
         "hand's cell, so what follows differs. See the pipeline README, \"Resuming a run\"")
      ->type_name("DIR")
      ->check(skillab::cli::non_empty_path());
  sub->add_flag("--no-progress", a->no_progress, "Do not draw the progress line");
  sub->add_option(
         "--threads", a->threads,
         "Threads for the run: auto (the default: two when two cores are free and the frames "
         "are slow enough to gain from a render thread), 1, or 2; the results are the same "
         "(same as the override threads=N)")
      ->type_name("N|auto");
  return [a] { return run(*a); };
});

}  // namespace
