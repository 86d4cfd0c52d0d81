// The per-run data's construction and its two views of Φ (see experiment_state.hpp).
#include "experiment_state.hpp"

namespace skillab::pipeline {

ExperimentState::ExperimentState(const RunRequest& req)
    : seed(config_seed(req.config.root)),
      comps(req.config.root, seed, default_cache_dir()),
      option_rng(derive_seed(seed, "pipeline/options")),
      agent_rng(derive_seed(seed, "pipeline/agent")),
      noise_rng(derive_seed(seed, "pipeline/noise")),
      eval_rng(derive_seed(seed, "pipeline/evaluation")) {}

std::vector<const Module*> ExperimentState::frozen_modules() const {
  std::vector<const Module*> p;
  for (const auto& f : frozen) p.push_back(&f.module);
  return p;
}

std::vector<int> ExperimentState::frozen_options() const {
  std::vector<int> o;
  for (const auto& f : frozen) o.push_back(f.option);
  return o;
}

}  // namespace skillab::pipeline
