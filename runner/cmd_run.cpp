// `skillab run CONFIG [overrides] [--out DIR] [--seed N]`: one experiment run into its own
// directory.
#include <chrono>
#include <ctime>
#include <filesystem>
#include <iostream>

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/spdlog.h>

#include "command.hpp"
#include "config_args.hpp"
#include "skillab/io.hpp"
#include "skillab/run.hpp"

namespace fs = std::filesystem;

namespace {

std::string timestamp() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}

std::string overrides_yaml(const std::vector<std::string>& overrides) {
  skillab::ConfigNode list = skillab::ConfigNode::sequence();
  for (const auto& o : overrides) list.push_back(skillab::ConfigNode::scalar(o, {}, true));
  return overrides.empty() ? "[]\n" : list.to_yaml();
}

struct RunArgs {
  skillab::cli::ConfigArgs config;
  std::string out;
  bool overwrite = false;
  bool no_progress = false;
};

int run(const RunArgs& a) {
  skillab::RunRequest req;
  req.config = a.config.resolve();
  // Everything is checked before the output directory is touched.
  skillab::validate_experiment(req.config);

  fs::path out = a.out;
  if (out.empty())
    out = fs::path("runs") / (fs::path(a.config.config).stem().string() + "-" + timestamp());
  if (fs::exists(out / "config.yaml") && !a.overwrite)
    throw skillab::cli::UsageError(
        "output directory " + out.string() +
        " already holds a run (config.yaml); choose another --out or pass "
        "--overwrite");
  fs::create_directories(out);
  req.out_dir = out;
  skillab::write_file_atomic(out / "config.yaml", req.config.root.to_yaml());
  std::vector<std::string> ovs = a.config.overrides;
  if (a.config.seed) ovs.push_back("seed=" + std::to_string(*a.config.seed));
  skillab::write_file_atomic(out / "overrides.yaml", overrides_yaml(ovs));

  auto file_sink =
      std::make_shared<spdlog::sinks::basic_file_sink_mt>((out / "run.log").string(), true);
  file_sink->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] %v");
  spdlog::default_logger()->sinks().push_back(file_sink);
  spdlog::info("run directory: {}", out.string());
  req.progress = !a.no_progress && skillab::cli::stderr_is_tty();
  const int code = skillab::run_experiment(req);
  spdlog::default_logger()->flush();
  return code;
}

skillab::cli::Command reg("run", 10, [](CLI::App& app) -> skillab::cli::Handler {
  auto* sub = app.add_subcommand(
      "run",
      "Run an experiment: curiosity-driven abstraction learning, skills, evaluation, figures. "
      "Writes config.yaml, overrides.yaml, run.log, metrics.csv, samples.csv, abstractions/, "
      "skills/, summary.json, figures and report.html into the output directory");
  auto a = std::make_shared<RunArgs>();
  a->config.add_to(sub);
  sub->add_option("--out", a->out, "Output directory (default: runs/<config>-<date>-<time>)");
  sub->add_flag("--overwrite", a->overwrite, "Allow an output directory that already holds a run");
  sub->add_flag("--no-progress", a->no_progress, "Do not draw the progress line");
  return [a] { return run(*a); };
});

}  // namespace
