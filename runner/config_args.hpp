// The arguments every config-taking subcommand shares: CONFIG, then overrides, then --seed; and the
// checks of path options shared by the subcommands.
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

/// "a seed is an integer from 0 to 9223372036854775807": the range in messages.
std::string seed_range_text();

/// A CLI11 check for --seed: decimal digits only, 0 to 2^63 - 1 (what the seed= override accepts).
CLI::Validator seed_check();

/// A CLI11 check for a path option (--out): an empty path is an error, not the default.
CLI::Validator non_empty_path();

}  // namespace skillab::cli
