// Options a run can never make available: one made from a skill the run will never have, or one
// waiting for more modules than it will ever freeze. Refused at validation when the config alone
// shows it; reported after curiosity (run.log and summary.json) when only the run could tell.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "skillab/config.hpp"
#include "skillab/pipeline/settings.hpp"

namespace skillab::pipeline {

/// Throws ConfigError at the `skill:` (or `after_modules:`) key of the first option whose skill
/// (module count) exceeds the most the run can ever have: the `loaded_skills`
/// (`loaded_abstractions`) of abstractions.load plus, when curiosity.target_modules > 0, that many
/// new modules, each with at most one skill (none when skills.build is false). With
/// target_modules 0 the run has no limit and only skills.build: false bounds the skills. `root` is
/// the resolved config the settings were read from (for the locations).
void check_options_reachable(const ConfigNode& root, const PipelineSettings& settings,
                             std::size_t loaded_abstractions, std::size_t loaded_skills);

/// One option that never joined the internal state set, and why.
struct UnjoinedOption {
  std::string name;
  std::string reason;  ///< "it is made from skill 2 and the run has 1 skill"
};

/// The options that never joined, given what the run ended with (`modules` in Φ, `skills`):
/// Φ and the skills only grow, so an option not available at the end never was.
std::vector<UnjoinedOption> unjoined_options(const std::vector<OptionSpec>& options,
                                             std::size_t modules, std::size_t skills);

}  // namespace skillab::pipeline
