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

struct LabelMatch {
  int label = -1;  ///< index into kLabelNames; -1 if no label varies in the run
  LabelScore score;
  std::vector<LabelScore> all;  ///< per label, in kLabelNames order
  std::string name() const {
    return label < 0 ? "none" : std::string(kLabelNames[static_cast<std::size_t>(label)]);
  }
};

/// Scores every label. The match is the label with the largest lift (agreement − chance) / (1 −
/// chance) among labels whose minority value holds at least `min_minority` of the steps; ties go to
/// the lower index.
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
  double success_rate() const { return episodes ? static_cast<double>(successes) / episodes : 0.0; }
};

}  // namespace skillab::pipeline
