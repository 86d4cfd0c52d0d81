// The learner interface: solves a finite MDP model (P, R, γ) into a policy.
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "skillab/export.hpp"
#include "skillab/plugin.hpp"

namespace skillab {

/// A finite MDP model. A (s, a) row of P that sums to 0 means "no data" for that pair; what the
/// learner does with it is documented by each learner. Otherwise every row must sum to 1.
struct FiniteMdp {
  int states = 0;
  int actions = 0;
  double gamma = 0.9;
  std::vector<double> transitions;  ///< P(s' | s, a) at [(s * actions + a) * states + s']
  std::vector<double> rewards;      ///< R(s, a) at [s * actions + a]
  /// Optional basis φ(s, a): (states * actions) rows, one per (s, a) at row s * actions + a.
  /// Empty: tabular indicator features.
  Eigen::MatrixXd features;

  double& p(int s, int a, int s2) {
    return transitions[(static_cast<std::size_t>(s) * actions + a) * states + s2];
  }
  double p(int s, int a, int s2) const {
    return transitions[(static_cast<std::size_t>(s) * actions + a) * states + s2];
  }
  double& r(int s, int a) { return rewards[static_cast<std::size_t>(s) * actions + a]; }
  double r(int s, int a) const { return rewards[static_cast<std::size_t>(s) * actions + a]; }
  /// An all-zero model of the given size.
  static FiniteMdp zeros(int states, int actions, double gamma) {
    FiniteMdp m;
    m.states = states;
    m.actions = actions;
    m.gamma = gamma;
    m.transitions.assign(static_cast<std::size_t>(states) * actions * states, 0.0);
    m.rewards.assign(static_cast<std::size_t>(states) * actions, 0.0);
    return m;
  }
};

/// A learner's answer.
struct Solution {
  std::vector<int> policy;  ///< greedy action per state
  Eigen::MatrixXd q;        ///< Q(s, a), states x actions
  int iterations = 0;
  bool converged = false;
};

class SKILLAB_EXPORT Learner {
 public:
  virtual ~Learner() = default;
  /// Solves `mdp`. Throws std::invalid_argument for a malformed model (sizes, rows not summing to 0
  /// or 1, γ outside [0, 1)), with a message naming the offending state and action.
  virtual Solution solve(const FiniteMdp& mdp) = 0;
};

template <>
struct PluginKindOf<Learner> {
  static constexpr PluginKind value = PluginKind::Learner;
};

}  // namespace skillab
