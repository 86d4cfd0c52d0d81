// Small value types shared by every plugin kind: grid cells, actions, ground-truth labels.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include "skillab/export.hpp"

namespace skillab {

/// A cell of the pose grid S† (the task-relevant roadmap's node lattice).
/// `x` runs west → east (0 .. cols-1), `y` runs south → north (0 .. rows-1).
struct GridCell {
  int x = 0;
  int y = 0;
  friend bool operator==(const GridCell&, const GridCell&) = default;
};

/// The robot's six actions (paper, sec. IV). The order is fixed: it indexes MDP actions.
enum class Action : int { North = 0, East = 1, South = 2, West = 3, HandClose = 4, HandOpen = 5 };
inline constexpr int kNumActions = 6;

/// "north", "east", ... as written in logs and CSV files.
SKILLAB_EXPORT std::string_view action_name(Action a);
/// Cell reached from `c` by a move action; HandClose/HandOpen return `c`. Not clipped to the grid.
SKILLAB_EXPORT GridCell neighbour(GridCell c, Action a);

/// Ground truth for evaluation and plots only. The learner never sees it: the pipeline passes it to
/// the evaluator and the per-step log, nowhere else.
struct GroundTruth {
  GridCell hand;                   ///< the hand's roadmap cell
  bool cup_toppled = false;        ///< cup tilted past the simulator's topple angle
  bool cup_grasped = false;        ///< cup held by the closed hand (moves with it)
  bool hand_closed = false;        ///< the hand's open/closed state
  bool interactor_active = false;  ///< the interactor's arm is in the scene
  /// The robot's own body hides more than kCupOccludedShare of the cup's visible side in either eye
  /// (occlusion.hpp); cup_occluded_share is that share, the larger of the two eyes'.
  bool cup_occluded = false;
  double cup_occluded_share = 0.0;
  /// The cup stands upright on the tray (a world with a tray; false in a world without one).
  bool cup_on_tray = false;
  /// The cup stands upright, not held and not on the tray, with its centre more than
  /// kCupDisplacedMetres (horizontally) from its home spot: pushed or set down elsewhere.
  bool cup_displaced = false;
  Eigen::Vector3d cup_position = Eigen::Vector3d::Zero();  ///< world frame, metres
  double cup_tilt_deg = 0.0;  ///< angle between the cup axis and the vertical, degrees
};

/// The binary labels an abstraction can be matched against, by name, in a fixed order.
inline constexpr std::array<std::string_view, 7> kLabelNames = {
    "cup_toppled",  "cup_grasped", "hand_closed",  "interactor_active",
    "cup_occluded", "cup_on_tray", "cup_displaced"};
/// How far (horizontally, metres) an upright cup's centre must be from its home spot to count as
/// cup_displaced: well above the placement jitter (at most 2 mm per axis), well below one roadmap
/// cell, so a cup nudged by the arm and one set down in another cell both count.
inline constexpr double kCupDisplacedMetres = 0.015;
/// Value of label `i` (index into kLabelNames) in `gt`.
SKILLAB_EXPORT bool label_value(const GroundTruth& gt, std::size_t i);

}  // namespace skillab
