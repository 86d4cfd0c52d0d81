// Curious Dr. MISFA's parts (paper, sec. II): the internal stay/switch agent with the eq. (5)
// transitions and the η-updated curiosity reward, abstraction modules (an encoder and a clusterer),
// gating by frozen modules, and the rule that decides when the adaptive module may be frozen.
//
// Everything here works on the plugin interfaces only, so tests drive it with small fakes.
#pragma once

#include <deque>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skillab/clusterer.hpp"
#include "skillab/encoder.hpp"
#include "skillab/learner.hpp"
#include "skillab/rng.hpp"
#include "skillab/types.hpp"

namespace skillab::pipeline {

/// Internal actions.
inline constexpr int kStay = 0;
inline constexpr int kSwitch = 1;

/// The internal RL agent: states = the available exploratory options, actions = stay / switch.
class InternalAgent {
 public:
  /// `states` ≥ 1. R^I starts at 0.
  InternalAgent(int states, double eta, double gamma);

  int states() const { return n_; }
  /// Adds one internal state (an option that became available), with R^I = 0 for its transitions.
  void add_state();

  /// P^I of eq. (5): stay keeps the state; switch goes to each other state with 1 / (N − 1). With
  /// one state, switch has nowhere to go and stays too.
  double transition(int from, int action, int to) const;

  /// R^I(s, s_−, a) ← (1 − η) R^I + η · reward, for the transition from `prev` by `action` into
  /// `cur`.
  void update_reward(int prev, int action, int cur, double reward);
  double reward(int prev, int action, int cur) const;

  /// The internal MDP (P^I, R(s, a) = Σ_s' P^I(s' | s, a) R^I(s', s, a), γ).
  FiniteMdp model() const;

  /// Solves model() with `learner` and keeps the greedy policy.
  void solve(Learner& learner);
  const std::vector<int>& policy() const { return policy_; }
  /// R^I as stored (index below), for a checkpoint.
  const std::vector<double>& reward_table() const { return r_; }
  /// Puts back what reward_table() and policy() returned. Throws std::runtime_error when the sizes
  /// do not fit this agent's states.
  void restore(std::vector<double> r, std::vector<int> policy) {
    const auto n = static_cast<std::size_t>(n_);
    if (r.size() != 2 * n * n || (!policy.empty() && policy.size() != n))
      throw std::runtime_error("internal agent state: sizes do not fit " + std::to_string(n_) +
                               " states");
    for (int a : policy)
      if (a != kStay && a != kSwitch) throw std::runtime_error("internal agent state: bad action");
    r_ = std::move(r);
    policy_ = std::move(policy);
  }

  /// ε-greedy: a uniformly random action with probability ε, else the policy's.
  int choose(int state, double epsilon, Rng& rng) const;
  /// Samples the next state for `action` from P^I.
  int next_state(int state, int action, Rng& rng) const;

 private:
  std::size_t index(int prev, int action, int cur) const;
  int n_;
  double eta_;
  double gamma_;
  std::vector<double> r_;  ///< R^I at [(prev * 2 + action) * n + cur]
  std::vector<int> policy_;
};

/// The robot's own state as one index: cell (row-major) and the hand command it last gave.
inline int self_state_index(int cell_index, bool hand_closed) {
  return 2 * cell_index + (hand_closed ? 1 : 0);
}
inline int self_state_index(GridCell cell, int cols, bool hand_closed) {
  return self_state_index(cell.y * cols + cell.x, hand_closed);
}

/// What a two-state feature q adds to the robot's own state S: I(q_t ; q_t−1 | S_t) / H(q_t), from
/// the pairs of consecutive steps (`follows`) with counts (plug-in). A feature that is a function
/// of the robot's state, or of it plus noise, scores about 0: knowing the robot's present state,
/// its own past says nothing more; a feature of the world (a cup that stays toppled) remembers.
/// `q[i]` is the state of step i (0 / 1), `state[i]` its S, `follows[i]` whether step i directly
/// follows step i − 1. NaN when fewer than `min_pairs` pairs exist or q is constant on them.
double self_information(const std::vector<int>& q, const std::vector<int>& state,
                        const std::vector<char>& follows, std::size_t min_pairs = 100);

/// An abstraction module φ: encoder + clusterer (IncSFA + ROC in the paper).
struct Module {
  int id = 0;  ///< 1-based, in freezing order (loaded modules first)
  std::shared_ptr<Encoder> encoder;
  std::shared_ptr<Clusterer> clusterer;
  // Bookkeeping of the adaptive module.
  std::int64_t trained = 0;     ///< samples it trained on
  double smoothed_error = 0.0;  ///< moving average of ξ(t)
  bool smoothed_started = false;
  std::deque<Eigen::VectorXd> recent;  ///< latest outputs (for the structure check)
};

/// Result of gating one window.
struct GateResult {
  int module = -1;                  ///< index into the frozen list that takes the window; -1: none
  std::vector<double> mean_errors;  ///< each frozen module's mean error on the window
  double lowest_error =
      std::numeric_limits<double>::quiet_NaN();  ///< the lowest of mean_errors, below δ or not;
                                                 ///< NaN: no module
};

/// Gating (paper, sec. II-E): the frozen module with the lowest mean estimation error on the window
/// takes it if that error is below δ. `outputs[m]` receives module m's outputs on the window.
GateResult gate_window(const std::vector<const Module*>& frozen,
                       const std::vector<Eigen::VectorXf>& window, double delta,
                       std::vector<std::vector<Eigen::VectorXd>>* outputs = nullptr);

/// Absolute learning progress over the latest 2k window errors of one stream (oldest first):
/// |mean of the older k − mean of the newer k|; 0 while fewer than 2k are known.
double absolute_progress(const std::deque<double>& window_errors, int k);

/// The order in a run of a module's outputs (oldest first) under one fixed encoder: 1 − Δ / (2 v),
/// where Δ is the mean squared step between consecutive outputs and v their variance. For a signal
/// in random order E[Δ] = 2 v, whatever its distribution (about 0, negative on some runs); a slow
/// feature steps rarely (near 1). 0 with fewer than three outputs or no variance.
double window_order(const std::vector<Eigen::VectorXd>& outputs);

/// What one trained window did to the adaptive module.
struct TrainResult {
  double error_before = 0.0;  ///< ξ before the window
  double error_after = 0.0;   ///< ξ after its last sample
  double reward = 0.0;        ///< Σ_t −ξ̇(t) over the window = error_before − error_after
  std::vector<Eigen::VectorXd> outputs;
  std::vector<ClusterStep> steps;
  std::vector<double> smoothed;  ///< the moving average after each sample
};

/// Trains `m` on a window. `continues` says whether the window's first sample follows the previous
/// trained sample in time; later samples always do. Updates m's bookkeeping (trained count, moving
/// average with rate `smoothing`, recent outputs kept up to `recent_capacity`).
TrainResult train_window(Module& m, const std::vector<Eigen::VectorXf>& window, bool continues,
                         double smoothing, int recent_capacity);

/// Where the freezing rule and the quantizer take the two feature levels from.
enum class LevelSource {
  Clusters,  ///< the clusterer's two most occupied centres among the recent outputs
  Split,     ///< the best two-group split of the recent outputs themselves (split_two_groups)
};

/// Why a module may (or may not) be frozen.
struct FreezeCheck {
  bool ok = false;
  std::string reason;       ///< when not ok
  int low = -1, high = -1;  ///< the two main clusters (indices into centers()), ordered by y[0]
  double low_share = 0.0, high_share = 0.0;
  double separation = 0.0;
  double spread =
      0.0;  ///< mean distance of the recent outputs of the two main clusters to their centre
  double contrast = 0.0;  ///< separation / spread
  double flip_rate =
      0.0;  ///< share of consecutive recent outputs (both in the main clusters) that switch
  /// self_information of the candidate on fresh steps of its option (NaN when not computed).
  double information = std::numeric_limits<double>::quiet_NaN();
  /// The module passed every other test but adds no information to what the robot knows: it is
  /// to be replaced, not trained on.
  bool refuse = false;
};

/// The two most occupied clusters of `recent` under `clusterer`'s assignment, their shares and the
/// distance of their centres (low/high ordered by the first coordinate).
FreezeCheck two_cluster_structure(const Clusterer& clusterer,
                                  const std::deque<Eigen::VectorXd>& recent);

/// Two-means refinement of two anchors on `recent`: each output goes to the nearer anchor (ties to
/// `low`), each anchor moves to the mean of its outputs, until no output changes side (at most
/// `iterations` rounds). An anchor that gets no output keeps its place. The `means` quantizer uses
/// it: ROC's amnesic prototypes can sit in a cluster's tail, far from where most of its outputs
/// are.
void refine_two_means(const std::deque<Eigen::VectorXd>& recent, Eigen::VectorXd& low,
                      Eigen::VectorXd& high, int iterations = 50);

/// The best split of `recent` into two groups (the largest between-group sum of squares): for
/// one-dimensional outputs the exact optimum over all thresholds (Otsu's rule), for more dimensions
/// the same along the outputs' principal axis, then two-means rounds in the full space. `low` and
/// `high` receive the two group means, ordered by the first coordinate. Returns false when fewer
/// than two distinct outputs exist. Unlike a clusterer's amnesic prototypes, the means cannot sit
/// in a tail or on top of each other.
bool split_two_groups(const std::deque<Eigen::VectorXd>& recent, Eigen::VectorXd& low,
                      Eigen::VectorXd& high);

/// The structure of `recent` around two given levels: each output goes to the nearer level;
/// shares, separation, spread, contrast and flip rate as in two_cluster_structure (low/high are
/// 0 and 1).
FreezeCheck level_structure(const std::deque<Eigen::VectorXd>& recent, const Eigen::VectorXd& low,
                            const Eigen::VectorXd& high);

/// The two feature levels of module `m` under `source`: the clusterer's two main centres, or the
/// two-group split of the recent outputs. Returns the structure around them.
FreezeCheck feature_levels(const Module& m, LevelSource source, Eigen::VectorXd& low,
                           Eigen::VectorXd& high);

}  // namespace skillab::pipeline
