// The knobs every simulated world shares (the cup's home and size, the interactor's delay, where it
// acts and what it returns, the tray, the eyes, the shades), read by one reader so that they have
// one name, one meaning and one unit in every world. Each world passes its own defaults and bounds
// and reads its own further keys from the same groups; a key a world does not read is an error
// naming that world.
//
//     simulator:
//       cup: {home: [2, 2], radius: 0.03, height: 0.10, lift: 0.02, shade: 0.9}
//       interactor: {delay: [100, 300], hand_cells: null, returns: toppled, shade: 0.8}
//       tray: {cell: null, size: [0.08, 0.08, 0.01], delay: [100, 300], shade: 0.7}
//       table: {shade: 0.45}
//       eyes: {gaze: fixed, gaze_point: [0, 0.3, 0], baseline: 0.068, fov_y_deg: 50}
//       left_hand: {radius: 0.1}
//       background: 0.2
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

#include "skillab/config.hpp"
#include "skillab/export.hpp"
#include "skillab/plugin.hpp"
#include "skillab/types.hpp"

namespace skillab {

/// A number's default and allowed range in one world.
struct NumberKnob {
  double value = 0.0;
  Bounds bounds = Bounds::any();
};

/// One world's defaults (and bounds) for the shared knobs.
struct WorldKnobDefaults {
  GridCell cup_home{2, 2};
  NumberKnob cup_radius{0.03, Bounds::positive()};
  NumberKnob cup_height{0.10, Bounds::positive()};
  NumberKnob cup_lift{0.02, Bounds::at_least(0)};
  double cup_shade = 0.9;
  int delay_min = 100, delay_max = 300;
  bool returns_displaced = false;
  double interactor_shade = 0.8;
  std::array<double, 3> tray_size{0.08, 0.08, 0.01};
  int tray_delay_min = 100, tray_delay_max = 300;
  double tray_shade = 0.7;
  double table_shade = 0.45;
  /// Empty: the world derives the point it looks at (`eyes.gaze_point: null` is then allowed).
  std::optional<Eigen::Vector3d> gaze_point;
  NumberKnob baseline{0.068, Bounds::at_least(0)};
  NumberKnob fov_y_deg{50.0, Bounds::open(0, 180)};
  double left_hand_radius = 0.10;
  double background = 0.2;
};

/// The shared knobs as read (units: cells, control steps, metres, degrees, gray levels in [0, 1]).
struct WorldKnobs {
  GridCell cup_home{};  ///< `cup.home`: the cell the cup stands in at reset and is put back to
  double cup_radius{};  ///< `cup.radius`, m
  double cup_height{};  ///< `cup.height`, m
  double cup_lift{};    ///< `cup.lift`: how far a grasped cup is lifted, m
  float cup_shade{};    ///< `cup.shade`
  int delay_min{};      ///< `interactor.delay` [min, max]: control steps after a topple before it
  int delay_max{};      ///< may act, uniform
  /// `interactor.hand_cells` [x_min, y_min, x_max, y_max]: it acts only while the hand is in this
  /// box of cells (inclusive); null: the half of the grid away from the cup's home.
  std::array<int, 4> hand_cells{};
  bool returns_displaced{};             ///< `interactor.returns: displaced` (else `toppled`)
  float interactor_shade{};             ///< `interactor.shade`
  std::optional<GridCell> tray_cell{};  ///< `tray.cell`; empty: no tray
  Eigen::Vector3d tray_size =
      Eigen::Vector3d::Zero();  ///< `tray.size` full extents [x, y, thickness], m
  float tray_shade{};           ///< `tray.shade`
  int tray_delay_min{};      ///< `tray.delay` [min, max]: control steps a cup set on the tray stays
  int tray_delay_max{};      ///< there before the interactor may take it home, uniform
  float table_shade{};       ///< `table.shade`
  bool gaze_follows_pose{};  ///< `eyes.gaze: follow_pose` (else `fixed`)
  std::optional<Eigen::Vector3d> gaze_point{};  ///< `eyes.gaze_point`, m; empty: the world's own
  double baseline{};                            ///< `eyes.baseline`: between the two eyes, m
  double fov_y_deg{};                           ///< `eyes.fov_y_deg`: vertical field of view, deg
  double left_hand_radius{};                    ///< `left_hand.radius`, m
  float background{};                           ///< `background`: gray level of empty pixels
};

/// Reads a simulator's section: the shared knobs with read(), the world's own keys through top()
/// and the group readers, then finish() rejects what nobody read, naming the world.
class SKILLAB_EXPORT WorldKnobReader {
 public:
  /// `world` names the plugin in messages ("grid": "the grid world has no such knob").
  WorldKnobReader(const PluginArgs& args, std::string world);

  ConfigReader& top() { return top_; }
  ConfigReader& cup() { return cup_; }
  ConfigReader& interactor() { return interactor_; }
  ConfigReader& tray() { return tray_; }
  ConfigReader& table() { return table_; }
  ConfigReader& eyes() { return eyes_; }
  ConfigReader& left_hand() { return left_hand_; }

  /// The shared knobs on a `cols` x `rows` grid of cells.
  WorldKnobs read(const WorldKnobDefaults& d, int cols, int rows);
  /// Throws on the first key no one read, in the world's name.
  void finish() const;

 private:
  std::string path_, owner_;
  ConfigReader top_, cup_, interactor_, tray_, table_, eyes_, left_hand_;
};

}  // namespace skillab
