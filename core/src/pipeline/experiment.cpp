// The experiment run's driver: checks the config, then runs the stages in order (stages.hpp) on
// one ExperimentState: setup, Curious Dr. MISFA (building a skill on each frozen abstraction),
// evaluation against ground truth, the summary, figures and report. Also `skillab validate`.
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "checkpoint.hpp"
#include "skillab/components.hpp"
#include "skillab/pipeline/experiment.hpp"
#include "skillab/pipeline/option_reach.hpp"
#include "skillab/pipeline/report.hpp"
#include "skillab/pipeline/settings.hpp"
#include "skillab/renderer.hpp"
#include "skillab/run_dir.hpp"
#include "stages.hpp"

namespace skillab {

namespace {

using namespace skillab::pipeline;

void check_top_level(const ConfigNode& root) {
  ConfigReader top(root, "<top level>");
  config_seed(root);
  top.allow("seed");
  top.allow("plugin_paths");
  for (const auto& s : plugin_sections()) top.allow(s);
  for (const auto& s : pipeline_sections()) top.allow(s);
  top.finish();
}

}  // namespace

std::vector<std::string> missing_sections(const ResolvedConfig& config) {
  std::vector<std::string> out;
  for (const auto& s : plugin_sections()) {
    const ConfigNode* n = config.root.find(s);
    if (!n || n->is_null()) out.push_back(s);
  }
  return out;
}

void validate_experiment(const ResolvedConfig& config, bool complete) {
  const ConfigNode& root = config.root;
  check_top_level(root);
  const PipelineSettings settings = read_settings(root);
  Components c(root, config_seed(root), default_cache_dir());
  ImageSpec spec;
  bool have_spec = false;
  for (const auto& s : plugin_sections()) {
    PluginKind k;
    parse_kind(s, k);
    if (!c.has(k)) {
      if (!complete) continue;
      throw ConfigError(root.loc(),
                        "the config has no '" + s + "' section (add e.g. '" + s + ": <name>')");
    }
    auto p = c.make_raw(k, "validate");
    // A residual module's encoder is made from the section with encoder.residual merged in.
    if (k == PluginKind::Encoder && settings.curiosity.residual)
      c.make_residual_encoder("validate");
    if (k == PluginKind::Renderer) {
      spec = std::static_pointer_cast<Renderer>(p)->spec();
      have_spec = true;
    }
  }
  // What abstractions.load brings counts towards the skills and modules an option may wait for;
  // without a renderer (a partial config) nothing is loaded and only an empty load is checked.
  if (have_spec && !settings.load.paths.empty()) {
    const Loaded loaded = load_abstractions(c, settings, spec);
    check_options_reachable(root, settings, loaded.modules.size(), loaded.skills.size());
  } else if (settings.load.paths.empty()) {
    check_options_reachable(root, settings, 0, 0);
  }
}

int run_experiment(const RunRequest& request) {
  validate_experiment(request.config);
  const PipelineSettings settings = read_settings(request.config.root);
  ExperimentState state(request);
  setup(request, settings, state);
  curiosity(request, settings, state);
  evaluate(request, settings, state);
  write_outputs(request, settings, state);
  // The summary's wall time covers learning and evaluation; figures come after it.
  if (settings.output.figures) draw_figures(request.out_dir);
  write_report(request.out_dir);
  // A complete run needs no durable point (and --resume refuses it); what a killed process left
  // half-written goes too: write_file_atomic's `<name>.tmp.<pid>` of another process, anywhere in
  // the run (a checkpoint, or an abstraction's or skill's file written as the kill came).
  std::error_code ec;
  std::filesystem::remove(request.out_dir / kCheckpointFile, ec);
  const std::string own = ".tmp." + std::to_string(::getpid());
  std::vector<std::filesystem::path> stale;
  for (auto it = std::filesystem::recursive_directory_iterator(request.out_dir, ec);
       !ec && it != std::filesystem::recursive_directory_iterator(); it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (it->is_regular_file(ec) && is_atomic_temporary(n) && !n.ends_with(own))
      stale.push_back(it->path());
  }
  for (const auto& p : stale) std::filesystem::remove(p, ec);
  spdlog::info("report: {}", (request.out_dir / "report.html").string());
  return 0;
}

void check_resumable(const std::filesystem::path& dir, const std::string& config_yaml) {
  pipeline::check_checkpoint(dir, config_yaml);
}

}  // namespace skillab
