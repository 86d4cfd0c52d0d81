// `skillab sweep`: many runs of one experiment over a grid of overrides and
// seeds, in parallel on this machine or as a Slurm job array, then one results
// table, a summary over seeds, plots and a page.
//
//   skillab sweep CONFIG -m curiosity.delta=0.2,0.3 'seed=range(0,10)' [-j N]
//   [--dry-run] skillab sweep SPEC.yaml [overrides] [--backend slurm
//   [--no-submit]] [--resume] skillab sweep OUT/NAME --task-index I      (what
//   each Slurm array task runs) skillab sweep --collect OUT/NAME (tables, plots
//   and index.html from whatever has finished)
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>

#include <spdlog/spdlog.h>

#include "command.hpp"
#include "config_args.hpp"
#include "skillab/config.hpp"
#include "skillab/io.hpp"
#include "skillab/process.hpp"
#include "skillab/sweep/execute.hpp"
#include "skillab/sweep/results.hpp"
#include "skillab/sweep/slurm.hpp"
#include "skillab/sweep/spec.hpp"

namespace fs = std::filesystem;
namespace sw = skillab::sweep;
using skillab::cli::UsageError;

namespace {

struct SweepArgs {
  std::string target;
  std::vector<std::string> overrides;
  bool multirun = false;
  std::string out = "sweeps";
  std::string name;
  bool dry_run = false;
  int jobs = 0;
  bool resume = false;
  bool force = false;
  std::string backend = "local";
  sw::Resources resources;
  bool no_submit = false;
  long long task_index = -1;
  std::string collect;
  std::string runner;
  bool no_plots = false;
  bool no_progress = false;
};

bool is_sweep_dir(const std::string& p) {
  std::error_code ec;
  return !p.empty() && fs::is_directory(p, ec) &&
         fs::is_regular_file(fs::path(p) / "sweep.json", ec);
}

void report_collect(const sw::Sweep& s, const sw::CollectReport& r) {
  for (const auto& w : r.warnings) spdlog::warn("{}", w);
  spdlog::info("{}: {} runs, {} ok, {} failed, {} interrupted, {} running, {} not run", s.name,
               r.jobs, r.ok, r.failed, r.interrupted, r.running, r.missing);
  spdlog::info("results: {}  summary: {}  page: {}", (s.root / "results.csv").string(),
               (s.root / "summary.csv").string(), (s.root / "index.html").string());
}

sw::CollectOptions collect_options(const SweepArgs& a) {
  sw::CollectOptions c;
  c.plots = !a.no_plots;
  return c;
}

// Holds an exclusive lock on ROOT/.lock for as long as it lives.
class SweepLock {
 public:
  explicit SweepLock(const fs::path& root) {
    fd_ = ::open((root / ".lock").c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0 || ::flock(fd_, LOCK_EX | LOCK_NB) != 0)
      throw UsageError("another `skillab sweep` is running the jobs of " + root.string());
  }
  ~SweepLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  SweepLock(const SweepLock&) = delete;
  SweepLock& operator=(const SweepLock&) = delete;

 private:
  int fd_ = -1;
};

bool same_jobs(const sw::Sweep& a, const sw::Sweep& b) {
  if (a.base != b.base || a.jobs.size() != b.jobs.size()) return false;
  for (std::size_t i = 0; i < a.jobs.size(); ++i)
    if (a.jobs[i].overrides != b.jobs[i].overrides || a.jobs[i].dir != b.jobs[i].dir) return false;
  return true;
}

int run_sweep(const SweepArgs& a) {
  if (!a.collect.empty()) {
    if (!is_sweep_dir(a.collect))
      throw UsageError("--collect " + a.collect + ": not a sweep directory (no sweep.json)");
    const sw::Sweep s = sw::Sweep::load(a.collect);
    report_collect(s, sw::collect(s, collect_options(a)));
    return 0;
  }
  if (a.target.empty()) throw UsageError("give a config, a sweep spec or a sweep directory");
  if (a.backend != "local" && a.backend != "slurm")
    throw UsageError("--backend must be local or slurm, not '" + a.backend + "'");

  sw::Sweep sweep;
  bool from_dir = false;
  if (is_sweep_dir(a.target)) {
    if (!a.overrides.empty())
      throw UsageError("overrides cannot be added to an existing sweep (" + a.target +
                       "); run the spec again with another --name");
    sweep = sw::Sweep::load(a.target);
    sweep.resources.merge(a.resources);
    from_dir = true;
  } else {
    if (a.task_index >= 0) throw UsageError("--task-index needs a sweep directory (OUT/NAME)");
    sw::SweepSpec spec = sw::spec_from_args(a.target, a.overrides);
    if (!a.name.empty()) spec.name = a.name;
    spec.resources.merge(a.resources);
    fs::path runner = a.runner.empty() ? skillab::self_exe() : fs::absolute(a.runner);
    sweep = sw::make_sweep(spec, a.out, runner);
  }

  if (a.task_index >= 0) {
    if (static_cast<std::size_t>(a.task_index) >= sweep.jobs.size())
      throw UsageError("--task-index " + std::to_string(a.task_index) + ": the sweep has " +
                       std::to_string(sweep.jobs.size()) + " jobs (0 to " +
                       std::to_string(sweep.jobs.size() - 1) + ")");
    sw::RunOptions o;
    o.workers = 1;
    const auto rep = sw::run_jobs(sweep, {static_cast<std::size_t>(a.task_index)}, o);
    return rep.stopped ? 128 + rep.stop_signal : rep.last_exit_code;
  }

  const bool exists = is_sweep_dir(sweep.root.string());
  if (a.dry_run) {
    std::cout << sw::describe(sweep);
    if (exists) {
      const auto pending = sw::pending_jobs(sw::Sweep::load(sweep.root));
      std::cout << sweep.root.string() << " exists: " << pending.size()
                << " job(s) missing or failed (--resume runs them)\n";
    }
    return 0;
  }
  if (exists && !from_dir) {
    const sw::Sweep old = sw::Sweep::load(sweep.root);
    if (!same_jobs(old, sweep))
      throw UsageError(sweep.root.string() +
                       " holds a different sweep; choose another --name or "
                       "--out, or delete it");
  }
  if (exists && !a.resume && !a.force) {
    const std::size_t pending = sw::pending_jobs(sweep).size();
    throw UsageError(sweep.root.string() + " already holds this sweep (" +
                     std::to_string(sweep.jobs.size() - pending) + " of " +
                     std::to_string(sweep.jobs.size()) +
                     " runs ok); pass --resume to run the missing or failed "
                     "ones, --force to run "
                     "all again, or --collect to gather the results");
  }
  fs::create_directories(sweep.root);
  skillab::write_file_atomic(sweep.root / "sweep.json", skillab::dump_json(sweep.to_json()));

  std::vector<std::size_t> todo;
  if (a.resume) {
    todo = sw::pending_jobs(sweep);
  } else {
    for (std::size_t i = 0; i < sweep.jobs.size(); ++i) todo.push_back(i);
  }
  if (todo.empty()) {
    spdlog::info("{}: every run is ok already; nothing to run", sweep.name);
    report_collect(sweep, sw::collect(sweep, collect_options(a)));
    return 0;
  }

  if (a.backend == "slurm") {
    const auto sub = sw::submit_slurm(sweep, todo, skillab::self_exe(), !a.no_submit);
    if (a.no_submit) {
      spdlog::info("wrote {} ({} array tasks); submit it with: sbatch {}", sub.script.string(),
                   todo.size(), sub.script.string());
    } else {
      spdlog::info("submitted Slurm job array {} ({} tasks) from {}", sub.job_id, todo.size(),
                   sub.script.string());
    }
    spdlog::info("gather the results at any time with: skillab sweep --collect {}",
                 sweep.root.string());
    return 0;
  }

  const SweepLock lock(sweep.root);
  // A job whose process still runs (left by a sweep that was killed) would have its directory
  // emptied under it.
  for (const std::size_t i : todo) {
    const sw::RunStatus st = sw::read_status(sweep, i);
    if (st.status == "running" && sw::job_process_alive(st, sweep.job_dir(i)))
      throw UsageError("job " + sweep.jobs[i].dir + " of " + sweep.root.string() +
                       " is still running as process " + std::to_string(st.pid) +
                       "; wait for it to end or stop it (kill " + std::to_string(st.pid) +
                       "), then resume");
  }
  sw::RunOptions o;
  o.workers = a.jobs > 0 ? a.jobs : skillab::available_cpus();
  o.progress = !a.no_progress && skillab::cli::stderr_is_tty();
  spdlog::info("sweep {}: running {} of {} jobs, {} at a time, in {}", sweep.name, todo.size(),
               sweep.jobs.size(), o.workers, sweep.root.string());
  const sw::RunReport rep = sw::run_jobs(sweep, todo, o);
  spdlog::info("sweep {}: {} ok, {} failed, {} interrupted in {}", sweep.name, rep.ok, rep.failed,
               rep.interrupted, sw::format_duration(rep.wall_seconds));
  report_collect(sweep, sw::collect(sweep, collect_options(a)));
  if (rep.stopped) {
    spdlog::warn("stopped; finish with: skillab sweep {} --resume", sweep.root.string());
    return 128 + rep.stop_signal;
  }
  return rep.failed > 0 ? 1 : 0;
}

skillab::cli::Command reg("sweep", 20, [](CLI::App& app) -> skillab::cli::Handler {
  auto* sub = app.add_subcommand("sweep",
                                 "Run an experiment over a grid of overrides and seeds "
                                 "(Hydra-style a=1,2 'seed=range(0,10)', or "
                                 "a YAML sweep spec), each run its own process in "
                                 "OUT/NAME/<job>/, in parallel here or as a "
                                 "Slurm job array; writes results.csv, summary.csv (over "
                                 "seeds), plots/ and index.html. Exit 0 "
                                 "when every run succeeded, 1 when any failed, 128+N when "
                                 "stopped by signal N");
  auto a = std::make_shared<SweepArgs>();
  sub->add_option("target", a->target,
                  "Experiment config, sweep spec (YAML with base:/grid:/zip:/seeds:) "
                  "or a sweep "
                  "directory OUT/NAME (to resume it or run one of its tasks)");
  sub->add_option("overrides", a->overrides,
                  "Overrides for every run (a.b=1) or swept (a.b=1,2,3, "
                  "'a.b=range(0,5)', "
                  "'a.b=choice(x,y)'); quote parentheses for the shell");
  sub->add_flag("-m,--multirun", a->multirun,
                "Accepted for Hydra habits (a sweep always multiruns)");
  sub->add_option("--out", a->out, "Parent directory of the sweep (default: sweeps)")
      ->check(skillab::cli::non_empty_path());
  sub->add_option("--name", a->name,
                  "Sweep name (default: the spec's name:, the spec file's "
                  "stem, or the config's "
                  "stem plus a hash of the overrides)");
  sub->add_flag("--dry-run", a->dry_run,
                "List the runs (job number and overrides) without running");
  sub->add_option("-j,--jobs", a->jobs, "Runs at once on this machine (default: number of CPUs)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--resume", a->resume, "Run only the jobs that are missing, failed or interrupted");
  sub->add_flag("--force", a->force, "Run every job again in an existing sweep");
  sub->add_option("--backend", a->backend, "local (default) or slurm");
  sub->add_option("--partition", a->resources.partition, "Slurm partition");
  sub->add_option("--time", a->resources.time, "Slurm time limit per run (e.g. 01:00:00)");
  sub->add_option("--cpus-per-task", a->resources.cpus_per_task, "Slurm CPUs per run")
      ->check(CLI::PositiveNumber);
  sub->add_option("--mem", a->resources.mem, "Slurm memory per run (e.g. 4G)");
  sub->add_option("--max-parallel", a->resources.max_parallel,
                  "Slurm array throttle: at most this many runs at once")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--no-submit", a->no_submit, "Write OUT/NAME/sweep.sbatch without submitting it");
  sub->add_option("--task-index", a->task_index,
                  "Run job I of the sweep directory given as target (a "
                  "Slurm array task)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--collect", a->collect,
                  "Gather the results of sweep directory DIR (tables, "
                  "plots, index.html) and exit");
  sub->add_option("--runner", a->runner,
                  "Program that runs one job as `PROGRAM run --out DIR ... "
                  "CONFIG overrides` "
                  "(default: this skillab)");
  sub->add_flag("--no-plots", a->no_plots, "Do not draw plots");
  sub->add_flag("--no-progress", a->no_progress, "Do not draw the progress line");
  return [a] { return run_sweep(*a); };
});

}  // namespace
