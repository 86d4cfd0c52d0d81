// Shared handling of CONFIG [overrides] [--seed N].
#include "config_args.hpp"

namespace skillab::cli {

void ConfigArgs::add_to(CLI::App* sub) {
  sub->add_option("config", config, "Experiment YAML file (e.g. configs/experiment/topple.yaml)")
      ->required();
  sub->add_option("overrides", overrides,
                  "Overrides: key.path=value, +key=value (add), ++key=value (set or add), ~key "
                  "(delete); group choices like simulator=grid");
  sub->add_option("--seed", seed, "Run seed (same as the override seed=N)")
      ->check(CLI::NonNegativeNumber);
}

ResolvedConfig ConfigArgs::resolve() const {
  std::vector<std::string> all = overrides;
  if (seed) all.push_back("seed=" + std::to_string(*seed));
  return resolve_config(config, all);
}

}  // namespace skillab::cli
