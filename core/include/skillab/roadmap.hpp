// The pose roadmap (the task-relevant roadmap, TRM) and the interface of the plugins that grow it.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "skillab/export.hpp"
#include "skillab/plugin.hpp"
#include "skillab/types.hpp"

namespace skillab {

/// One joint of a kinematic chain.
struct JointInfo {
  std::string name;
  double lower = 0.0;  ///< radians (or metres for a prismatic joint)
  double upper = 0.0;
};

/// What a posture q achieves, as the roadmap's costs need it. World frame, metres.
struct PostureFeatures {
  Eigen::Vector3d hand_position = Eigen::Vector3d::Zero();       ///< palm centre of the right hand
  Eigen::Vector3d palm_normal = -Eigen::Vector3d::UnitZ();       ///< outward normal of the palm
  Eigen::Vector3d left_hand_position = Eigen::Vector3d::Zero();  ///< palm centre of the left hand
  Eigen::Vector3d head_position = Eigen::Vector3d::Zero();       ///< midpoint between the eyes
  Eigen::Vector3d gaze_direction = Eigen::Vector3d::UnitX();  ///< unit vector the head looks along
};

/// The task the roadmap covers and the constraints it must respect, as the simulator proposes them.
struct RoadmapTask {
  int cols = 10;                                     ///< cells along x (west → east)
  int rows = 5;                                      ///< cells along y (south → north)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< hand target of cell (0, 0), world frame
  double dx = 0.06;                                  ///< cell spacing along x, metres
  double dy = 0.06;                                  ///< cell spacing along y, metres
  Eigen::Vector3d left_hand_center = Eigen::Vector3d::Zero();  ///< centre of the left hand's region
  double left_hand_radius = 0.1;                               ///< radius of that region, metres
  Eigen::Vector3d gaze_target =
      Eigen::Vector3d::Zero();  ///< the point on the table the head looks at
  /// Hand target of a cell.
  Eigen::Vector3d target(GridCell c) const {
    return origin + Eigen::Vector3d(c.x * dx, c.y * dy, 0.0);
  }
};

/// Forward kinematics of a simulator's robot, without physics. Exposed by Simulator::kinematics().
class SKILLAB_EXPORT KinematicModel {
 public:
  virtual ~KinematicModel() = default;
  /// Identifies the chain (structure, link lengths, limits): a roadmap made for another id is
  /// stale.
  virtual std::string chain_id() const = 0;
  /// The joints a posture vector holds, in order. May be empty (a world with no arm).
  virtual const std::vector<JointInfo>& joints() const = 0;
  /// A posture inside the limits to start searches from.
  virtual Eigen::VectorXd home_posture() const = 0;
  /// Forward kinematics. `q` has joints().size() entries.
  virtual PostureFeatures forward(const Eigen::VectorXd& q) const = 0;
  /// The grid and constraints this robot's roadmap should cover.
  virtual RoadmapTask task() const = 0;
};

/// One node of the roadmap: a posture that puts the hand over one grid cell.
struct RoadmapNode {
  GridCell cell;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< the hand target
  Eigen::VectorXd posture;     ///< joint values (empty for a world with no arm)
  double task_error = 0.0;     ///< ‖hand − target‖, metres
  double palm_tilt_deg = 0.0;  ///< angle of the palm normal from straight down
  double cost = 0.0;           ///< the optimiser's final total cost
};

/// The pose grid S†: cols x rows nodes, node index = y * cols + x.
struct Roadmap {
  int cols = 0;
  int rows = 0;
  std::string chain_id;  ///< KinematicModel::chain_id() it was grown for
  std::vector<RoadmapNode> nodes;
  bool from_cache = false;  ///< true when the last build() loaded it from a cache file

  int size() const { return cols * rows; }
  bool contains(GridCell c) const { return c.x >= 0 && c.y >= 0 && c.x < cols && c.y < rows; }
  int index(GridCell c) const { return c.y * cols + c.x; }
  GridCell cell(int index) const { return {index % cols, index / cols}; }
  const RoadmapNode& node(GridCell c) const { return nodes.at(static_cast<std::size_t>(index(c))); }
};

/// A roadmap plugin: grows (or loads from its cache) the roadmap for a kinematic chain.
class SKILLAB_EXPORT RoadmapBuilder {
 public:
  virtual ~RoadmapBuilder() = default;
  /// Builds the roadmap for `model`, or loads it from `cache_dir` when a cache entry made for
  /// exactly the same inputs exists. A corrupt or stale cache entry is rebuilt with a warning.
  /// Throws std::runtime_error when no acceptable roadmap can be made.
  virtual Roadmap build(const KinematicModel& model, const std::filesystem::path& cache_dir) = 0;
};

template <>
struct PluginKindOf<RoadmapBuilder> {
  static constexpr PluginKind value = PluginKind::Roadmap;
};

}  // namespace skillab
