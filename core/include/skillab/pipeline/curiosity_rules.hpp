// Two decisions of the curiosity loop as pure functions of their inputs (no world, no random draws,
// no logging), so that tests can check them on hand-computed cases:
// - the freezing decision: whether the adaptive module freezes on an iteration (the paper's rule
//   and its guards, in one function);
// - the active-option set: which options are the internal agent's states, given Φ, and how that
//   set changes after a freeze.
#pragma once

#include <cstddef>
#include <deque>
#include <functional>
#include <vector>

#include "skillab/pipeline/misfa.hpp"
#include "skillab/pipeline/settings.hpp"

namespace skillab::pipeline {

// The freezing decision ------------------------------------------------------------------------

/// The option that gave most of the adaptive module's recent outputs and its share of them.
struct MainOption {
  /// The lowest index among equally frequent options (0 when there are no outputs: all tie);
  /// -1 when there are no options.
  int option = -1;
  double share = 0.0;  ///< its share of the outputs (0 when there are none)
};
/// `recent_option[t]`: the option (index < `options`) of recent output t.
MainOption main_option(const std::deque<int>& recent_option, std::size_t options);

/// The candidate's information about the world beyond the robot's own state, measured on fresh
/// steps of its option (self_information; NaN when it cannot be computed). Called only when every
/// other test has passed.
using InformationProbe = std::function<double()>;

/// The one freezing rule: whether the adaptive module freezes on this iteration. The paper's rule
/// (smoothed estimation error below δ) and the guards, in this order, each for a way the error
/// alone misleads (curiosity_rules.cpp says why for each): at least `min_samples` trained; two
/// levels in the recent outputs (`levels`); each holding `min_share` of them; `min_separation`
/// apart; switching on at most `max_flip_rate` of the steps; `min_contrast` times their spread
/// apart; `min_option_share` of the recent outputs from one option and, once every recent output
/// has its option (`recent_option` as long as `adaptive.recent`), the same two levels in that
/// option's own outputs (else the feature may be "which stream"); and last, when `information`
/// is given and `min_information` > 0, information ≥ `min_information` (else `refuse`: the
/// candidate is to be replaced). Never on a `gated` window (the module did not train) or while
/// the run is `stopping` (its target is reached). The check returned holds the levels' structure,
/// and ok = false with the first failed test's reason.
/// `recent_option[t]`: the option (index < `options`) of recent output t.
FreezeCheck freeze_decision(const Module& adaptive, const std::deque<int>& recent_option,
                            std::size_t options, const CuriositySettings& cs, bool gated,
                            bool stopping, const InformationProbe& information = {});

// The active-option set ------------------------------------------------------------------------

/// Whether option `option` is assigned to a frozen module: with `assign_options`, when a module of
/// Φ was learned (or loaded) on it. `frozen_options[m]`: module m's option index (-1: none of this
/// run's).
bool option_assigned(int option, const std::vector<int>& frozen_options, bool assign_options);

/// The options that should be internal states now, in config order: those whose `after_modules`
/// is at most |Φ| (= frozen_options.size()), that are not assigned, and, for an option made from
/// the K-th skill (OptionSpec::skill = K), once `skills` ≥ K skills exist.
std::vector<int> wanted_options(const std::vector<OptionSpec>& options,
                                const std::vector<int>& frozen_options, bool assign_options,
                                std::size_t skills = 0);

/// How the internal agent's state set changes when the wanted options change (after a freeze).
struct ActiveChange {
  std::vector<int> joined;  ///< wanted options not yet active, in wanted order
  std::vector<int> left;    ///< active options no longer wanted, in active order
  /// The new state set: when an option left, the wanted options (the agent starts over);
  /// otherwise the active ones with the joined appended, so the existing state indices (and R^I)
  /// stay valid. Empty: nothing is left to explore.
  std::vector<int> active;
  bool restart() const { return !left.empty(); }
};
ActiveChange change_active_options(const std::vector<int>& active, const std::vector<int>& wanted);

}  // namespace skillab::pipeline
