// Shared handling of CONFIG [overrides] [--seed N].
#include "config_args.hpp"

#include <cstdint>
#include <limits>

namespace skillab::cli {

std::string seed_range_text() {
  return "a seed is an integer from 0 to " +
         std::to_string(std::numeric_limits<std::int64_t>::max());
}

CLI::Validator seed_check() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        const std::string max = std::to_string(std::numeric_limits<std::int64_t>::max());
        const bool digits = !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
        // Compare as text: no conversion can overflow.
        std::string t = digits ? s.substr(std::min(s.find_first_not_of('0'), s.size() - 1)) : "";
        const bool fits = digits && (t.size() < max.size() || (t.size() == max.size() && t <= max));
        if (fits) return "";
        return "'" + s + "' is not a valid seed: " + seed_range_text();
      },
      "SEED", "seed");
}

CLI::Validator non_empty_path() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        return s.empty() ? "the path is empty; give a directory (or leave the option out for "
                           "the default)"
                         : "";
      },
      "PATH", "non-empty path");
}

void ConfigArgs::add_to(CLI::App* sub) {
  sub->add_option("config", config, "Experiment YAML file (e.g. configs/experiment/topple.yaml)")
      ->required();
  sub->add_option("overrides", overrides,
                  "Overrides: key.path=value, +key=value (add), ++key=value (set or add), ~key "
                  "(delete); group choices like simulator=grid");
  sub->add_option("--seed", seed, "Run seed, 0 to 2^63 - 1 (same as the override seed=N)")
      ->check(seed_check());
}

ResolvedConfig ConfigArgs::resolve() const {
  std::vector<std::string> all = overrides;
  if (seed) all.push_back("seed=" + std::to_string(*seed));
  return resolve_config(config, all);
}

}  // namespace skillab::cli
