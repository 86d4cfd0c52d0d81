// Validation of a run config's top level and plugin sections. The pipeline proper is built on top.
#include <stdexcept>

#include "skillab/clusterer.hpp"
#include "skillab/components.hpp"
#include "skillab/encoder.hpp"
#include "skillab/learner.hpp"
#include "skillab/renderer.hpp"
#include "skillab/roadmap.hpp"
#include "skillab/run.hpp"
#include "skillab/simulator.hpp"

namespace skillab {

// Contract kept by the kernel's tests (core/test/cli_test.cpp): a config holding only some sections
// (e.g. just `encoder:`) validates, because every section's keys have defaults and absent plugin sections
// are not created here; what a run additionally requires is checked by run_experiment before it starts.
void validate_experiment(const ResolvedConfig& config) {
  const ConfigNode& root = config.root;
  ConfigReader top(root, "<top level>");
  config_seed(root);
  top.allow("seed");
  top.allow("plugin_paths");
  for (const auto& s : plugin_sections()) top.allow(s);
  top.finish();
  Components c(root, config_seed(root), std::filesystem::temp_directory_path());
  for (const auto& s : plugin_sections()) {
    PluginKind k;
    parse_kind(s, k);
    if (c.has(k)) c.make_raw(k, "validate");
  }
}

int run_experiment(const RunRequest& request) {
  validate_experiment(request.config);
  throw std::runtime_error("the curiosity-skill pipeline is not built yet");
}

}  // namespace skillab
