// Evaluation against ground truth (after learning, never fed back): which label an abstraction's
// feature state encodes, its agreement with it, and the three baselines of the same run (chance,
// the best function of the cell, the best function of the cell and the hand command).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "skillab/types.hpp"

namespace skillab::pipeline {

/// One evaluated step: the abstraction's feature state, the hand's cell index, the robot's hand
/// command, the labels.
struct EvalStep {
  int feature_state = 0;
  int cell = 0;
  bool hand_closed = false;  ///< what the robot last commanded its hand (not the ground truth)
  std::array<bool, kLabelNames.size()> labels{};
};

/// Agreement of a feature state with one label.
struct LabelScore {
  double agreement = 0.0;  ///< max over the two sign choices of the share of steps where they agree
  bool inverted = false;   ///< the best choice is "feature state 0 ⇔ label true"
  double chance = 0.0;     ///< the share of the label's majority value
  double pose_only = 0.0;  ///< the best agreement of any function of the hand's cell
  double pose_hand = 0.0;  ///< the best agreement of any function of the cell and the hand command
  double minority = 0.0;   ///< the share of the label's minority value
};

/// What a feature state is compared with: one label, or the OR / AND of two.
struct LabelExpr {
  enum class Op { One, Or, And };
  int a = -1;  ///< index into kLabelNames; -1: no label
  int b = -1;  ///< the second label of an OR / AND
  Op op = Op::One;
  bool valid() const { return a >= 0; }
  bool compound() const { return op != Op::One; }
  bool value(const std::array<bool, kLabelNames.size()>& labels) const;
  bool value(const GroundTruth& gt) const;
  /// The expression as summary.json writes it: "cup_toppled", "cup_grasped|cup_toppled" (or),
  /// "cup_grasped&hand_closed" (and); "none" without a label.
  std::string key() const;
  /// In words a person reads: "cup toppled", "cup away from home" (grasped or toppled).
  std::string words() const;
};

struct LabelMatch {
  int label = -1;    ///< index into kLabelNames of the best single label; -1 if no label varies
  LabelScore score;  ///< the scores of `expr`
  std::vector<LabelScore> all;  ///< per label, in kLabelNames order
  /// What the feature state encodes: the best single label, or the best OR / AND of two labels
  /// where that agrees at least kCompoundMargin better.
  LabelExpr expr;
  std::string name() const { return expr.key(); }
};

/// How much better an OR / AND of two labels must agree than the best single label to be named
/// instead: a compound always agrees at least as well on some stream, so it must earn its name.
inline constexpr double kCompoundMargin = 0.05;

/// The scores of one label expression over `steps` (agreement, chance, the pose baselines).
LabelScore score_expr(const std::vector<EvalStep>& steps, int cells, const LabelExpr& expr);

/// Scores every label. The best single label is the one with the largest lift (agreement − chance)
/// / (1 − chance) among labels whose minority value holds at least `min_minority` of the steps;
/// ties go to the lower index. Then every OR and AND of two labels is scored the same way, and the
/// best of them is the match if its agreement is at least kCompoundMargin above the single label's.
LabelMatch match_label(const std::vector<EvalStep>& steps, int cells, double min_minority);

/// Success statistics of a set of episodes.
struct EpisodeStats {
  int episodes = 0;
  int successes = 0;
  double mean_steps = 0.0;  ///< over the successful episodes (0 when none)
  /// Failed skill episodes that the skill ended because its own feature state changed without the
  /// event (the abstraction changed for another reason: the arm hiding the cup, a grasp, ...); the
  /// other failures ran out of time.
  int feature_changes_without_event = 0;
  /// Failed episodes in which the cup stood displaced (GroundTruth::cup_displaced) at some step:
  /// pushed off its spot instead of the event.
  int failures_cup_displaced = 0;
  double success_rate() const { return episodes ? static_cast<double>(successes) / episodes : 0.0; }
};

}  // namespace skillab::pipeline
