// The arguments every config-taking subcommand shares: CONFIG, then overrides, then --seed.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "skillab/compose.hpp"

namespace skillab::cli {

struct ConfigArgs {
  std::string config;
  std::vector<std::string> overrides;
  std::optional<long long> seed;

  /// Adds CONFIG, [overrides...] and --seed to `sub`.
  void add_to(CLI::App* sub);
  /// Resolves the config with the overrides, then --seed (which wins over a seed= override).
  ResolvedConfig resolve() const;
};

}  // namespace skillab::cli
