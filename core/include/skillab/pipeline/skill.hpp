// Skills as target options (paper, sec. III): the quantizer that turns a frozen abstraction's
// output into two feature states, the augmented state space S† × S^φ, the transition and eq. (6)
// reward models estimated from (s, a, s', y) samples, and the skill itself (policy, initiation set,
// termination).
#pragma once

#include <algorithm>
#include <cmath>
#include <deque>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skillab/learner.hpp"
#include "skillab/pipeline/pipeline_export.hpp"
#include "skillab/types.hpp"

namespace skillab::pipeline {

/// ‖a − b‖² by a plain loop (short vectors; avoids Eigen's wide reductions).
inline double squared_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double s = 0.0;
  const Eigen::Index n = std::min(a.size(), b.size());
  for (Eigen::Index i = 0; i < n; ++i) s += (a(i) - b(i)) * (a(i) - b(i));
  return s;
}

/// Maps a feature output y to a feature state in {0, 1} (the paper's −1 / +1).
struct SKILLAB_PIPELINE_EXPORT Quantizer {
  enum class Kind { Sign, Threshold };
  Kind kind = Kind::Threshold;
  Eigen::VectorXd low;   ///< Threshold: the centre of feature state 0 (lower first coordinate)
  Eigen::VectorXd high;  ///< Threshold: the centre of feature state 1
  /// Threshold: the band around the midpoint, as a share of half the centres' distance, inside
  /// which the previous state is kept (0: none). A slow feature crosses the whole gap at an event;
  /// a small wobble around the midpoint does not change the state.
  double hysteresis = 0.0;
  /// Sign: y[0] ≥ 0 → 1. Threshold: the nearer of the two centres (the midpoint plane between
  /// them).
  int state(const Eigen::VectorXd& y) const;
  /// The state after `previous` (0 or 1; −1: none) for output y, with the hysteresis band.
  int state(const Eigen::VectorXd& y, int previous) const;
  std::string kind_name() const { return kind == Kind::Sign ? "sign" : "threshold"; }
};

/// The feature state of a stream as a skill sees it, step by step: the quantizer's state, where a
/// change counts only once the new state has held for `persistence` consecutive steps. A slow
/// feature steps at an event and stays; a blip of a few steps (the arm passing between the eyes and
/// the cup reads like a toppled cup) is not a change. With persistence 1 every change counts at
/// once. This is the causal form used while a skill runs; SkillModel labels logged streams with the
/// same rule, looking ahead instead of waiting.
class FeatureTracker {
 public:
  FeatureTracker(const Quantizer& quantizer, int persistence)
      : quantizer_(&quantizer), persistence_(std::max(persistence, 1)) {}
  /// Starts a stream at output y; returns its state.
  int reset(const Eigen::VectorXd& y) {
    raw_ = state_ = quantizer_->state(y);
    run_ = 0;
    return state_;
  }
  /// The state after the next output y.
  int update(const Eigen::VectorXd& y) {
    raw_ = quantizer_->state(y, raw_);
    if (raw_ == state_) {
      run_ = 0;
    } else if (++run_ >= persistence_) {
      state_ = raw_;
      run_ = 0;
    }
    return state_;
  }
  int state() const { return state_; }
  int raw() const { return raw_; }

 private:
  const Quantizer* quantizer_;
  int persistence_;
  int state_ = 0;
  int raw_ = 0;
  int run_ = 0;
};

/// One logged step of an option's stream, as the skill's models need it.
struct Transition {
  GridCell from;
  Action action = Action::North;
  GridCell to;
  Eigen::VectorXd y_from;  ///< the abstraction's output before the action
  Eigen::VectorXd y_to;    ///< and after it
  bool chained =
      false;  ///< follows the previous transition added to a model (its feature state carries on)
  bool hand_from = false;   ///< the robot's hand command before the action (true: closed)
  bool hand_to = false;     ///< and after it
  bool moved_from = false;  ///< the arm moved since the hand closed, before the action
  bool moved_to = false;    ///< and after it
};

/// The augmented state space S† × S^φ: S† is the roadmap cell times the robot's hand state
/// and S^φ two feature states. index = feature_state * poses() + hand * cells() + cell, where
/// hand is 0 (open) or 1 (closed) with `hands` = 2, and with `hands` = 3 also 2: closed, and the
/// arm moved since the hand closed (the robot's own motor memory: a hand closed on the spot
/// versus one that has carried whatever it closed on). With `hands` = 1 the hand is not part of
/// the state (skills saved before it was); every hand then maps to the open one.
struct AugmentedSpace {
  int cols = 10;
  int rows = 5;
  int hands = 2;
  int cells() const { return cols * rows; }
  int poses() const { return hands * cells(); }  ///< |S†|
  int states() const { return 2 * poses(); }
  int hand_index(bool hand_closed, bool moved) const {
    if (hands < 2 || !hand_closed) return 0;
    return hands > 2 && moved ? 2 : 1;
  }
  int index(GridCell c, bool hand_closed, int feature_state, bool moved = false) const {
    return feature_state * poses() + hand_index(hand_closed, moved) * cells() + c.y * cols + c.x;
  }
  /// The state with the hand open.
  int index(GridCell c, int feature_state) const { return index(c, false, feature_state); }
  GridCell cell(int s) const { return {(s % cells()) % cols, (s % cells()) / cols}; }
  bool hand_closed(int s) const { return hands > 1 && (s % poses()) >= cells(); }
  bool hand_moved(int s) const { return hands > 2 && (s % poses()) >= 2 * cells(); }
  int feature_state(int s) const { return s / poses(); }
};

/// Which output eq. (6), r = ‖y(t) − y(t−1)‖, is taken on.
enum class SkillReward {
  Quantized,  ///< the quantized output, −1 / +1 (the paper's skill learner): r = 2 on a
              ///< feature-state change
  Raw,        ///< the abstraction's raw output y, on every transition
  Change,  ///< the raw output, counted only on transitions that change the feature state (else 0)
};

/// Counts of (s, a, s') and sums of the eq. (6) reward per (s, a).
class SkillModel {
 public:
  /// `persistence`: steps a new feature state must hold before a transition counts as a change
  /// (FeatureTracker); the transition where the held run starts is the one that changes.
  SkillModel(AugmentedSpace space, Quantizer quantizer, SkillReward reward = SkillReward::Quantized,
             int persistence = 1);
  /// Adds a transition; a chained one starts in the feature state the previous one ended in.
  /// With persistence > 1 a transition whose new state has not yet held long enough waits for the
  /// next ones (or finish()). Returns the quantizer's state after it (before persistence).
  int add(const Transition& t);
  /// Decides the transitions still waiting (a run cut short by the end of the stream is no change).
  /// Call before mdp() when persistence > 1.
  void finish();
  /// The MDP: P(s' | s, a) = count / visits; R(s, a) = mean reward; rows of unvisited (s, a) are 0.
  /// `terminal`: the option ends when the feature state changes, so every transition into the other
  /// feature state goes to one extra absorbing, zero-reward state (index states()); the MDP then
  /// has states() + 1 states.
  FiniteMdp mdp(double gamma, bool terminal = false) const;
  std::int64_t visits(int s, int a) const {
    return visits_[static_cast<std::size_t>(s) * kNumActions + a];
  }
  double mean_reward(int s, int a) const;
  std::int64_t samples() const { return samples_; }
  /// Pseudo-visits of zero reward added to every (s, a) when the mean reward is taken: R = sum /
  /// (visits + prior). A change seen once (a blip, an occlusion, a cup that slid) then weighs less
  /// than one seen on every visit. 0: the plain mean.
  void set_reward_prior(double prior) { reward_prior_ = std::max(prior, 0.0); }
  const AugmentedSpace& space() const { return space_; }
  const Quantizer& quantizer() const { return quantizer_; }
  int persistence() const { return persistence_; }

 private:
  AugmentedSpace space_;
  struct Pending {
    Transition t;
    int raw_to = 0;
  };
  void commit_ready(bool flush);
  void record(const Transition& t, int f1, int f2);

  Quantizer quantizer_;
  SkillReward reward_;
  int persistence_ = 1;
  std::deque<Pending> pending_;
  int committed_ = -1;  ///< the feature state before pending_.front() (after the last decided one)
  int raw_last_ = -1;   ///< the quantizer's state after the last added transition
  std::vector<double> counts_;
  std::vector<double> reward_sum_;
  std::vector<std::int64_t> visits_;
  std::int64_t samples_ = 0;
  double reward_prior_ = 0.0;
};

/// A target option: the frozen abstraction (by module id), quantizer, policy over the augmented
/// space, initiation set, termination (a change of feature state, or `timeout` steps).
struct Skill {
  int id = 0;
  int abstraction = 0;  ///< the module id of its abstraction
  std::string option;   ///< the exploratory option whose stream it was built from
  AugmentedSpace space;
  Quantizer quantizer;
  std::vector<int> policy;       ///< action per augmented state
  std::vector<char> initiation;  ///< 1 for augmented states in the initiation set
  std::vector<double> rewards;   ///< R(s, a), states x actions (the model's mean eq. (6) reward)
  std::vector<std::int64_t> visits;  ///< model samples per (s, a)
  Eigen::MatrixXd q;                 ///< the learner's Q(s, a)
  int timeout = 30;
  int persistence = 1;  ///< steps a new feature state must hold to count as a change
  std::int64_t model_samples = 0;

  /// The skill's action in `cell` with the hand command `hand_closed` and feature state `fs`;
  /// `moved`: the arm moved since the hand closed (used when the skill's space has 3 hand states).
  Action act(GridCell cell, bool hand_closed, int fs, bool moved = false) const {
    return static_cast<Action>(
        policy.at(static_cast<std::size_t>(space.index(cell, hand_closed, fs, moved))));
  }
  /// The same with the hand open.
  Action act(GridCell cell, int fs) const { return act(cell, false, fs); }
  /// The option's termination: the feature state (FeatureTracker with `persistence`) differs from
  /// the one it started in, or time-out.
  bool terminates(int start_state, int current_state, int steps) const {
    return current_state != start_state || steps >= timeout;
  }
};

/// Builds the skill from its model with `learner`. `initiation_cells` is the exploratory option's
/// initiation set over the cells (the skill's is that times both hand commands and both feature
/// states). The skill keeps the
/// model's quantizer and persistence.
Skill build_skill(const SkillModel& model, Learner& learner, double gamma,
                  const std::vector<char>& initiation_cells, int timeout, bool terminal = false);

}  // namespace skillab::pipeline
